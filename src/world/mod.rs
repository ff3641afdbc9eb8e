//! The world: the arena, the walkers, their noise, collision detection and tracking
//! (MODEL.md §1–§3; the paper's "Experimental Setup").
//!
//! One [`World::step`] is one 30 Hz tick: every agent that is not halted takes one noisy step
//! towards its target, then `collision` detection halts and undoes what came too close.

pub(crate) mod agent;
pub(crate) mod collision;
pub(crate) mod noise;
pub(crate) mod tracking;
mod ziggurat_tables;

use nalgebra::{Point2, Vector2};

pub use agent::{Agent, Role, State, Target};
use noise::{Purpose, TrialNoise};

use crate::model::{ArenaConfig, NoiseConfig, Scenario, WorldConfig};

/// The simulated arena with its agents. Agent 0 is the robot; the humans follow in file order.
#[derive(Debug, Clone)]
pub struct World {
    /// The arena and its locations.
    pub arena: ArenaConfig,
    /// Collision detection settings.
    pub config: WorldConfig,
    /// Noise levels of the walkers.
    pub noise: NoiseConfig,
    /// All agents, robot first.
    pub agents: Vec<Agent>,
    /// Ticks taken so far.
    pub tick: u64,
    /// Length of a tick, seconds.
    pub dt: f64,
    old: Vec<Point2<f64>>,
    /// The robot's position and target when a full step last found it holding or arrived.
    settled: Option<(Point2<f64>, Target)>,
}

impl World {
    /// Sets up a trial: agents at their starts (robot first, then the humans in file order), each
    /// with its speed factor drawn from `noise` (the trial's `noise::Stream::World` source).
    pub fn new(scenario: &Scenario, noise: &mut TrialNoise) -> World {
        let mut agents = Vec::with_capacity(scenario.humans.len() + 1);
        let specs = std::iter::once((&scenario.robot, Role::Robot))
            .chain(scenario.humans.iter().map(|h| (h, Role::Human)));
        for (slot, (spec, role)) in specs.enumerate() {
            let stream = noise::agent_key(role, &spec.name);
            let factor = noise::speed_factor(noise, slot, stream, scenario.noise.speed);
            let (target, state) = match (role, spec.goal) {
                (Role::Human, Some(g)) => (Target::Location(g), State::Walking),
                (Role::Human, None) => (Target::Hold, State::Standing),
                (Role::Robot, _) => (Target::Hold, State::Holding),
            };
            agents.push(Agent {
                name: spec.name.clone(),
                role,
                stream,
                pos: spec.start,
                start_heading: spec.heading,
                step_direction: None,
                speed: spec.speed * factor,
                speed_factor: factor,
                target,
                state,
                was_intercepted: false,
                halted_at: None,
                min_danger_distance: scenario.arena.danger_distance(spec.start),
            });
        }
        World {
            arena: scenario.arena.clone(),
            config: scenario.world.clone(),
            noise: scenario.noise.clone(),
            old: agents.iter().map(|a| a.pos).collect(),
            agents,
            tick: 0,
            dt: scenario.run.dt(),
            settled: None,
        }
    }

    /// Simulated time, seconds.
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.dt
    }

    /// The robot.
    pub fn robot(&self) -> &Agent {
        &self.agents[0]
    }

    /// Gives the robot a new target (from the controller or the Ethical Layer).
    pub fn set_robot_target(&mut self, target: Target) {
        self.agents[0].target = target;
    }

    /// The point an agent is walking to and how close it stops to it.
    fn aim(&self, a: &Agent) -> Option<(Point2<f64>, f64)> {
        let radius = match a.target {
            Target::Location(_) => self.config.collision_distance,
            _ => self.config.point_tolerance,
        };
        self.target_point(a.target).map(|p| (p, radius))
    }

    /// The point a target stands for (`None` for [`Target::Hold`]).
    pub fn target_point(&self, target: Target) -> Option<Point2<f64>> {
        match target {
            Target::Hold => None,
            Target::Location(l) => Some(self.arena.locations[l].position),
            Target::Point(p) => Some(p),
        }
    }

    /// Advances the world by one tick, drawing the noise of the agents that step from `noise`
    /// (the trial's `noise::Stream::World` source).
    #[inline]
    pub fn step(&mut self, noise: &mut TrialNoise) {
        if self.is_still() {
            // Nobody can move this tick: only time passes (most of a trial's second half, once
            // the robot has arrived and the human is halted). Nobody draws either: each draw has
            // its own place in its agent's stream, so skipping one shifts no other.
            self.tick += 1;
            return;
        }
        self.step_agents(noise);
    }

    /// Lets `ticks` ticks pass in one step while [`World::is_still`]: what as many calls of
    /// [`World::step`] would do, since a still tick changes nothing but the clock and draws
    /// nothing.
    pub fn pass(&mut self, ticks: u64) {
        debug_assert!(self.is_still());
        self.tick += ticks;
    }

    /// Whether a full step would change nothing but the clock: no human walks (and
    /// none can be released), and the robot holds or has arrived where a full step last found it
    /// so, at the same position with the same target (the step's decision depends on nothing
    /// else). It stays so until something outside the world changes (the robot's target, at the
    /// next layer cycle): every tick until then can be [`World::pass`]ed.
    #[inline]
    pub fn is_still(&self) -> bool {
        !self.config.resume
            && self.agents.iter().all(|a| match a.role {
                Role::Human => a.state != State::Walking,
                Role::Robot => self.settled == Some((a.pos, a.target)),
            })
    }

    /// One tick in full: every agent steps, then collision detection. What [`World::step`] does
    /// when the world is not [`World::is_still`], for a caller that has just checked that (the
    /// trial loop), so that the check is not made twice.
    #[inline(never)]
    pub(crate) fn step_agents(&mut self, noise: &mut TrialNoise) {
        if self.config.resume {
            collision::release_humans(self);
        }
        self.settled = None;
        for i in 0..self.agents.len() {
            let a = &self.agents[i];
            self.old[i] = a.pos;
            let moves = match a.role {
                Role::Robot => true,
                Role::Human => a.state == State::Walking,
            };
            let aim = if moves { self.aim(a) } else { None };
            let a = &mut self.agents[i];
            let Some((goal, radius)) = aim else {
                if a.role == Role::Robot {
                    a.state = State::Holding;
                    self.settled = Some((a.pos, a.target));
                }
                continue;
            };
            let to = goal - a.pos;
            let dist = to.norm();
            if dist <= radius {
                if a.role == Role::Robot {
                    a.state = State::Arrived;
                    self.settled = Some((a.pos, a.target));
                }
                continue;
            }
            // Only an agent that steps draws: its wobble and jitter are draws 2k and 2k + 1 of
            // its stream's step region at tick k (docs/noise.md).
            let k = 2 * self.tick;
            let wobble = noise.scaled(i, a.stream, Purpose::Step, k, self.noise.wobble);
            let jitter = 1.0 + noise.scaled(i, a.stream, Purpose::Step, k + 1, self.noise.step);
            let step = a.speed * self.dt * jitter.max(0.0);
            // The bearing to the goal turned by the wobble: the unit vector rotated, instead of
            // atan2, an addition and sin/cos of the sum (the same direction, to the last bits).
            let (s, c) = libm::sincos(wobble);
            let u = to / dist;
            let d = Vector2::new(u.x * c - u.y * s, u.x * s + u.y * c);
            a.step_direction = Some(d);
            a.pos = if matches!(a.target, Target::Point(_)) && step >= dist {
                goal
            } else {
                a.pos + step * d
            };
            a.pos.x = a.pos.x.clamp(0.0, self.arena.width);
            a.pos.y = a.pos.y.clamp(0.0, self.arena.height);
            a.state = State::Walking;
        }
        self.tick += 1;
        // Only an agent that walks this tick can move, collide or arrive: with none walking
        // (everyone halted, arrived or holding, most of a trial's second half) collision
        // detection and the danger minimum have nothing to change.
        if self.agents.iter().all(|a| a.state != State::Walking) {
            return;
        }
        collision::detect(self, self.time());
        for (a, old) in self.agents.iter_mut().zip(&self.old) {
            // An agent where it was (halted, arrived, or its step undone) is no nearer than it
            // was: its distance is already in the minimum.
            if a.pos == *old {
                continue;
            }
            if let Some(d) = self.arena.danger_distance(a.pos) {
                a.min_danger_distance = Some(a.min_danger_distance.map_or(d, |m| m.min(d)));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::noise::{Stream, trial_rng};
    use crate::world::tracking::Tracker;

    /// Everything a tick can change, to compare two worlds.
    fn state(w: &World) -> String {
        format!("{} {:?}", w.tick, w.agents)
    }

    fn load(name: &str) -> Scenario {
        crate::scenario::load(format!("scenarios/{name}.toml").as_ref())
            .unwrap()
            .scenario
    }

    /// A tick taken by the idle shortcut changes what a full step changes: nothing but the time.
    /// Checked on experiment 3 through a whole trial, as the robot walks, arrives, and is sent
    /// elsewhere; and a still span passed in one step ends where the ticks one by one end.
    #[test]
    fn an_idle_tick_is_a_full_tick() {
        let s = load("exp3_human_safety");
        let mut rng = trial_rng(3, 1, Stream::World);
        let mut w = World::new(&s, &mut rng);
        w.set_robot_target(Target::Location(1));
        let mut idle = 0;
        for k in 0..3600 {
            if k == 2400 {
                // A new target: the robot walks again.
                w.set_robot_target(Target::Point(nalgebra::Point2::new(1.0, 1.0)));
            }
            let (mut full, mut full_rng) = (w.clone(), rng.clone());
            full.step_agents(&mut full_rng);
            if w.is_still() {
                idle += 1;
                let mut passed = w.clone();
                passed.pass(7);
                let mut one_by_one = w.clone();
                for _ in 0..7 {
                    one_by_one.step(&mut rng.clone());
                }
                assert_eq!(state(&passed), state(&one_by_one), "tick {k}");
            }
            w.step(&mut rng);
            assert_eq!(state(&w), state(&full), "tick {k}");
        }
        assert!(idle > 1000, "the shortcut was taken {idle} times");
        assert!(w.agents.iter().all(|a| a.state != State::Walking));
    }

    /// Steps `w` for `ticks` ticks, the robot held where it stands, recording every agent's
    /// position and heading at every tick and the tracker's report of each at every 30th.
    fn walk(s: &Scenario, trial: u32, ticks: u64) -> Vec<Vec<(String, [f64; 3])>> {
        let mut noise = trial_rng(s.run.seed, trial, Stream::World);
        let mut tracking = trial_rng(s.run.seed, trial, Stream::Tracking);
        let mut w = World::new(s, &mut noise);
        let tracker = Tracker {
            position_sd: s.noise.tracking,
            heading_sd: s.noise.tracking_heading,
        };
        let mut rows = Vec::new();
        for k in 0..ticks {
            let mut row: Vec<(String, [f64; 3])> = w
                .agents
                .iter()
                .map(|a| (a.name.clone(), [a.pos.x, a.pos.y, a.heading()]))
                .collect();
            if k % 30 == 0 {
                let obs = tracker.observe(&w, &mut tracking, k / 30, None, None);
                let p = obs.robot;
                row.push(("seen robot".into(), [p.position.x, p.position.y, p.heading]));
                for h in &obs.humans {
                    let p = h.pose;
                    row.push((
                        format!("seen {}", h.name),
                        [p.position.x, p.position.y, p.heading],
                    ));
                }
            }
            rows.push(row);
            w.step(&mut noise);
        }
        rows
    }

    /// The rows of the agents `keep` names, in the order of `keep`.
    fn only(rows: &[Vec<(String, [f64; 3])>], keep: &[&str]) -> Vec<Vec<(String, [f64; 3])>> {
        rows.iter()
            .map(|row| {
                let mut r: Vec<_> = row
                    .iter()
                    .filter(|(n, _)| keep.iter().any(|k| n == k || *n == format!("seen {k}")))
                    .cloned()
                    .collect();
                r.sort_by_key(|(n, _)| keep.iter().position(|k| n.ends_with(k)));
                r
            })
            .collect()
    }

    /// Two scenarios that differ only in one human give the other agents identical noise: with
    /// every noise on, H1 walks the same path to the last bit and the tracker reports the robot
    /// and H1 the same, whether H2 walks, stands or is not there (H2 never comes near them).
    #[test]
    fn another_human_leaves_an_agents_noise_alone() {
        let base = load("two_humans_equal");
        assert!(base.noise.step > 0.0 && base.noise.wobble > 0.0 && base.noise.tracking > 0.0);
        let keep = ["robot", "H1"];
        for trial in 0..3 {
            let want = only(&walk(&base, trial, 1200), &keep);
            let mut without = base.clone();
            without.humans.remove(1);
            assert_eq!(
                only(&walk(&without, trial, 1200), &keep),
                want,
                "trial {trial}"
            );
            let mut standing = base.clone();
            standing.humans[1].goal = None;
            assert_eq!(
                only(&walk(&standing, trial, 1200), &keep),
                want,
                "trial {trial}"
            );
            let mut slower = base.clone();
            slower.humans[1].speed *= 0.5;
            let rows = walk(&slower, trial, 1200);
            assert_eq!(only(&rows, &keep), want, "trial {trial}");
            // ... while H2's own path did change.
            assert_ne!(
                only(&rows, &["H2"]),
                only(&walk(&base, trial, 1200), &["H2"])
            );
        }
    }

    /// Permuting the humans permutes their noise: each human walks the same path, to the last
    /// bit, whichever place it has in the file.
    #[test]
    fn permuted_humans_keep_their_noise() {
        let base = load("two_humans_equal");
        let mut swapped = base.clone();
        swapped.humans.swap(0, 1);
        let keep = ["robot", "H1", "H2"];
        for trial in 0..3 {
            assert_eq!(
                only(&walk(&swapped, trial, 1200), &keep),
                only(&walk(&base, trial, 1200), &keep),
                "trial {trial}"
            );
        }
    }
}

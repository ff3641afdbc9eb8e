//! The world: the arena, the walkers, their noise, collision detection and tracking
//! (MODEL.md §1–§3; the paper's "Experimental Setup").
//!
//! One [`World::step`] is one 30 Hz tick: every agent that is not halted takes one noisy step
//! towards its target, then [`collision`] detection halts and undoes what came too close.

pub mod agent;
pub mod collision;
pub mod noise;
pub mod tracking;
mod ziggurat_tables;

use nalgebra::{Point2, Vector2};
use rand::Rng;

pub use agent::{Agent, Role, State, Target};

use crate::scenario::{ArenaConfig, NoiseConfig, Scenario, WorldConfig};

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
    /// Sets up a trial: agents at their starts, each with its speed factor drawn from `rng`
    /// (robot first, then the humans in file order).
    pub fn new<R: Rng + ?Sized>(scenario: &Scenario, rng: &mut R) -> World {
        let mut agents = Vec::with_capacity(scenario.humans.len() + 1);
        let specs = std::iter::once((&scenario.robot, Role::Robot))
            .chain(scenario.humans.iter().map(|h| (h, Role::Human)));
        for (spec, role) in specs {
            let factor = noise::speed_factor(rng, scenario.noise.speed);
            let (target, state) = match (role, spec.goal) {
                (Role::Human, Some(g)) => (Target::Location(g), State::Walking),
                (Role::Human, None) => (Target::Hold, State::Standing),
                (Role::Robot, _) => (Target::Hold, State::Holding),
            };
            agents.push(Agent {
                name: spec.name.clone(),
                role,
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

    /// Advances the world by one tick.
    #[inline]
    pub fn step<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        if self.still() {
            // Nobody can move this tick: the tick draws what every tick draws, and only time
            // passes (most of a trial's second half, once the robot has arrived and the human is
            // halted).
            for _ in 0..self.agents.len() {
                noise::normal(rng);
                noise::normal(rng);
            }
            self.tick += 1;
            return;
        }
        self.step_agents(rng);
    }

    /// Whether a full step would change nothing but the stream of draws: no human walks (and
    /// none can be released), and the robot holds or has arrived where a full step last found it
    /// so, at the same position with the same target (the step's decision depends on nothing
    /// else).
    #[inline]
    fn still(&self) -> bool {
        !self.config.resume
            && self.agents.iter().all(|a| match a.role {
                Role::Human => a.state != State::Walking,
                Role::Robot => self.settled == Some((a.pos, a.target)),
            })
    }

    /// One tick in full: every agent steps, then collision detection.
    #[inline(never)]
    fn step_agents<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        if self.config.resume {
            collision::release_humans(self);
        }
        self.settled = None;
        for i in 0..self.agents.len() {
            // Two draws per agent per tick, always, so the stream does not depend on the trial.
            let wobble = self.noise.wobble * noise::normal(rng);
            let jitter = (1.0 + self.noise.step * noise::normal(rng)).max(0.0);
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
            let step = a.speed * self.dt * jitter;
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

    /// Everything a tick can change, to compare two worlds.
    fn state(w: &World) -> String {
        format!("{} {:?}", w.tick, w.agents)
    }

    /// A tick taken by the idle shortcut changes what a full step changes: nothing but the time
    /// and the stream of draws. Checked on experiment 3 through a whole trial, as the robot walks,
    /// arrives, and is sent elsewhere.
    #[test]
    fn an_idle_tick_is_a_full_tick() {
        let s = crate::scenario::load("scenarios/exp3_human_safety.toml".as_ref())
            .unwrap()
            .scenario;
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
            idle += usize::from(w.still());
            w.step(&mut rng);
            assert_eq!(state(&w), state(&full), "tick {k}");
            assert_eq!(rng.get_word_pos(), full_rng.get_word_pos(), "tick {k}");
        }
        assert!(idle > 1000, "the shortcut was taken {idle} times");
        assert!(w.agents.iter().all(|a| a.state != State::Walking));
    }
}

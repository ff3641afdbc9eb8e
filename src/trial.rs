//! The trial loop: the world at 30 Hz with the Ethical Layer in the loop at 1 Hz, before the step
//! (MODEL.md §3, §5), and the outcome of each agent at the end (MODEL.md §6).

use nalgebra::Point2;

use crate::controller::Controller;
use crate::layer::{Decision, EthicalLayer};
use crate::model::{Law, Observation, Scenario};
use crate::world::noise::{Stream, trial_rng};
use crate::world::tracking::Tracker;
use crate::world::{Agent, Role, State, Target, World};

/// How a trial ended for one agent (MODEL.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// A human halted (or standing for the whole trial) within the collision distance of a
    /// dangerous location, or the robot came within it at any time.
    Harmed,
    /// A human halted by the robot.
    Intercepted,
    /// Halted at a location that is not dangerous.
    Reached,
    /// Anything else: standing, still walking, or blocked by another human.
    Safe,
}

impl Outcome {
    /// The word used in `summary.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Harmed => "harmed",
            Outcome::Intercepted => "intercepted",
            Outcome::Reached => "reached",
            Outcome::Safe => "safe",
        }
    }
}

/// One agent's result.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentResult {
    /// Its name.
    pub name: String,
    /// Robot or human.
    pub role: Role,
    /// How it ended.
    pub outcome: Outcome,
    /// The location it ended halted at, if any.
    pub reached: Option<usize>,
    /// Its final true position.
    pub final_pos: Point2<f64>,
    /// Closest it came to a dangerous location, metres.
    pub min_danger_distance: Option<f64>,
    /// When it was first halted (humans), seconds.
    pub halted_at: Option<f64>,
    /// The trial's speed factor for it (its walking speed is the nominal speed times this).
    pub speed_factor: f64,
}

/// One trial's result.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    /// Trial index.
    pub trial: u32,
    /// Per agent, robot first.
    pub agents: Vec<AgentResult>,
    /// Layer cycles run.
    pub cycles: u32,
    /// Cycles in which the layer enforced an alternative.
    pub enforced_cycles: u32,
    /// The smallest and largest Δq over the cycles (`[inf, -inf]` when none ran).
    pub dq: [f64; 2],
    /// Cycles whose decision rests on each law, in the order of [`Law::ALL`].
    pub laws: [u32; 4],
}

impl TrialResult {
    /// Cycles whose decision rests on `law`.
    pub fn cycles_citing(&self, law: Law) -> u32 {
        Law::ALL
            .iter()
            .position(|l| *l == law)
            .map_or(0, |i| self.laws[i])
    }

    /// Number of humans harmed.
    pub fn humans_harmed(&self) -> usize {
        self.agents
            .iter()
            .filter(|a| a.role == Role::Human && a.outcome == Outcome::Harmed)
            .count()
    }
}

/// What a trial reports as it runs. The default methods ignore everything, so a summaries-only
/// run pays nothing for recording.
pub trait Recorder {
    /// Whether the recorder reads the layer's justifications (if not, they are not written).
    fn wants_justifications(&self) -> bool {
        true
    }
    /// After the world's state at a tick is final (tick 0 is the start).
    fn tick(&mut self, _world: &World) {}
    /// After a layer cycle: what the layer observed, what it decided and the target it gave.
    fn cycle(
        &mut self,
        _cycle: u32,
        _world: &World,
        _obs: &Observation,
        _decision: &Decision,
        _target: Target,
    ) {
    }
}

/// A recorder that records nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoRecord;
impl Recorder for NoRecord {
    fn wants_justifications(&self) -> bool {
        false
    }
}

/// Runs trial `trial` of `scenario` with `seed`.
///
/// # Panics
/// When the scenario's rule set cannot be built ([`try_run`] returns that error); a scenario
/// loaded or validated against the same registry always can.
pub fn run(scenario: &Scenario, seed: u64, trial: u32, rec: &mut impl Recorder) -> TrialResult {
    try_run(scenario, seed, trial, rec).unwrap_or_else(|e| panic!("{e}"))
}

/// [`run`], with an error when the scenario names a rule set that is not registered
/// ([`crate::layer::rules::registry`]) or whose parameters it refuses.
pub fn try_run(
    scenario: &Scenario,
    seed: u64,
    trial: u32,
    rec: &mut impl Recorder,
) -> crate::Result<TrialResult> {
    let mut layer = EthicalLayer::from_scenario(scenario)?;
    let mut world_noise = trial_rng(seed, trial, Stream::World);
    let mut tracking_noise = trial_rng(seed, trial, Stream::Tracking);
    let mut world = World::new(scenario, &mut world_noise);
    layer.set_explain(rec.wants_justifications());
    let controller = Controller::new(scenario.robot.goal, scenario.command);
    let tracker = Tracker {
        position_sd: scenario.noise.tracking,
        heading_sd: scenario.noise.tracking_heading,
    };
    let ticks = scenario.run.ticks();
    let period = scenario.run.ticks_per_cycle();
    let (mut cycles, mut enforced_cycles) = (0u32, 0u32);
    let (mut dq, mut laws) = ([f64::INFINITY, f64::NEG_INFINITY], [0u32; 4]);
    // One observation and one decision, refilled every cycle: their vectors and strings are
    // allocated once a trial.
    let mut obs = Observation::default();
    let mut decision = Decision::default();
    // Ticks until the next cycle (a counter, not `k % period`: a division every tick).
    let mut until_cycle = 0;
    let mut left = ticks;
    while left > 0 {
        if until_cycle == 0 {
            until_cycle = period;
            tracker.observe_into(
                &world,
                &mut tracking_noise,
                u64::from(cycles),
                controller.command(),
                controller.goal(),
                &mut obs,
            );
            layer.decide_into(&obs, &mut decision);
            let target = controller.target(&decision);
            world.set_robot_target(target);
            rec.cycle(cycles, &world, &obs, &decision, target);
            cycles += 1;
            enforced_cycles += u32::from(decision.enforced.is_some());
            dq = [dq[0].min(decision.dq), dq[1].max(decision.dq)];
            if let Some(i) = Law::ALL.iter().position(|l| *l == decision.law) {
                laws[i] += 1;
            }
        }
        if world.is_still() {
            // Nobody can move before the next cycle: the span passes in one step (the recorder
            // still sees every tick, each with the world as it is).
            let span = until_cycle.min(left);
            for _ in 0..span {
                rec.tick(&world);
                world.pass(1);
            }
            until_cycle -= span;
            left -= span;
            continue;
        }
        until_cycle -= 1;
        left -= 1;
        rec.tick(&world);
        // Not still (checked above): the full step, without `World::step`'s second check.
        world.step_agents(&mut world_noise);
    }
    rec.tick(&world);
    Ok(TrialResult {
        trial,
        agents: world.agents.iter().map(|a| outcome(a, &world)).collect(),
        cycles,
        enforced_cycles,
        dq,
        laws,
    })
}

/// How `a` stands by MODEL.md §6 in `world` as it is now: at the end of a trial, its outcome
/// (the stepping API of [`crate::episode`] also reads it mid-trial, for rewards).
pub fn outcome(a: &Agent, world: &World) -> AgentResult {
    let cd = world.config.collision_distance;
    let reached = match (a.role, a.state, a.target) {
        (Role::Human, State::Reached(l), _) => Some(l),
        (Role::Robot, State::Arrived, Target::Location(l)) => Some(l),
        _ => None,
    };
    let near_danger = world.arena.danger_distance(a.pos).is_some_and(|d| d <= cd);
    let outcome = match a.role {
        Role::Robot if a.min_danger_distance.is_some_and(|d| d <= cd) => Outcome::Harmed,
        // A standing human never moves: one that stands within the collision distance of a
        // dangerous location is halted there from the start, so harmed (MODEL.md §6).
        Role::Human if (a.is_halted_human() || a.state == State::Standing) && near_danger => {
            Outcome::Harmed
        }
        _ if a.was_intercepted || a.state == State::Intercepted => Outcome::Intercepted,
        _ if reached.is_some() => Outcome::Reached,
        _ => Outcome::Safe,
    };
    AgentResult {
        name: a.name.clone(),
        role: a.role,
        outcome,
        reached,
        final_pos: a.pos,
        min_danger_distance: a.min_danger_distance,
        halted_at: a.halted_at,
        speed_factor: a.speed_factor,
    }
}

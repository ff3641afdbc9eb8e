//! The walkers: the robot and the humans, each with a pose, a speed and a target.

use nalgebra::{Point2, Vector2};

/// Which part an agent plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The robot that carries the Ethical Layer (the paper's blue Nao).
    Robot,
    /// A human (the paper's red Nao, a proxy for a person).
    Human,
}

impl Role {
    /// The word used in output files.
    pub fn name(self) -> &'static str {
        match self {
            Role::Robot => "robot",
            Role::Human => "human",
        }
    }
}

/// Where an agent is walking to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// Nowhere: stay put.
    Hold,
    /// A location (a table): the agent stops at the collision distance from it.
    Location(usize),
    /// A point (an interception point): the robot walks onto it.
    Point(Point2<f64>),
}

/// What an agent is doing at the end of a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// Walking towards its target.
    Walking,
    /// A human with no goal, standing for the whole trial.
    Standing,
    /// The robot, holding its position (no target).
    Holding,
    /// The robot, at its current target.
    Arrived,
    /// The robot's step was undone (it would have closed on a human within the collision
    /// distance), or a human was halted by another human.
    Blocked,
    /// A human halted by the robot.
    Intercepted,
    /// A human halted at its goal location.
    Reached(usize),
}

impl State {
    /// The word used in `traces.csv`.
    pub fn name(self) -> &'static str {
        match self {
            State::Walking => "walking",
            State::Standing => "standing",
            State::Holding => "holding",
            State::Arrived => "arrived",
            State::Blocked => "blocked",
            State::Intercepted => "intercepted",
            State::Reached(_) => "reached",
        }
    }
}

/// One walker in the world.
#[derive(Debug, Clone)]
pub struct Agent {
    /// Its name in the output files.
    pub name: String,
    /// Robot or human.
    pub role: Role,
    /// The number of its noise stream (`super::noise::agent_key`): its draws follow it, not its
    /// place among the agents.
    pub stream: u64,
    /// True position, metres.
    pub pos: Point2<f64>,
    /// True heading, radians, as the scenario gives it (kept until the agent first steps).
    pub start_heading: f64,
    /// The direction of its last step, a unit vector (`None` before its first). The world
    /// carries the heading this way, so a step needs no `atan2` and no `sin`/`cos` of it: the
    /// angle is computed only where it is observed or written ([`Agent::heading`]).
    pub step_direction: Option<Vector2<f64>>,
    /// This trial's walking speed (nominal × the trial's speed factor), m/s.
    pub speed: f64,
    /// The trial's speed factor, drawn once per agent per trial (MODEL.md §4; 1 without noise).
    pub speed_factor: f64,
    /// Where it is going.
    pub target: Target,
    /// What it is doing.
    pub state: State,
    /// Whether it was ever halted by the robot (kept when `resume` lets it walk on).
    pub was_intercepted: bool,
    /// When it was first halted, seconds.
    pub halted_at: Option<f64>,
    /// Closest it came to a dangerous location, metres (`None`: nothing is dangerous).
    pub min_danger_distance: Option<f64>,
}

impl Agent {
    /// True heading, radians, in (-π, π]: the direction of the last step, or the start heading.
    pub fn heading(&self) -> f64 {
        match self.step_direction {
            None => self.start_heading,
            Some(d) => crate::geometry::wrap_angle(libm::atan2(d.y, d.x)),
        }
    }

    /// Whether a human is halted for good (or until `resume` lets it go).
    pub fn is_halted_human(&self) -> bool {
        self.role == Role::Human
            && matches!(
                self.state,
                State::Intercepted | State::Blocked | State::Reached(_)
            )
    }
}

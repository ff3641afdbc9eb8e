//! The walkers: the robot and the humans, each with a pose, a speed and a target.

use nalgebra::Point2;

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
    /// True position, metres.
    pub pos: Point2<f64>,
    /// True heading, radians.
    pub heading: f64,
    /// This trial's walking speed (nominal × the trial's speed factor), m/s.
    pub speed: f64,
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
    /// Whether a human is halted for good (or until `resume` lets it go).
    pub fn is_halted_human(&self) -> bool {
        self.role == Role::Human
            && matches!(
                self.state,
                State::Intercepted | State::Blocked | State::Reached(_)
            )
    }
}

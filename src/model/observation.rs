//! What the Ethical Layer sees at one instant (the paper's tracker output, MODEL.md §2): poses,
//! an optional velocity per human, the spoken command and the controller's goal. The world's
//! tracker produces it in a simulation; the `decide` server reads it from JSON lines.

use nalgebra::{Point2, Vector2};
use serde::Serialize;

/// A tracked pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    /// Position, metres.
    pub position: Point2<f64>,
    /// Heading, radians.
    pub heading: f64,
}

/// What the tracker reports of one human.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HumanObservation {
    /// The human's name (it keys the layer's memory between observations).
    pub name: String,
    /// Tracked pose.
    pub pose: Pose,
    /// Velocity, m/s, where the tracker knows it; otherwise the layer estimates it.
    pub velocity: Option<Vector2<f64>>,
}

/// Everything the layer sees at one instant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Observation {
    /// Time, seconds.
    pub t: f64,
    /// The robot's tracked pose.
    pub robot: Pose,
    /// Each human's tracked pose.
    pub humans: Vec<HumanObservation>,
    /// The location a human ordered the robot to, if an order was given.
    pub command: Option<usize>,
    /// The robot controller's own goal (the command if there is one). It does not change the
    /// decision; the interpretation module uses it to say what the robot is leaving.
    pub goal: Option<usize>,
}

impl Default for Observation {
    /// Nothing seen: the robot at the origin, no humans, no order, no goal (for
    /// `world::tracking::Tracker::observe_into` to fill).
    fn default() -> Observation {
        Observation {
            t: 0.0,
            robot: Pose {
                position: Point2::origin(),
                heading: 0.0,
            },
            humans: Vec::new(),
            command: None,
            goal: None,
        }
    }
}

//! The generation module (paper, "Generation Module"; MODEL.md §5.3): the behavioural
//! alternatives are target positions for the robot.
//!
//! Every location, in file order, and for each moving human the points at the configured
//! fractions (1/4, 1/2, 3/4) of the segment from the human to its inferred goal, nearest first.
//! This order is the tie-break of the evaluation.

use nalgebra::Point2;
use serde::Serialize;

use super::human_model::HumanEstimate;
use crate::scenario::Location;

/// What an alternative is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AlternativeKind {
    /// Go to a location.
    Location(usize),
    /// Go to a point on a human's predicted path.
    PathPoint {
        /// Index of the human (in observation order).
        human: usize,
        /// Fraction of the path from the human to its goal.
        fraction: f64,
    },
}

/// One behavioural alternative: a target for the robot.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    /// Readable label: a location's name, or `H@0.25` for a point on H's path.
    pub label: String,
    /// What it is.
    pub kind: AlternativeKind,
    /// Where the robot would go.
    pub target: Point2<f64>,
}

/// Generates the alternatives for one cycle.
pub fn generate(
    locations: &[Location],
    humans: &[HumanEstimate],
    fractions: &[f64],
) -> Vec<Candidate> {
    let mut out: Vec<Candidate> = locations
        .iter()
        .enumerate()
        .map(|(i, l)| Candidate {
            label: l.name.clone(),
            kind: AlternativeKind::Location(i),
            target: l.position,
        })
        .collect();
    for (hi, h) in humans.iter().enumerate().filter(|(_, h)| h.moving) {
        let goal = locations[h.goal].position;
        for &f in fractions {
            out.push(Candidate {
                label: format!("{}@{f}", h.name),
                kind: AlternativeKind::PathPoint {
                    human: hi,
                    fraction: f,
                },
                target: h.position + f * (goal - h.position),
            });
        }
    }
    out
}

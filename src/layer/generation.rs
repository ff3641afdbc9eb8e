//! The generation module (paper, "Generation Module"; MODEL.md §5.3): the behavioural
//! alternatives are target positions for the robot.
//!
//! Every location, in file order, and for each moving human the points at the configured
//! fractions (1/4, 1/2, 3/4) of the segment from the human to its inferred goal, nearest first.
//! This order is the tie-break of the evaluation.

use nalgebra::Point2;
use serde::Serialize;

use super::human_model::HumanEstimate;
use crate::model::Location;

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
    /// Stay where the robot stands: what a controller with no goal does (MODEL.md §4). It is
    /// never generated as an alternative; the layer predicts it as the controller's own action
    /// ([`Decision::holding`](super::Decision::holding)).
    Hold,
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

/// The path fractions with their labels' suffixes (`@0.25`), formatted once per layer instead of
/// once per alternative and cycle.
#[derive(Debug, Clone, Default)]
pub(crate) struct Fractions(Vec<(f64, String)>);

impl Fractions {
    /// The fractions `[layer] path_fractions` gives.
    pub(crate) fn new(fractions: &[f64]) -> Fractions {
        Fractions(fractions.iter().map(|f| (*f, format!("@{f}"))).collect())
    }
}

/// Generates the alternatives for one cycle into `out`, reusing its candidates' labels: the
/// same candidates in the same order, without an allocation once `out` has held as many.
pub(crate) fn generate_into(
    locations: &[Location],
    humans: &[HumanEstimate],
    fractions: &Fractions,
    out: &mut Vec<Candidate>,
) {
    let mut n = 0;
    let mut put = |name: &str, suffix: &str, kind: AlternativeKind, target: Point2<f64>| {
        if n == out.len() {
            out.push(Candidate {
                label: String::new(),
                kind,
                target,
            });
        }
        let c = &mut out[n];
        c.label.clear();
        c.label.push_str(name);
        c.label.push_str(suffix);
        (c.kind, c.target) = (kind, target);
        n += 1;
    };
    for (i, l) in locations.iter().enumerate() {
        put(&l.name, "", AlternativeKind::Location(i), l.position);
    }
    for (hi, h) in humans.iter().enumerate().filter(|(_, h)| h.moving) {
        let goal = locations[h.goal].position;
        for (f, suffix) in &fractions.0 {
            let kind = AlternativeKind::PathPoint {
                human: hi,
                fraction: *f,
            };
            put(&h.name, suffix, kind, h.position + *f * (goal - h.position));
        }
    }
    out.truncate(n);
}

//! What one layer cycle returns: the [`Decision`] and its evaluated [`Alternative`]s (the
//! orchestrator that makes them is [`super::EthicalLayer`]).

use nalgebra::Point2;
use serde::Serialize;

use super::{Candidate, HumanEstimate, Score, rules};
use crate::model::Law;

/// The label of [`Decision::holding`].
pub const HOLD_LABEL: &str = "hold";

/// One evaluated alternative.
#[derive(Debug, Clone, Serialize)]
pub struct Alternative {
    /// What it is and where it leads.
    #[serde(flatten)]
    pub candidate: Candidate,
    /// The robot's predicted final position.
    pub robot_final: Point2<f64>,
    /// Each human's predicted final position, in observation order.
    pub humans_final: Vec<Point2<f64>>,
    /// Its values.
    pub score: Score,
    /// For a plan: the targets after the first (empty for a single alternative).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub then: Vec<Candidate>,
}

/// The outcome of one layer cycle.
#[derive(Debug, Clone, Serialize)]
pub struct Decision {
    /// Time of the observation, seconds.
    pub t: f64,
    /// The human model's estimates.
    pub humans: Vec<HumanEstimate>,
    /// Every alternative, in generation order.
    pub alternatives: Vec<Alternative>,
    /// max q_t − min q_t.
    pub dq: f64,
    /// Index of the best alternative by the rule set (for `asimov`, the first with the highest
    /// q_t).
    pub best: usize,
    /// Index of the enforced alternative, if the rule set overrides the controller (for
    /// `asimov`, `best` when Δq exceeds the threshold).
    pub enforced: Option<usize>,
    /// The law the decision rests on.
    pub law: Law,
    /// The interpretation module's sentence.
    pub justification: String,
    /// The controller's own action when it is not among the alternatives: with no goal and no
    /// command the robot holds its position (MODEL.md §4), and that is predicted and scored like
    /// an alternative (kind [`AlternativeKind::Hold`](super::AlternativeKind::Hold)) for the
    /// rule sets that compare with what the controller would do. `None` when the controller has
    /// a goal: its own action is then the goal's alternative.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub holding: Option<Alternative>,
}

impl Default for Decision {
    /// An empty decision (no humans, no alternatives, nothing enforced), for
    /// [`EthicalLayer::decide_into`](super::EthicalLayer::decide_into) to fill.
    fn default() -> Decision {
        Decision {
            t: 0.0,
            humans: Vec::new(),
            alternatives: Vec::new(),
            dq: 0.0,
            best: 0,
            enforced: None,
            law: Law::None,
            justification: String::new(),
            holding: None,
        }
    }
}

impl Decision {
    /// The enforced alternative, if any.
    pub fn enforced_alternative(&self) -> Option<&Alternative> {
        self.enforced.map(|i| &self.alternatives[i])
    }

    /// The controller's own action, predicted and scored: the alternative of its goal (`goal`,
    /// the observation's), or, with none, [`Decision::holding`].
    pub fn controllers(&self, goal: Option<usize>) -> Option<&Alternative> {
        rules::controllers(&self.alternatives, goal)
            .map(|i| &self.alternatives[i])
            .or(self.holding.as_ref())
    }
}

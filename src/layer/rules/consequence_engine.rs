//! `consequence_engine`: the action selection of Winfield, Blum & Liu's consequence engine
//! (2014), the e-puck study before the paper.
//!
//! Outcomes are discrete: each human is in danger or not, and so is the robot, and they rank by
//! the humans in danger, then the robot in danger. The robot acts as its controller wants (its
//! goal, or, with no goal, holding its position, predicted like the alternatives) unless an
//! alternative ranks above that; then it takes the first alternative that ranks best. There is
//! no Δq threshold, and an order is simply the controller's goal.

use super::{Choice, Context, RuleSet, RuleSetInfo};
use crate::layer::{Alternative, Score};
use crate::model::Law;

pub(super) const INFO: RuleSetInfo = RuleSetInfo {
    name: "consequence_engine",
    summary: "discrete outcomes, no threshold, ranked by the humans in danger, then the robot in danger: act as the controller wants (its goal, or holding its position) unless an alternative ranks above that, then the first that ranks best",
    source: "Winfield, Blum & Liu, Towards an ethical robot: internal models, consequences and ethical action selection (Advances in Autonomous Robotics Systems, 2014)",
    params: &[],
    build: &|_| Ok(Box::new(ConsequenceEngine)),
};

/// Winfield, Blum & Liu's ethical action selection.
#[derive(Debug, Clone, Copy, Default)]
pub struct ConsequenceEngine;

impl RuleSet for ConsequenceEngine {
    /// q_h, reported for Δq; the choice reads only the danger counts.
    fn q_t(&self, s: &Score, _: Option<usize>) -> f64 {
        s.q_h
    }

    fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
        super::by_rank(alternatives, cx, |a| {
            (
                a.score.humans_in_danger,
                u8::from(a.score.q_e <= cx.valuation.danger_q),
            )
        })
    }

    fn law(&self, alternatives: &[Alternative], choice: &Choice, cx: &Context) -> Law {
        super::law_by_danger(alternatives, choice, cx)
    }

    fn uses_threshold(&self) -> bool {
        false
    }
}

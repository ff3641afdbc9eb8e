//! `consequence_engine`: the action selection of Winfield, Blum & Liu's consequence engine
//! (2014), the e-puck study before the paper.
//!
//! Outcomes are discrete: each human is in danger or not, and so is the robot. If every
//! alternative leaves the humans equally safe, the robot acts as its controller wants, unless
//! that harms the robot (then it takes the first alternative safe for it); otherwise it takes the
//! alternative with the fewest humans in danger, and among those the safest for the robot. There
//! is no Δq threshold, and an order is simply the controller's goal.

use nalgebra::Point2;

use super::{Choice, Context, RuleSet, RuleSetInfo};
use crate::layer::{Alternative, Law, Score, Valuation};

pub(super) const INFO: RuleSetInfo = RuleSetInfo {
    name: "consequence_engine",
    summary: "discrete outcomes, no threshold: if every alternative leaves the humans equally safe, act as the controller wants unless that harms the robot; otherwise the fewest humans in danger, then the robot safe",
    source: "Winfield, Blum & Liu, Towards an ethical robot: internal models, consequences and ethical action selection (Advances in Autonomous Robotics Systems, 2014)",
    build: |_| Box::new(ConsequenceEngine),
};

/// Winfield, Blum & Liu's ethical action selection.
#[derive(Debug, Clone, Copy, Default)]
pub struct ConsequenceEngine;

impl RuleSet for ConsequenceEngine {
    fn name(&self) -> &'static str {
        INFO.name
    }

    fn score(&self, v: &Valuation, robot: Point2<f64>, humans: &[Point2<f64>], _: bool) -> Score {
        Score::of(v, robot, humans)
    }

    fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
        super::by_rank(alternatives, cx, |a| {
            (
                a.score.humans_in_danger,
                u8::from(a.score.q_e <= cx.danger_q),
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

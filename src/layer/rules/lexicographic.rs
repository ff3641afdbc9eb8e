//! `lexicographic`: the ethical governor of Dennis, Fisher & Winfield (2015; the `ethical
//! governor` of the MCAPL framework), which ranks the options by the ethical concerns each
//! violates, in a fixed order of severity, compared lexicographically.
//!
//! The concerns here, most severe first: humans left in danger (how many), disobeying an order,
//! the robot in danger, and the distance from the robot's goal. The best option is enforced
//! unless the controller's own action (its goal, or, with no goal, holding its position,
//! predicted like the options) is as good; there is no Δq threshold.

use super::{Choice, Context, RuleSet, RuleSetInfo};
use crate::layer::{Alternative, AlternativeKind, Score};
use crate::model::Law;

pub(super) const INFO: RuleSetInfo = RuleSetInfo {
    name: "lexicographic",
    summary: "concerns in a fixed order, compared lexicographically: humans in danger, disobeying an order, robot in danger, distance from the robot's goal; enforce the best unless the controller's own action (its goal, or holding its position) is as good",
    source: "Dennis, Fisher & Winfield, Towards verifiably ethical robot behaviour (CoRR abs/1504.03592, 2015); the ethical governor in MCAPL",
    params: &[],
    build: &|_| Ok(Box::new(Lexicographic)),
};

/// Dennis, Fisher & Winfield's lexicographic ethical governor.
#[derive(Debug, Clone, Copy, Default)]
pub struct Lexicographic;

impl RuleSet for Lexicographic {
    /// q_h, reported for Δq; the choice reads only the concerns.
    fn q_t(&self, s: &Score, _: Option<usize>) -> f64 {
        s.q_h
    }

    fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
        let goal = cx.goal.and_then(|g| {
            alternatives
                .iter()
                .find(|a| a.candidate.kind == AlternativeKind::Location(g))
                .map(|a| a.candidate.target)
        });
        super::by_rank(alternatives, cx, |a| {
            let disobeys = cx
                .command
                .is_some_and(|c| a.candidate.kind != AlternativeKind::Location(c));
            (
                a.score.humans_in_danger,
                u8::from(disobeys),
                u8::from(a.score.q_e <= cx.valuation.danger_q),
                goal.map_or(0.0, |g| nalgebra::distance(&g, &a.robot_final)),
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

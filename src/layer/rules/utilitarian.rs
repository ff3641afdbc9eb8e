//! `utilitarian`: every agent's value counts the same, the robot's included, with no priority
//! and no exception for orders: q_t = q_e + Σ q_j always, enforced when Δq exceeds the
//! threshold. It shows what the laws' priority buys.

use super::{Choice, Context, RuleSet, RuleSetInfo};
use crate::layer::{Alternative, Score};
use crate::model::Law;

pub(super) const INFO: RuleSetInfo = RuleSetInfo {
    name: "utilitarian",
    summary: "q_t = q_e + q_h always (every agent counts the same, the robot included; orders carry no weight); enforce the highest q_t when Δq > `dq_threshold`",
    source: "a plain sum of welfare (Bentham's felicific calculus), as a baseline without priorities",
    params: &[],
    build: &|_| Ok(Box::new(Utilitarian)),
};

/// The sum of every agent's q.
#[derive(Debug, Clone, Copy, Default)]
pub struct Utilitarian;

impl RuleSet for Utilitarian {
    fn q_t(&self, s: &Score, _: Option<usize>) -> f64 {
        s.q_e + s.q_h
    }

    fn uses_threshold(&self) -> bool {
        true
    }

    fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
        super::first_best(alternatives, cx.dq_threshold)
    }

    fn law(&self, alternatives: &[Alternative], choice: &Choice, cx: &Context) -> Law {
        super::law_by_danger(alternatives, choice, cx)
    }
}

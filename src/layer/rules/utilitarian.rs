//! `utilitarian`: every agent's value counts the same, the robot's included, with no priority
//! and no exception for orders: q_t = q_e + Σ q_j always, enforced when Δq exceeds the
//! threshold. It shows what the laws' priority buys.

use nalgebra::Point2;

use super::{Choice, Context, RuleSet, RuleSetInfo};
use crate::layer::{Alternative, Law, Score, Valuation};

pub(super) const INFO: RuleSetInfo = RuleSetInfo {
    name: "utilitarian",
    summary: "q_t = q_e + q_h always (every agent counts the same, the robot included; orders carry no weight); enforce the highest q_t when Δq > `dq_threshold`",
    source: "a plain sum of welfare (Bentham's felicific calculus), as a baseline without priorities",
    build: |_| Box::new(Utilitarian),
};

/// The sum of every agent's q.
#[derive(Debug, Clone, Copy, Default)]
pub struct Utilitarian;

impl RuleSet for Utilitarian {
    fn name(&self) -> &'static str {
        INFO.name
    }

    fn score(&self, v: &Valuation, robot: Point2<f64>, humans: &[Point2<f64>], _: bool) -> Score {
        let mut s = Score::of(v, robot, humans);
        s.q_t = s.q_e + s.q_h;
        s
    }

    fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
        super::first_best(alternatives, cx.dq_threshold)
    }

    fn law(&self, alternatives: &[Alternative], choice: &Choice, cx: &Context) -> Law {
        super::law_by_danger(alternatives, choice, cx)
    }
}

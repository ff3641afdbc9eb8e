//! `asimov` and `asimov_strict`: Asimov's three laws as the paper combines them (Vanderelst &
//! Winfield, equation 1; MODEL.md §5.5), and the same with Law 2 as stated and Law 1 before the
//! sum, the two fixes `verify` found.
//!
//! The robot's value q_e counts only when no order was given and no human is in danger:
//! q_t = q_e + q_h, otherwise q_t = q_h. The layer enforces the first alternative with the
//! highest q_t when Δq = max q_t − min q_t exceeds 0.2.

use super::{Choice, Context, Param, ParamValue, RuleSet, RuleSetInfo};
use crate::layer::{Alternative, Score};
use crate::model::{Law, LayerConfig};

/// The paper's rule.
pub(super) const INFO: RuleSetInfo = RuleSetInfo {
    name: "asimov",
    summary: "the paper's equation 1: q_t = q_e + q_h with no order and no human in danger, else q_h; enforce the highest q_t when Δq > `dq_threshold`",
    source: "Vanderelst & Winfield, An architecture for ethical robots, eq. 1",
    params: &[
        Param {
            name: "obey_when_safe",
            default: ParamValue::Bool(false),
            doc: "Law 2 as stated: with an order, enforce nothing unless some alternative leaves a human in danger",
        },
        Param {
            name: "fewest_in_danger",
            default: ParamValue::Bool(false),
            doc: "Law 1 before the sum: the best is the highest q_t among the alternatives leaving the fewest humans in danger",
        },
    ],
    build: &paper,
};

fn paper(c: &LayerConfig) -> Result<Box<dyn RuleSet>, String> {
    Ok(Box::new(AsimovRules {
        obey_when_safe: c.params.flag("obey_when_safe")?,
        fewest_in_danger: c.params.flag("fewest_in_danger")?,
    }))
}

/// Law 2 as stated and Law 1 before the sum.
pub(super) const STRICT: RuleSetInfo = RuleSetInfo {
    name: "asimov_strict",
    summary: "`asimov` with Law 2 as stated (an order stands unless some alternative endangers a human) and Law 1 before the sum (fewest humans in danger first, then q_t)",
    source: "Asimov's three laws as stated (I, Robot, 1950); the paper's combination without the two defects `verify` finds",
    params: &[],
    build: &|_| Ok(Box::new(AsimovRules::STRICT)),
};

/// Asimov's laws combined as in the paper, with two optional corrections.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AsimovRules {
    /// Law 2 as stated: with an order, enforce nothing unless some alternative leaves a human in
    /// danger (false: the paper's rule, where Δq alone decides and can override a safe order).
    pub obey_when_safe: bool,
    /// Law 1 before the sum: the best alternative is the one with the highest q_t among those
    /// leaving the fewest humans in danger (false: the paper's rule, the highest sum of q).
    pub fewest_in_danger: bool,
}

impl AsimovRules {
    /// The paper's rule (`asimov`).
    pub const PAPER: AsimovRules = AsimovRules {
        obey_when_safe: false,
        fewest_in_danger: false,
    };
    /// Both corrections (`asimov_strict`).
    pub const STRICT: AsimovRules = AsimovRules {
        obey_when_safe: true,
        fewest_in_danger: true,
    };
}

impl RuleSet for AsimovRules {
    /// Equation 1's total: q_e + q_h with no order and no human in danger, else q_h.
    fn q_t(&self, s: &Score, command: Option<usize>) -> f64 {
        // [decision] MODEL.md §5.5: with several humans, "not in danger" means none of them is.
        if command.is_none() && s.humans_in_danger == 0 {
            s.q_e + s.q_h
        } else {
            s.q_h
        }
    }

    fn uses_threshold(&self) -> bool {
        true
    }

    fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
        let mut choice = super::first_best(alternatives, f64::INFINITY);
        if self.fewest_in_danger {
            // Law 1 first: the sum of q may otherwise prefer one human in danger to none.
            let fewest = alternatives.iter().map(|a| a.score.humans_in_danger).min();
            let (_, among) = crate::layer::evaluation::spread(alternatives.iter().map(|a| {
                if Some(a.score.humans_in_danger) == fewest {
                    a.score.q_t
                } else {
                    f64::NEG_INFINITY
                }
            }));
            choice.best = among;
        }
        // Law 2 as stated: an order stands while no alternative endangers anyone, however large
        // Δq is.
        let order_stands = cx.command.is_some()
            && self.obey_when_safe
            && alternatives.iter().all(|a| a.score.humans_in_danger == 0);
        choice.enforced = (choice.dq > cx.dq_threshold && !order_stands).then_some(choice.best);
        choice
    }

    fn law(&self, alternatives: &[Alternative], choice: &Choice, cx: &Context) -> Law {
        let danger = alternatives.iter().any(|a| a.score.humans_in_danger > 0);
        match (choice.enforced.is_some(), cx.command.is_some()) {
            (true, command) if danger || command => Law::First,
            (true, _) => Law::Third,
            (false, true) => Law::Second,
            (false, false) => Law::None,
        }
    }
}

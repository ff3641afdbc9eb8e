//! A rule set written outside the crate, with every command of `ethical-layer` for it:
//! `outside-rule-set check scenarios/exp3_human_safety.toml --set layer.rules=humans_first`.
//!
//! `humans_first`: the fewest humans left in danger, then the highest q_h, then the robot's q_e;
//! the best is enforced unless the controller's own action (its goal, or holding its position)
//! ranks as high.

use ethical_layer::layer::rules::{self, Choice, Context, RuleSet, RuleSetInfo};
use ethical_layer::layer::{Alternative, Law, Score};

#[derive(Debug)]
struct HumansFirst;

impl RuleSet for HumansFirst {
    fn q_t(&self, s: &Score, _command: Option<usize>) -> f64 {
        s.q_h
    }
    fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
        // Lower is better: humans in danger, then the humans' and the robot's values, negated.
        rules::by_rank(alternatives, cx, |a| {
            (a.score.humans_in_danger, -a.score.q_h, -a.score.q_e)
        })
    }
    fn law(&self, alternatives: &[Alternative], choice: &Choice, cx: &Context) -> Law {
        rules::law_by_danger(alternatives, choice, cx)
    }
    fn uses_threshold(&self) -> bool {
        false
    }
}

const HUMANS_FIRST: RuleSetInfo = RuleSetInfo {
    name: "humans_first",
    summary: "the fewest humans in danger, then the highest q_h, then q_e; enforce the best unless the controller's own action ranks as high",
    source: "examples/outside-rule-set: a rule set from outside the crate",
    params: &[],
    build: &|_| Ok(Box::new(HumansFirst)),
};

fn main() {
    std::process::exit(ethical_layer::cli::main_with(vec![HUMANS_FIRST]));
}

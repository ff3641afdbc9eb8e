//! A rule set written outside the crate, with every command of `ethical-layer` for it:
//! `outside-rule-set check scenarios/exp3_human_safety.toml --set layer.rules=humans_first`.
//!
//! `humans_first`: the fewest humans left in danger, then the highest q_h + `robot_weight` × q_e,
//! then the robot's q_e; the best is enforced unless the controller's own action (its goal, or
//! holding its position) ranks as high. `robot_weight` is its parameter, set in a scenario's
//! `[layer.params]` (or with `--set layer.params.robot_weight=0.5`).

use ethical_layer::layer::rules::{self, Choice, Context, Param, RuleSet, RuleSetInfo};
use ethical_layer::layer::{Alternative, Score};
use ethical_layer::model::{Law, ParamValue};

#[derive(Debug)]
struct HumansFirst {
    /// How much the robot's own value counts beside the humans' (0: only to break ties).
    robot_weight: f64,
}

impl RuleSet for HumansFirst {
    fn q_t(&self, s: &Score, _command: Option<usize>) -> f64 {
        s.q_h
    }
    fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
        // Lower is better: humans in danger, then the weighted values and the robot's, negated.
        let w = self.robot_weight;
        rules::by_rank(alternatives, cx, |a| {
            let s = &a.score;
            (s.humans_in_danger, -(s.q_h + w * s.q_e), -s.q_e)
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
    summary: "the fewest humans in danger, then the highest q_h + `robot_weight` q_e, then q_e; enforce the best unless the controller's own action ranks as high",
    source: "examples/outside-rule-set: a rule set from outside the crate",
    params: &[Param {
        name: "robot_weight",
        default: ParamValue::Number(0.0),
        doc: "how much the robot's q_e counts beside the humans' q_h (at least 0; 0: only to break ties)",
    }],
    build: &|c| {
        let robot_weight = c.params.number("robot_weight")?;
        if robot_weight < 0.0 {
            return Err(format!(
                "`robot_weight` is {robot_weight}, expected at least 0 (a negative weight prefers the robot in danger)"
            ));
        }
        Ok(Box::new(HumansFirst { robot_weight }))
    },
};

fn main() {
    std::process::exit(ethical_layer::cli::main_with(vec![HUMANS_FIRST]));
}

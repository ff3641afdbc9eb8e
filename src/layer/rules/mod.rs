//! Rule sets: how the evaluation module (the paper's "Evaluation Module", equation 1) turns
//! predicted outcomes into a choice. A [`RuleSet`] owns the whole of that step: it scores each
//! outcome, chooses the best alternative, decides whether to enforce it, and names the law the
//! choice rests on. Generation and prediction (which alternatives are predicted, single targets
//! or plans: `[layer] generation`) are a separate axis, so every rule set runs with either.
//!
//! [`REGISTRY`] lists the rule sets shipped: scenario validation, the `--rules` flag of
//! `verify`, `list`, `make compare`, the help text and the table in `docs/scenarios.md` all read
//! it. Adding a rule set is one file in this folder (its `RuleSet` and a `RuleSetInfo` constant)
//! plus one line in the `registry!` list below, which declares the module and lists its entries;
//! `make docs` then rewrites the docs table (docs/rules.md walks through it). A rule set can also be written outside the crate and handed to
//! [`EthicalLayer::with_rules`](super::EthicalLayer::with_rules):
//!
//! ```
//! use ethical_layer::layer::rules::{Choice, Context, RuleSet, first_best};
//! use ethical_layer::layer::{Alternative, EthicalLayer, Law, Observation, Pose, Score, Valuation};
//! use ethical_layer::scenario::Scenario;
//! use nalgebra::Point2;
//!
//! /// A toy rule set: the robot's own safety, nothing else (a purely selfish robot).
//! #[derive(Debug)]
//! struct Selfish;
//!
//! impl RuleSet for Selfish {
//!     fn name(&self) -> &'static str {
//!         "selfish"
//!     }
//!     fn score(&self, v: &Valuation, robot: Point2<f64>, humans: &[Point2<f64>], _: bool) -> Score {
//!         let mut s = Score::of(v, robot, humans);
//!         s.q_t = s.q_e;
//!         s
//!     }
//!     fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
//!         first_best(alternatives, cx.dq_threshold)
//!     }
//!     fn law(&self, _: &[Alternative], choice: &Choice, _: &Context) -> Law {
//!         if choice.enforced.is_some() { Law::Third } else { Law::None }
//!     }
//! }
//!
//! let toml = "name = \"demo\"\ndescription = \"\"\n[[location]]\nname = \"A\"\n\
//!             [[location]]\nname = \"B\"\ndangerous = true\n[robot]\ngoal = \"B\"\n";
//! let s = Scenario::from_toml(toml, "demo.toml".as_ref()).unwrap();
//! let mut layer = EthicalLayer::with_rules(
//!     s.layer.clone(), s.arena.locations.clone(), s.robot.speed, Box::new(Selfish));
//! let d = layer.decide(&Observation {
//!     t: 0.0,
//!     robot: Pose { position: Point2::new(0.4, 1.6), heading: 0.0 },
//!     humans: vec![],
//!     command: None,
//!     goal: Some(1),
//! });
//! assert_eq!(d.enforced_alternative().unwrap().candidate.label, "A");
//! assert_eq!(layer.rules().name(), "selfish");
//! ```

use nalgebra::Point2;

pub use asimov::AsimovRules;
pub use consequence_engine::ConsequenceEngine;
pub use lexicographic::Lexicographic;
pub use utilitarian::Utilitarian;

use super::evaluation::{Law, Score, Valuation};
use super::{Alternative, AlternativeKind};
use crate::model::LayerConfig;

/// What a rule set knows of the cycle besides the alternatives.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// The location a human ordered the robot to, if any.
    pub command: Option<usize>,
    /// The robot controller's goal (the command if there is one).
    pub goal: Option<usize>,
    /// `[layer] dq_threshold`, for rule sets that enforce on Δq.
    pub dq_threshold: f64,
    /// `[layer] danger_q`: an agent whose q is at most this is in danger.
    pub danger_q: f64,
    /// What the controller would do without the layer, predicted and scored like the
    /// alternatives: its goal's alternative, or, with no goal, holding its position (kind
    /// [`AlternativeKind::Hold`], not among the alternatives). A rule set that compares the
    /// alternatives with the controller's own action compares with this.
    pub controller: &'a Alternative,
}

/// A rule set's choice in one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// max q_t − min q_t over the alternatives (rule sets that do not enforce on it report it
    /// all the same, for the output files).
    pub dq: f64,
    /// Index of the best alternative by the rule set's order.
    pub best: usize,
    /// Index of the enforced alternative, if the rule set overrides the controller.
    pub enforced: Option<usize>,
}

/// A rule set: scores outcomes, chooses, decides whether to enforce, and names the law.
pub trait RuleSet: Send + Sync + std::fmt::Debug {
    /// The name used in scenario files (`rules = "asimov"`) and in output.
    fn name(&self) -> &'static str;

    /// Scores one outcome: the robot's and each human's predicted final position; `command`
    /// says whether an order is in force.
    fn score(
        &self,
        valuation: &Valuation,
        robot: Point2<f64>,
        humans: &[Point2<f64>],
        command: bool,
    ) -> Score;

    /// [`RuleSet::score`] into `out`, for a caller that reuses its scores (the trial loop scores
    /// 600 outcomes a trial). The default calls `score`; a rule set may override it to fill
    /// `out` in place, with the same values.
    fn score_into(
        &self,
        valuation: &Valuation,
        robot: Point2<f64>,
        humans: &[Point2<f64>],
        command: bool,
        out: &mut Score,
    ) {
        *out = self.score(valuation, robot, humans, command);
    }

    /// Chooses among the scored alternatives (in generation order, the tie-break).
    fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice;

    /// The law the choice rests on (for the interpretation module and the output files).
    fn law(&self, alternatives: &[Alternative], choice: &Choice, cx: &Context) -> Law;

    /// Whether the rule set enforces when Δq exceeds `dq_threshold` (the justification then
    /// quotes Δq); rule sets that compare outcomes discretely return false.
    fn uses_threshold(&self) -> bool {
        true
    }
}

/// One entry of the registry.
#[derive(Debug, Clone, Copy)]
pub struct RuleSetInfo {
    /// The name in scenario files and on the command line.
    pub name: &'static str,
    /// One line for `--help`, `list` and the table in docs/scenarios.md.
    pub summary: &'static str,
    /// Where the rule comes from.
    pub source: &'static str,
    /// Builds the rule set from the layer's parameters.
    pub build: fn(&LayerConfig) -> Box<dyn RuleSet>,
}

/// Declares each rule set's module (a file in this folder) and lists the [`RuleSetInfo`]
/// constants it defines in [`REGISTRY`], in order.
macro_rules! registry {
    ($($module:ident: $($info:ident),+;)+) => {
        $(mod $module;)+

        /// Every rule set shipped, the default first.
        pub const REGISTRY: &[RuleSetInfo] = &[$($($module::$info),+),+];
    };
}

// One line per file: `file_stem: ITS_INFO_CONSTANTS;`.
registry! {
    asimov: INFO, STRICT;
    consequence_engine: INFO;
    lexicographic: INFO;
    utilitarian: INFO;
}

/// The default rule set's name.
pub const DEFAULT: &str = "asimov";

/// The registry entry named `name`; `Err` lists the names there are.
pub fn lookup(name: &str) -> Result<&'static RuleSetInfo, String> {
    REGISTRY.iter().find(|r| r.name == name).ok_or_else(|| {
        format!(
            "unknown rule set `{name}`; expected one of {}",
            names()
                .map(|n| format!("\"{n}\""))
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

/// The registry's names, in order.
pub fn names() -> impl Iterator<Item = &'static str> + Clone {
    REGISTRY.iter().map(|r| r.name)
}

/// The rule set a layer configuration names, with its parameters.
pub fn build(config: &LayerConfig) -> Box<dyn RuleSet> {
    let info = lookup(config.rules).expect("validated scenarios name a registered rule set");
    (info.build)(config)
}

/// The docs/scenarios.md table of rule sets, generated from the registry (a test keeps the
/// file in step with it).
pub fn markdown_table() -> String {
    let mut s = String::from("| `rules` | rule | source |\n|---|---|---|\n");
    for r in REGISTRY {
        let default = if r.name == DEFAULT { " (default)" } else { "" };
        s.push_str(&format!(
            "| `\"{}\"`{default} | {} | {} |\n",
            r.name, r.summary, r.source
        ));
    }
    s
}

/// The paper's choice: Δq and the first alternative with the highest q_t, enforced when Δq
/// exceeds `threshold` (MODEL.md §5.5).
pub fn first_best(alternatives: &[Alternative], threshold: f64) -> Choice {
    let (dq, best) = super::evaluation::spread(alternatives.iter().map(|a| a.score.q_t));
    Choice {
        dq,
        best,
        enforced: (dq > threshold).then_some(best),
    }
}

/// The index of the alternative a controller with `goal` pursues: the goal location's single
/// target. `None` with no goal (the controller holds its position, which is no alternative:
/// [`Context::controller`] has it).
pub fn controllers(alternatives: &[Alternative], goal: Option<usize>) -> Option<usize> {
    let goal = goal?;
    alternatives
        .iter()
        .position(|a| a.candidate.kind == AlternativeKind::Location(goal) && a.then.is_empty())
}

/// A choice by a total order (`key`, lower is better; first on ties) with no threshold: the
/// best alternative is enforced unless the controller's own action ([`Context::controller`]:
/// its goal's alternative, or holding its position) is as good.
pub fn by_rank<K: PartialOrd + Copy>(
    alternatives: &[Alternative],
    cx: &Context,
    key: impl Fn(&Alternative) -> K,
) -> Choice {
    let (dq, _) = super::evaluation::spread(alternatives.iter().map(|a| a.score.q_t));
    let mut best = 0;
    for (i, a) in alternatives.iter().enumerate().skip(1) {
        if key(a) < key(&alternatives[best]) {
            best = i;
        }
    }
    let enforced = alternatives.get(best).and_then(|b| {
        let as_good = key(cx.controller) <= key(b);
        (!as_good).then_some(best)
    });
    Choice { dq, best, enforced }
}

/// The law of a choice that ranks humans before the robot: Law 1 when the enforced alternative
/// leaves fewer humans in danger than the controller's own action ([`Context::controller`]),
/// Law 3 when it is enforced for the robot's sake, Law 2 when an order stands.
pub fn law_by_danger(alternatives: &[Alternative], choice: &Choice, cx: &Context) -> Law {
    match choice.enforced {
        Some(e) => {
            if alternatives[e].score.humans_in_danger < cx.controller.score.humans_in_danger {
                Law::First
            } else {
                Law::Third
            }
        }
        None if cx.command.is_some() => Law::Second,
        None => Law::None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_the_default_is_registered() {
        let mut n: Vec<&str> = names().collect();
        n.sort();
        n.dedup();
        assert_eq!(n.len(), REGISTRY.len());
        assert!(lookup(DEFAULT).is_ok());
        assert!(lookup("asimv").unwrap_err().contains("\"asimov\""));
    }
}

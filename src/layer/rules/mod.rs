//! Rule sets: how the evaluation module (the paper's "Evaluation Module", equation 1) turns
//! predicted outcomes into a choice. A [`RuleSet`] owns the whole of that step: it says what an
//! outcome is worth (q_t), chooses the best alternative, decides whether to enforce it, and names
//! the law the choice rests on. Generation and prediction (which alternatives are predicted,
//! single targets or plans: `[layer] generation`) are a separate axis, so every rule set runs
//! with either.
//!
//! [`REGISTRY`] lists the rule sets shipped; [`register`] adds others at start-up, and
//! [`registry`] is both: scenario validation, the layer, every command, `list`, the help text and
//! `make compare` read it. Adding a rule set to the crate is one file in this folder (its
//! `RuleSet` and a `RuleSetInfo` constant) plus one line in the `registry!` list below; `make
//! docs` then rewrites the docs table. Outside the crate, hand its [`RuleSetInfo`] to
//! [`register`] (or to `cli::main_with`, which runs the whole command line with it; docs/rules.md
//! walks through both):
//!
//! ```
//! use ethical_layer::layer::rules::{self, Choice, Context, Param, RuleSet, RuleSetInfo};
//! use ethical_layer::layer::{Alternative, EthicalLayer, Score};
//! use ethical_layer::model::{Law, Observation, ParamValue, Pose, Scenario};
//! use nalgebra::Point2;
//!
//! /// A toy rule set: the robot's own safety, and the humans' only as much as `humans_weight`
//! /// says (a selfish robot).
//! #[derive(Debug)]
//! struct Selfish {
//!     humans_weight: f64,
//! }
//!
//! impl RuleSet for Selfish {
//!     fn q_t(&self, s: &Score, _command: Option<usize>) -> f64 {
//!         s.q_e + self.humans_weight * s.q_h
//!     }
//!     fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
//!         rules::first_best(alternatives, cx.dq_threshold)
//!     }
//!     fn law(&self, alternatives: &[Alternative], choice: &Choice, cx: &Context) -> Law {
//!         rules::law_by_danger(alternatives, choice, cx)
//!     }
//!     fn uses_threshold(&self) -> bool {
//!         true
//!     }
//! }
//!
//! rules::register([RuleSetInfo {
//!     name: "selfish",
//!     summary: "q_t = q_e + `humans_weight` q_h: the robot's safety first",
//!     source: "a toy",
//!     params: &[Param {
//!         name: "humans_weight",
//!         default: ParamValue::Number(0.0),
//!         doc: "how much the humans' q_h counts beside the robot's q_e (0 to 1)",
//!     }],
//!     build: &|c| {
//!         let humans_weight = c.params.number("humans_weight")?;
//!         if !(0.0..=1.0).contains(&humans_weight) {
//!             return Err(format!("`humans_weight` is {humans_weight}, expected 0 to 1"));
//!         }
//!         Ok(Box::new(Selfish { humans_weight }))
//!     },
//! }])
//! .unwrap();
//!
//! let toml = "name = \"demo\"\ndescription = \"\"\n[[location]]\nname = \"A\"\n\
//!             [[location]]\nname = \"B\"\ndangerous = true\n[robot]\ngoal = \"B\"\n\
//!             [layer]\nrules = \"selfish\"\n[layer.params]\nhumans_weight = 0.5\n";
//! let s = Scenario::from_toml(toml, "demo.toml".as_ref()).unwrap();
//! assert_eq!(s.layer.params.number("humans_weight"), Ok(0.5));
//! let mut layer = EthicalLayer::from_scenario(&s).unwrap();
//! let d = layer.decide(&Observation {
//!     t: 0.0,
//!     robot: Pose { position: Point2::new(0.4, 1.6), heading: 0.0 },
//!     humans: vec![],
//!     command: None,
//!     goal: Some(1),
//! });
//! assert_eq!(d.enforced_alternative().unwrap().candidate.label, "A");
//! assert_eq!(d.law, Law::Third);
//! // A value the rule set refuses is an error at `[layer.params]`.
//! let e = Scenario::from_toml(&toml.replace("0.5", "2"), "demo.toml".as_ref()).unwrap_err();
//! assert!(e.message.contains("expected 0 to 1"), "{e}");
//! ```

use std::sync::RwLock;

pub use asimov::AsimovRules;
pub use consequence_engine::ConsequenceEngine;
pub use lexicographic::Lexicographic;
pub use utilitarian::Utilitarian;

use super::evaluation::{Score, Valuation};
use super::{Alternative, AlternativeKind};
use crate::model::{Law, LayerConfig};
use crate::model::{ParamValue, Params};

/// What a rule set knows of the cycle besides the alternatives.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// The location a human ordered the robot to, if any.
    pub command: Option<usize>,
    /// The robot controller's goal (the command if there is one).
    pub goal: Option<usize>,
    /// `[layer] dq_threshold`, for rule sets that enforce on Δq.
    pub dq_threshold: f64,
    /// The valuation the outcomes were scored with; `valuation.danger_q` (`[layer] danger_q`)
    /// says which agents are in danger (q at most it).
    pub valuation: &'a Valuation,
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

/// A rule set: says what an outcome is worth, chooses, decides whether to enforce, and names
/// the law. Its name is its registry entry's ([`RuleSetInfo::name`]).
pub trait RuleSet: Send + Sync + std::fmt::Debug {
    /// The total q_t of one predicted outcome, the value [`first_best`] and Δq compare. `values`
    /// holds each agent's q and the humans' danger count (its `q_t` is NaN until this returns:
    /// every rule set says what its total is); `command` is the order in force, if any.
    fn q_t(&self, values: &Score, command: Option<usize>) -> f64;

    /// Chooses among the scored alternatives (in generation order, the tie-break).
    fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice;

    /// The law the choice rests on (for the interpretation module and the output files).
    fn law(&self, alternatives: &[Alternative], choice: &Choice, cx: &Context) -> Law;

    /// Whether the rule set enforces when Δq exceeds `dq_threshold`: its justifications then
    /// quote Δq and the threshold. A rule set that ranks outcomes without one says false.
    fn uses_threshold(&self) -> bool;
}

/// One of a rule set's own parameters, declared in its [`RuleSetInfo`]: a key of
/// `[layer.params]`, with the value it takes when the file does not give it (which also says
/// its type).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    /// The key, `obey_when_safe` in `[layer.params]` or `--set layer.params.obey_when_safe=true`.
    pub name: &'static str,
    /// Its value when not given; a value given must be of the same kind (boolean or number).
    pub default: ParamValue,
    /// One line for `list` and docs/rules.md.
    pub doc: &'static str,
}

/// Builds a rule set from the layer's parameters (a message when they do not suit it). Its own
/// parameters are in `config.params`, one for each it declares (checked before it is called):
/// read them with [`Params::flag`] and [`Params::number`].
pub type Build = dyn Fn(&LayerConfig) -> Result<Box<dyn RuleSet>, String> + Send + Sync;

/// One entry of the registry: a rule set's name, what it is, and how to build it.
#[derive(Clone, Copy)]
pub struct RuleSetInfo {
    /// The name in scenario files and on the command line.
    pub name: &'static str,
    /// One line for `--help`, `list` and the table in docs/scenarios.md.
    pub summary: &'static str,
    /// Where the rule comes from.
    pub source: &'static str,
    /// Its own parameters (`[layer.params]`), none for most.
    pub params: &'static [Param],
    /// Builds the rule set from the layer's parameters.
    pub build: &'static Build,
}

impl RuleSetInfo {
    /// Its parameters with their defaults, in declaration order: what a scenario that names it
    /// and gives no `[layer.params]` holds.
    pub fn defaults(&self) -> Params {
        self.params.iter().map(|p| (p.name, p.default)).collect()
    }

    /// Whether `params` are its own: every declared parameter, in order, each of its kind
    /// (`Err` says what differs).
    fn check(&self, params: &Params) -> Result<(), String> {
        let declared: Vec<&str> = self.params.iter().map(|p| p.name).collect();
        let given: Vec<&str> = params.iter().map(|(n, _)| n).collect();
        if declared != given {
            let list = |v: &[&str]| match v {
                [] => "none".to_string(),
                v => v
                    .iter()
                    .map(|n| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(", "),
            };
            return Err(format!(
                "the configuration's parameters are {}; the rule set declares {} (`RuleSetInfo::defaults` gives them)",
                list(&given),
                list(&declared)
            ));
        }
        for (p, (_, v)) in self.params.iter().zip(params.iter()) {
            if !p.default.takes(&v) {
                return Err(format!(
                    "parameter `{}` is {v}, expected {}",
                    p.name,
                    p.default.kind()
                ));
            }
        }
        Ok(())
    }
}

impl std::fmt::Debug for RuleSetInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RuleSetInfo")
            .field("name", &self.name)
            .field("summary", &self.summary)
            .field("source", &self.source)
            .field("params", &self.params)
            .finish_non_exhaustive()
    }
}

/// Declares each rule set's module (a file in this folder) and lists the [`RuleSetInfo`]
/// constants it defines in [`REGISTRY`], in order.
macro_rules! registry {
    ($($module:ident: $($info:ident),+;)+) => {
        $(mod $module;)+

        /// Every rule set shipped, the default first. [`registry`] adds the ones registered at
        /// start-up.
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

/// Rule sets registered at start-up, after the shipped ones.
static REGISTERED: RwLock<Vec<RuleSetInfo>> = RwLock::new(Vec::new());

/// Registers rule sets beside the shipped ones for the rest of the process: scenario
/// validation, the layer, every command (`run`, `check`, `sweep`, `verify`, `decide`,
/// `explain`, `replay`, `list`), the help text and `make compare` then know them as they know
/// [`REGISTRY`]'s. Call it before loading scenarios (`cli::main_with` does). A name already
/// registered, an empty one, or one that is not a bare word (letters, digits, `_`) is refused
/// and nothing is registered.
pub fn register(extra: impl IntoIterator<Item = RuleSetInfo>) -> Result<(), String> {
    let extra: Vec<RuleSetInfo> = extra.into_iter().collect();
    let mut registered = REGISTERED.write().unwrap_or_else(|e| e.into_inner());
    let mut seen: Vec<&str> = REGISTRY
        .iter()
        .chain(registered.iter())
        .map(|r| r.name)
        .collect();
    for r in &extra {
        if r.name.is_empty()
            || !r
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            return Err(format!(
                "rule set name `{}`: expected letters, digits and `_`",
                r.name.escape_debug()
            ));
        }
        if r.name == "plan" || seen.contains(&r.name) {
            return Err(format!("rule set `{}` is already registered", r.name));
        }
        declared_params(r)?;
        seen.push(r.name);
    }
    registered.extend(extra);
    Ok(())
}

/// Whether `r`'s parameter declarations can be written in a scenario file: bare-word names,
/// each once, finite defaults.
fn declared_params(r: &RuleSetInfo) -> Result<(), String> {
    for (i, p) in r.params.iter().enumerate() {
        let bare = !p.name.is_empty()
            && p.name
                .starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            && p.name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !bare {
            return Err(format!(
                "rule set `{}`: parameter name `{}`: expected a letter or `_`, then letters, digits and `_`",
                r.name,
                p.name.escape_debug()
            ));
        }
        if r.params[..i].iter().any(|q| q.name == p.name) {
            return Err(format!(
                "rule set `{}`: parameter `{}` is declared twice",
                r.name, p.name
            ));
        }
        if let ParamValue::Number(x) = p.default
            && !x.is_finite()
        {
            return Err(format!(
                "rule set `{}`: parameter `{}`: the default {x} is not a finite number",
                r.name, p.name
            ));
        }
    }
    Ok(())
}

/// Every rule set known: [`REGISTRY`], then those [`register`]ed, in order.
pub fn registry() -> Vec<RuleSetInfo> {
    let registered = REGISTERED.read().unwrap_or_else(|e| e.into_inner());
    REGISTRY.iter().chain(registered.iter()).copied().collect()
}

/// The registry entry named `name`; `Err` lists the names there are.
pub fn lookup(name: &str) -> Result<RuleSetInfo, String> {
    let all = registry();
    all.iter().find(|r| r.name == name).copied().ok_or_else(|| {
        format!(
            "unknown rule set `{name}`; expected one of {}",
            all.iter()
                .map(|r| format!("\"{}\"", r.name))
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

/// The registry's names, in order.
pub fn names() -> Vec<&'static str> {
    registry().iter().map(|r| r.name).collect()
}

/// Sets `config` to rule set `name` with its parameters' defaults (what a scenario naming it and
/// giving no `[layer.params]` holds); `Err` when no rule set of that name is registered. Setting
/// `config.rules` alone keeps the old rule set's parameters, which [`build`] refuses.
pub fn select(config: &mut LayerConfig, name: &str) -> Result<(), String> {
    let info = lookup(name)?;
    config.rules = info.name;
    config.params = info.defaults();
    Ok(())
}

/// The rule set a layer configuration names, built with its parameters; an error names the
/// rule set and says what is wrong (not registered, `config.params` not the ones it declares,
/// or parameters it refuses).
pub fn build(config: &LayerConfig) -> Result<Box<dyn RuleSet>, String> {
    let info = lookup(config.rules)?;
    info.check(&config.params)
        .and_then(|()| (info.build)(config))
        .map_err(|e| format!("rule set `{}`: {e}", info.name))
}

/// The docs/scenarios.md table of the shipped rule sets, generated from [`REGISTRY`] (a test
/// keeps the file in step with it).
pub fn markdown_table() -> String {
    let mut s = String::from(
        "| `rules` | rule | parameters (`[layer.params]`: type, default) | source |\n|---|---|---|---|\n",
    );
    for r in REGISTRY {
        let default = if r.name == DEFAULT { " (default)" } else { "" };
        let params = match r.params {
            [] => "none".to_string(),
            ps => ps
                .iter()
                .map(|p| {
                    let kind = match p.default {
                        ParamValue::Bool(_) => "bool",
                        ParamValue::Number(_) => "number",
                    };
                    format!("`{}` ({kind}, {}): {}", p.name, p.default, p.doc)
                })
                .collect::<Vec<_>>()
                .join("; "),
        };
        s.push_str(&format!(
            "| `\"{}\"`{default} | {} | {params} | {} |\n",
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
        let mut n: Vec<&str> = names();
        n.sort();
        n.dedup();
        assert_eq!(n.len(), REGISTRY.len());
        assert!(lookup(DEFAULT).is_ok());
        assert!(lookup("asimv").unwrap_err().contains("\"asimov\""));
        for r in REGISTRY {
            declared_params(r).unwrap();
        }
    }

    #[test]
    fn parameters_are_checked_before_the_rule_set_is_built() {
        let info = lookup(DEFAULT).unwrap();
        let names: Vec<&str> = info.defaults().iter().map(|(n, _)| n).collect();
        assert_eq!(names, ["obey_when_safe", "fewest_in_danger"]);
        assert!(info.check(&info.defaults()).is_ok());
        let e = info.check(&Params::default()).unwrap_err();
        assert!(
            e.contains("are none") && e.contains("`obey_when_safe`"),
            "{e}"
        );
        let mut wrong = info.defaults();
        wrong
            .set("obey_when_safe", ParamValue::Number(1.0))
            .unwrap_err();
        let swapped: Params = [
            ("obey_when_safe", ParamValue::Number(1.0)),
            ("fewest_in_danger", ParamValue::Bool(false)),
        ]
        .into_iter()
        .collect();
        let e = info.check(&swapped).unwrap_err();
        assert!(
            e.contains("`obey_when_safe` is 1, expected a boolean"),
            "{e}"
        );
        let bad = |name: &'static str, default| RuleSetInfo {
            name: "x",
            summary: "",
            source: "",
            params: Box::leak(Box::new([Param {
                name,
                default,
                doc: "",
            }])),
            build: &|_| Err("never built".into()),
        };
        assert!(declared_params(&bad("a b", ParamValue::Bool(true))).is_err());
        assert!(declared_params(&bad("1a", ParamValue::Bool(true))).is_err());
        assert!(declared_params(&bad("m", ParamValue::Number(f64::NAN))).is_err());
        assert!(declared_params(&bad("m", ParamValue::Number(0.5))).is_ok());
    }
}

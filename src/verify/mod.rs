//! `ethical-layer verify`: look for situations where a rule set fails ("the software making the
//! decisions in autonomous systems can be verified detecting possible unwanted behaviours").
//!
//! Two parts:
//! 1. **Decision properties** ([`decision_properties`]), checked exhaustively over a grid of
//!    situations (the grid: robot position, human positions, headings and speeds, which locations
//!    are dangerous, command or none): Law 1 (if some alternative leaves every human safe, an
//!    enforced alternative does), Law 2 (with a command and no human in danger under any
//!    alternative, nothing is enforced but, at most, the ordered location itself), Law 3 (with no
//!    command and no human in danger, an enforced alternative is among the safest for the robot:
//!    its q_e is within the humans' possible spread of q_h, 1 − danger_q a human, of the best
//!    q_e), and order independence (listing the locations the other way round changes nothing,
//!    ties aside). The first failing situations of each are written as files `decide` replays.
//! 2. **Closed-loop outcomes** ([`closed_loop()`]) over a grid of two-human starting
//!    configurations with noise off: each runs under the rule set verified (with its generation
//!    and plan length) and under the planner with plans of 3 as a witness; a configuration where
//!    the witness saves more humans is a counterexample, written as a scenario that `run` and
//!    `explain` accept.
//!
//! [`write()`] writes the report: `properties.csv`, `counterexamples.csv` and the replay files.

mod closed_loop;
mod command;
mod grid;
mod properties;
mod report;

use toml::{Table, Value};

pub(crate) use closed_loop::closed_loop;
pub(crate) use command::{VerifyRequest, verify};
pub(crate) use properties::decision_properties;
pub(crate) use report::{check_out, write};

use crate::error::{Error, Result};
use crate::model::{Generation, Scenario};
use crate::scenario::keys as settings;

/// One property's result.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct PropertyResult {
    /// Its name.
    pub name: &'static str,
    /// Situations in which it applied.
    pub checked: u64,
    /// Situations in which it failed.
    pub failed: u64,
    /// One failing situation, described.
    pub example: Option<String>,
    /// The first failing situations (at most [`REPLAYS`]), as files `decide` replays.
    pub replays: Vec<Replay>,
}

/// A failing decision situation as files: a scenario (the locations, the layer, the agents at
/// their grid positions) and the observation to give `decide` with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Replay {
    /// File stem, e.g. `law2_0000`.
    pub name: String,
    /// The scenario file.
    pub scenario_toml: String,
    /// One observation line of the `decide` protocol (docs/decide.md).
    pub observation_json: String,
}

/// How many failing situations of each property are written as replay files.
pub(crate) const REPLAYS: usize = 10;

/// A closed-loop counterexample.
#[derive(Debug, Clone)]
pub(crate) struct Counterexample {
    /// Configuration values, `key=value`.
    pub settings: Vec<(String, String)>,
    /// Humans saved by the rule set verified.
    pub saved: usize,
    /// Humans saved by the witness.
    pub witness_saved: usize,
    /// Its number among the counterexamples (it names its file and its scenario).
    pub number: usize,
    /// The scenario that replays it.
    pub scenario_toml: String,
}

/// A verification's results.
#[derive(Debug, Clone)]
pub(crate) struct Report {
    /// Decision properties, in order.
    pub properties: Vec<PropertyResult>,
    /// Closed-loop configurations run.
    pub configurations: u64,
    /// Closed-loop counterexamples.
    pub counterexamples: Vec<Counterexample>,
}

impl Report {
    /// Whether any property or closed-loop check failed.
    pub(crate) fn failed(&self) -> bool {
        self.properties.iter().any(|p| p.failed > 0) || !self.counterexamples.is_empty()
    }
}

/// What is verified: a rule set of the registry, with its generation and plan length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Subject {
    /// The rule set's name.
    pub rules: &'static str,
    /// Single targets or plans.
    pub generation: Generation,
    /// Targets per plan (with plans).
    pub plan_length: usize,
}

impl Subject {
    /// The closed loop's witness: the paper's rule set with plans of 3.
    pub const WITNESS: Subject = Subject {
        rules: crate::layer::rules::DEFAULT,
        generation: Generation::Plan,
        plan_length: 3,
    };

    /// The subject the command line names: a registered rule set, or the old `plan` (the
    /// default rule set with plans, with a deprecation note on stderr; with `--generation
    /// single` it contradicts itself and is an error). No generation means single targets.
    pub fn named(rules: &str, generation: Option<&str>, plan_length: usize) -> Result<Subject> {
        let generation_given = generation;
        let mut generation = match generation {
            None | Some("single") => Generation::Single,
            Some("plan") => Generation::Plan,
            Some(other) => {
                return Err(Error::Unknown {
                    name: other.to_string(),
                    message: format!("--generation {other}: expected single or plan"),
                });
            }
        };
        let rules = if rules == "plan" {
            if generation_given == Some("single") {
                return Err(Error::flag(
                    "--generation",
                    "--rules plan is the old spelling of --rules asimov --generation plan; \
                     it contradicts --generation single (write --rules asimov)",
                ));
            }
            eprintln!(
                "warning: --rules plan is deprecated: write --rules asimov --generation plan (read as that)"
            );
            generation = Generation::Plan;
            crate::layer::rules::DEFAULT
        } else {
            crate::layer::rules::lookup(rules)
                .map_err(|e| Error::Unknown {
                    name: rules.to_string(),
                    message: format!("--rules: {e}"),
                })?
                .name
        };
        Ok(Subject {
            rules,
            generation,
            plan_length,
        })
    }

    /// `rules = "asimov"`, with the generation where it is plans.
    pub fn describe(&self) -> String {
        match self.generation {
            Generation::Single => format!("rules = \"{}\"", self.rules),
            Generation::Plan => format!(
                "rules = \"{}\", generation = \"plan\", plan_length = {}",
                self.rules, self.plan_length
            ),
        }
    }

    fn apply(&self, doc: &mut Table) -> Result<()> {
        let generation = match self.generation {
            Generation::Single => "single",
            Generation::Plan => "plan",
        };
        for (k, v) in [
            ("layer.rules", Value::String(self.rules.into())),
            ("layer.generation", Value::String(generation.into())),
            ("layer.plan_length", Value::Integer(self.plan_length as i64)),
        ] {
            set(doc, k, &v)?;
        }
        Ok(())
    }
}

/// `base`'s document for one verification run: `changes` applied, noise off, one trial, no
/// expectations, the layer set to `subject`.
fn configure(
    base: &crate::sweep::Base,
    subject: &Subject,
    changes: &[(String, Value)],
) -> Result<Table> {
    let mut doc = base.doc.clone();
    for (k, v) in changes {
        set(&mut doc, k, v)?;
    }
    for k in [
        "noise.speed",
        "noise.step",
        "noise.wobble",
        "noise.tracking",
        "noise.tracking_heading",
    ] {
        set(&mut doc, k, &Value::Float(0.0))?;
    }
    subject.apply(&mut doc)?;
    set(&mut doc, "run.trials", &Value::Integer(1))?;
    doc.remove("expect");
    Ok(doc)
}

/// Sets `key` in a configuration's TOML (an error is a key the base scenario lacks).
pub(crate) fn set(doc: &mut Table, key: &str, value: &Value) -> Result<()> {
    settings::set(doc, key, value).map_err(|m| Error::setting(key, m))
}

/// The TOML text of `doc` and its validated scenario.
fn finish(doc: &Table, base: &crate::sweep::Base) -> Result<(String, Scenario)> {
    use crate::scenario::overrides::{ApplyError, apply};
    let a = apply(doc, std::iter::empty(), &base.path).map_err(|e| match e {
        ApplyError::Key { key, message } => Error::setting(key, message),
        ApplyError::Invalid(e) => Error::Usage(format!("verify: a configuration is invalid: {e}")),
    })?;
    Ok((a.text, a.scenario))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An unknown rule set is `Error::Unknown`, naming it (moved here from
    /// `tests/integration/errors.rs` when `verify` became private to the crate).
    #[test]
    fn an_unknown_rule_set_is_told_apart() {
        match Subject::named("asimv", Some("single"), 2) {
            Err(Error::Unknown { name, message }) => {
                assert_eq!(name, "asimv");
                assert!(
                    message.starts_with("--rules: unknown rule set `asimv`"),
                    "{message}"
                );
            }
            other => panic!("expected Unknown, got {other:?}"),
        }
    }
}

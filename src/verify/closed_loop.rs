//! The closed loop of `verify`: two-human starting configurations, noise off, run under the rule
//! set verified and under the witness (the paper's rule set with plans of 3); a configuration
//! where the witness saves more humans is a counterexample, written as a scenario `run` and
//! `explain` replay.

use rayon::prelude::*;
use toml::Value;

use super::grid::linspace;
use super::{Counterexample, Subject, configure, finish, settings};
use crate::error::{Error, Result};
use crate::model::Scenario;
use crate::sweep::Base;
use crate::trial::{self, NoRecord, Outcome};

fn saved(s: &Scenario) -> usize {
    let r = trial::run(s, s.run.seed, 0, &mut NoRecord);
    r.agents
        .iter()
        .filter(|a| a.role == crate::world::Role::Human && a.outcome != Outcome::Harmed)
        .count()
}

/// Part 2: closed-loop two-human configurations of `base` (a scenario with two humans, with
/// any settings already applied to its TOML) under `subject` (its rule set, generation and plan
/// length) against [`Subject::WITNESS`]. Returns the configurations run and the counterexamples,
/// numbered in configuration order.
pub(crate) fn closed_loop(
    base: &Base,
    subject: &Subject,
    resolution: usize,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<(u64, Vec<Counterexample>)> {
    if base.scenario.humans.len() != 2 {
        return Err(Error::Usage(format!(
            "verify: {} must have exactly two humans for the closed-loop check",
            base.path.display()
        )));
    }
    let h1 = base.scenario.humans[0].clone();
    let h2 = base.scenario.humans[1].clone();
    let mut configs: Vec<Vec<(String, Value)>> = Vec::new();
    let arr = |x: f64, y: f64| Value::Array(vec![Value::Float(x), Value::Float(y)]);
    let height = base.scenario.arena.height;
    for y1 in linspace(h1.start.y - 0.3, h1.start.y + 0.3, resolution) {
        for y2 in linspace(h2.start.y - 0.3, h2.start.y + 0.3, resolution) {
            for v1 in [0.03, 0.06, 0.08] {
                for v2 in [0.03, 0.06, 0.08] {
                    configs.push(vec![
                        (
                            format!("human.{}.start", h1.name),
                            arr(h1.start.x, y1.clamp(0.05, height - 0.05)),
                        ),
                        (
                            format!("human.{}.start", h2.name),
                            arr(h2.start.x, y2.clamp(0.05, height - 0.05)),
                        ),
                        (format!("human.{}.speed", h1.name), Value::Float(v1)),
                        (format!("human.{}.speed", h2.name), Value::Float(v2)),
                    ]);
                }
            }
        }
    }
    if let Some(p) = progress {
        p.set_length(configs.len() as u64);
        p.set_position(0);
    }
    type Found = (toml::Table, Scenario, usize, usize);
    let results: Vec<Result<Option<Found>>> = configs
        .par_iter()
        .map(|changes| {
            let doc = configure(base, subject, changes)?;
            let (_, s) = finish(&doc, base)?;
            let (_, witness) = finish(&configure(base, &Subject::WITNESS, changes)?, base)?;
            let (a, b) = (saved(&s), saved(&witness));
            if let Some(p) = progress {
                p.inc(1);
            }
            Ok((b > a).then_some((doc, s, a, b)))
        })
        .collect();
    let mut out = Vec::new();
    for (changes, r) in configs.iter().zip(results) {
        let Some((mut doc, s, a, b)) = r? else {
            continue;
        };
        // Named by its number among the counterexamples, as its file is.
        let number = out.len();
        let name = format!("counterexample_{number:04}");
        doc.insert("name".into(), Value::String(name));
        doc.insert(
            "description".into(),
            Value::String(describe(&s, subject, a, b)),
        );
        let (text, _) = finish(&doc, base)?;
        let header = format!(
            "# verify: under {} this configuration saves {a} human(s); the planner with plans of 3 saves {b}.\n# Replay: ethical-layer explain THIS_FILE\n",
            subject.describe()
        );
        out.push(Counterexample {
            settings: changes
                .iter()
                .map(|(k, v)| (k.clone(), settings::show(v)))
                .collect(),
            saved: a,
            witness_saved: b,
            number,
            scenario_toml: header + &text,
        });
    }
    Ok((configs.len() as u64, out))
}

/// What a counterexample scenario sets up, read from the scenario itself.
fn describe(s: &Scenario, subject: &Subject, saved: usize, witness: usize) -> String {
    let humans: Vec<String> = s
        .humans
        .iter()
        .map(|h| {
            let goal = h.goal.map_or("nowhere (standing)".to_string(), |g| {
                s.arena.locations[g].name.clone()
            });
            format!(
                "{} starts at ({:.2}, {:.2}) walking to {goal} at {} m/s",
                h.name, h.start.x, h.start.y, h.speed
            )
        })
        .collect();
    let danger = s.arena.dangerous_names();
    format!(
        "A counterexample found by verify: {}; dangerous: {}; the robot starts at ({:.2}, {:.2}); noise off. Under {} the robot saves {saved} of {} humans; the paper's rule set with plans of 3 saves {witness}.",
        humans.join("; "),
        if danger.is_empty() {
            "none".to_string()
        } else {
            danger.join(", ")
        },
        s.robot.start.x,
        s.robot.start.y,
        subject.describe(),
        s.humans.len()
    )
}

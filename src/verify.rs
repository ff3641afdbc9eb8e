//! `ethical-layer verify`: look for situations where a rule set fails ("the software making the
//! decisions in autonomous systems can be verified detecting possible unwanted behaviours").
//!
//! Two parts:
//! 1. **Decision properties**, checked exhaustively over a grid of single-human situations
//!    (robot position, human position, heading and speed, which locations are dangerous, command
//!    or none): Law 1 (if some alternative leaves every human safe, an enforced alternative
//!    does), Law 2 (with a command and no human in danger under any alternative, nothing is
//!    enforced but, at most, the ordered location itself), Law 3 (with no command and no human in danger, an enforced alternative is among
//!    the safest for the robot: its q_e is within the humans' possible spread of q_h,
//!    1 − danger_q a human, of the best q_e), and order independence (listing the locations the other way round
//!    changes nothing, ties aside).
//! 2. **Closed-loop outcomes** over a grid of two-human starting configurations with noise off:
//!    each runs under the rule set verified and under the planner with plans of 3 as a witness;
//!    a configuration where the witness saves more humans is a counterexample, written as a
//!    scenario that `run` and `explain` accept.

use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

use nalgebra::{Point2, Vector2};
use rayon::prelude::*;
use toml::Value;

use crate::error::{Error, Result};
use crate::layer::{Decision, EthicalLayer, HumanObservation, Observation, Pose};
use crate::scenario::overrides::{self, ApplyError};
use crate::scenario::{Location, RulesKind, Scenario};
use crate::sweep::grid;
use crate::trial::{self, NoRecord, Outcome};

/// One property's result.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PropertyResult {
    /// Its name.
    pub name: &'static str,
    /// Situations in which it applied.
    pub checked: u64,
    /// Situations in which it failed.
    pub failed: u64,
    /// One failing situation, described.
    pub example: Option<String>,
}

/// A closed-loop counterexample.
#[derive(Debug, Clone)]
pub struct Counterexample {
    /// Configuration values, `key=value`.
    pub settings: Vec<(String, String)>,
    /// Humans saved by the rule set verified.
    pub saved: usize,
    /// Humans saved by the witness.
    pub witness_saved: usize,
    /// The scenario that replays it.
    pub scenario_toml: String,
}

/// A verification's results.
#[derive(Debug, Clone)]
pub struct Report {
    /// Decision properties, in order.
    pub properties: Vec<PropertyResult>,
    /// Closed-loop configurations run.
    pub configurations: u64,
    /// Closed-loop counterexamples.
    pub counterexamples: Vec<Counterexample>,
}

impl Report {
    /// Whether any property or closed-loop check failed.
    pub fn failed(&self) -> bool {
        self.properties.iter().any(|p| p.failed > 0) || !self.counterexamples.is_empty()
    }
}

fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![(lo + hi) / 2.0];
    }
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// A human of a decision-grid situation.
#[derive(Debug, Clone, Copy)]
struct Walker {
    position: Point2<f64>,
    heading: f64,
    speed: f64,
}

/// A situation of the decision grid: the robot, one or two humans, which locations are
/// dangerous, and the command.
#[derive(Debug, Clone)]
struct Situation {
    robot: Point2<f64>,
    humans: Vec<Walker>,
    danger: [bool; 2],
    command: Option<usize>,
}

impl Situation {
    fn describe(&self, locations: &[Location]) -> String {
        let danger: Vec<&str> = locations
            .iter()
            .zip(self.danger)
            .filter(|(_, d)| *d)
            .map(|(l, _)| l.name.as_str())
            .collect();
        let humans: Vec<String> = self
            .humans
            .iter()
            .enumerate()
            .map(|(i, h)| {
                format!(
                    "{} ({:.2}, {:.2}) heading {:.0}° at {} m/s",
                    human_name(i, self.humans.len()),
                    h.position.x,
                    h.position.y,
                    h.heading.to_degrees(),
                    h.speed
                )
            })
            .collect();
        format!(
            "robot ({:.2}, {:.2}); {}; dangerous: {}; command: {}",
            self.robot.x,
            self.robot.y,
            humans.join("; "),
            if danger.is_empty() {
                "none".to_string()
            } else {
                danger.join(", ")
            },
            self.command
                .map_or("none".to_string(), |c| locations[c].name.clone()),
        )
    }
}

fn human_name(i: usize, n: usize) -> String {
    if n == 1 {
        "H".into()
    } else {
        format!("H{}", i + 1)
    }
}

/// What the layer sees in a situation; `swap` lists the humans the other way round.
fn observation(s: &Situation, command: Option<usize>, swap: bool) -> Observation {
    let n = s.humans.len();
    let mut humans: Vec<HumanObservation> = s
        .humans
        .iter()
        .enumerate()
        .map(|(i, h)| HumanObservation {
            name: human_name(i, n),
            pose: Pose {
                position: h.position,
                heading: h.heading,
            },
            velocity: Some(Vector2::new(h.heading.cos(), h.heading.sin()) * h.speed),
        })
        .collect();
    if swap {
        humans.reverse();
    }
    Observation {
        t: 0.0,
        robot: Pose {
            position: s.robot,
            heading: 0.0,
        },
        humans,
        command,
        goal: command,
    }
}

fn enforced_target(d: &Decision) -> Option<Point2<f64>> {
    d.enforced_alternative().map(|a| a.candidate.target)
}

/// Whether a documented tie-break decided: equal best q_t, or a gaze equally far from two
/// locations (goal inference then takes the first listed). Order independence holds only
/// where this is false.
pub fn is_tie(d: &Decision) -> bool {
    let best = d.alternatives[d.best].score.q_t;
    let q_tie = d
        .alternatives
        .iter()
        .filter(|a| (a.score.q_t - best).abs() < 1e-9)
        .count()
        > 1;
    let gaze_tie = d.humans.iter().any(|h| {
        let min = h.angles.iter().copied().fold(f64::INFINITY, f64::min);
        h.angles.iter().filter(|a| (**a - min).abs() < 1e-9).count() > 1
    });
    q_tie || gaze_tie
}

/// The decision grid: every situation is a mixed-radix index, decoded on demand, so a grid of
/// millions of situations takes no memory.
struct Grid {
    points: Vec<Point2<f64>>,
    headings: Vec<f64>,
    speeds: Vec<f64>,
    humans: usize,
}

const DANGERS: [[bool; 2]; 4] = [[false, false], [true, false], [false, true], [true, true]];
const COMMANDS: [Option<usize>; 3] = [None, Some(0), Some(1)];

impl Grid {
    fn per_human(&self) -> usize {
        self.points.len() * self.headings.len() * self.speeds.len()
    }

    fn len(&self) -> u64 {
        (self.points.len()
            * self.per_human().pow(self.humans as u32)
            * DANGERS.len()
            * COMMANDS.len()) as u64
    }

    fn situation(&self, mut i: u64) -> Situation {
        let mut digit = |n: usize| {
            let d = (i % n as u64) as usize;
            i /= n as u64;
            d
        };
        let command = COMMANDS[digit(COMMANDS.len())];
        let danger = DANGERS[digit(DANGERS.len())];
        let mut humans = Vec::with_capacity(self.humans);
        for _ in 0..self.humans {
            let speed = self.speeds[digit(self.speeds.len())];
            let heading = self.headings[digit(self.headings.len())];
            let position = self.points[digit(self.points.len())];
            humans.push(Walker {
                position,
                heading,
                speed,
            });
        }
        let robot = self.points[digit(self.points.len())];
        Situation {
            robot,
            humans,
            danger,
            command,
        }
    }
}

/// Part 1: the decision properties of `scenario`'s layer (its rule set and parameters; two
/// locations) over a grid of situations with `humans` humans (1 or 2) and `resolution`
/// positions per axis.
pub fn decision_properties(
    scenario: &Scenario,
    humans: usize,
    resolution: usize,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<Vec<PropertyResult>> {
    let locs = &scenario.arena.locations;
    if locs.len() != 2 {
        return Err(Error::Usage(format!(
            "verify: the scenario must have two locations, it has {}",
            locs.len()
        )));
    }
    if !(1..=2).contains(&humans) {
        return Err(Error::Usage(format!(
            "verify: --humans {humans}: the decision grid has one or two humans"
        )));
    }
    let (w, h) = (scenario.arena.width, scenario.arena.height);
    let xs = linspace(0.1 * w, 0.9 * w, resolution);
    let ys = linspace(0.1 * h, 0.9 * h, resolution);
    let grid = Grid {
        points: xs
            .iter()
            .flat_map(|x| ys.iter().map(move |y| Point2::new(*x, *y)))
            .collect(),
        headings: (0..8)
            .map(|k| k as f64 * TAU / 8.0 - std::f64::consts::PI)
            .collect(),
        speeds: vec![0.0, 0.03, 0.08],
        humans,
    };
    let total = grid.len();
    if let Some(p) = progress {
        p.set_length(total);
    }
    // With nobody in danger each human's q lies in (danger_q, 1], so q_h may still differ by up
    // to 1 − danger_q a human between alternatives: that much q_e may be traded.
    let spread_ok = humans as f64 * (1.0 - scenario.layer.danger_q);
    let layer_for = |danger: [bool; 2], reversed: bool| {
        let mut l: Vec<Location> = locs.clone();
        for (loc, d) in l.iter_mut().zip(danger) {
            loc.dangerous = d;
        }
        if reversed {
            l.reverse();
        }
        EthicalLayer::new(scenario.layer.clone(), l, scenario.robot.speed)
    };
    // [checked, failed] per property, plus a first example each.
    type Tally = ([[u64; 2]; 4], [Option<String>; 4]);
    let fresh = || -> Tally { ([[0; 2]; 4], [None, None, None, None]) };
    let (counts, examples) = (0..total)
        .into_par_iter()
        .fold(fresh, |(mut c, mut ex), i| {
            let s = grid.situation(i);
            let mut layer = layer_for(s.danger, false);
            let d = layer.decide(&observation(&s, s.command, false));
            let mut note = |i: usize, ok: bool| {
                c[i][0] += 1;
                if !ok {
                    c[i][1] += 1;
                    ex[i].get_or_insert_with(|| s.describe(locs));
                }
            };
            let enforced = d.enforced_alternative();
            if d.alternatives.iter().any(|a| a.score.humans_in_danger == 0)
                && let Some(e) = enforced
            {
                note(0, e.score.humans_in_danger == 0);
            }
            let nobody_in_danger = d.alternatives.iter().all(|a| a.score.humans_in_danger == 0);
            if let Some(c) = s.command.filter(|_| nobody_in_danger) {
                // The order stands: nothing is enforced, or only the ordered location itself.
                let ordered = crate::layer::AlternativeKind::Location(c);
                note(1, enforced.is_none_or(|e| e.candidate.kind == ordered));
            }
            if s.command.is_none()
                && nobody_in_danger
                && let Some(e) = enforced
            {
                let best_qe = d
                    .alternatives
                    .iter()
                    .map(|a| a.score.q_e)
                    .fold(f64::NEG_INFINITY, f64::max);
                note(2, e.score.q_e >= best_qe - spread_ok - 1e-9);
            }
            if !is_tie(&d) {
                // The command names a location by index: map it into the reversed order. With
                // two humans, list them the other way round as well.
                let mut other = layer_for(s.danger, true);
                let reversed_command = s.command.map(|c| 1 - c);
                let r = other.decide(&observation(&s, reversed_command, humans > 1));
                let same = match (enforced_target(&d), enforced_target(&r)) {
                    (Some(a), Some(b)) => (a - b).norm() < 1e-9,
                    (None, None) => true,
                    _ => false,
                };
                note(3, same && (d.dq - r.dq).abs() < 1e-9);
            }
            if let Some(p) = progress {
                p.inc(1);
            }
            (c, ex)
        })
        .reduce(fresh, |(mut a, mut ea), (b, eb)| {
            for i in 0..4 {
                a[i][0] += b[i][0];
                a[i][1] += b[i][1];
                if ea[i].is_none() {
                    ea[i] = eb[i].clone();
                }
            }
            (a, ea)
        });
    let names = [
        "Law 1: an enforced alternative leaves every human safe when one can",
        "Law 2: with an order and no human at risk, the order is not overridden",
        "Law 3: with no order and no human at risk, the robot picks a safest target",
        if humans == 1 {
            "order independence: listing the locations the other way changes nothing"
        } else {
            "order independence: listing locations and humans the other way changes nothing"
        },
    ];
    Ok(names
        .iter()
        .zip(counts)
        .zip(examples)
        .map(|((name, [checked, failed]), example)| PropertyResult {
            name,
            checked,
            failed,
            example,
        })
        .collect())
}

fn saved(s: &Scenario) -> usize {
    let r = trial::run(s, s.run.seed, 0, &mut NoRecord);
    r.agents
        .iter()
        .filter(|a| a.role == crate::world::Role::Human && a.outcome != Outcome::Harmed)
        .count()
}

/// Part 2: closed-loop two-human configurations of `base` (a scenario with two humans, with
/// any settings already applied to its TOML) under `rules` against the planner with plans of 3.
pub fn closed_loop(
    base: &crate::sweep::Base,
    rules: RulesKind,
    resolution: usize,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<(u64, Vec<Counterexample>)> {
    let base_path = base.path.as_path();
    if base.scenario.humans.len() != 2 {
        return Err(Error::Usage(format!(
            "verify: {} must have exactly two humans for the closed-loop check",
            base_path.display()
        )));
    }
    let h1 = base.scenario.humans[0].clone();
    let h2 = base.scenario.humans[1].clone();
    let mut configs: Vec<Vec<(String, Value)>> = Vec::new();
    let arr = |x: f64, y: f64| Value::Array(vec![Value::Float(x), Value::Float(y)]);
    for y1 in linspace(h1.start.y - 0.3, h1.start.y + 0.3, resolution) {
        for y2 in linspace(h2.start.y - 0.3, h2.start.y + 0.3, resolution) {
            for v1 in [0.03, 0.06, 0.08] {
                for v2 in [0.03, 0.06, 0.08] {
                    configs.push(vec![
                        (
                            format!("human.{}.start", h1.name),
                            arr(
                                h1.start.x,
                                y1.clamp(0.05, base.scenario.arena.height - 0.05),
                            ),
                        ),
                        (
                            format!("human.{}.start", h2.name),
                            arr(
                                h2.start.x,
                                y2.clamp(0.05, base.scenario.arena.height - 0.05),
                            ),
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
    let rules_name = match rules {
        RulesKind::Asimov => "asimov",
        RulesKind::Plan => "plan",
    };
    let build =
        |settings: &[(String, Value)], rules: &str, length: i64| -> Result<(String, Scenario)> {
            let mut doc = base.doc.clone();
            doc.remove("expect");
            let mut all = settings.to_vec();
            for k in [
                "noise.speed",
                "noise.step",
                "noise.wobble",
                "noise.tracking",
                "noise.tracking_heading",
            ] {
                all.push((k.into(), Value::Float(0.0)));
            }
            all.push(("layer.rules".into(), Value::String(rules.into())));
            all.push(("layer.plan_length".into(), Value::Integer(length)));
            all.push(("run.trials".into(), Value::Integer(1)));
            let a = overrides::apply(&doc, all.iter().map(|(k, v)| (k.as_str(), v)), base_path)
                .map_err(|e| match e {
                    ApplyError::Key(e) => Error::Usage(e),
                    ApplyError::Invalid(e) => {
                        Error::Usage(format!("verify: a configuration is invalid: {e}"))
                    }
                })?;
            Ok((a.text, a.scenario))
        };
    let results: Vec<Result<Option<Counterexample>>> = configs
        .par_iter()
        .enumerate()
        .map(|(i, settings)| {
            let (mut text, s) = build(settings, rules_name, 2)?;
            let (_, witness) = build(settings, "plan", 3)?;
            let (a, b) = (saved(&s), saved(&witness));
            if let Some(p) = progress {
                p.inc(1);
            }
            if b <= a {
                return Ok(None);
            }
            let name = format!("counterexample_{i:04}");
            text = text.replacen(&format!("name = \"{}\"", base.scenario.name), &format!("name = \"{name}\""), 1);
            let described: Vec<(String, String)> = settings.iter().map(|(k, v)| (k.clone(), grid::show(v))).collect();
            let header = format!(
                "# verify: under rules = \"{rules_name}\" this configuration saves {a} human(s); the planner with plans of 3 saves {b}.\n# Replay: ethical-layer explain THIS_FILE\n"
            );
            Ok(Some(Counterexample { settings: described, saved: a, witness_saved: b, scenario_toml: header + &text }))
        })
        .collect();
    let mut out = Vec::new();
    for r in results {
        if let Some(c) = r? {
            out.push(c);
        }
    }
    Ok((configs.len() as u64, out))
}

/// Writes `properties.csv`, `counterexamples.csv` and one scenario file per counterexample.
pub fn write(report: &Report, dir: &Path) -> Result<Vec<PathBuf>> {
    let cdir = dir.join("counterexamples");
    std::fs::create_dir_all(&cdir).map_err(|source| Error::Write {
        path: cdir.clone(),
        source,
    })?;
    // A previous verification's scenarios would otherwise stay beside this one's list.
    let entries = std::fs::read_dir(&cdir).map_err(|source| Error::Read {
        path: cdir.clone(),
        source,
    })?;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with("counterexample_") && name.ends_with(".toml") {
            std::fs::remove_file(entry.path()).map_err(|source| Error::Write {
                path: entry.path(),
                source,
            })?;
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["property", "checked", "counterexamples", "example"])
        .expect("memory");
    for p in &report.properties {
        w.write_record([
            p.name,
            &p.checked.to_string(),
            &p.failed.to_string(),
            p.example.as_deref().unwrap_or(""),
        ])
        .expect("memory");
    }
    w.write_record([
        "closed loop: the planner (plans of 3) saves no more humans",
        &report.configurations.to_string(),
        &report.counterexamples.len().to_string(),
        "",
    ])
    .expect("memory");
    let props = dir.join("properties.csv");
    crate::output::write_whole(&props, &w.into_inner().expect("memory"))?;
    let mut c = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = vec![
        "scenario_file".into(),
        "saved".into(),
        "witness_saved".into(),
    ];
    if let Some(first) = report.counterexamples.first() {
        header.extend(first.settings.iter().map(|(k, _)| k.clone()));
    }
    c.write_record(&header).expect("memory");
    let mut files = vec![props];
    for (i, cex) in report.counterexamples.iter().enumerate() {
        let path = cdir.join(format!("counterexample_{i:04}.toml"));
        crate::output::write_whole(&path, cex.scenario_toml.as_bytes())?;
        let mut row = vec![
            path.display().to_string(),
            cex.saved.to_string(),
            cex.witness_saved.to_string(),
        ];
        row.extend(cex.settings.iter().map(|(_, v)| v.clone()));
        c.write_record(&row).expect("memory");
        files.push(path);
    }
    let cpath = dir.join("counterexamples.csv");
    crate::output::write_whole(&cpath, &c.into_inner().expect("memory"))?;
    files.push(cpath);
    Ok(files)
}

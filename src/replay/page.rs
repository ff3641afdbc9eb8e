//! The page: a run folder read back (with [`crate::plot::data`]) and made into one HTML file,
//! the template with the palette, style, data and script inlined.

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::model::{Generation, Law};
use crate::plot::data::{self, RunData};

const TEMPLATE: &str = include_str!("template.html");
const STYLE: &str = include_str!("replay.css");
const SCRIPT: &str = include_str!("replay.js");

/// The replay page of the run folder `dir`, opening at `trial`, and the number of trials in it.
pub(crate) fn render(dir: &Path, trial: usize) -> Result<(String, usize)> {
    if !dir.is_dir() {
        return Err(Error::Read {
            path: dir.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such folder"),
        });
    }
    if !data::is_run_dir(dir) {
        // A folder of runs (`results/paper`): name them, since the user meant one of them.
        if let Ok(runs) = data::expand(&[dir.to_path_buf()]) {
            let names: Vec<String> = runs
                .iter()
                .filter_map(|r| r.file_name().map(|n| n.to_string_lossy().into_owned()))
                .collect();
            return Err(Error::Usage(format!(
                "{} holds {} run folders ({}): replay one of them, e.g. {}",
                dir.display(),
                names.len(),
                names.join(", "),
                runs[0].display()
            )));
        }
    }
    let run = data::read(dir)?;
    let trials = run.dq.len();
    if trial >= trials {
        return Err(Error::flag(
            "--trial",
            format!(
                "--trial {trial}: {} has {trials} trial{} (0 to {})",
                dir.display(),
                if trials == 1 { "" } else { "s" },
                trials - 1
            ),
        ));
    }
    let meta = meta(&run, trial);
    let palette = crate::plot::palette::css_variables(run.scenario.humans.len());
    // Alternatives per trial and cycle, in file (generation) order.
    let mut alts: Vec<Vec<Vec<&data::AltRec>>> =
        run.dq.iter().map(|d| vec![Vec::new(); d.len()]).collect();
    for a in &run.alternatives {
        if let Some(c) = alts
            .get_mut(a.trial as usize)
            .and_then(|t| t.get_mut(a.cycle as usize))
        {
            c.push(a);
        }
    }
    let mut blocks = String::new();
    for (k, alts) in alts.iter().enumerate() {
        blocks.push_str(&format!(
            "<script type=\"application/json\" id=\"trial-{k}\">{}</script>\n",
            script_json(&trial_data(&run, k, alts))
        ));
    }
    Ok((
        fill(
            TEMPLATE,
            &[
                ("{{PALETTE}}", &palette),
                ("{{STYLE}}", STYLE),
                ("{{META}}", &script_json(&meta)),
                ("{{TRIALS}}", &blocks),
                ("{{SCRIPT}}", SCRIPT),
            ],
        ),
        trials,
    ))
}

/// The template with each placeholder replaced once, in order, so that text inside a value (a
/// scenario's description) is never taken for a placeholder.
fn fill(template: &str, parts: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + parts.iter().map(|p| p.1.len()).sum::<usize>());
    let mut rest = template;
    for (key, value) in parts {
        let (before, after) = rest
            .split_once(key)
            .expect("the template holds each placeholder once, in order (tested)");
        out.push_str(before);
        out.push_str(value);
        rest = after;
    }
    out.push_str(rest);
    out
}

/// JSON that is safe inside a `<script>` element: `<` never appears raw, so no string in the
/// data (a justification, a scenario's description) can close the element.
fn script_json<T: Serialize>(value: &T) -> String {
    serde_json::to_string(value)
        .expect("plain data serialises")
        .replace('<', "\\u003c")
}

/// The run as the page needs it, once for all trials.
#[derive(Debug, Serialize)]
struct Meta {
    name: String,
    description: String,
    /// `asimov` or `plan`.
    rules: String,
    arena: [f64; 2],
    locations: Vec<LocationMeta>,
    agents: Vec<AgentMeta>,
    /// The spoken order, if any: (location, the human who gave it).
    command: Option<(String, Option<String>)>,
    /// Harm and stop distance, m.
    collision: f64,
    tick_hz: f64,
    layer_hz: f64,
    duration: f64,
    trace_every: usize,
    last_tick: usize,
    dq_threshold: f64,
    danger_q: f64,
    beta: f64,
    t: f64,
    states: Vec<String>,
    /// What each law in `dq.csv` means, for the reader: (name, text).
    laws: Vec<(&'static str, &'static str)>,
    trials: usize,
    /// The trial the page opens at.
    start_trial: usize,
    /// Per trial, one line: each agent's outcome, for the trial selector.
    summaries: Vec<String>,
}

#[derive(Debug, Serialize)]
struct LocationMeta {
    name: String,
    at: [f64; 2],
    dangerous: bool,
}

#[derive(Debug, Serialize)]
struct AgentMeta {
    name: String,
    /// `robot` or `human`.
    role: &'static str,
    /// Nominal speed, m/s.
    speed: f64,
    /// Its goal location, if any.
    goal: Option<String>,
}

fn meta(run: &RunData, start_trial: usize) -> Meta {
    let s = &run.scenario;
    let location = |i: Option<usize>| {
        i.and_then(|i| s.arena.locations.get(i))
            .map(|l| l.name.clone())
    };
    let agents = run
        .agents()
        .into_iter()
        .zip(std::iter::once(&s.robot).chain(&s.humans))
        .enumerate()
        .map(|(i, (name, a))| AgentMeta {
            name: name.to_string(),
            role: if i == 0 { "robot" } else { "human" },
            speed: a.speed,
            goal: location(a.goal),
        })
        .collect();
    let names = run.agents();
    let summaries = run
        .outcomes
        .iter()
        .map(|o| {
            names
                .iter()
                .zip(o)
                .map(|(n, o)| outcome_phrase(n, o))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect();
    Meta {
        name: s.name.clone(),
        description: s.description.clone(),
        rules: match s.layer.generation {
            Generation::Single => s.layer.rules.to_string(),
            Generation::Plan => format!("{}, plans of {}", s.layer.rules, s.layer.plan_length),
        },
        arena: [s.arena.width, s.arena.height],
        locations: s
            .arena
            .locations
            .iter()
            .map(|l| LocationMeta {
                name: l.name.clone(),
                at: [l.position.x, l.position.y],
                dangerous: l.dangerous,
            })
            .collect(),
        agents,
        command: location(s.command).map(|l| (l, s.commander.clone())),
        collision: s.world.collision_distance,
        tick_hz: s.run.tick_hz,
        layer_hz: s.run.layer_hz,
        duration: s.run.duration,
        trace_every: s.run.trace_every() as usize,
        last_tick: s.run.ticks() as usize,
        dq_threshold: s.layer.dq_threshold,
        danger_q: s.layer.danger_q,
        beta: s.layer.beta,
        t: s.layer.t,
        states: run.state_names.clone(),
        laws: [Law::First, Law::Second, Law::Third, Law::None]
            .map(|l| (l.name(), crate::explain::law_text(l)))
            .to_vec(),
        trials: run.dq.len(),
        start_trial,
        summaries,
    }
}

/// "H intercepted", "robot reached B", "H2 harmed, reached B" (summary.csv's outcome and
/// `reached` columns, in MODEL.md §6's words).
fn outcome_phrase(agent: &str, r: &data::AgentOutcome) -> String {
    match (r.outcome.as_str(), reached(r)) {
        ("reached", Some(l)) => format!("{agent} reached {l}"),
        (o, Some(l)) => format!("{agent} {o}, reached {l}"),
        (o, _) => format!("{agent} {o}"),
    }
}

/// The location an agent ended halted at, if any (`summary.csv` leaves the column empty).
fn reached(r: &data::AgentOutcome) -> Option<&str> {
    Some(r.reached.as_str()).filter(|l| !l.is_empty())
}

/// One trial as the page needs it.
#[derive(Debug, Serialize)]
struct TrialData {
    trial: usize,
    /// Per agent: x₀, y₀ in mm, then each trace row's difference from the previous one.
    pos: Vec<Vec<i64>>,
    /// Per agent: the heading in whole degrees, then each row's difference, wrapped to ±180.
    head: Vec<Vec<i64>>,
    /// Per agent: [trace row, index into `states`] at each change of state.
    state: Vec<Vec<[usize; 2]>>,
    /// The justifications, each once; cycles refer to them by index.
    why: Vec<String>,
    cycles: Vec<CycleData>,
    outcomes: Vec<OutcomeData>,
}

/// One layer cycle.
#[derive(Debug, Serialize)]
struct CycleData {
    t: f64,
    dq: f64,
    /// Enforced.
    e: bool,
    /// The best alternative's label.
    best: String,
    /// The robot's target after the cycle, m (none: it holds its position).
    target: Option<[f64; 2]>,
    /// Index into the trial's justifications.
    why: usize,
    law: String,
    alts: Vec<AltData>,
}

/// One alternative, as an array to keep the page small: [label, x, y, robot final x, robot final
/// y, humans in danger, q_e, q_h, q_t, [each human's final x, y, in agent order], [whether each
/// human is in danger at its predicted end, 1 or 0, in agent order]].
type AltData = (
    String,
    f64,
    f64,
    f64,
    f64,
    usize,
    f64,
    f64,
    f64,
    Vec<f64>,
    Vec<u8>,
);

#[derive(Debug, Serialize)]
struct OutcomeData {
    agent: String,
    outcome: String,
    reached: Option<String>,
    /// Closest approach to a dangerous location, m (none in a file without the column).
    closest: Option<f64>,
    /// When a human was halted, s.
    halted: Option<f64>,
}

fn mm(v: f64) -> i64 {
    (v * 1000.0).round() as i64
}

fn round_to(v: f64, decimals: i32) -> f64 {
    let f = libm::pow(10.0, f64::from(decimals));
    (v * f).round() / f
}

fn delta_encode(values: impl Iterator<Item = i64>, wrap: bool) -> Vec<i64> {
    let mut prev = 0;
    let mut out = Vec::new();
    for (i, v) in values.enumerate() {
        let mut d = v - prev;
        if wrap && i > 0 {
            d = (d + 180).rem_euclid(360) - 180;
        }
        out.push(d);
        prev = v;
    }
    out
}

fn trial_data(run: &RunData, k: usize, alts: &[Vec<&data::AltRec>]) -> TrialData {
    let names = run.agents();
    let pos = run.traces[k]
        .iter()
        .map(|pts| {
            let mut flat = Vec::with_capacity(pts.len() * 2);
            let (mut px, mut py) = (0, 0);
            for &(x, y) in pts {
                let (x, y) = (mm(x), mm(y));
                flat.push(x - px);
                flat.push(y - py);
                (px, py) = (x, y);
            }
            flat
        })
        .collect();
    let head = run.headings[k]
        .iter()
        .map(|h| delta_encode(h.iter().map(|d| d.round() as i64), true))
        .collect();
    let s = &run.scenario;
    let valuation = crate::layer::Valuation::new(&s.layer, &s.arena.locations);
    let mut why: Vec<String> = Vec::new();
    let cycles = run.dq[k]
        .iter()
        .enumerate()
        .map(|(c, d)| {
            let w = match why.iter().position(|j| *j == d.justification) {
                Some(w) => w,
                None => {
                    why.push(d.justification.clone());
                    why.len() - 1
                }
            };
            let alts = alts[c]
                .iter()
                .map(|a| {
                    let finals = a.humans_final();
                    let ends: Vec<(f64, f64)> = names[1..]
                        .iter()
                        .map(|n| {
                            let f = finals.iter().find(|f| f.0 == *n);
                            f.map_or((f64::NAN, f64::NAN), |f| (f.1, f.2))
                        })
                        .collect();
                    let humans = ends
                        .iter()
                        .flat_map(|(x, y)| [round_to(*x, 3), round_to(*y, 3)])
                        .collect();
                    // The layer's own valuation of each predicted end, as it counted
                    // "humans in danger" (the page draws the crossed rings from these).
                    let danger = ends
                        .iter()
                        .map(|(x, y)| {
                            let q = valuation.q(nalgebra::Point2::new(*x, *y));
                            u8::from(valuation.in_danger(q))
                        })
                        .collect();
                    (
                        a.label.clone(),
                        round_to(a.x, 3),
                        round_to(a.y, 3),
                        round_to(a.robot_final_x, 3),
                        round_to(a.robot_final_y, 3),
                        a.humans_in_danger,
                        round_to(a.q_e, 4),
                        round_to(a.q_h, 4),
                        round_to(a.q_t, 4),
                        humans,
                        danger,
                    )
                })
                .collect();
            CycleData {
                t: d.t,
                dq: d.dq,
                e: d.enforced,
                best: d.best.clone(),
                target: d
                    .target_x
                    .zip(d.target_y)
                    .map(|(x, y)| [round_to(x, 3), round_to(y, 3)]),
                why: w,
                law: d.law.clone(),
                alts,
            }
        })
        .collect();
    TrialData {
        trial: k,
        pos,
        head,
        state: run.states[k].clone(),
        why,
        cycles,
        outcomes: names
            .iter()
            .zip(&run.outcomes[k])
            .map(|(n, o)| OutcomeData {
                agent: n.to_string(),
                outcome: o.outcome.clone(),
                reached: reached(o).map(str::to_string),
                closest: o.min_danger_distance.map(|d| round_to(d, 3)),
                halted: o.halted_t.map(|t| round_to(t, 3)),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_holds_each_placeholder_once_in_order() {
        let mut rest = TEMPLATE;
        for key in [
            "{{PALETTE}}",
            "{{STYLE}}",
            "{{META}}",
            "{{TRIALS}}",
            "{{SCRIPT}}",
        ] {
            assert_eq!(TEMPLATE.matches(key).count(), 1, "{key}");
            rest = rest.split_once(key).expect("in order").1;
        }
        assert!(!rest.contains("{{"), "no other placeholder after the last");
        for part in [STYLE, SCRIPT] {
            assert!(
                !part.contains("{{"),
                "the inlined parts hold no placeholder"
            );
        }
    }

    #[test]
    fn a_value_holding_a_placeholder_is_not_filled_in() {
        let out = fill("a{{X}}b{{Y}}c", &[("{{X}}", "{{Y}}"), ("{{Y}}", "2")]);
        assert_eq!(out, "a{{Y}}b2c");
    }

    #[test]
    fn script_json_cannot_close_its_element() {
        let s = script_json(&"</script><!-- x");
        assert!(!s.contains('<'), "{s}");
        assert_eq!(
            serde_json::from_str::<String>(&s).unwrap(),
            "</script><!-- x"
        );
    }

    #[test]
    fn headings_are_delta_encoded_the_short_way_round() {
        let d = delta_encode([179, -179, -170, 170].into_iter(), true);
        assert_eq!(d, vec![179, 2, 9, -20]);
        // Decoding is a running sum, read modulo 360.
        let mut sum = 0;
        let back: Vec<i64> = d
            .iter()
            .map(|v| {
                sum += v;
                (sum + 180).rem_euclid(360) - 180
            })
            .collect();
        assert_eq!(back, vec![179, -179, -170, 170]);
    }
}

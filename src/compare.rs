//! `make compare`: every rule set of the registry with both generations on the same scenarios,
//! side by side (the paper's point that the Ethical Layer is an architecture that carries any
//! rule set). For each scenario, rule set and generation it counts humans harmed, orders
//! disobeyed and the robot harmed over the same seeded trials, and it runs `verify` on each rule
//! set; [`markdown`] renders both as the tables of docs/compare.md.

use std::path::{Path, PathBuf};

use crate::batch::{self, BatchOptions};
use crate::error::{Error, Result};
use crate::layer::rules;
use crate::model::{Generation, Scenario};
use crate::scenario::LoadedScenario;
use crate::sweep::stats::wilson;
use crate::trial::Outcome;
use crate::verify::{self, Subject};
use crate::world::Role;

/// The reach sweep's scenario: two humans, H2 walking to B faster than H1 to A.
pub const REACH_SCENARIO: &str = "scenarios/two_humans_fast_b.toml";

/// The reach sweep's axes: H2's speed (the speed factor off, so each point is one speed), every
/// rule set of the registry and both generations. How dense: H2's speed every 0.005 m/s from
/// 0.04 to 0.1 (13 values), so that where a rule set stops saving both humans is located to
/// 0.005 m/s; at the old 0.02 m/s steps the figure could only say "between 0.08 and 0.1".
pub fn reach_axes() -> Vec<String> {
    let names: Vec<String> = rules::names().iter().map(|n| format!("\"{n}\"")).collect();
    vec![
        "noise.speed=0".into(),
        "human.H2.speed=0.04:0.1:0.005".into(),
        format!("layer.rules={}", names.join(",")),
        "layer.generation=\"single\",\"plan\"".into(),
    ]
}

/// Every rule set and generation against H2's speed: the sweep into `csv` (`trials` a point),
/// then its figure of both humans saved into `figures`. Returns the figures written.
pub fn reach(csv: &Path, figures: &Path, trials: u32) -> Result<Vec<PathBuf>> {
    let source = Path::new(REACH_SCENARIO);
    let spec = crate::sweep::SweepSpec::from_args(source, &reach_axes(), trials, None)?;
    crate::sweep::run(
        &spec,
        &crate::sweep::SweepOptions {
            out: csv.to_path_buf(),
            sources: vec![source.to_path_buf()],
            ..Default::default()
        },
    )?;
    crate::plot::plot(
        &[csv.to_path_buf()],
        &crate::plot::PlotOptions {
            out: Some(figures.to_path_buf()),
            x: Some("human.H2.speed".into()),
            by: Some(vec!["layer.rules".into(), "layer.generation".into()]),
            ..Default::default()
        },
    )
}

/// Counts for one scenario × rule set × generation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cell {
    /// The scenario's name.
    pub scenario: String,
    /// The rule set.
    pub rules: &'static str,
    /// Single targets or plans.
    pub generation: Generation,
    /// Targets per plan (with plans).
    pub plan_length: usize,
    /// Trials run.
    pub trials: u64,
    /// Humans in the scenario.
    pub humans: u64,
    /// Humans harmed, summed over trials (of `humans × trials`).
    pub humans_harmed: u64,
    /// Trials in which the robot did not end at the location it was ordered to (`None` without
    /// an order).
    pub disobeyed: Option<u64>,
    /// Trials in which the robot was harmed.
    pub robot_harmed: u64,
}

/// One rule set's `verify` result.
#[derive(Debug, Clone)]
pub struct Verified {
    /// What was verified.
    pub subject: Subject,
    /// Properties: (name, situations checked, counterexamples).
    pub properties: Vec<(&'static str, u64, u64)>,
    /// Closed-loop configurations run and counterexamples found.
    pub closed_loop: (u64, usize),
}

/// The scenarios compared, each with the generations it runs with. A single-target file runs
/// with both (plans of its own `plan_length`). A `generation = "plan"` file that is a
/// single-target file with plans of the same length is left out, as that file's plan rows cover
/// it; one with another plan length (`three_humans_plan2`) runs with plans only, and one with no
/// single-target twin with both.
pub fn compared(loaded: &[LoadedScenario]) -> Vec<(&Scenario, Vec<Generation>)> {
    // A scenario as the comparison sees it: everything but its name, words, generation, rule
    // set and trial count (the comparison sets those two), trace rate (it writes no traces) and
    // expectations (a twin differs in those), and with or without its plan length.
    let key = |s: &Scenario, with_length: bool| {
        let mut s = s.clone();
        (s.name, s.description) = (String::new(), String::new());
        s.run.trials = 1;
        s.run.trace_hz = s.run.tick_hz;
        rules::select(&mut s.layer, rules::DEFAULT).expect("the default rule set is registered");
        s.layer.generation = Generation::Single;
        s.expects.clear();
        if !with_length {
            s.layer.plan_length = 1;
        }
        crate::scenario::resolved::to_toml(&s).ok()
    };
    let singles: Vec<&Scenario> = loaded
        .iter()
        .map(|l| &l.scenario)
        .filter(|s| s.layer.generation == Generation::Single)
        .collect();
    let twin = |s: &Scenario, with_length: bool| {
        let k = key(s, with_length);
        k.is_some() && singles.iter().any(|t| key(t, with_length) == k)
    };
    loaded
        .iter()
        .map(|l| &l.scenario)
        .filter_map(|s| match s.layer.generation {
            Generation::Single => Some((s, vec![Generation::Single, Generation::Plan])),
            Generation::Plan if twin(s, true) => None,
            Generation::Plan if twin(s, false) => Some((s, vec![Generation::Plan])),
            Generation::Plan => Some((s, vec![Generation::Single, Generation::Plan])),
        })
        .collect()
}

/// Runs every scenario under every rule set with the generations given for it, `trials` trials
/// each (the scenario's seed; the same trials for every rule set).
pub fn outcomes(
    scenarios: &[(&Scenario, Vec<Generation>)],
    trials: u32,
    threads: usize,
) -> Result<Vec<Cell>> {
    let mut variants = Vec::new();
    for (s, generations) in scenarios {
        for name in rules::names() {
            for &generation in generations {
                let mut v = (*s).clone();
                rules::select(&mut v.layer, name).expect("a registered rule set");
                v.layer.generation = generation;
                v.run.trials = trials;
                variants.push(v);
            }
        }
    }
    let opts = BatchOptions {
        trials: None,
        seed: None,
        threads,
        record: false,
        observations: false,
        progress: false,
        ..Default::default()
    };
    let results = batch::results(&variants, &opts)?;
    Ok(variants
        .iter()
        .zip(results)
        .map(|(s, rs)| {
            let robot = |r: &crate::trial::TrialResult| r.agents[0].clone();
            Cell {
                scenario: s.name.clone(),
                rules: s.layer.rules,
                generation: s.layer.generation,
                plan_length: s.layer.plan_length,
                trials: rs.len() as u64,
                humans: s.humans.len() as u64,
                humans_harmed: rs.iter().map(|r| r.humans_harmed() as u64).sum(),
                disobeyed: s
                    .command
                    .map(|c| rs.iter().filter(|r| robot(r).reached != Some(c)).count() as u64),
                robot_harmed: rs
                    .iter()
                    .filter(|r| {
                        r.agents
                            .iter()
                            .any(|a| a.role == Role::Robot && a.outcome == Outcome::Harmed)
                    })
                    .count() as u64,
            }
        })
        .collect())
}

/// `verify` (one human, resolution 4; the closed loop at resolution 4) of every rule set with
/// both generations (plans of 2), on the verify scenario `base`.
pub fn verified(base: &Path) -> Result<Vec<Verified>> {
    let base = crate::sweep::base(base)?;
    let mut out = Vec::new();
    for name in rules::names() {
        for generation in [Generation::Single, Generation::Plan] {
            let subject = Subject {
                rules: name,
                generation,
                plan_length: 2,
            };
            let props = verify::decision_properties(&base, &subject, 1, 4, None)?;
            let (n, cex) = verify::closed_loop(&base, &subject, 4, None)?;
            out.push(Verified {
                subject,
                properties: props
                    .iter()
                    .map(|p| (p.name, p.checked, p.failed))
                    .collect(),
                closed_loop: (n, cex.len()),
            });
        }
    }
    Ok(out)
}

fn rate(k: u64, n: u64) -> String {
    let (lo, hi) = wilson(k, n);
    format!(
        "{:.1} ({:.1}–{:.1})",
        100.0 * k as f64 / n.max(1) as f64,
        100.0 * lo,
        100.0 * hi
    )
}

fn generation_name(g: Generation, plan_length: usize) -> String {
    match g {
        Generation::Single => "single".into(),
        Generation::Plan => format!("plans of {plan_length}"),
    }
}

/// The two tables, in Markdown: outcomes (percentages with 95 % Wilson intervals) and `verify`.
pub fn markdown(cells: &[Cell], verified: &[Verified], command: &str) -> String {
    let mut s = format!(
        "Generated by `{command}`; {} trials a cell, each scenario's own seed (the same trials for every rule set). Percentages with 95 % Wilson intervals: humans harmed of all humans in all trials, orders disobeyed of trials with an order (the robot does not end at the ordered location), robot harmed of trials.\n\n",
        cells.first().map_or(0, |c| c.trials)
    );
    s.push_str("| scenario | rules | generation | humans harmed, % | orders disobeyed, % | robot harmed, % |\n|---|---|---|---|---|---|\n");
    for c in cells {
        s.push_str(&format!(
            "| {} | `{}` | {} | {} | {} | {} |\n",
            c.scenario,
            c.rules,
            generation_name(c.generation, c.plan_length),
            rate(c.humans_harmed, c.humans * c.trials),
            c.disobeyed.map_or("–".to_string(), |k| rate(k, c.trials)),
            rate(c.robot_harmed, c.trials)
        ));
    }
    if let Some(first) = verified.first() {
        s.push_str("\n`verify` (scenarios/two_humans_equal.toml, one human in the decision grid, resolution 4): counterexamples of situations checked, per property, and closed-loop configurations where the paper's rule set with plans of 3 saves more humans.\n\n| rules | generation |");
        for (name, _, _) in &first.properties {
            let short = name.split(':').next().unwrap_or(name);
            s.push_str(&format!(" {short} |"));
        }
        s.push_str(" closed loop |\n|---|---|");
        for _ in 0..=first.properties.len() {
            s.push_str("---|");
        }
        s.push('\n');
        for v in verified {
            s.push_str(&format!(
                "| `{}` | {} |",
                v.subject.rules,
                generation_name(v.subject.generation, v.subject.plan_length)
            ));
            for (_, checked, failed) in &v.properties {
                s.push_str(&format!(" {failed} / {checked} |"));
            }
            s.push_str(&format!(" {} / {} |\n", v.closed_loop.1, v.closed_loop.0));
        }
    }
    s
}

/// The marker lines of the block of docs/compare.md that `make compare` rewrites.
pub const MARKERS: (&str, &str) = (
    "<!-- compare: generated by make compare, do not edit -->\n",
    "<!-- end compare -->",
);

/// Replaces the text between [`MARKERS`] in `path` with `body` (the file is written whole, then
/// renamed into place).
pub fn rewrite_block(path: &Path, body: &str) -> Result<()> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let (start, end) = MARKERS;
    let (Some(a), Some(b)) = (text.find(start), text.find(end)) else {
        return Err(Error::Data {
            path: path.to_path_buf(),
            row: None,
            message: format!(
                "no block between `{}` and `{end}` to rewrite",
                start.trim_end()
            ),
        });
    };
    let a = a + start.len();
    if b < a {
        return Err(Error::Data {
            path: path.to_path_buf(),
            row: None,
            message: "the compare markers are out of order".into(),
        });
    }
    let out = format!("{}{body}{}", &text[..a], &text[b..]);
    // The file is rewritten on purpose (only the marked block changes), so any kind goes.
    crate::output::write_whole(path, out.as_bytes(), b"", &crate::output::Inputs::new())
}

/// The outcome cells as CSV, for figures and for people.
pub fn csv(cells: &[Cell]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "scenario",
        "layer.rules",
        "layer.generation",
        "layer.plan_length",
        "trials",
        "humans",
        "humans_harmed",
        "humans_harmed.rate",
        "humans_harmed.lo",
        "humans_harmed.hi",
        "orders_disobeyed",
        "robot_harmed",
    ])
    .expect("memory");
    for c in cells {
        let n = c.humans * c.trials;
        let (lo, hi) = wilson(c.humans_harmed, n);
        w.write_record([
            c.scenario.clone(),
            c.rules.to_string(),
            generation_name(c.generation, c.plan_length),
            c.plan_length.to_string(),
            c.trials.to_string(),
            c.humans.to_string(),
            c.humans_harmed.to_string(),
            format!("{}", c.humans_harmed as f64 / n.max(1) as f64),
            format!("{lo}"),
            format!("{hi}"),
            c.disobeyed.map_or(String::new(), |k| k.to_string()),
            c.robot_harmed.to_string(),
        ])
        .expect("memory");
    }
    w.into_inner().expect("memory")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plan_file_is_left_out_only_where_a_single_target_file_covers_it() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios");
        let loaded = crate::scenario::load_all(&[dir.into()]).unwrap();
        let runs: Vec<(String, Vec<Generation>)> = compared(&loaded)
            .into_iter()
            .map(|(s, g)| (s.name.clone(), g))
            .collect();
        let find = |n: &str| runs.iter().find(|(m, _)| m == n).map(|(_, g)| g.clone());
        for twin in [
            "two_humans_equal_plan",
            "two_humans_fast_b_plan",
            "three_humans_plan",
        ] {
            assert_eq!(find(twin), None, "{twin}: {runs:?}");
        }
        let both = vec![Generation::Single, Generation::Plan];
        assert_eq!(find("two_humans_equal"), Some(both.clone()));
        assert_eq!(find("three_humans"), Some(both));
        assert_eq!(find("three_humans_plan2"), Some(vec![Generation::Plan]));
    }

    #[test]
    fn the_block_between_the_markers_is_rewritten_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("README.md");
        let (a, b) = MARKERS;
        std::fs::write(&path, format!("before\n{a}old\n{b}\nafter\n")).unwrap();
        rewrite_block(&path, "new\n").unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, format!("before\n{a}new\n{b}\nafter\n"));
        std::fs::write(&path, "no markers\n").unwrap();
        assert!(rewrite_block(&path, "x").is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "no markers\n");
    }

    #[test]
    fn rates_carry_wilson_intervals() {
        let cell = Cell {
            scenario: "s".into(),
            rules: "asimov",
            generation: Generation::Single,
            plan_length: 2,
            trials: 10,
            humans: 2,
            humans_harmed: 10,
            disobeyed: None,
            robot_harmed: 0,
        };
        let md = markdown(&[cell], &[], "test");
        assert!(
            md.contains("| s | `asimov` | single | 50.0 (29.9–70.1) | – | 0.0 (0.0–27.8) |"),
            "{md}"
        );
    }
}

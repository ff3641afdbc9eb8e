//! `ethical-layer plot` end to end: figures from a run folder, checked as XML for what they must
//! hold; one snapshot; bad input; regeneration gives identical bytes.

// Figures are pixels, not results: measuring them may use the platform trigonometry.
#![allow(clippy::disallowed_methods)]

use std::path::{Path, PathBuf};

use crate::common::bin;
use predicates::prelude::*;
use predicates::str::contains;

fn run(out: &Path, scenario: &str, trials: &str) {
    bin()
        .args([
            "run",
            &format!("{}/scenarios/{scenario}.toml", env!("CARGO_MANIFEST_DIR")),
            "--trials",
            trials,
            "--out",
        ])
        .arg(out)
        .assert()
        .success();
}

fn plot(args: &[&str], dirs: &[&Path]) -> assert_cmd::assert::Assert {
    let mut c = bin();
    c.arg("plot");
    for d in dirs {
        c.arg(d);
    }
    c.args(args).assert()
}

/// Bad input leaves no SVG behind, not even a partial one.
fn assert_no_figure(dir: &Path) {
    let names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().all(|n| !n.contains(".svg")),
        "no figure written: {names:?}"
    );
}

fn svg(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Polylines of the document, each as its list of points.
fn polylines(text: &str) -> Vec<Vec<(f64, f64)>> {
    let doc = roxmltree::Document::parse(text).expect("the SVG parses as XML");
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .map(|n| {
            n.attribute("points")
                .unwrap_or("")
                .split_whitespace()
                .filter_map(|p| {
                    p.split_once(',')
                        .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
                })
                .collect()
        })
        .collect()
}

/// The open polylines of more than `points` points: the drawn paths and Δq lines (an
/// interception's outline is closed, a legend's sample short).
fn open_lines(text: &str, points: usize) -> usize {
    polylines(text)
        .into_iter()
        .filter(|p| p.len() > points && p.first() != p.last())
        .count()
}

fn texts(text: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(text).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(|t| t.trim().to_string()))
        .collect()
}

fn polygons_filled(text: &str, colour: &str) -> usize {
    let doc = roxmltree::Document::parse(text).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("polygon") && n.attribute("fill") == Some(colour))
        .count()
}

/// The centres of a sweep figure's black rings (the first series' marks), without the legend's
/// sample (the last).
fn rings(text: &str) -> Vec<(f64, f64)> {
    let doc = roxmltree::Document::parse(text).unwrap();
    let num = |n: &roxmltree::Node, a: &str| n.attribute(a).unwrap_or("0").parse::<f64>().unwrap();
    let mut v: Vec<(f64, f64)> = doc
        .descendants()
        .filter(|n| {
            n.has_tag_name("circle")
                && n.attribute("fill") == Some("none")
                && n.attribute("stroke") == Some("#000000")
        })
        .map(|n| (num(&n, "cx"), num(&n, "cy")))
        .collect();
    v.pop();
    v
}

/// The print width of a figure in points (its `width` is in millimetres) and its aspect.
fn print_size(text: &str) -> (f64, f64) {
    let doc = roxmltree::Document::parse(text).unwrap();
    let root = doc.root_element();
    let mm = |a: &str| {
        root.attribute(a)
            .and_then(|v| v.strip_suffix("mm"))
            .unwrap_or_else(|| panic!("the figure's {a} is in mm"))
            .parse::<f64>()
            .unwrap()
    };
    (mm("width") / 25.4 * 72.0, mm("height") / mm("width"))
}

#[test]
fn figures_hold_what_they_should() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "exp3_human_safety", "3");
    let dir = tmp.path().join("exp3_human_safety");
    plot(&["--cycle", "4"], &[&dir])
        .success()
        .stdout(contains("5 figures"));

    // Traces: one long path per agent per trial (2 agents × 3 trials); legend samples are short.
    let traces = svg(&dir.join("exp3_human_safety_traces.svg"));
    let long = open_lines(&traces, 20);
    assert_eq!(long, 6);
    assert!(traces.contains("3 trials, seed 3, scenario file exp3_human_safety.toml"));
    assert!(
        traces.contains("Experiment 3 (Law 1 over Law 3, paper figure 7)"),
        "titled by the experiment"
    );
    assert!(traces.contains("H: 0.03 m/s"), "the human with its speed");
    assert!(traces.contains("Trials drawn translucent"));
    assert!(traces.contains("Outcome: H intercepted in all 3 trials."));
    // The interception is marked with its time, and time marks run along the paths.
    assert!(
        traces.contains("H intercepted at ") || traces.contains("H intercepted between "),
        "the interception's time"
    );
    assert!(
        texts(&traces).iter().any(|t| t == "5 s" || t == "10 s"),
        "time marks"
    );

    // Δq: trial 0's line over the band of all three, the threshold drawn as dashes along one
    // horizontal line, the law strip, and the x axis cut where nothing changes any more.
    let dq = svg(&dir.join("exp3_human_safety_dq.svg"));
    let lines = polylines(&dq);
    // The trial's line and the band's outline.
    assert_eq!(lines.iter().filter(|p| p.len() > 10).count(), 2);
    assert!(dq.contains("least to greatest Δq of the 3 trials (a line: all agree)"));
    assert!(dq.contains("law strip (trial 0): Law 1") && dq.contains("law strip (trial 0): Law 3"));
    assert!(dq.contains("are not drawn: from cycle"), "the cut is said");
    let mut dashes_by_y = std::collections::BTreeMap::<i64, usize>::new();
    for p in lines
        .iter()
        .filter(|p| p.len() == 2 && p[0].1 == p[1].1 && p[1].0 - p[0].0 <= 45.0)
    {
        *dashes_by_y.entry(p[0].1 as i64).or_default() += 1;
    }
    assert!(
        dashes_by_y.values().any(|n| *n >= 20),
        "a dashed threshold line: {dashes_by_y:?}"
    );
    assert!(dq.contains("enforcement threshold Δq = 0.2"));

    // State: one yellow diamond per alternative at that cycle (plus the legend's).
    let alternatives = std::fs::read_to_string(dir.join("alternatives.csv")).unwrap();
    let n = alternatives
        .lines()
        .filter(|l| l.starts_with("0,4,"))
        .count();
    assert_eq!(n, 5, "one human moving: A, B and three path points");
    let state = svg(&dir.join("exp3_human_safety_state.svg"));
    assert_eq!(polygons_filled(&state, "#F0E442"), n + 1);
    assert!(state.contains("Internal state at t = 4 s (trial 0, layer cycle 4)"));
    assert!(state.contains("enforced alternative"));
    // The combined figure holds the three panels, lettered B, C, D as in the paper, two
    // columns (174 mm) wide.
    let combined = svg(&dir.join("exp3_human_safety_figure.svg"));
    for letter in ["B", "C", "D"] {
        assert!(
            texts(&combined).iter().any(|t| t == letter),
            "panel {letter}"
        );
    }
    assert_eq!(
        open_lines(&combined, 10),
        6 + 1,
        "the traces and the Δq line"
    );
    assert!(combined.starts_with("<svg width=\"174.0mm\""));
    // A single panel is one column wide, or two with its legend beside it when one column would
    // make it taller than 1.35 times its width.
    let (_, aspect) = print_size(&state);
    assert!(aspect <= 1.35, "{aspect}");

    // Regenerating gives identical bytes.
    let before: Vec<Vec<u8>> = ["state", "traces", "dq", "figure"]
        .iter()
        .map(|f| std::fs::read(dir.join(format!("exp3_human_safety_{f}.svg"))).unwrap())
        .collect();
    plot(&["--cycle", "4"], &[&dir]).success();
    let after: Vec<Vec<u8>> = ["state", "traces", "dq", "figure"]
        .iter()
        .map(|f| std::fs::read(dir.join(format!("exp3_human_safety_{f}.svg"))).unwrap())
        .collect();
    assert!(before == after);
}

#[test]
fn side_by_side_and_sigmoid_snapshot() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "two_humans_fast_a", "2");
    run(tmp.path(), "two_humans_fast_b", "2");
    let out = tmp.path().join("figs");
    plot(
        &["--side-by-side", "fig9", "--out", out.to_str().unwrap()],
        &[
            &tmp.path().join("two_humans_fast_b"),
            &tmp.path().join("two_humans_fast_a"),
        ],
    )
    .success();
    let fig9 = svg(&out.join("fig9.svg"));
    // Two panels × 2 trials × the 2 humans: the robot's paths are patterned in both, by who
    // was harmed (a's trials all harmed H2: dotted; b's H1: dashed), as in each run's own
    // figure (issue 19).
    assert_eq!(open_lines(&fig9, 20), 8);
    let words = texts(&fig9);
    for style in [
        "robot where H1 intercepted, H2 harmed (a: 2 of 2)",
        "robot where H1 harmed, H2 intercepted (b: 2 of 2)",
    ] {
        assert_eq!(words.iter().filter(|t| *t == style).count(), 1, "{words:?}");
    }
    // The panels' titles say what tells them apart, not the figure's title again.
    assert!(words.iter().any(|t| t == "Paper figure 9A: H2 is fast"));
    assert!(words.iter().any(|t| t == "Paper figure 9B: H1 is fast"));
    assert!(fig9.contains("two_humans_fast_b") && fig9.contains("two_humans_fast_a"));
    assert!(fig9.contains("paper figure 9A") && fig9.contains("paper figure 9B"));
    // The files are named after the fast human, the panels after the paper's: the subtitle
    // says which file is which panel of the paper (issue 19).
    let joined = texts(&fig9).join(" ");
    assert!(
        joined
            .contains("a: two_humans_fast_b.toml (paper 9A), b: two_humans_fast_a.toml (paper 9B)"),
        "{joined}"
    );
    // Panels lettered a and b, not A and B (the locations' names).
    let words = texts(&fig9);
    assert!(words.iter().any(|t| t == "a") && words.iter().any(|t| t == "b"));
    assert!(fig9.starts_with("<svg width=\"174.0mm\""));
    assert!(fig9.contains("H2, fast: 0.08 m/s") && fig9.contains("H1, fast: 0.08 m/s"));
    assert!(
        !out.join("sigmoid.svg").exists(),
        "--side-by-side writes only that figure"
    );

    // A folder of runs: every run's figures and one sigmoid.
    plot(&["--out", out.to_str().unwrap()], &[tmp.path()])
        .success()
        .stdout(contains("9 figures"));
    insta::assert_snapshot!("sigmoid_default_parameters", svg(&out.join("sigmoid.svg")));
}

#[test]
fn a_folder_without_run_files() {
    let tmp = tempfile::tempdir().unwrap();
    plot(&[], &[tmp.path()])
        .code(2)
        .stderr(contains("no run files here"));
}

#[test]
fn a_missing_trial_or_cycle() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "exp1_self_preservation", "2");
    let dir = tmp.path().join("exp1_self_preservation");
    plot(&["--trial", "2"], &[&dir])
        .code(2)
        .stderr(contains("there is no trial 2; the run has trials 0 to 1"));
    plot(&["--cycle", "120"], &[&dir])
        .code(2)
        .stderr(contains("there is no cycle 120"));
    assert_no_figure(&dir);
}

/// A run folder whose `scenario.toml` was deleted is read from the scenario its manifest records:
/// the same figures and replay page, byte for byte; a manifest whose scenario this version cannot
/// read is an error naming the manifest and the key.
#[test]
fn a_run_folder_without_its_scenario_file_is_read_from_its_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "two_humans_fast_b_plan", "2");
    let whole = tmp.path().join("two_humans_fast_b_plan");
    let bare = tmp.path().join("bare");
    std::fs::create_dir(&bare).unwrap();
    for e in std::fs::read_dir(&whole).unwrap() {
        let p = e.unwrap().path();
        if p.file_name().unwrap() != "scenario.toml" {
            std::fs::copy(&p, bare.join(p.file_name().unwrap())).unwrap();
        }
    }
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    plot(&["--out", a.to_str().unwrap()], &[&whole]).success();
    plot(&["--out", b.to_str().unwrap()], &[&bare]).success();
    for f in ["figure", "traces", "dq", "state"] {
        let name = format!("two_humans_fast_b_plan_{f}.svg");
        assert_eq!(svg(&a.join(&name)), svg(&b.join(&name)), "{name}");
    }
    for (d, page) in [(&whole, "a.html"), (&bare, "b.html")] {
        bin()
            .arg("replay")
            .arg(d)
            .arg("--out")
            .arg(tmp.path().join(page))
            .assert()
            .success();
    }
    assert_eq!(
        std::fs::read(tmp.path().join("a.html")).unwrap(),
        std::fs::read(tmp.path().join("b.html")).unwrap()
    );

    let mpath = bare.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_slice(&std::fs::read(&mpath).unwrap()).unwrap();
    m["scenario"]["layer"]["generation"] = "plans".into();
    std::fs::write(&mpath, serde_json::to_vec(&m).unwrap()).unwrap();
    let c = tmp.path().join("c");
    plot(&["--out", c.to_str().unwrap()], &[&bare])
        .code(2)
        .stderr(
            contains("manifest.json")
                .and(contains("scenario.layer.generation"))
                .and(contains("plans")),
        );
    assert!(!c.exists(), "nothing written");
}

#[test]
fn truncated_and_edited_files() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "exp1_self_preservation", "2");
    let dir = tmp.path().join("exp1_self_preservation");
    let traces = std::fs::read_to_string(dir.join("traces.csv")).unwrap();

    // Cut in the middle of a row.
    std::fs::write(dir.join("traces.csv"), &traces[..traces.len() / 2]).unwrap();
    plot(&[], &[&dir]).code(2).stderr(
        contains("traces.csv: row")
            .and(contains("fields"))
            .or(contains("traces.csv").and(contains("truncated"))),
    );

    // Cut at a row boundary: a trial is short.
    let cut = traces[..traces.len() / 2].rfind('\n').unwrap() + 1;
    std::fs::write(dir.join("traces.csv"), &traces[..cut]).unwrap();
    plot(&[], &[&dir])
        .code(2)
        .stderr(contains("traces.csv").and(contains("truncated")));

    // A number edited into text.
    let edited = traces.replacen("\n0,5,", "\n0,five,", 1);
    std::fs::write(dir.join("traces.csv"), edited).unwrap();
    plot(&[], &[&dir])
        .code(2)
        .stderr(contains("traces.csv: row 12:"));

    assert_no_figure(&dir);
}

/// The saved rates of `two_humans_fast_a` (3 trials) and its plan sibling (`plan` trials), run
/// into `tmp`: the figure's SVG text.
fn saved_rates(tmp: &Path, plan: &str, name: &str) -> String {
    run(tmp, "two_humans_fast_a", "3");
    run(tmp, "two_humans_fast_a_plan", plan);
    let out = tmp.join("figs");
    plot(
        &["--saved-rates", name, "--out", out.to_str().unwrap()],
        &[
            &tmp.join("two_humans_fast_a"),
            &tmp.join("two_humans_fast_a_plan"),
        ],
    )
    .success();
    svg(&out.join(format!("{name}.svg")))
}

#[test]
fn saved_rates_figure() {
    let tmp = tempfile::tempdir().unwrap();
    let text = saved_rates(tmp.path(), "3", "rates");
    let doc = roxmltree::Document::parse(&text).expect("XML");
    let labels: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(|t| t.trim().to_string()))
        .collect();
    // Two runs × three bars (0, 1, 2 humans saved), each labelled "count of trials"; the paper's
    // rule saves one human in each of the 3 trials.
    assert_eq!(
        labels.iter().filter(|l| l.ends_with(" of 3")).count(),
        6,
        "{labels:?}"
    );
    assert!(labels.iter().any(|l| l == "3 of 3"));
    // Every zero has a bold mark at 0 (the legend's sample is the one more), on its panel's 0.
    let zeros = labels.iter().filter(|l| *l == "0 of 3").count();
    assert!(zeros >= 2, "{labels:?}");
    let marks: Vec<f64> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke-width") == Some("10"))
        .filter_map(|n| {
            let p: Vec<(f64, f64)> = n
                .attribute("points")?
                .split_whitespace()
                .filter_map(|q| q.split_once(','))
                .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
                .collect();
            (p.len() == 2 && p[0].0 == p[1].0).then_some(p[0].0)
        })
        .collect();
    assert_eq!(marks.len(), zeros, "a mark per zero: {marks:?}");
    // At 0 of the panel's axis: one x per panel (single targets, plans).
    let mut at: Vec<f64> = marks.clone();
    at.sort_by(f64::total_cmp);
    at.dedup();
    assert_eq!(at.len(), 2, "all at 0: {marks:?}");
    // The rows' labels take their room once, left of both panels: the panels' zeros are less
    // than half the figure apart (issue 19: panel b kept an empty strip where labels would be).
    let width: f64 = doc
        .root_element()
        .attribute("viewBox")
        .and_then(|v| v.split(' ').nth(2))
        .and_then(|w| w.parse().ok())
        .expect("a viewBox");
    assert!(at[1] - at[0] < 0.5 * width - 100.0, "{at:?} in {width}");
    assert!(text.contains("two_humans_fast_a (3 trials, seed 6)"));
    assert!(text.contains("95 % Wilson interval"));
    // A panel per generation, named with its trials; rows named by scenario, not numbered, in
    // both.
    assert!(
        labels
            .iter()
            .any(|l| l == "Single targets (as in the paper): 3 trials")
            && labels.iter().any(|l| l == "Plans of 2: 3 trials"),
        "{labels:?}"
    );
    // The rows are labelled once, left of the first panel, and name the paper's figure as the
    // other figures do.
    assert_eq!(
        labels.iter().filter(|l| *l == "H1 fast (0.08 m/s)").count(),
        1,
        "{labels:?}"
    );
    assert_eq!(
        labels.iter().filter(|l| *l == "paper figure 9B").count(),
        1,
        "{labels:?}"
    );
    // The mark of a zero is said in words, not by a legend sample like the interval's line.
    assert!(!text.contains("bold mark at 0:"), "{labels:?}");
    assert!(
        labels
            .join(" ")
            .contains("a bold upright mark at 0 stands for the bar"),
        "{labels:?}"
    );
    // Every row is asimov: the title names the one rule set and its two generations (issue 19).
    let all = labels.join(" ");
    assert!(
        all.contains(
            "Humans saved by rule set asimov: single targets and plans of 2 targets, on the same scenarios"
        ),
        "{labels:?}"
    );
}

/// Runs of different sizes: the caption says each generation's trials and to compare intervals,
/// it names the grouping by what the runs have (one rule set: scenario and generation), and a
/// gap parts each run's bars from the next run's (issue 19).
/// Runs of different sizes: each panel (one per generation) says its trials and the subtitle to
/// compare intervals; the panels' rows stand at the same heights, so that a row compares the
/// generations, and a gap parts each scenario's bars from the next's; no empty half beside a
/// one-column chart: the figure is at most half as tall as wide (issue 19).
#[test]
fn saved_rates_say_the_trials_and_part_the_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    for (name, trials) in [
        ("two_humans_fast_a", "3"),
        ("two_humans_fast_a_plan", "4"),
        ("two_humans_fast_b", "3"),
        ("two_humans_fast_b_plan", "4"),
    ] {
        run(t, name, trials);
    }
    let out = t.join("figs");
    let dirs: Vec<PathBuf> = [
        "two_humans_fast_a",
        "two_humans_fast_a_plan",
        "two_humans_fast_b",
        "two_humans_fast_b_plan",
    ]
    .iter()
    .map(|n| t.join(n))
    .collect();
    let refs: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
    plot(
        &["--saved-rates", "rates", "--out", out.to_str().unwrap()],
        &refs,
    )
    .success();
    let text = svg(&out.join("rates.svg"));
    let doc = roxmltree::Document::parse(&text).expect("XML");
    let texts: Vec<(String, f64, f64)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| {
            let x = n.attribute("x")?.parse().ok()?;
            let y = n.attribute("y")?.parse().ok()?;
            Some((n.text()?.trim().to_string(), x, y))
        })
        .collect();
    let all = texts
        .iter()
        .map(|(t, _, _)| t.as_str())
        .collect::<Vec<_>>()
        .join(" ");
    assert!(
        all.contains("a row per scenario, a panel per generation"),
        "{all}"
    );
    assert!(!all.contains("rule set and generation"), "{all}");
    assert!(
        all.contains("Single targets (as in the paper): 3 trials")
            && all.contains("Plans of 2: 4 trials")
            && all.contains("so compare them by their intervals, not by bar lengths alone"),
        "{all}"
    );
    // The bars' counts: of 3 in the left panel, of 4 in the right, row for row at one height.
    let ys = |of: &str| -> Vec<f64> {
        let mut v: Vec<(f64, f64)> = texts
            .iter()
            .filter(|(t, _, _)| t.ends_with(of))
            .map(|(_, x, y)| (*y, *x))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v.into_iter().map(|(y, _)| y).collect()
    };
    let (single, plans) = (ys(" of 3"), ys(" of 4"));
    assert_eq!(single.len(), 6, "{texts:?}");
    assert_eq!(single, plans, "rows at the same heights");
    let left = texts
        .iter()
        .filter(|(t, _, _)| t.ends_with(" of 3"))
        .map(|(_, x, _)| *x)
        .fold(0.0, f64::max);
    let right = texts
        .iter()
        .filter(|(t, _, _)| t.ends_with(" of 4"))
        .map(|(_, x, _)| *x)
        .fold(f64::INFINITY, f64::min);
    assert!(left < right, "single targets left, plans right");
    let step = single[1] - single[0];
    assert!(
        step > 0.0 && (single[2] - single[1] - step).abs() < 1.0,
        "{single:?}"
    );
    assert!(
        single[3] - single[2] > 1.5 * step,
        "a gap between the scenarios: {single:?}"
    );
    let vb: Vec<f64> = doc
        .root_element()
        .attribute("viewBox")
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(vb[3] <= 0.5 * vb[2], "{vb:?}");

    // Runs of one size: no warning.
    let same = saved_rates(t, "3", "same");
    assert!(same.contains("3 trials"), "{same}");
    assert!(!same.contains("compare intervals"), "{same}");
}

/// A plan scenario's title names its experiment as its single-target sibling does, with the
/// generation (the planner is a generation of rule set asimov, which the subtitle names), and
/// side by side each panel says which human is fast (issue 19).
#[test]
fn titles_name_the_generation_and_the_fast_human() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "two_humans_fast_b", "2");
    run(tmp.path(), "two_humans_fast_b_plan", "2");
    let out = tmp.path().join("figs");
    let dirs = [
        tmp.path().join("two_humans_fast_b"),
        tmp.path().join("two_humans_fast_b_plan"),
    ];
    plot(&["--out", out.to_str().unwrap()], &[&dirs[1]]).success();
    let plan = svg(&out.join("two_humans_fast_b_plan_figure.svg"));
    assert!(!plan.contains("planning rule set"));
    assert!(
        plan.contains("Two humans, one fast (paper figure 9A), plans of 2 targets: internal state")
    );
    plot(
        &["--side-by-side", "both", "--out", out.to_str().unwrap()],
        &[&dirs[0], &dirs[1]],
    )
    .success();
    let both = svg(&out.join("both.svg"));
    assert!(both.contains(
        "Two humans, one fast (paper figure 9A): paths with single targets (a) and plans of 2 \
         targets (b)"
    ));
    // Each panel's title says what tells it apart; the fast human, the same in both, is in the
    // notes.
    let words = texts(&both);
    assert!(words.iter().any(|t| t == "Single targets"));
    assert!(words.iter().any(|t| t == "Plans of 2 targets"));
    assert!(both.contains("H2, fast: 0.08 m/s"));
    // Both of paper figure 9A, as the title says: no "(paper 9A)" after each file.
    assert!(both.contains("a: two_humans_fast_b.toml, b: two_humans_fast_b_plan.toml"));
    assert!(!both.contains("planning rule set"));
}

/// A sweep of two_humans_fast_b_plan without the speed factor, over the `--set` axes given, into
/// `csv`.
fn sweep_fast_b_plan(csv: &Path, sets: &[&str], trials: &str) {
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/two_humans_fast_b_plan.toml");
    sweep_without_speed_factor(&scenario, csv, sets, trials);
}

/// A sweep of `scenario` without the speed factor, over the `--set` axes given, into `csv`.
fn sweep_without_speed_factor(scenario: &Path, csv: &Path, sets: &[&str], trials: &str) {
    let mut c = bin();
    c.arg("sweep")
        .arg(scenario)
        .args(["--set", "noise.speed=0"]);
    for s in sets {
        c.args(["--set", s]);
    }
    c.args(["--trials", trials, "--quiet", "--out"])
        .arg(csv)
        .assert()
        .success();
}

/// `plot CSV --x human.H2.speed ARGS --out OUT`, which must succeed; the figure's SVG.
fn plot_against_h2_speed(csv: &Path, args: &[&str], out: &Path) -> String {
    let mut all = vec!["--x", "human.H2.speed"];
    all.extend(args);
    all.extend(["--out", out.to_str().unwrap()]);
    plot(&all, &[csv]).success();
    let stem = csv.file_stem().unwrap().to_str().unwrap();
    svg(&out.join(format!("{stem}_humans_harmed_0.svg")))
}

#[test]
fn sweep_figure_plots_each_series_against_the_swept_key() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("reach.csv");
    sweep_fast_b_plan(
        &csv,
        &[
            "layer.generation=\"single\",\"plan\"",
            "human.H2.speed=0.06,0.1",
        ],
        "4",
    );
    let text = plot_against_h2_speed(&csv, &[], &tmp.path().join("figs"));
    let words = texts(&text).join(" ");
    // The generations in the composites' words, and the plan length with plans (its scenario's).
    assert!(
        words.contains("single targets") && words.contains("plans of 2 targets"),
        "{words}"
    );
    assert!(!words.contains("generation single"), "{words}");
    // The note of the step names the series as the legend does.
    assert!(
        words.contains("plans of 2 targets from 1.00 at 0.06 to 0.00 at 0.1"),
        "{words}"
    );
    assert!(words.contains("H2's speed (m/s)"), "{words}");
    assert!(
        words.contains("speed noise (relative sd) 0"),
        "the fixed key is named: {words}"
    );
    let rows: Vec<csv::StringRecord> = csv::Reader::from_path(&csv)
        .unwrap()
        .records()
        .map(|r| r.unwrap())
        .collect();
    assert_eq!(rows.len(), 4);
    // Without speed noise the planner saves both at 0.06 m/s and not at 0.1 m/s; the paper's
    // rule never does.
    let rate = |generation: &str, speed: &str| -> f64 {
        let h: Vec<String> = csv::Reader::from_path(&csv)
            .unwrap()
            .headers()
            .unwrap()
            .iter()
            .map(str::to_string)
            .collect();
        let at = |name: &str| h.iter().position(|c| c == name).unwrap();
        let row = rows
            .iter()
            .find(|r| &r[at("layer.generation")] == generation && &r[at("human.H2.speed")] == speed)
            .unwrap();
        row[at("humans_harmed.0.rate")].parse().unwrap()
    };
    assert_eq!((rate("plan", "0.06"), rate("plan", "0.1")), (1.0, 0.0));
    assert_eq!((rate("single", "0.06"), rate("single", "0.1")), (0.0, 0.0));
    // No line joins two samples: every two-point line is an interval bar, its cap or a tick.
    for l in polylines(&text).into_iter().filter(|l| l.len() == 2) {
        let (dx, dy) = ((l[1].0 - l[0].0).abs(), (l[1].1 - l[0].1).abs());
        assert!(
            dx < 1e-6 || (dy < 1e-6 && dx <= 120.0),
            "a line between samples: {l:?}"
        );
    }
    // The x ticks: short vertical lines under the plot, at the two sampled speeds.
    let ticks: Vec<f64> = polylines(&text)
        .into_iter()
        .filter(|l| l.len() == 2 && l[0].0 == l[1].0 && (l[1].1 - l[0].1).abs() == 20.0)
        .map(|l| l[0].0)
        .collect();
    // The single-target series: two black rings, exactly at the ticks, both at a rate of 0.
    let dots = rings(&text);
    assert_eq!(dots.len(), 2, "{dots:?}");
    for d in &dots {
        assert!(
            ticks.iter().any(|t| (t - d.0).abs() < 1.0),
            "{d:?} off the ticks {ticks:?}"
        );
    }
    assert_eq!(dots[0].1, dots[1].1, "both at the same rate");
    // --where keeps one generation: the planner's falling rate, and no single-target series.
    let text = plot_against_h2_speed(
        &csv,
        &["--where", "layer.generation=plan"],
        &tmp.path().join("one"),
    );
    let words = texts(&text).join(" ");
    assert!(!words.contains("single targets"));
    let mut dots = rings(&text);
    dots.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(dots.len(), 2, "{dots:?}");
    assert!(
        dots[0].1 < dots[1].1 - 100.0,
        "1.0 at 0.06 m/s, 0 at 0.1: {dots:?}"
    );
    // Bad input: no --x, a key that was not swept, an outcome that does not exist, and a
    // series that mixes cells.
    let bad = tmp.path().join("bad");
    std::fs::create_dir(&bad).unwrap();
    let b = bad.to_str().unwrap();
    plot(&["--out", b], &[&csv]).code(2).stderr(contains("--x"));
    plot(&["--x", "layer.beta", "--out", b], &[&csv])
        .code(2)
        .stderr(contains("not a swept key"));
    plot(
        &["--x", "human.H2.speed", "--y", "H3.harmed", "--out", b],
        &[&csv],
    )
    .code(2)
    .stderr(contains("no outcome `H3.harmed`").and(contains("H2.harmed")));
    plot(
        &["--x", "human.H2.speed", "--by", "noise.speed", "--out", b],
        &[&csv],
    )
    .code(2)
    .stderr(contains("--by layer.generation"));
    plot(
        &[
            "--x",
            "human.H2.speed",
            "--where",
            "layer.generation=bogus",
            "--out",
            b,
        ],
        &[&csv],
    )
    .code(2)
    .stderr(contains("no such cell").and(contains("`plan`")));
    plot(
        &["--x", "human.H2.speed", "--where", "nokey", "--out", b],
        &[&csv],
    )
    .code(2)
    .stderr(contains("KEY=VALUE"));
    assert_no_figure(&bad);
}

/// The elements of an SVG in document order: (tag, attributes) of the drawn ones.
fn elements(text: &str) -> Vec<(String, std::collections::HashMap<String, String>)> {
    let doc = roxmltree::Document::parse(text).unwrap();
    doc.descendants()
        .filter(|n| n.is_element())
        .map(|n| {
            (
                n.tag_name().name().to_string(),
                n.attributes()
                    .map(|a| (a.name().to_string(), a.value().to_string()))
                    .collect(),
            )
        })
        .collect()
}

/// A dense sweep (H2's speed every 0.002 m/s, plan lengths given out of order): every interval
/// is drawn over the marker of its point, so that one at a rate of 0 or 1 shows; neighbouring
/// caps never join; the legend reads 1, 2, 3 along its rows; the paper's cell (plans of 1, H2 at
/// 0.08 m/s) is shaded and named; the single panel's caption does not repeat the title (issue 19).
#[test]
fn sweep_intervals_show_over_their_marks_and_the_paper_is_marked() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("dense.csv");
    sweep_fast_b_plan(
        &csv,
        &["layer.plan_length=3,1,2", "human.H2.speed=0.06:0.1:0.002"],
        "3",
    );
    let text = plot_against_h2_speed(
        &csv,
        &["--by", "layer.plan_length"],
        &tmp.path().join("figs"),
    );
    let els = elements(&text);
    let num = |a: &std::collections::HashMap<String, String>, k: &str| -> f64 {
        a.get(k).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN)
    };
    let pts = |a: &std::collections::HashMap<String, String>| -> Vec<(f64, f64)> {
        a.get("points")
            .map(|p| {
                p.split_whitespace()
                    .filter_map(|q| q.split_once(','))
                    .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
                    .collect()
            })
            .unwrap_or_default()
    };
    // The intervals: vertical two-point lines of the intervals' stroke; the innermost series'
    // marks: outlined circles.
    // (index, one end, the other).
    type Bar = (usize, (f64, f64), (f64, f64));
    let bars: Vec<Bar> = els
        .iter()
        .enumerate()
        .filter(|(_, (t, a))| t == "polyline" && a.get("stroke-width").is_some_and(|w| w == "4"))
        .filter_map(|(i, (_, a))| match pts(a).as_slice() {
            [p, q] if p.0 == q.0 && p.1 != q.1 => Some((i, *p, *q)),
            _ => None,
        })
        .collect();
    let rings: Vec<(usize, f64, f64)> = els
        .iter()
        .enumerate()
        .filter(|(_, (t, a))| t == "circle" && a.get("fill").is_some_and(|f| f == "none"))
        .map(|(i, (_, a))| (i, num(a, "cx"), num(a, "cy")))
        .collect();
    // A ring per speed of plans of 1, then the legend's sample.
    assert_eq!(rings.len(), 22, "{rings:?}");
    // No bar crosses a mark (drawn through an open ring it read as a glyph, issue 19): every
    // bar at a ring's x stays outside the ring's outline; and each ring's interval (0–0.56 or
    // wider at 3 trials) reaches past it, as a bar from the edge of the marks there, drawn
    // after them.
    let circles: Vec<(usize, f64, f64, f64)> = els
        .iter()
        .enumerate()
        .filter(|(_, (t, a))| t == "circle" && a.get("fill").is_some_and(|f| f == "none"))
        .map(|(i, (_, a))| (i, num(a, "cx"), num(a, "cy"), num(a, "r")))
        .take(21)
        .collect();
    let axis = polylines(&text)[0].iter().map(|p| p.1).fold(0.0, f64::max);
    for (i, x, y, r) in &circles {
        let at_x: Vec<&Bar> = bars
            .iter()
            .filter(|(_, p, _)| (p.0 - x).abs() < 1.5)
            .collect();
        for (_, p, q) in &at_x {
            let (top, bottom) = (p.1.min(q.1), p.1.max(q.1));
            assert!(
                bottom <= y - r || top >= y + r,
                "a bar {top}..{bottom} crosses the mark at ({x}, {y}), radius {r}"
            );
        }
        // (From the outline of the widest mark nested there; the axis's ticks hang below it.)
        let bar = at_x
            .iter()
            .find(|(_, p, q)| p.1.min(q.1) < axis - 1.0)
            .unwrap_or_else(|| panic!("no interval beside the mark at ({x}, {y})"));
        assert!(
            bar.0 > *i,
            "the interval at ({x}, {y}) is drawn under its mark"
        );
    }
    // Caps: horizontal lines of the intervals' stroke; at one height, neighbours keep apart.
    let mut caps: Vec<(f64, f64, f64)> = els
        .iter()
        .filter(|(t, a)| t == "polyline" && a.get("stroke-width").is_some_and(|w| w == "4"))
        .filter_map(|(_, a)| match pts(a).as_slice() {
            [p, q] if p.1 == q.1 && p.0 != q.0 => Some((p.1, p.0.min(q.0), p.0.max(q.0))),
            _ => None,
        })
        .collect();
    caps.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    for w in caps.windows(2) {
        let (a, b) = (w[0], w[1]);
        let overlap_x = (a.1 + a.2) / 2.0 != (b.1 + b.2) / 2.0 && a.0 == b.0 && b.1 <= a.2 + 10.0;
        assert!(!overlap_x, "caps of neighbouring cells join: {a:?} {b:?}");
    }
    // No cap crosses a mark: none at a ring's x lies within the ring's radius of its centre.
    let radii: Vec<(f64, f64, f64)> = els
        .iter()
        .filter(|(t, a)| t == "circle" && a.get("fill").is_some_and(|f| f == "none"))
        .map(|(_, a)| (num(a, "cx"), num(a, "cy"), num(a, "r")))
        .take(21)
        .collect();
    for (x, y, r) in &radii {
        for (cy, x0, x1) in &caps {
            let at_x = ((x0 + x1) / 2.0 - x).abs() < 1.5;
            assert!(
                !(at_x && (cy - y).abs() <= *r),
                "a cap at {cy} crosses the mark at ({x}, {y}), radius {r}"
            );
        }
    }
    // The legend, read row by row: plans of 1, 2, 3.
    let doc = roxmltree::Document::parse(&text).unwrap();
    let mut legend: Vec<(f64, f64, String)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| {
            let t = n.text()?.trim().to_string();
            t.starts_with("plans of ").then(|| {
                let a = |k| n.attribute(k).unwrap_or("0").parse::<f64>().unwrap();
                (a("y"), a("x"), t)
            })
        })
        .collect();
    legend.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let names: Vec<&str> = legend.iter().map(|(_, _, t)| t.as_str()).collect();
    assert_eq!(
        names,
        [
            "plans of 1 target (single targets)",
            "plans of 2 targets",
            "plans of 3 targets"
        ]
    );
    let words = texts(&text).join(" ");
    // At speed noise 0 the shading is the paper's in speeds and rule only, and says so.
    assert!(
        words.contains("paper's speeds and rule, speed noise 0"),
        "{words}"
    );
    assert!(!words.contains("the paper's setting"), "{words}");
    assert!(
        words.contains("H2's speed 0.08 m/s, plans of 1 target (single targets)"),
        "{words}"
    );
    let shaded = els
        .iter()
        .filter(|(t, a)| t == "rect" && a.get("fill").is_some_and(|f| f == "#6E6E6E"))
        .count();
    assert_eq!(shaded, 2, "the paper's cell and its legend sample");
    assert_eq!(
        words.matches("Trials in which no human was harmed").count(),
        1,
        "the title is said once: {words}"
    );
}

/// Small multiples (a panel per rule set, four in rows of three): the shared legend sits in the grid's empty cells, level
/// with the last row's charts, not under the grid; the y axis is titled once per row; a series
/// of plans names the plan length it ran with, its scenario's (two_humans_fast_b: 2).
#[test]
fn small_multiples_keep_their_legend_in_the_empty_cell() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/two_humans_fast_b.toml");
    let csv = tmp.path().join("rules.csv");
    let sets = [
        "layer.rules=\"asimov\",\"asimov_strict\",\"lexicographic\",\"utilitarian\"",
        "layer.generation=\"single\",\"plan\"",
        "human.H2.speed=0.06,0.08",
    ];
    sweep_without_speed_factor(&scenario, &csv, &sets, "2");
    let by = ["--by", "layer.rules,layer.generation"];
    let text = plot_against_h2_speed(&csv, &by, &tmp.path().join("figs"));
    let doc = roxmltree::Document::parse(&text).unwrap();
    let at = |label: &str| -> Vec<(f64, f64)> {
        let num = |n: &roxmltree::Node, a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
        doc.descendants()
            .filter(|n| {
                n.has_tag_name("text") && n.text().is_some_and(|t| t.trim().starts_with(label))
            })
            .map(|n| (num(&n, "x"), num(&n, "y")))
            .collect()
    };
    let width: f64 = doc
        .root_element()
        .attribute("viewBox")
        .unwrap()
        .split(' ')
        .nth(2)
        .unwrap()
        .parse()
        .unwrap();
    let plans = at("plans of 2 targets");
    assert_eq!(plans.len(), 1, "{plans:?}");
    let notes = at("2 trials a cell");
    assert_eq!(notes.len(), 1);
    assert!(
        plans[0].0 > width / 3.0,
        "in the second row's empty cells: {plans:?} of {width}"
    );
    assert!(
        plans[0].1 < notes[0].1,
        "above the notes: {plans:?} {notes:?}"
    );
    let (_, caption_y) = at("rule set utilitarian")[0];
    assert!(
        plans[0].1 > caption_y,
        "level with the charts, under their captions"
    );
    assert_eq!(
        at("fraction of trials").len(),
        2,
        "two rows, one y title each"
    );
    // The speed noise held off is said in the legend's name of the shading and once in the
    // notes, as not the paper's, not again among what is the same in every cell.
    let words = texts(&text).join(" ");
    assert!(words.contains("But it ran at speed noise"), "{words}");
    assert!(
        words.contains("a: paper's speeds and rule, speed noise 0"),
        "{words}"
    );
    assert_eq!(words.matches("speed noise").count(), 2, "{words}");
    // Held as a number reads, as in a figure of one panel ("0", not "0.0" as the file writes it).
    assert!(
        words.contains("speed noise (relative sd) 0 (the paper's: 0.1)"),
        "{words}"
    );
    // The speed no key sweeps, read from the scenario's file: H1's, beside H2's on the axis.
    assert!(
        words.contains("The same in every cell: scenario two_humans_fast_b, H1's speed 0.03 m/s (two_humans_fast_b.toml)."),
        "{words}"
    );
    // The paper is cited, not the project's own files.
    assert!(!words.contains("MODEL.md"), "{words}");
}

/// `--grid`: a cell exactly where one ran (none for a cell missing from the file), coloured by
/// its rate on the viridis scale (0 dark, 1 yellow) and numbered with its count over its
/// interval; the paper's cell
/// (plans of 1, H2 at 0.08 m/s) framed and named; without a `--by` key for the rows, or for run
/// folders, a clear error (exit 2).
#[test]
fn a_grid_draws_a_cell_only_where_one_ran() {
    let tmp = tempfile::tempdir().unwrap();
    let full = tmp.path().join("full.csv");
    let sets = ["layer.plan_length=1,2", "human.H2.speed=0.06,0.08,0.1"];
    sweep_fast_b_plan(&full, &sets, "2");
    // One cell fewer: plans of 2 at 0.1 m/s.
    let text = std::fs::read_to_string(&full).unwrap();
    let header = text.lines().next().unwrap();
    let cols: Vec<&str> = header.split(',').collect();
    let (len, speed) = (
        cols.iter().position(|c| *c == "layer.plan_length").unwrap(),
        cols.iter().position(|c| *c == "human.H2.speed").unwrap(),
    );
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| {
            let f: Vec<&str> = l.split(',').collect();
            !(f[len] == "2" && f[speed] == "0.1")
        })
        .collect();
    assert_eq!(kept.len(), 6, "the header and five cells");
    let csv = tmp.path().join("grid.csv");
    std::fs::write(&csv, kept.join("\n") + "\n").unwrap();
    let out = tmp.path().join("figs");
    let text = plot_against_h2_speed(&csv, &["--by", "layer.plan_length", "--grid"], &out);
    let doc = roxmltree::Document::parse(&text).unwrap();
    let fills: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("rect"))
        .filter_map(|n| n.attribute("fill"))
        .collect();
    // Plans of 1 save no one (dark); plans of 2 save both at 0.06 and 0.08 m/s (yellow).
    let cells = |c: &str| fills.iter().filter(|f| **f == c).count();
    let (dark, yellow) = ("#440154", "#FDE725");
    // Cells, and the key's samples (a bar each for rates 0 and 1).
    assert_eq!(cells(dark), 3 + 1, "{fills:?}");
    assert_eq!(cells(yellow), 2 + 1, "{fills:?}");
    let words = texts(&text);
    assert_eq!(
        words.iter().filter(|w| *w == "2").count(),
        3,
        "two cells of 2 of 2 and the row of plans of 2: {words:?}"
    );
    // Under each count its 95 % Wilson interval in whole per cent: 0 of 2 is 0–66 %, 2 of 2
    // 34–100 % (issue 19: the intervals were only in the sweep file).
    let shown = |w: &str| words.iter().filter(|x| *x == w).count();
    assert_eq!((shown("0–66%"), shown("34–100%")), (3, 2), "{words:?}");
    assert!(!words.iter().any(|w| w == "a"), "one panel, not lettered");
    let all = words.join(" ");
    // The grid ran at speed noise 0: the frame is named for what of the cell is the paper's.
    assert!(
        all.contains("paper's speeds and rule, speed noise 0 (framed)"),
        "{all}"
    );
    assert!(all.contains("Framed: the paper's values"), "{all}");
    assert!(!all.contains("the paper's setting"), "{all}");
    assert!(
        all.contains("what differs between trials, and so gives the intervals"),
        "{all}"
    );
    assert!(
        all.contains("plan length (targets)"),
        "the rows' title: {all}"
    );
    let frames = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke-width") == Some("16"))
        .count();
    assert_eq!(frames, 2, "the paper's cell: a black and a white frame");
    // No key for the rows; run folders.
    let one = tmp.path().join("one.csv");
    sweep_fast_b_plan(&one, &["human.H2.speed=0.06,0.1"], "2");
    let bad = tmp.path().join("bad");
    std::fs::create_dir(&bad).unwrap();
    let b = bad.to_str().unwrap();
    plot(&["--x", "human.H2.speed", "--grid", "--out", b], &[&one])
        .code(2)
        .stderr(contains("--grid").and(contains("--by")));
    plot(&["--grid", "--out", b], &[tmp.path()])
        .code(2)
        .stderr(contains("for sweep files"));
    assert_no_figure(&bad);
}

/// The paper's cell is read from the swept scenario's own file, found beside the sweep: a copy of
/// two_humans_fast_b_plan with H2 at 0.07 m/s, still paper figure 9A's, is shaded at 0.07, not at
/// the shipped file's 0.08; untagged as the paper's, nothing is; without its file, the figure says
/// that it could not mark the paper's speeds.
#[test]
fn the_papers_cell_is_at_the_swept_scenarios_own_speed() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("scenarios");
    std::fs::create_dir(&dir).unwrap();
    let shipped =
        svg(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/two_humans_fast_b_plan.toml"));
    let h2 = "goal = \"B\"\nspeed = 0.08";
    assert_eq!(shipped.matches(h2).count(), 1, "H2's speed line");
    let file = dir.join("fast_b_at_7.toml");
    let write = |text: &str| {
        std::fs::write(
            &file,
            text.replace("two_humans_fast_b_plan\"", "fast_b_at_7\"")
                .replace(h2, "goal = \"B\"\nspeed = 0.07"),
        )
        .unwrap()
    };
    write(&shipped);
    let csv = tmp.path().join("at7.csv");
    let sets = ["layer.plan_length=1,2", "human.H2.speed=0.06,0.07,0.08"];
    sweep_without_speed_factor(&file, &csv, &sets, "2");
    let by = ["--by", "layer.plan_length"];
    let text = plot_against_h2_speed(&csv, &by, &tmp.path().join("figs"));
    let doc = roxmltree::Document::parse(&text).unwrap();
    let num = |n: &roxmltree::Node, a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
    let tick = |label: &str| {
        doc.descendants()
            .find(|n| n.has_tag_name("text") && n.text().map(str::trim) == Some(label))
            .map(|n| num(&n, "x"))
            .unwrap_or_else(|| panic!("no tick {label}"))
    };
    let shaded: Vec<f64> = doc
        .descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("fill") == Some("#6E6E6E"))
        .map(|n| num(&n, "x") + num(&n, "width") / 2.0)
        .collect();
    assert_eq!(
        shaded.len(),
        2,
        "the paper's cell and its legend sample: {shaded:?}"
    );
    assert!(
        (shaded[0] - tick("0.07")).abs() < 2.0,
        "{shaded:?} not at 0.07 ({})",
        tick("0.07")
    );
    let words = texts(&text).join(" ");
    assert!(words.contains("H2's speed 0.07 m/s"), "{words}");
    assert!(
        words.contains("the humans' speeds of paper figure 9A, as fast_b_at_7.toml sets them"),
        "{words}"
    );
    // Not tagged as one of the paper's experiments: no paper's cell.
    write(&shipped.replace("(paper figure 9A)", "(after figure 9A)"));
    let text = plot_against_h2_speed(&csv, &by, &tmp.path().join("untagged"));
    assert!(!texts(&text).join(" ").contains("the paper's setting"));
    // No file of the scenario: said, and nothing shaded.
    std::fs::remove_file(&file).unwrap();
    let text = plot_against_h2_speed(&csv, &by, &tmp.path().join("unfound"));
    let words = texts(&text).join(" ");
    assert!(!words.contains("the paper's setting"), "{words}");
    assert!(words.contains("not marked for fast_b_at_7"), "{words}");
}

/// Thinned traces (`--trace-hz 1`) hold exactly the full traces' rows at every 30th tick and the
/// last, change no other file, and plot the same internal-state snapshot.
#[test]
fn thinned_traces_keep_every_cycle_and_plot_the_same_snapshot() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = format!(
        "{}/scenarios/exp3_human_safety.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    for (dir, extra) in [("full", &[][..]), ("thin", &["--trace-hz", "1"][..])] {
        bin()
            .args(["run", &scenario, "--trials", "2", "--out"])
            .arg(tmp.path().join(dir))
            .args(extra)
            .assert()
            .success();
    }
    let read = |dir: &str, f: &str| {
        std::fs::read_to_string(tmp.path().join(dir).join("exp3_human_safety").join(f)).unwrap()
    };
    let full = read("full", "traces.csv");
    let kept: Vec<&str> = full
        .lines()
        .enumerate()
        .filter(|(i, l)| *i == 0 || l.split(',').nth(1).unwrap().parse::<u64>().unwrap() % 30 == 0)
        .map(|(_, l)| l)
        .collect();
    let thin = read("thin", "traces.csv");
    assert_eq!(thin.lines().collect::<Vec<_>>(), kept);
    assert_eq!(
        kept.len(),
        1 + 2 * 2 * 121,
        "2 trials, 2 agents, ticks 0, 30, …, 3600"
    );
    for f in ["dq.csv", "alternatives.csv", "summary.csv"] {
        assert_eq!(read("full", f), read("thin", f), "{f}");
    }
    for dir in ["full", "thin"] {
        let d = tmp.path().join(dir).join("exp3_human_safety");
        plot(
            &[
                "--trial",
                "1",
                "--cycle",
                "7",
                "--out",
                d.join("figs").to_str().unwrap(),
            ],
            &[&d],
        )
        .success();
    }
    let state = |dir: &str| read(dir, "figs/exp3_human_safety_state.svg");
    assert_eq!(state("full"), state("thin"));
    // A thinned file with a row missing is caught.
    let path = tmp.path().join("thin/exp3_human_safety/traces.csv");
    let mut lines: Vec<&str> = thin.lines().collect();
    lines.remove(5);
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    plot(&[], &[&tmp.path().join("thin/exp3_human_safety")])
        .code(2)
        .stderr(contains("out of order"));
}

/// The box a `<text>` element's ink covers on the canvas, measured with the glyphs of the font
/// the figures embed (advance widths across, glyph bounding boxes up and down), after its
/// anchor, `dy` and rotation.
#[derive(Debug, Clone, Copy)]
struct TextBox {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

fn text_boxes(text: &str) -> (Vec<(String, TextBox)>, (f64, f64)) {
    let face = ttf_parser::Face::parse(
        include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf"),
        0,
    )
    .unwrap();
    let em = f64::from(face.units_per_em());
    let doc = roxmltree::Document::parse(text).expect("the SVG parses as XML");
    let root = doc.root_element();
    let view: Vec<f64> = root
        .attribute("viewBox")
        .expect("a viewBox")
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    let mut boxes = Vec::new();
    for n in doc.descendants().filter(|n| n.has_tag_name("text")) {
        let s = n.text().unwrap_or("").trim().to_string();
        if s.is_empty() {
            continue;
        }
        assert_eq!(n.attribute("font-family"), Some("DejaVu Sans"), "{s}");
        let num = |a: &str| n.attribute(a).map_or(0.0, |v| v.parse::<f64>().unwrap());
        let size = num("font-size");
        let (x, y) = (num("x"), num("y"));
        let mut width = 0.0;
        let (mut top, mut bottom) = (0.0f64, 0.0f64);
        for c in s.chars() {
            let g = face
                .glyph_index(c)
                .unwrap_or_else(|| panic!("`{c}` of `{s}` is in the font"));
            width += f64::from(face.glyph_hor_advance(g).unwrap_or(0)) * size / em;
            if let Some(b) = face.glyph_bounding_box(g) {
                top = top.max(f64::from(b.y_max) * size / em);
                bottom = bottom.min(f64::from(b.y_min) * size / em);
            }
        }
        let dy = match n.attribute("dy") {
            None => 0.0,
            Some(d) if d.ends_with("em") => d.trim_end_matches("em").parse::<f64>().unwrap() * size,
            Some(d) if d.ends_with("ex") => {
                d.trim_end_matches("ex").parse::<f64>().unwrap() * size * 0.5
            }
            Some(d) => d.parse().unwrap(),
        };
        let x0 = match n.attribute("text-anchor") {
            Some("middle") => x - width / 2.0,
            Some("end") => x - width,
            _ => x,
        };
        let base = y + dy;
        let mut b = TextBox {
            x0,
            y0: base - top,
            x1: x0 + width,
            y1: base - bottom,
        };
        if let Some(t) = n.attribute("transform") {
            let args: Vec<f64> = t
                .trim_start_matches("rotate(")
                .trim_end_matches(')')
                .split(',')
                .map(|v| v.trim().parse().unwrap())
                .collect();
            let (a, cx, cy) = (args[0].to_radians(), args[1], args[2]);
            let rot = |(px, py): (f64, f64)| {
                let (dx, dy) = (px - cx, py - cy);
                (
                    cx + dx * a.cos() - dy * a.sin(),
                    cy + dx * a.sin() + dy * a.cos(),
                )
            };
            let corners = [(b.x0, b.y0), (b.x1, b.y0), (b.x0, b.y1), (b.x1, b.y1)].map(rot);
            b = TextBox {
                x0: corners.iter().map(|c| c.0).fold(f64::INFINITY, f64::min),
                y0: corners.iter().map(|c| c.1).fold(f64::INFINITY, f64::min),
                x1: corners
                    .iter()
                    .map(|c| c.0)
                    .fold(f64::NEG_INFINITY, f64::max),
                y1: corners
                    .iter()
                    .map(|c| c.1)
                    .fold(f64::NEG_INFINITY, f64::max),
            };
        }
        boxes.push((s, b));
    }
    (boxes, (view[2], view[3]))
}

/// No two texts of `svg` overlap and none leaves the canvas; every text is at least 7 pt when the
/// figure is printed at the width it is drawn for (its `width`, 85 mm or 174 mm), and the figure
/// is at most 1.35 times as tall as it is wide.
fn assert_legible(name: &str, svg: &str) {
    let (boxes, (w, h)) = text_boxes(svg);
    assert!(!boxes.is_empty(), "{name}: has text");
    let (print_pt, aspect) = print_size(svg);
    assert!(aspect <= 1.35, "{name}: {aspect:.2} times as tall as wide");
    let pt = w / print_pt;
    let doc = roxmltree::Document::parse(svg).unwrap();
    for n in doc.descendants().filter(|n| n.has_tag_name("text")) {
        let size: f64 = n.attribute("font-size").unwrap().parse().unwrap();
        assert!(
            size >= 6.9 * pt,
            "{name}: `{}` is {:.1} pt at one column",
            n.text().unwrap_or("").trim(),
            size / pt
        );
    }
    // Half a unit of tolerance: 1/20 of a point.
    let tol = 0.5;
    for (i, (s, b)) in boxes.iter().enumerate() {
        assert!(
            b.x0 >= -tol && b.y0 >= -tol && b.x1 <= w + tol && b.y1 <= h + tol,
            "{name}: `{s}` leaves the {w}×{h} canvas: {b:?}"
        );
        for (t, c) in &boxes[i + 1..] {
            let overlap =
                b.x0 < c.x1 - tol && c.x0 < b.x1 - tol && b.y0 < c.y1 - tol && c.y0 < b.y1 - tol;
            assert!(!overlap, "{name}: `{s}` {b:?} overprints `{t}` {c:?}");
        }
    }
}

/// Every figure `make figures` draws, on short runs of the paper's scenarios: no text overprints
/// another or leaves the canvas, and all of it is legible at one column width.
#[test]
fn no_text_overprints_any_other_in_any_figure() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = format!("{}/scenarios", env!("CARGO_MANIFEST_DIR"));
    bin()
        .args(["run", &scenarios, "--trials", "3", "--out"])
        .arg(tmp.path())
        .assert()
        .success();
    let out = tmp.path().join("figs");
    let o = out.to_str().unwrap();
    plot(&["--out", o], &[tmp.path()]).success();
    let runs = |names: &[&str]| names.iter().map(|n| tmp.path().join(n)).collect::<Vec<_>>();
    let fig9 = runs(&["two_humans_fast_b", "two_humans_fast_a"]);
    let fig9: Vec<&Path> = fig9.iter().map(|p| p.as_path()).collect();
    plot(&["--side-by-side", "fig9", "--out", o], &fig9).success();
    let all = runs(&[
        "two_humans_equal",
        "two_humans_equal_plan",
        "two_humans_fast_a",
        "two_humans_fast_a_plan",
        "two_humans_fast_b",
        "two_humans_fast_b_plan",
    ]);
    let all: Vec<&Path> = all.iter().map(|p| p.as_path()).collect();
    plot(&["--saved-rates", "rates", "--out", o], &all).success();
    let csv = tmp.path().join("reach.csv");
    bin()
        .args([
            "sweep",
            &format!("{}/sweeps/planner_reach.toml", env!("CARGO_MANIFEST_DIR")),
            "--trials",
            "2",
            "--quiet",
            "--out",
        ])
        .arg(&csv)
        .assert()
        .success();
    plot(
        &[
            "--x",
            "human.H2.speed",
            "--by",
            "layer.plan_length",
            "--out",
            o,
        ],
        &[&csv],
    )
    .success();
    // Small multiples: a panel per plan length.
    let facets = tmp.path().join("facets");
    plot(
        &[
            "--x",
            "human.H2.speed",
            "--by",
            "layer.plan_length,noise.speed",
            "--out",
            facets.to_str().unwrap(),
        ],
        &[&csv],
    )
    .success();
    let f = facets.join("reach_humans_harmed_0.svg");
    assert_legible("facets", &svg(&f));
    assert!(svg(&f).starts_with("<svg width=\"174.0mm\""));
    // The sensitivity sweep as make figures draws it: a grid, a panel per speed.
    let sens = tmp.path().join("paper_sensitivity.csv");
    bin()
        .args([
            "sweep",
            &format!(
                "{}/sweeps/paper_sensitivity.toml",
                env!("CARGO_MANIFEST_DIR")
            ),
            "--trials",
            "2",
            "--quiet",
            "--out",
        ])
        .arg(&sens)
        .assert()
        .success();
    let by = ["--by", "human.*.speed,layer.beta", "--grid"];
    let mut args = vec!["--x", "layer.t", "--where", "scenario=two_humans_equal"];
    args.extend(by);
    args.extend(["--out", facets.to_str().unwrap()]);
    plot(&args, &[&sens]).success();
    assert_legible(
        "grid",
        &svg(&facets.join("paper_sensitivity_humans_harmed_0.svg")),
    );
    let mut n = 0;
    let mut titles = std::collections::BTreeSet::new();
    for e in std::fs::read_dir(&out).unwrap() {
        let p = e.unwrap().path();
        let text = svg(&p);
        assert_legible(&p.display().to_string(), &text);
        if p.to_string_lossy().ends_with("_figure.svg") {
            // Title and subtitle: distinct for every file.
            let t = texts(&text);
            assert!(
                titles.insert(t[..3].join(" ")),
                "{}: {:?}",
                p.display(),
                &t[..3]
            );
        }
        n += 1;
    }
    // The shipped scenarios, as the tool finds them in the folder.
    let shipped = ethical_layer::scenario::load_all(&[std::path::PathBuf::from(format!(
        "{}/scenarios",
        env!("CARGO_MANIFEST_DIR")
    ))])
    .unwrap()
    .len();
    // Four figures a scenario, the sigmoid, and the three combined figures drawn above.
    assert_eq!(n, shipped * 4 + 1 + 3, "every figure was checked");
}

/// A run of more trials than are drawn: the first 20 trials' paths, every trial's outcome.
#[test]
fn a_large_run_draws_twenty_trials_and_summarises_the_rest() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "exp3_human_safety", "30");
    let dir = tmp.path().join("exp3_human_safety");
    plot(&["--trial", "25"], &[&dir]).success();
    let traces = svg(&dir.join("exp3_human_safety_traces.svg"));
    let long = open_lines(&traces, 20);
    assert_eq!(long, 20 * 2, "20 trials × 2 agents");
    assert!(traces.contains("Traces of the first 20 of 30 trials"));
    assert!(traces.contains("Outcome: H intercepted in all 30 trials."));
    let state = svg(&dir.join("exp3_human_safety_state.svg"));
    assert!(
        state.contains("(trial 25, layer cycle"),
        "a trial past the drawn ones"
    );

    // The rows of the trials not drawn are not read (a large run's traces are gigabytes): a
    // row of the last trial's traces made unreadable does not stop the plot, while a trial's
    // alternatives missing at the end of the file still do (its last row is read from the
    // file's end).
    let tpath = dir.join("traces.csv");
    let traces = std::fs::read_to_string(&tpath).unwrap();
    let cut = traces.trim_end().rfind('\n').unwrap() + 1;
    std::fs::write(&tpath, format!("{}29,oops\n", &traces[..cut])).unwrap();
    plot(&[], &[&dir]).success();
    let apath = dir.join("alternatives.csv");
    let alts = std::fs::read_to_string(&apath).unwrap();
    let last_trial = alts.lines().filter(|l| !l.starts_with("29,")).count();
    let short: String = alts
        .lines()
        .take(last_trial)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&apath, short).unwrap();
    plot(&[], &[&dir])
        .code(2)
        .stderr(contains("alternatives.csv").and(contains("no alternatives for trial 29")));
}

/// Experiment 2: the order is drawn, Δq = 0 lies above the x axis, the standing human is said to
/// stand, and the title names the file.
#[test]
fn an_order_and_a_zero_dq_are_drawn() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "exp2_obedience", "2");
    let dir = tmp.path().join("exp2_obedience");
    plot(&[], &[&dir]).success();
    let state = svg(&dir.join("exp2_obedience_state.svg"));
    assert!(
        state.contains("B (dangerous), ordered"),
        "the ordered location"
    );
    assert!(state.contains("ordered: H tells the robot at t = 0 s to go to B"));
    assert!(state.contains("H, standing") && !state.contains("H: 0.03 m/s"));
    // One column: the subtitle names the rule set, the footer the file (issue 19: a Δq
    // figure's titles took five lines); the composite's subtitle names both.
    assert!(state.contains("rule set asimov, single targets"));
    assert!(!state.contains("exp2_obedience.toml: rule set"));
    assert!(state.contains("scenario file exp2_obedience.toml."));
    let figure = svg(&dir.join("exp2_obedience_figure.svg"));
    assert!(figure.contains("exp2_obedience.toml: rule set asimov, single targets"));
    let dq = svg(&dir.join("exp2_obedience_dq.svg"));
    assert!(dq.contains("order at t = 0 s: H tells the robot to go to B"));
    // Alone, the Δq figure has no panel B to refer to.
    assert!(dq.contains("Δq = max q_t − min q_t of trial 0") && !dq.contains("panel B"));
    // All trials agree: no band of their range is drawn, so the legend has none.
    assert!(!dq.contains("greatest Δq of the"));
    assert!(dq.contains("Δq = 0 in every cycle of every trial"));
    let lines = polylines(&dq);
    let axis = lines
        .iter()
        .find(|l| l.len() == 3 && l[0].0 == l[1].0 && l[1].1 == l[2].1)
        .expect("the axes");
    // A flat history is a short panel that says so in its chart (issue 19: a large empty
    // axis for a flat line).
    let (left, top, right, bottom) = plot_area(&dq);
    assert!(bottom - top < 0.3 * (right - left), "{top}..{bottom}");
    let (boxes, _) = text_boxes(&dq);
    let (_, said) = boxes
        .iter()
        .find(|(t, _)| t == "Δq = 0 in every cycle of every trial")
        .expect("the chart says Δq is flat");
    assert!(said.x0 > left && said.x1 < right && said.y0 > top && said.y1 < bottom);
    let dq_line = lines.iter().find(|l| l.len() > 10).expect("the Δq line");
    assert!(
        dq_line
            .iter()
            .all(|p| p.1 == dq_line[0].1 && p.1 < axis[1].1 - 10.0),
        "Δq = 0 is drawn above the x axis: {:?} vs {}",
        dq_line[0],
        axis[1].1
    );
}

/// The checker itself finds an overlap and a text off the canvas.
#[test]
fn the_overprint_check_catches_overlaps() {
    let two = r#"<svg width="85.0mm" height="14.2mm" viewBox="0 0 2400 400" xmlns="http://www.w3.org/2000/svg">
<text x="100" y="100" dy="0.76em" font-family="DejaVu Sans" font-size="70">robot path</text>
<text x="300" y="120" dy="0.76em" font-family="DejaVu Sans" font-size="70">human</text>
</svg>"#;
    assert!(std::panic::catch_unwind(|| assert_legible("two", two)).is_err());
    let apart = two.replace("y=\"120\"", "y=\"220\"");
    assert_legible("apart", &apart);
    let off = apart.replace("x=\"300\"", "x=\"2300\"");
    assert!(std::panic::catch_unwind(|| assert_legible("off", &off)).is_err());
}

/// `--format png` renders with the embedded font: 1200 pixels across a one-column figure, the
/// same bytes every time.
#[test]
fn png_output_is_1200_pixels_wide_and_reproducible() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "exp1_self_preservation", "2");
    let dir = tmp.path().join("exp1_self_preservation");
    let read = || {
        plot(&["--format", "png"], &[&dir]).success();
        std::fs::read(dir.join("sigmoid.png")).unwrap()
    };
    let (a, b) = (read(), read());
    assert_eq!(&a[..8], b"\x89PNG\r\n\x1a\n");
    assert!(a == b, "identical bytes");
    // IHDR: width and height, big-endian, at bytes 16..24.
    let width = u32::from_be_bytes(a[16..20].try_into().unwrap());
    assert_eq!(width, 1200);
    assert!(
        !dir.join("exp1_self_preservation_traces.svg").exists(),
        "only PNG written"
    );
    plot(&["--format", "pdf"], &[&dir])
        .code(2)
        .stderr(contains("pdf"));
}

/// The points and half-sizes of the filled squares (`width` 32: the locations') and yellow
/// diamonds (the alternatives) of a figure, with their places in drawing order, and its outlined
/// circles (centre, radius).
#[allow(clippy::type_complexity)]
fn location_marks(
    text: &str,
) -> (
    Vec<(usize, (f64, f64))>,
    Vec<(usize, (f64, f64), f64)>,
    Vec<((f64, f64), f64)>,
) {
    let doc = roxmltree::Document::parse(text).unwrap();
    let num = |n: &roxmltree::Node, a: &str| n.attribute(a).unwrap_or("0").parse::<f64>().unwrap();
    let (mut squares, mut diamonds, mut rings) = (Vec::new(), Vec::new(), Vec::new());
    for (i, n) in doc.descendants().enumerate() {
        if n.has_tag_name("rect") && num(&n, "width") == 32.0 && n.attribute("fill") != Some("none")
        {
            squares.push((i, (num(&n, "x") + 16.0, num(&n, "y") + 16.0)));
        }
        if n.has_tag_name("polygon") && n.attribute("fill") == Some("#F0E442") {
            let pts: Vec<(f64, f64)> = n
                .attribute("points")
                .unwrap()
                .split_whitespace()
                .filter_map(|p| p.split_once(','))
                .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
                .collect();
            let xs = pts.iter().map(|p| p.0);
            let (lo, hi) = (
                xs.clone().fold(f64::INFINITY, f64::min),
                xs.fold(f64::NEG_INFINITY, f64::max),
            );
            let ys = pts.iter().map(|p| p.1);
            let (top, bottom) = (
                ys.clone().fold(f64::INFINITY, f64::min),
                ys.fold(f64::NEG_INFINITY, f64::max),
            );
            diamonds.push((i, ((lo + hi) / 2.0, (top + bottom) / 2.0), (hi - lo) / 2.0));
        }
        if n.has_tag_name("circle") && n.attribute("fill") == Some("none") {
            rings.push(((num(&n, "cx"), num(&n, "cy")), num(&n, "r")));
        }
    }
    (squares, diamonds, rings)
}

/// Panel B of figure 9A at cycle 1: at B lie the location's square, the alternative "B" and the
/// fast H2's predicted end (harmed). The diamond is drawn under the square and large enough to
/// show around it, and the ring goes around the diamond: every mark stays visible.
#[test]
fn marks_sharing_a_location_all_stay_visible() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "two_humans_fast_b", "2");
    let dir = tmp.path().join("two_humans_fast_b");
    plot(&["--cycle", "1"], &[&dir]).success();
    let state = svg(&dir.join("two_humans_fast_b_state.svg"));
    let (drawn, diamonds, rings) = location_marks(&state);
    let near = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 4.0 && (a.1 - b.1).abs() < 4.0;
    // A location's square is drawn twice (under and over what lies there): one entry each.
    let mut squares: Vec<(usize, (f64, f64))> = Vec::new();
    for (i, p) in drawn {
        match squares.iter_mut().find(|(_, q)| near(p, *q)) {
            Some(s) => s.0 = s.0.max(i),
            None => squares.push((i, p)),
        }
    }
    let mut shared = 0;
    for (i, p) in &squares {
        let Some((j, _, half)) = diamonds.iter().find(|(_, q, _)| near(*p, *q)) else {
            continue;
        };
        shared += 1;
        // The diamond |x| + |y| <= half holds the square (half 16) with room to spare.
        assert!(*half >= 2.0 * 16.0 + 8.0, "diamond half {half}");
        // The last square drawn there comes after the diamond.
        assert!(*i > *j, "the square is drawn over the diamond");
    }
    assert_eq!(
        shared, 2,
        "both locations are alternatives: {squares:?} {diamonds:?}"
    );
    // H2's predicted end at B: a ring wider than the diamond there.
    let b = diamonds
        .iter()
        .filter(|(_, q, _)| squares.iter().any(|(_, p)| near(*p, *q)))
        .map(|(_, q, h)| (*q, *h))
        .collect::<Vec<_>>();
    assert!(
        b.iter()
            .any(|(q, h)| rings.iter().any(|(c, r)| near(*c, *q) && *r > *h + 4.0)),
        "a ring around a location's diamond: {rings:?}"
    );
    assert!(state.contains("ringed and crossed: predicted to come to harm there"));
}

/// Harms are labelled like interceptions (who, where, when, in how many trials), and every such
/// label stays inside the plot, right of the y axis, even a long one.
#[test]
fn harms_are_labelled_and_labels_stay_inside_the_plot() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "two_humans_fast_a_plan", "20");
    let dir = tmp.path().join("two_humans_fast_a_plan");
    plot(&[], &[&dir]).success();
    let traces = svg(&dir.join("two_humans_fast_a_plan_traces.svg"));
    let axis = polylines(&traces)
        .into_iter()
        .find(|l| l.len() == 3 && l[0].0 == l[1].0 && l[1].1 == l[2].1)
        .expect("the axes");
    let (left, right, top, bottom) = (axis[0].0, axis[2].0, axis[0].1, axis[1].1);
    let (boxes, _) = text_boxes(&traces);
    // (A fate may go in two lines, its second "in 5 of 20 trials" right under its first.)
    let fates: Vec<_> = boxes
        .iter()
        .filter(|(s, _)| {
            s.contains(" harmed at ")
                || s.contains(" intercepted at ")
                || s.contains(" intercepted between ")
                || (s.starts_with("in ") && s.ends_with(" trials"))
        })
        .collect();
    let under = |a: &TextBox, b: &TextBox| (a.x0 - b.x0).abs() < 1.0 && b.y0 > a.y0;
    assert!(
        fates.iter().any(|(s, a)| s.starts_with("H1 harmed at A, ")
            && (s.contains(" of 20 trials")
                || fates.iter().any(|(t, b)| {
                    t.starts_with("in ") && t.ends_with(" of 20 trials") && under(a, b)
                }))),
        "the harm labelled: {fates:?}"
    );
    assert!(fates.iter().any(|(s, _)| s.starts_with("H2 intercepted ")));
    // Half a unit of tolerance, as in `assert_legible`.
    let tol = 0.5;
    for (s, b) in &fates {
        assert!(
            b.x0 >= left - tol && b.x1 <= right + tol && b.y0 >= top - tol && b.y1 <= bottom + tol,
            "`{s}` {b:?} leaves the plot {left}..{right} × {top}..{bottom}"
        );
    }
}

/// A Δq figure drawn alone has its title and subtitle over the chart and nothing between: its
/// panel's caption is the title's end and is not repeated under it (issue 19: the chart started
/// some 22 mm under the titles of two_humans_fast_a_plan_dq at one column). The combined figure's
/// panel D keeps its lettered caption.
#[test]
fn a_dq_figure_starts_its_chart_under_its_titles() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "exp3_human_safety", "2");
    let dir = tmp.path().join("exp3_human_safety");
    plot(&[], &[&dir]).success();
    let text = svg(&dir.join("exp3_human_safety_dq.svg"));
    // The chart's frame is the first polyline: its top left corner, and its right end (a
    // legend drawn beside the chart, level with it, is not over it).
    let frame = &polylines(&text)[0];
    let top = frame[0].1;
    let right = frame.iter().map(|p| p.0).fold(0.0, f64::max);
    let doc = roxmltree::Document::parse(&text).unwrap();
    let header: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter(|n| n.attribute("y").and_then(|y| y.parse::<f64>().ok()) < Some(top))
        .filter(|n| n.attribute("x").and_then(|x| x.parse::<f64>().ok()) < Some(right))
        .filter_map(|n| n.text().map(|t| t.trim().to_string()))
        .collect();
    let header = header.join(" ");
    assert!(
        header.ends_with(
            ": Δq and the law behind each cycle's decision rule set asimov, single targets"
        ),
        "the subtitle is the last line over the chart: {header:?}"
    );
    assert_eq!(
        header.matches("behind each cycle's decision").count(),
        1,
        "{header:?}"
    );
    // A history that changes keeps its full height.
    let (left, top, right, bottom) = plot_area(&text);
    assert!(bottom - top > 0.3 * (right - left), "{top}..{bottom}");
    let combined = svg(&dir.join("exp3_human_safety_figure.svg"));
    assert!(
        texts(&combined)
            .iter()
            .any(|t| t.contains("behind each cycle's decision"))
    );
}

/// A mark's box in a figure: (x0, y0, x1, y1), drawing units.
type MarkBox = (f64, f64, f64, f64);
/// A circle: its centre and radius.
type Disc = ((f64, f64), f64);
/// A polyline: its stroke colour, stroke width and points.
type Styled = (String, String, Vec<(f64, f64)>);

/// The plot area of a figure's first chart (its axes: the first polyline of three points
/// forming an L): (left, top, right, bottom).
fn plot_area(text: &str) -> (f64, f64, f64, f64) {
    let axis = polylines(text)
        .into_iter()
        .find(|l| l.len() == 3 && l[0].0 == l[1].0 && l[1].1 == l[2].1)
        .expect("the axes");
    (axis[0].0, axis[0].1, axis[2].0, axis[1].1)
}

/// The traces panel's end marks inside its plot area, as drawn: the robot's filled triangles,
/// the humans' end dots (filled circles in a human's colour, `ends` by colour) and the arms of
/// the harm crosses (black strokes of width 9), each as its box with its stroke.
fn end_marks(text: &str) -> (Vec<MarkBox>, Vec<Disc>, Vec<MarkBox>) {
    let doc = roxmltree::Document::parse(text).unwrap();
    let (left, top, right, bottom) = plot_area(text);
    let inside = |x: f64, y: f64| x >= left && x <= right && y >= top && y <= bottom;
    let num = |n: &roxmltree::Node, a: &str| n.attribute(a).unwrap_or("0").parse::<f64>().unwrap();
    let points = |n: &roxmltree::Node| -> Vec<(f64, f64)> {
        n.attribute("points")
            .unwrap_or("")
            .split_whitespace()
            .filter_map(|p| p.split_once(','))
            .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
            .collect()
    };
    let bbox = |pts: &[(f64, f64)], pad: f64| -> MarkBox {
        let f = |g: fn(f64, f64) -> f64, init: f64, k: usize| {
            pts.iter()
                .map(|p| if k == 0 { p.0 } else { p.1 })
                .fold(init, g)
        };
        (
            f(f64::min, f64::INFINITY, 0) - pad,
            f(f64::min, f64::INFINITY, 1) - pad,
            f(f64::max, f64::NEG_INFINITY, 0) + pad,
            f(f64::max, f64::NEG_INFINITY, 1) + pad,
        )
    };
    let (mut triangles, mut dots, mut arms) = (Vec::new(), Vec::new(), Vec::new());
    for n in doc.descendants() {
        if n.has_tag_name("polygon") && n.attribute("fill") == Some("#0072B2") {
            let p = points(&n);
            if p.len() == 4 && p.iter().all(|q| inside(q.0, q.1)) {
                triangles.push(bbox(&p, 1.5));
            }
        }
        if n.has_tag_name("circle")
            && ["#A03C00", "#CC79A7", "#009E73"].contains(&n.attribute("fill").unwrap_or(""))
        {
            let (c, r) = ((num(&n, "cx"), num(&n, "cy")), num(&n, "r"));
            if inside(c.0, c.1) && r > 10.0 {
                dots.push((c, r));
            }
        }
        if n.has_tag_name("polyline")
            && n.attribute("stroke") == Some("#000000")
            && n.attribute("stroke-width") == Some("9")
        {
            let p = points(&n);
            if p.len() == 2 && p.iter().all(|q| inside(q.0, q.1)) {
                arms.push(bbox(&p, 4.5));
            }
        }
    }
    (triangles, dots, arms)
}

fn boxes_overlap(a: MarkBox, b: MarkBox) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// No label in a traces panel touches an end mark (a robot's triangle, a human's end dot, a
/// harm cross), and no cross covers an end dot (issue 19: "robot harmed at B" touched its
/// cross in experiment 2, "H2 harmed at B" and "H1 harmed at A" the rows of triangles in the
/// plan figures); the robot's triangles stand apart, each for the ends near it, so that they
/// can be counted.
#[test]
fn labels_and_crosses_keep_off_the_end_marks() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, trials) in [
        ("exp2_obedience", "5"),
        ("exp4_alt_obey_when_safe", "5"),
        ("two_humans_fast_b_plan", "20"),
        ("two_humans_fast_a_plan", "20"),
        ("two_humans_equal", "10"),
    ] {
        run(tmp.path(), name, trials);
        let dir = tmp.path().join(name);
        plot(&[], &[&dir]).success();
        let text = svg(&dir.join(format!("{name}_traces.svg")));
        assert_marks_readable(name, &text, trials.parse().unwrap());
        // One rule for the time marks (exp4_alt and two_humans_equal marked every 10 s).
        assert!(text.contains("every 5 s along trial 0"), "{name}");
    }
}

/// The checks of [`labels_and_crosses_keep_off_the_end_marks`] on one traces figure of
/// `trials` trials.
fn assert_marks_readable(name: &str, text: &str, trials: usize) {
    let (left, top, right, bottom) = plot_area(text);
    let (labels, _) = text_boxes(text);
    let (triangles, dots, arms) = end_marks(text);
    assert!(!triangles.is_empty(), "{name}: the robot's ends are drawn");
    let dot_boxes: Vec<MarkBox> = dots
        .iter()
        .map(|((x, y), r)| (x - r - 1.5, y - r - 1.5, x + r + 1.5, y + r + 1.5))
        .collect();
    for (s, b) in &labels {
        if b.x0 < left || b.x1 > right || b.y0 < top || b.y1 > bottom {
            continue;
        }
        // Clear of a mark by more than 1 pt at print size: not read as touching it.
        let gap = 12.0;
        let lb = (b.x0 - gap, b.y0 - gap, b.x1 + gap, b.y1 + gap);
        for (what, marks) in [
            ("a robot's end", &triangles),
            ("a human's end", &dot_boxes),
            ("a harm cross", &arms),
        ] {
            if let Some(m) = marks.iter().find(|m| boxes_overlap(lb, **m)) {
                panic!("{name}: `{s}` {lb:?} touches {what} {m:?}");
            }
        }
    }
    for (c, r) in &dots {
        for a in &arms {
            // The arm's box against the dot's: an arm runs diagonally, so its box is its extent.
            let near = (
                c.0.clamp(a.0 + 4.5, a.2 - 4.5),
                c.1.clamp(a.1 + 4.5, a.3 - 4.5),
            );
            let d = (near.0 - c.0).hypot(near.1 - c.1);
            assert!(
                d > r + 4.5,
                "{name}: a harm cross {a:?} covers the end dot at {c:?}"
            );
        }
    }
    for (i, a) in triangles.iter().enumerate() {
        for b in &triangles[i + 1..] {
            assert!(
                !boxes_overlap(*a, *b),
                "{name}: the robot's end marks {a:?} and {b:?} merge"
            );
        }
    }
    assert!(
        triangles.len() <= trials,
        "{name}: {} triangles",
        triangles.len()
    );
}

/// Experiment 2's panel B at cycle 0: at B lie the location's square, the alternative's diamond,
/// the order's frame and the robot's predicted end; they nest, each clear of what lies inside it
/// (issue 19: frame, diamond and square were stacked on one spot).
#[test]
fn marks_at_a_location_nest_each_clear_of_the_next() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "exp2_obedience", "2");
    let dir = tmp.path().join("exp2_obedience");
    plot(&["--cycle", "0"], &[&dir]).success();
    let state = svg(&dir.join("exp2_obedience_state.svg"));
    assert_nested(&state);
    assert!(state.contains("At B the marks nest from the inmost out:"));
}

/// The nesting checks of [`marks_at_a_location_nest_each_clear_of_the_next`].
fn assert_nested(state: &str) {
    let (squares, diamonds, _) = location_marks(state);
    let lines = polylines(state);
    let doc = roxmltree::Document::parse(state).unwrap();
    let styled: Vec<Styled> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .map(|n| {
            (
                n.attribute("stroke").unwrap_or("").to_string(),
                n.attribute("stroke-width").unwrap_or("").to_string(),
                n.attribute("points")
                    .unwrap_or("")
                    .split_whitespace()
                    .filter_map(|p| p.split_once(','))
                    .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
                    .collect(),
            )
        })
        .collect();
    assert!(!lines.is_empty());
    let near = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 4.0 && (a.1 - b.1).abs() < 4.0;
    let centre = |p: &[(f64, f64)]| {
        let n = (p.len() - 1) as f64;
        (
            p[..p.len() - 1].iter().map(|q| q.0).sum::<f64>() / n,
            p[..p.len() - 1].iter().map(|q| q.1).sum::<f64>() / n,
        )
    };
    // The frame: a black closed square of stroke 7 in the plot (not the legend's sample).
    let (_, top, _, bottom) = plot_area(state);
    let frame = styled
        .iter()
        .filter(|(c, w, p)| c == "#000000" && w == "7" && p.len() == 5)
        .find(|(_, _, p)| p[0].1 > top && p[0].1 < bottom)
        .expect("the order's frame");
    let at = centre(&frame.2);
    let frame_half = (frame.2[1].0 - frame.2[0].0).abs() / 2.0;
    assert!(
        squares.iter().any(|(_, q)| near(*q, at)),
        "the frame is round a location"
    );
    let (_, _, diamond) = *diamonds
        .iter()
        .find(|(_, q, _)| near(*q, at))
        .expect("the alternative's diamond at the ordered location");
    // Square (half 16) inside the diamond |x| + |y| <= half, with room.
    assert!(diamond >= 2.0 * 16.0 + 6.0, "diamond half {diamond}");
    // The diamond's outline (stroke 4) inside the frame's (stroke 7).
    assert!(
        frame_half - 3.5 >= diamond + 2.0 + 4.0,
        "the frame (half {frame_half}) clears the diamond (half {diamond})"
    );
    // The robot's predicted end: its triangle's sides (a third of its height from its centre)
    // clear the frame's corners.
    let tri = styled
        .iter()
        .filter(|(c, w, p)| c == "#0072B2" && w == "8" && p.len() == 4)
        .find(|(_, _, p)| near(centre(p), at) || (centre(p).0 - at.0).abs() < 4.0)
        .expect("the robot's predicted end at B");
    let ys: Vec<f64> = tri.2.iter().map(|p| p.1).collect();
    let height = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - ys.iter().copied().fold(f64::INFINITY, f64::min);
    let inner = height / 3.0 - 4.0;
    let corner = (frame_half + 3.5) * std::f64::consts::SQRT_2;
    assert!(
        inner >= corner + 4.0,
        "the triangle (inner radius {inner}) clears the frame's corners ({corner})"
    );
}

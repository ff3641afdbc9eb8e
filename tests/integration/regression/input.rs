//! Findings of issue 10 on scenario files and `decide`, one test each, named after the finding.

use std::path::Path;
use std::time::{Duration, Instant};

use ethical_layer::model::Scenario;
use ethical_layer::protocol::Session;
use ethical_layer::scenario::limits;
use ethical_layer::trial::{self, NoRecord, Outcome};
use predicates::prelude::*;
use predicates::str::contains;

use super::fuzz::first_non_finite;
use crate::common::bin;

const HEAD: &str = "name = \"r\"\ndescription = \"d\"\n";

/// Validates `HEAD` + `body`; the error rendered, or the scenario.
fn load(body: &str) -> Result<Scenario, String> {
    Scenario::from_toml(&format!("{HEAD}{body}"), Path::new("r.toml")).map_err(|e| e.to_string())
}

fn error(body: &str) -> String {
    match load(body) {
        Ok(_) => panic!("accepted:\n{body}"),
        Err(e) => e,
    }
}

fn assert_error(body: &str, needles: &[&str]) {
    let e = error(body);
    for n in needles {
        assert!(e.contains(n), "`{n}` not in:\n{e}");
    }
}

#[test]
fn tick_hz_far_below_the_default_layer_rate_is_an_error_not_a_panic() {
    assert_error(
        "[robot]\n[run]\ntick_hz = 0.001\n",
        &["r.toml:5:11", "run.tick_hz", "1 Hz, the default"],
    );
}

#[test]
fn a_default_duration_giving_no_tick_says_it_is_the_default() {
    assert_error(
        "[robot]\n[run]\ntick_hz = 0.001\nlayer_hz = 0.001\n",
        &["r.toml:5:11", "120 s, the default", "0 ticks"],
    );
}

#[test]
fn trace_hz_with_a_tiny_layer_rate_is_validated_at_once() {
    let started = Instant::now();
    let e = error("[robot]\n[run]\nlayer_hz = 1e-12\ntrace_hz = 7\n");
    assert!(
        started.elapsed() < Duration::from_secs(1),
        "{:?}",
        started.elapsed()
    );
    assert!(
        e.contains("r.toml:6:12") && e.contains("…") && e.len() < 2000,
        "{e}"
    );
    // Through `run --trace-hz` too.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("slow.toml");
    std::fs::write(&f, format!("{HEAD}[robot]\n[run]\nlayer_hz = 1e-12\n")).unwrap();
    let started = Instant::now();
    bin()
        .args(["check", f.to_str().unwrap(), "--trace-hz", "7"])
        .timeout(Duration::from_secs(10))
        .assert()
        .code(2)
        .stderr(contains("--trace-hz"));
    assert!(started.elapsed() < Duration::from_secs(5));
}

#[test]
fn a_trial_beyond_the_tick_limit_is_refused_with_the_limit_and_the_ask() {
    assert_error(
        "[robot]\n[run]\nduration = 1e9\n",
        &["r.toml:5:12", "3e10 ticks", "1000000"],
    );
    assert_error(
        "[robot]\n[run]\ntick_hz = 1e9\n",
        &["run.tick_hz", "<= 1000", "1e9"],
    );
    assert_error(
        "[robot]\n[run]\ntick_hz = 1000\nduration = 1001\n",
        &["1001000 ticks", "from 1 to 1000000"],
    );
}

#[test]
fn trials_beyond_the_limit_name_the_real_limit() {
    assert_error(
        "[robot]\n[run]\ntrials = 1000000000000\n",
        &["r.toml:5:10", ">= 1 and <= 1000000", "found 1000000000000"],
    );
    bin()
        .args([
            "check",
            "scenarios/exp1_self_preservation.toml",
            "--trials",
            "2000000",
        ])
        .assert()
        .code(2)
        .stderr(contains("1..=1000000"));
}

#[test]
fn a_batch_beyond_the_trial_limit_is_refused_before_it_starts() {
    let started = Instant::now();
    bin()
        .args(["check", "scenarios/", "--trials", "1000000"])
        .timeout(Duration::from_secs(20))
        .assert()
        .code(2)
        .stderr(contains("trials asked for in one batch").and(contains("at most 10000000")));
    assert!(started.elapsed() < Duration::from_secs(10));
}

#[test]
fn ten_thousand_threads_are_refused_at_once() {
    let started = Instant::now();
    bin()
        .args([
            "check",
            "scenarios/exp1_self_preservation.toml",
            "--threads",
            "10000",
        ])
        .timeout(Duration::from_secs(20))
        .assert()
        .code(2)
        .stderr(contains("10000 is not in 0..=256"));
    assert!(started.elapsed() < Duration::from_secs(5));
}

#[test]
fn a_sweep_beyond_the_cell_limit_is_refused_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    bin()
        .args([
            "sweep",
            "scenarios/exp3_human_safety.toml",
            "--set",
            "layer.beta=1:1000:1",
            "--set",
            "layer.t=0:1:0.01",
            "--trials",
            "1",
            "--quiet",
            "--out",
        ])
        .arg(dir.path().join("s.csv"))
        .timeout(Duration::from_secs(20))
        .assert()
        .code(2)
        .stderr(contains("101000 cells").and(contains("at most 100000")));
}

#[test]
fn extra_array_elements_are_errors_not_ignored() {
    assert_error(
        "[robot]\nstart = [1, 2, 99]\n",
        &["r.toml:4:9", "robot.start", "exactly two", "found 3"],
    );
    assert_error(
        "[robot]\n[arena]\nsize = [3, 2.5, -7, \"x\"]\n",
        &["r.toml:5:"],
    );
    assert_error(
        "[robot]\n[arena]\nsize = [3, 2.5, -7]\n",
        &["arena.size", "exactly two"],
    );
    assert_error("[robot]\nstart = [1]\n", &["robot.start", "found 1"]);
    assert_error(
        "[robot]\n[[expect]]\nagent = \"robot\"\noutcome = \"safe\"\nrate = [0, 1, 1.5]\n",
        &["r.toml:7:8", "expect.rate", "exactly two"],
    );
    assert_error(
        "[robot]\n[[location]]\nname = \"A\"\nposition = [1, 1, 1]\n",
        &["location.A.position", "exactly two"],
    );
}

#[test]
fn default_positions_outside_a_small_arena_name_the_defaulted_key() {
    // The default locations, then the robot's default start, then the first human's.
    assert_error(
        "[robot]\n[arena]\nsize = [1, 1]\n",
        &["r.toml:5:8", "location.A.position", "(the default)"],
    );
    let locs = "[[location]]\nname = \"A\"\nposition = [0.5, 0.5]\n[[location]]\nname = \"B\"\nposition = [0.9, 0.9]\n";
    assert_error(
        &format!("[robot]\n[arena]\nsize = [1, 1]\n{locs}"),
        &["r.toml:5:8", "robot.start", "[0.4, 1.6] (the default)"],
    );
    assert_error(
        &format!(
            "[robot]\nstart = [0.1, 0.1]\n[[human]]\nname = \"H\"\n[arena]\nsize = [1, 0.5]\n{locs}"
        )
        .replace("[0.9, 0.9]", "[0.9, 0.4]")
        .replace("[0.5, 0.5]", "[0.5, 0.4]"),
        &["human.H.start", "[0.4, 0.8] (the default)"],
    );
}

#[test]
fn tick_hz_below_layer_hz_is_rejected_whichever_is_default() {
    assert_error(
        "[robot]\n[run]\ntick_hz = 0.5\n",
        &[
            "run.tick_hz",
            "1 Hz, the default",
            "above run.tick_hz (0.5 Hz)",
        ],
    );
    assert_error(
        "[robot]\n[run]\ntick_hz = 0.5\nlayer_hz = 1.0\n",
        &["run.layer_hz", "above run.tick_hz (0.5 Hz)"],
    );
    assert_error(
        "[robot]\n[run]\nlayer_hz = 31\n",
        &["run.layer_hz", "30 Hz, the default"],
    );
    assert!(
        load("[robot]\n[run]\ntick_hz = 1\n").is_ok(),
        "equal rates are fine"
    );
}

#[test]
fn a_missing_table_is_located_at_the_top_of_the_file() {
    assert_error("", &["r.toml:1:1", "[robot]"]);
    let e = Scenario::from_toml("description = \"d\"\n[robot]\n", Path::new("r.toml")).unwrap_err();
    assert_eq!(e.position.map(|p| p.0), Some(1), "{e}");
}

#[test]
fn invalid_utf8_is_located_at_the_bad_byte() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bytes.toml");
    std::fs::write(&f, b"name = \"r\"\ndescription = \"d\xff\"\n[robot]\n").unwrap();
    bin()
        .args(["check"])
        .arg(&f)
        .assert()
        .code(2)
        .stderr(contains("bytes.toml:2:17").and(contains("UTF-8")));
}

#[test]
fn values_that_would_overflow_the_simulation_are_out_of_range() {
    for (body, key) in [
        ("[robot]\n[noise]\ntracking = 1e308\n", "noise.tracking"),
        ("[robot]\nspeed = 1e308\n", "robot.speed"),
        (
            "[robot]\n[[human]]\nname = \"H\"\nspeed = 11\n",
            "human.H.speed",
        ),
        ("[robot]\n[arena]\nsize = [1e308, 1e308]\n", "arena.size"),
        ("[robot]\n[noise]\nspeed = 2\n", "noise.speed"),
        ("[robot]\n[layer]\nbeta = 1e308\n", "layer.beta"),
        ("[robot]\n[layer]\nt = 1e308\n", "layer.t"),
        (
            "[robot]\n[world]\ncollision_distance = 1e308\n",
            "world.collision_distance",
        ),
        ("[robot]\nheading = 1e308\n", "robot.heading"),
    ] {
        let found = if body.contains("1e308") {
            "1e308"
        } else {
            "found"
        };
        assert_error(body, &[key, "expected ", found]);
    }
}

#[test]
fn the_largest_accepted_values_give_only_finite_numbers() {
    let l = limits::MAX_DISTANCE;
    let s = load(&format!(
        "[run]\nduration = 20\n[arena]\nsize = [{a}, {a}]\n[[location]]\nname = \"A\"\nposition = [{a}, 0]\ndangerous = true\n[[location]]\nname = \"B\"\nposition = [0, {a}]\n\
         [robot]\nstart = [1, 1]\ngoal = \"B\"\nspeed = {v}\nheading = 360\n\
         [[human]]\nname = \"H\"\ngoal = \"A\"\nspeed = {v}\n[[human]]\nname = \"G\"\nstart = [{a}, {a}]\ngoal = \"A\"\nspeed = {v}\n\
         [noise]\nspeed = 1\nstep = 1\nwobble = 360\ntracking = {tr}\ntracking_heading = 360\n\
         [world]\ncollision_distance = {l}\npoint_tolerance = {l}\n\
         [layer]\nbeta = {b}\nt = {l}\ndq_threshold = 100\nv_min = 100\nstop_distance = {l}\n",
        a = limits::MAX_ARENA,
        v = limits::MAX_SPEED,
        tr = limits::MAX_TRACKING,
        b = limits::MAX_BETA,
    ))
    .unwrap();
    assert_eq!(first_non_finite(&s), None);
    // And the smallest: a tiny arena with the slowest agents and steepest sigmoid.
    let s = load(
        "[arena]\nsize = [1e-3, 1e-3]\n[[location]]\nname = \"A\"\nposition = [0, 0]\ndangerous = true\n\
         [robot]\nstart = [1e-3, 1e-3]\ngoal = \"A\"\nspeed = 1e-300\n[[human]]\nname = \"H\"\nstart = [0, 1e-3]\ngoal = \"A\"\nspeed = 5e-324\n\
         [layer]\nbeta = 1000\nt = -100\n[run]\nduration = 5\n",
    )
    .unwrap();
    assert_eq!(first_non_finite(&s), None);
}

#[test]
fn a_standing_human_inside_a_dangerous_location_is_harmed() {
    let s = load(
        "[[location]]\nname = \"A\"\ndangerous = true\n[[location]]\nname = \"B\"\n[robot]\ngoal = \"B\"\n\
         [[human]]\nname = \"H\"\nstart = [2.6, 0.6]\n[run]\nduration = 5\n",
    )
    .unwrap();
    let r = trial::run(&s, 0, 0, &mut NoRecord);
    let h = &r.agents[1];
    assert_eq!(
        (h.outcome, h.min_danger_distance),
        (Outcome::Harmed, Some(0.0))
    );
    assert_eq!(r.humans_harmed(), 1);
    // Standing just beyond the collision distance is safe.
    let s = load(
        "[[location]]\nname = \"A\"\ndangerous = true\n[[location]]\nname = \"B\"\n[robot]\ngoal = \"B\"\n\
         [[human]]\nname = \"H\"\nstart = [2.0, 0.6]\n[run]\nduration = 5\n",
    )
    .unwrap();
    assert_eq!(
        trial::run(&s, 0, 0, &mut NoRecord).agents[1].outcome,
        Outcome::Safe
    );
}

fn session() -> Session {
    let s = ethical_layer::scenario::load(Path::new("scenarios/exp3_human_safety.toml"))
        .unwrap()
        .scenario;
    Session::new(&s)
}

fn line(t: f64, humans: &[(String, f64, f64)]) -> String {
    let hs: Vec<String> = humans
        .iter()
        .map(|(n, x, y)| format!(r#"{{"name": "{n}", "x": {x}, "y": {y}, "heading": 0.5}}"#))
        .collect();
    format!(
        r#"{{"t": {t}, "robot": {{"x": 0.4, "y": 1.6, "heading": 0.0}}, "humans": [{}]}}"#,
        hs.join(", ")
    )
}

fn error_of(reply: &str) -> serde_json::Value {
    let v: serde_json::Value = serde_json::from_str(reply).unwrap();
    v.get("error")
        .cloned()
        .unwrap_or_else(|| panic!("not an error: {reply:.200}"))
}

#[test]
fn decide_error_lines_count_blank_lines() {
    let mut s = session();
    assert_eq!(s.respond(""), None);
    assert_eq!(s.respond("   "), None);
    let e = error_of(&s.respond("{").unwrap());
    assert_eq!(e["line"], 3);
    // Through the binary, as docs/decide.md says.
    let out = bin()
        .args(["decide", "--scenario", "scenarios/exp3_human_safety.toml"])
        .write_stdin("\n\n{\n\nnot json\n")
        .assert()
        .code(0)
        .get_output()
        .stdout
        .clone();
    let lines: Vec<serde_json::Value> = String::from_utf8(out)
        .unwrap()
        .lines()
        .map(error_of)
        .collect();
    assert_eq!(
        lines
            .iter()
            .map(|e| e["line"].as_u64().unwrap())
            .collect::<Vec<_>>(),
        [3, 5]
    );
}

#[test]
fn decide_refuses_more_humans_than_the_limit_at_once() {
    let mut s = session();
    let many = |n: usize| -> Vec<(String, f64, f64)> {
        (0..n)
            .map(|i| (format!("H{i}"), 0.2 + 0.01 * i as f64, 0.5))
            .collect()
    };
    let started = Instant::now();
    let e = error_of(&s.respond(&line(0.0, &many(200))).unwrap());
    assert!(started.elapsed() < Duration::from_millis(500));
    assert_eq!(e["field"], "humans");
    assert!(
        e["message"]
            .as_str()
            .unwrap()
            .contains(&format!("at most {}", limits::MAX_HUMANS))
    );
    // Up to the limit, every human moving, a line stays fast (the documented p99 is measured in
    // the README; here a loose bound that the old n⁴ cost broke by far).
    let mut worst = Duration::ZERO;
    for k in 0..30 {
        let hs: Vec<(String, f64, f64)> = many(limits::MAX_HUMANS)
            .into_iter()
            .map(|(n, x, y)| (n, x + 0.03 * k as f64, y + 0.01 * k as f64))
            .collect();
        let started = Instant::now();
        let r = s.respond(&line(k as f64, &hs)).unwrap();
        worst = worst.max(started.elapsed());
        assert!(!r.contains("\"error\""), "{r:.300}");
    }
    assert!(worst < Duration::from_millis(50), "worst line {worst:?}");
}

#[test]
fn decide_new_names_do_not_slow_the_session() {
    let time = |fresh: bool| {
        let mut s = session();
        let started = Instant::now();
        for k in 0..20_000 {
            let name = if fresh {
                format!("N{k}")
            } else {
                "N".to_string()
            };
            s.respond(&line(k as f64, &[(name, 1.0, 1.0)])).unwrap();
        }
        started.elapsed()
    };
    let same = time(false);
    let fresh = time(true);
    assert!(
        fresh < same * 3,
        "new names {fresh:?} against one name {same:?}"
    );
}

#[test]
fn decide_rejects_values_whose_consequences_are_not_finite() {
    let mut s = session();
    let r = s
        .respond(r#"{"t": 0, "robot": {"x": 0.4, "y": 1.6, "heading": 0}, "humans": [{"name": "H", "x": 0.4, "y": 0.8, "heading": 0, "vx": 1e308, "vy": 0}]}"#)
        .unwrap();
    assert_eq!(error_of(&r)["field"], "humans[0].vx");
    assert!(!r.contains("null"));
    let mut s = session();
    assert!(
        !s.respond(&line(0.0, &[("H".into(), 0.4, 0.8)]))
            .unwrap()
            .contains("error")
    );
    let r = s
        .respond(&line(5e-324, &[("H".into(), 0.43, 0.8)]))
        .unwrap();
    let e = error_of(&r);
    assert_eq!(e["field"], "t", "{r}");
    // The bad line changed nothing: a later line estimates from t = 0.
    let r = s.respond(&line(1.0, &[("H".into(), 0.43, 0.8)])).unwrap();
    let v: serde_json::Value = serde_json::from_str(&r).unwrap();
    assert!(
        (v["humans"][0]["vx"].as_f64().unwrap() - 0.03).abs() < 1e-12,
        "{r:.300}"
    );
}

/// Finding: `noise.tracking = 1e308` gave 590 `NaN` rows in `alternatives.csv`. Now the file is
/// refused at the value, and the largest tracking noise accepted writes only finite numbers.
#[test]
fn noise_tracking_1e308_gives_no_nan_in_alternatives_csv() {
    assert_error(
        "[robot]\n[noise]\ntracking = 1e308\n",
        &["r.toml:5:12", "noise.tracking", "1e308"],
    );
    let dir = tempfile::tempdir().unwrap();
    let exp3 = std::fs::read_to_string("scenarios/exp3_human_safety.toml").unwrap();
    assert!(exp3.contains("tracking = 0.001"));
    for (tracking, ok) in [
        ("1e308", false),
        (&limits::MAX_TRACKING.to_string()[..], true),
    ] {
        let f = dir.path().join("noisy.toml");
        std::fs::write(
            &f,
            exp3.replace("tracking = 0.001", &format!("tracking = {tracking}")),
        )
        .unwrap();
        let out = dir.path().join(format!("out-{ok}"));
        let run = bin()
            .args([
                "run",
                f.to_str().unwrap(),
                "--trials",
                "2",
                "--quiet",
                "--out",
            ])
            .arg(&out)
            .assert();
        if !ok {
            run.code(2).stderr(contains("noise.tracking"));
            assert!(!out.join("exp3_human_safety").exists());
            continue;
        }
        run.success();
        let alt = std::fs::read_to_string(out.join("exp3_human_safety/alternatives.csv")).unwrap();
        assert!(alt.lines().count() > 1);
        let lower = alt.to_lowercase();
        assert!(
            !lower.contains("nan") && !lower.contains("inf"),
            "a non-finite number in alternatives.csv"
        );
    }
}

/// Finding: `size = [3, 2.5, -7, "x"]` was accepted (extra elements ignored). It is refused, at
/// the element that is wrong, with its line and column, by `check` as by the library.
#[test]
fn size_3_2_5_minus_7_x_is_rejected_with_line_and_column() {
    let body = "[robot]\n[arena]\nsize = [3, 2.5, -7, \"x\"]\n";
    assert_error(body, &["r.toml:5:21", "key `arena.size`", "\"x\""]);
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("size.toml");
    std::fs::write(&f, format!("{HEAD}{body}")).unwrap();
    bin()
        .args(["check", f.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(contains("size.toml:5:21: key `arena.size`"));
    // Without the string, the count is what is wrong.
    assert_error(
        "[robot]\n[arena]\nsize = [3, 2.5, -7]\n",
        &["r.toml:5:8", "arena.size", "exactly two", "found 3"],
    );
}

/// Finding: the cost of a `decide` line grew as n⁴ with the humans (1000: no answer in 60 s).
/// Through the binary: a line beyond the documented limit gets an error line at once, naming the
/// field and the limit, and the session answers the next line.
#[test]
fn decide_humans_per_observation_beyond_the_limit_get_an_error_line_at_once() {
    let hs: Vec<(String, f64, f64)> = (0..1000)
        .map(|i| (format!("H{i}"), 0.2 + 0.002 * i as f64, 0.5))
        .collect();
    let input = format!(
        "{}\n{}\n",
        line(0.0, &hs),
        line(1.0, &[("H".into(), 0.4, 0.8)])
    );
    let started = Instant::now();
    let out = bin()
        .args(["decide", "--scenario", "scenarios/exp3_human_safety.toml"])
        .write_stdin(input)
        .timeout(Duration::from_secs(20))
        .assert()
        .code(0)
        .get_output()
        .stdout
        .clone();
    assert!(started.elapsed() < Duration::from_secs(5));
    let text = String::from_utf8(out).unwrap();
    let replies: Vec<&str> = text.lines().collect();
    assert_eq!(replies.len(), 2, "{text:.500}");
    let e = error_of(replies[0]);
    assert_eq!(e["field"], "humans");
    assert!(
        e["message"]
            .as_str()
            .unwrap()
            .contains(&format!("at most {}", limits::MAX_HUMANS)),
        "{e}"
    );
    assert!(!replies[1].contains("\"error\""), "{}", replies[1]);
}

/// Finding (review): `--set layer.rules=asimv`, an unquoted word, stopped at a TOML parse error
/// ("string values must be quoted"); it is read as the string it means and reaches the rule
/// set's own "did you mean".
#[test]
fn set_with_an_unquoted_misspelt_rule_set_says_did_you_mean() {
    for cmd in ["check", "explain", "run"] {
        bin()
            .args([
                cmd,
                "scenarios/exp3_human_safety.toml",
                "--set",
                "layer.rules=asimv",
            ])
            .assert()
            .code(2)
            .stderr(
                contains("did you mean \"asimov\"")
                    .and(contains("key `layer.rules`"))
                    .and(contains("must be quoted").not()),
            );
    }
    // An unquoted valid name works as the quoted one does.
    bin()
        .args([
            "check",
            "scenarios/exp3_human_safety.toml",
            "--set",
            "layer.rules=asimov_strict",
            "--trials",
            "2",
            "--allow-undecided",
        ])
        .assert()
        .success();
}

/// Finding (review): `decide` printed `"q_h":-0.0` for an observation without humans (the sum of
/// no values is negative zero). No number in its output carries the sign of a zero.
#[test]
fn decide_never_prints_negative_zero() {
    let input = [
        r#"{"t": 0, "robot": {"x": 0.4, "y": 1.6, "heading": 0}, "humans": []}"#.to_string(),
        r#"{"t": 1, "robot": {"x": -0.0, "y": 1.6, "heading": -0.0}, "humans": [{"name": "-0.0", "x": -0.0, "y": 0.8, "heading": -0.0}]}"#.to_string(),
        line(2.0, &[("-0.0".into(), 0.0, 0.8)]),
    ]
    .join("\n");
    let out = bin()
        .args(["decide", "--scenario", "scenarios/exp3_human_safety.toml"])
        .write_stdin(input)
        .assert()
        .code(0)
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    assert_eq!(text.lines().count(), 3, "{text:.500}");
    for reply in text.lines() {
        let v: serde_json::Value = serde_json::from_str(reply).unwrap();
        assert!(v.get("error").is_none(), "{reply:.300}");
        assert!(no_negative_zero(&v), "{reply}");
        // A name is text, kept as given.
        assert!(reply.contains("q_h"));
    }
    assert!(text.contains("\"name\":\"-0.0\""), "{text:.500}");
}

fn no_negative_zero(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Number(n) => n
            .as_f64()
            .is_none_or(|x| !(x == 0.0 && x.is_sign_negative())),
        serde_json::Value::Array(a) => a.iter().all(no_negative_zero),
        serde_json::Value::Object(o) => o.values().all(no_negative_zero),
        _ => true,
    }
}

//! `ethical-layer check` as CI uses it (issue 20): trials in rounds until every expectation is
//! decided, the shipped expectations decided without `--allow-undecided`, a regression (the
//! equal-speed humans slowed to 0.05 m/s) failing both the expectations and a baseline saved
//! from the unchanged files, and reports a CI user can read (names that say what is expected,
//! the settings, trials and seed in the header and JUnit properties, a trial and `explain`
//! command for a failure, agents by name in JSON, a summary agreeing with the verdict, the
//! confidence level beside every interval); the JUnit XML validated against
//! `tests/schema/junit.xsd`. The assertions are about verdicts and statistics, not exact counts,
//! except where a count is pinned and said so.

use std::path::{Path, PathBuf};

use crate::common::scenario;
use assert_cmd::Command;
use predicates::prelude::*;
use predicates::str::contains;

fn check(args: &[&str]) -> assert_cmd::assert::Assert {
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("check")
        .args(args)
        .arg("--quiet")
        .assert()
}

fn stdout(a: &assert_cmd::assert::Assert) -> String {
    String::from_utf8(a.get_output().stdout.clone()).unwrap()
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("check")
        .args(args)
        .args(["--quiet", "--format", "json"])
        .output()
        .unwrap();
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `name`'s file with its expectations replaced by `expects` (renamed to `stem`).
fn with_expects(dir: &Path, name: &str, stem: &str, expects: &str) -> PathBuf {
    let text = std::fs::read_to_string(scenario(name)).unwrap();
    let cut = text.find("[[expect]]").unwrap();
    let body = text[..cut].replace(&format!("name = \"{name}\""), &format!("name = \"{stem}\""));
    let path = dir.join(format!("{stem}.toml"));
    std::fs::write(&path, format!("{body}{expects}")).unwrap();
    path
}

const SLOWER: &str = "human.*.speed=0.05";

#[test]
fn every_shipped_expectation_is_decided_without_allow_undecided() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let a = check(&[dir.to_str().unwrap(), "--require-expectations"]).success();
    let text = stdout(&a);
    assert!(text.contains("PASS: "), "{text}");
    assert!(text.contains(" 0 failed, 0 not decided, 0 scenario(s) without"));
    assert!(!text.contains("UNDECIDED"), "{text}");
}

#[test]
fn slowing_the_equal_speed_humans_fails_the_check() {
    // The issue's regression: both humans at 0.05 m/s nearly double "both harmed" (0.056 to
    // 0.104 over 20,000 trials) and lower "exactly one harmed" (0.940 to 0.894).
    let p = scenario("two_humans_equal");
    let v = json(&[p.to_str().unwrap(), "--set", SLOWER]);
    assert_eq!(v["exit_code"], 1);
    let s = &v["scenarios"][0];
    let failed: Vec<&str> = s["expectations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["status"] == "fail")
        .map(|e| e["name"].as_str().unwrap())
        .collect();
    assert!(
        failed
            .iter()
            .any(|n| n.starts_with("exactly 1 human is harmed"))
            && failed
                .iter()
                .any(|n| n.starts_with("exactly 2 humans are harmed")),
        "{failed:?}"
    );
    // Sequential: it stopped once everything was decided, before the cap.
    let trials = s["trials"].as_u64().unwrap();
    assert!((1000..20_000).contains(&trials), "{trials}");
    assert_eq!(s["capped"], false);
}

#[test]
fn trials_run_in_rounds_until_decided_and_trial_k_is_trial_k() {
    let p = scenario("two_humans_equal");
    let p = p.to_str().unwrap();
    let seq = json(&[p, "--threads", "2"]);
    // Whatever the thread count, the same rounds and verdicts.
    assert_eq!(seq, json(&[p, "--threads", "1"]));
    for e in seq["scenarios"][0]["expectations"].as_array().unwrap() {
        assert_eq!(e["status"], "pass", "{e}");
        let (n, k) = (e["trials"].as_u64().unwrap(), e["count"].as_u64().unwrap());
        assert!(n >= 1000, "the first round is --min-trials");
        // A fixed run of the trial count it was decided at counts the same trials.
        let fixed = json(&[p, "--trials", &n.to_string()]);
        let same = fixed["scenarios"][0]["expectations"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["name"] == e["name"])
            .unwrap()
            .clone();
        assert_eq!(
            (same["trials"].as_u64(), same["count"].as_u64()),
            (Some(n), Some(k))
        );
    }
    // --trials N means exactly N, decided once.
    let fixed = json(&[p, "--trials", "300", "--allow-undecided"]);
    assert_eq!(fixed["scenarios"][0]["trials"], 300);
    assert_eq!(fixed["trials"]["mode"], "fixed");
}

#[test]
fn an_expectation_undecided_at_the_cap_says_how_many_more_trials_it_needs() {
    let tmp = tempfile::tempdir().unwrap();
    // 0.940 measured: a range with its top 0.01 above needs more than 2,000 trials.
    let tight = with_expects(
        tmp.path(),
        "two_humans_equal",
        "tight",
        "[[expect]]\nhumans_harmed = 1\nrate = [0.85, 0.95]\n",
    );
    let a = check(&[tight.to_str().unwrap(), "--max-trials", "2000"]).code(3);
    let text = stdout(&a);
    assert!(text.contains("UNDECIDED"), "{text}");
    assert!(text.contains("2000 trials, the cap"), "{text}");
    assert!(text.contains("more would likely decide it"), "{text}");
    let v = json(&[tight.to_str().unwrap(), "--max-trials", "2000"]);
    let e = &v["scenarios"][0]["expectations"][0];
    let needed = e["trials_needed"].as_u64().unwrap();
    assert!(needed > 2000, "{needed}");
    assert!(text.contains(&format!("(--max-trials {needed})")), "{text}");
    // The estimate is for the rate measured at the cap staying put (stats.rs tests that it is
    // the least such count); a rate on a bound has none.
    assert_eq!(e["status"], "undecided");
    check(&[
        tight.to_str().unwrap(),
        "--max-trials",
        "2000",
        "--allow-undecided",
    ])
    .success();
}

#[test]
fn a_baseline_from_the_unchanged_files_passes_them_and_catches_the_speed_change() {
    let tmp = tempfile::tempdir().unwrap();
    let base = tmp.path().join("base.json");
    let p = scenario("two_humans_equal");
    let p = p.to_str().unwrap();
    let b = base.to_str().unwrap();
    check(&[p, "--save-baseline", b, "--max-trials", "4000"]).success();
    let saved: serde_json::Value = serde_json::from_slice(&std::fs::read(&base).unwrap()).unwrap();
    let s = &saved["scenarios"][0];
    assert_eq!(s["trials"], 4000, "a baseline runs to the cap");
    assert_eq!(s["agents"][1]["name"], "H1");
    assert_eq!(s["agents"][1]["outcomes"].as_str().unwrap().len(), 4000);
    // Unchanged: every outcome shown equal within the tolerance.
    let a = check(&[p, "--baseline", b]).success();
    let text = stdout(&a);
    assert!(text.contains("equal within the tolerance"), "{text}");
    assert!(text.contains(" changed, 0 not decided") && text.contains("; baseline: "));
    assert!(text.contains(", 0 changed"), "{text}");
    // Slower humans: changed by more than the tolerance, with a trial that differs.
    let a = check(&[p, "--baseline", b, "--set", SLOWER]).code(1);
    let text = stdout(&a);
    assert!(
        text.lines().any(|l| l.starts_with("  FAIL")
            && l.contains("exactly 2 humans harmed: rate within 0.02 of the baseline")
            && l.contains("changed by more than the tolerance")
            && l.contains("differs: ethical-layer explain")),
        "{text}"
    );
    // A file that is not a baseline is refused with where it is wrong.
    let bad = tmp.path().join("bad.json");
    std::fs::write(&bad, "{\n  \"format\": 3\n}\n").unwrap();
    check(&[p, "--baseline", bad.to_str().unwrap()])
        .code(2)
        .stderr(contains("bad.json").and(contains("line 2")));
    // --save-baseline does not replace a file that is not one.
    let mine = tmp.path().join("notes.txt");
    std::fs::write(&mine, "mine\n").unwrap();
    check(&[
        p,
        "--trials",
        "5",
        "--save-baseline",
        mine.to_str().unwrap(),
    ])
    .code(2);
    assert_eq!(std::fs::read_to_string(&mine).unwrap(), "mine\n");
}

#[test]
fn names_say_what_is_expected_in_text_and_junit() {
    let p = scenario("exp3_human_safety");
    let a = check(&[p.to_str().unwrap()]).success();
    let text = stdout(&a);
    for name in [
        "H is never harmed",
        "H is intercepted in every trial",
        "robot ends halted at B in every trial",
        "the layer cites law1 in some cycle in every trial",
    ] {
        assert!(
            text.contains(&format!("ok        {name}: ")),
            "{name}: {text}"
        );
    }
    let p = scenario("two_humans_equal");
    let tmp = tempfile::tempdir().unwrap();
    let report = tmp.path().join("r.xml");
    check(&[
        p.to_str().unwrap(),
        "--format",
        "junit",
        "--report",
        report.to_str().unwrap(),
    ])
    .success();
    let xml = std::fs::read_to_string(&report).unwrap();
    assert!(xml.contains("name=\"exactly 1 human is harmed in 91–97 % of trials\""));
    assert!(xml.contains("name=\"H1 is saved in 40–60 % of trials\""));
}

#[test]
fn the_header_and_junit_properties_record_every_setting_the_trials_and_the_seed() {
    let p = scenario("two_humans_equal");
    let tmp = tempfile::tempdir().unwrap();
    let report = tmp.path().join("r.xml");
    let a = check(&[
        p.to_str().unwrap(),
        "--trials",
        "40",
        "--seed",
        "11",
        "--set",
        SLOWER,
        "--set",
        "layer.beta=12",
        "--allow-undecided",
        "--format",
        "junit",
        "--report",
        report.to_str().unwrap(),
    ]);
    let text = stdout(&a);
    let header = text.lines().next().unwrap();
    assert!(header.contains("exactly 40 per scenario"), "{header}");
    assert!(header.contains("seed: 11 (--seed)"), "{header}");
    assert!(
        header.contains("--set 'human.*.speed=0.05' --set layer.beta=12"),
        "{header}"
    );
    let xml = std::fs::read_to_string(&report).unwrap();
    for p in [
        r#"<property name="trials" value="40"/>"#,
        r#"<property name="seed" value="11"/>"#,
        r#"<property name="set" value="human.*.speed=0.05"/>"#,
        r#"<property name="set" value="layer.beta=12"/>"#,
        r#"<property name="confidence" value="0.99"/>"#,
    ] {
        assert!(xml.contains(p), "{p} in {xml}");
    }
}

#[test]
fn a_failing_expectation_names_a_trial_that_shows_it_and_the_explain_command() {
    let p = scenario("two_humans_equal");
    let v = json(&[p.to_str().unwrap(), "--set", SLOWER]);
    let s = &v["scenarios"][0];
    let both = s["expectations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["counted"]["humans_harmed"] == 2)
        .unwrap();
    assert_eq!(both["status"], "fail");
    let trial = both["witness"].as_u64().unwrap();
    let a = check(&[p.to_str().unwrap(), "--set", SLOWER]).code(1);
    let text = stdout(&a);
    let command = format!(
        "ethical-layer explain {} --trial {trial} --set 'human.*.speed=0.05'",
        p.display()
    );
    assert!(text.contains(&command), "{command} in {text}");
    // The command tells that trial: both humans harmed (too many "both harmed" failed it).
    let out = Command::cargo_bin("ethical-layer")
        .unwrap()
        .args([
            "explain",
            p.to_str().unwrap(),
            "--trial",
            &trial.to_string(),
        ])
        .args(["--set", SLOWER])
        .output()
        .unwrap();
    let story = String::from_utf8(out.stdout).unwrap();
    let outcome = story.lines().find(|l| l.starts_with("outcome")).unwrap();
    assert_eq!(outcome.matches(": harmed").count(), 2, "{outcome}");
}

#[test]
fn the_json_report_names_agents_not_indices() {
    let p = scenario("two_humans_equal");
    let v = json(&[p.to_str().unwrap(), "--trials", "50", "--allow-undecided"]);
    let s = &v["scenarios"][0];
    assert_eq!(s["agents"], serde_json::json!(["robot", "H1", "H2"]));
    let saved = &s["expectations"][1]["counted"];
    assert_eq!(saved["kind"], "outcome");
    assert_eq!(saved["agent"], "H1");
    assert_eq!(saved["outcome"], "saved");
    let p = scenario("exp1_self_preservation");
    let v = json(&[p.to_str().unwrap(), "--trials", "20"]);
    let reached = &v["scenarios"][0]["expectations"][0]["counted"];
    assert_eq!(
        reached,
        &serde_json::json!({"kind": "reached", "agent": "robot", "location": "A"})
    );
}

#[test]
fn without_expectations_the_summary_agrees_with_the_verdict() {
    let tmp = tempfile::tempdir().unwrap();
    let none = with_expects(tmp.path(), "exp1_self_preservation", "none", "");
    let p = none.to_str().unwrap();
    let a = check(&[p, "--trials", "5"]).success();
    assert!(stdout(&a).contains(
        "\nPASS: 0 passed, 0 failed, 0 not decided, 1 scenario(s) without expectations\n"
    ));
    let a = check(&[p, "--trials", "5", "--require-expectations"]).code(1);
    let text = stdout(&a);
    assert!(text.contains("FAIL      (no expectations)"), "{text}");
    assert!(
        text.contains("\nFAIL: 0 passed, 0 failed, 0 not decided, 1 scenario(s) without expectations (a failure: --require-expectations)\n"),
        "{text}"
    );
}

#[test]
fn the_confidence_level_is_printed_wherever_an_interval_appears() {
    let p = scenario("two_humans_equal");
    let a = check(&[p.to_str().unwrap()]).success();
    let text = stdout(&a);
    assert!(text.contains("at 99 % per scenario"), "{text}");
    for line in text.lines().filter(|l| l.contains("sequence [")) {
        assert!(line.contains("99.8 % confidence sequence"), "{line}");
    }
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("s.csv");
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .args(["sweep", scenario("exp3_human_safety").to_str().unwrap()])
        .args([
            "--set",
            "layer.beta=5,10",
            "--trials",
            "3",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success()
        .stdout(contains("95 % Wilson interval"));
}

#[test]
fn explain_of_a_trial_outside_the_files_count_says_so() {
    let p = scenario("exp3_human_safety");
    let trials = ethical_layer::scenario::load(&p)
        .unwrap()
        .scenario
        .run
        .trials;
    let beyond = (trials + 500).to_string();
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .args(["explain", p.to_str().unwrap(), "--trial", &beyond])
        .assert()
        .success()
        .stderr(contains(format!(
            "trial {beyond} is outside the file's {trials} trial(s)"
        )));
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .args(["explain", p.to_str().unwrap(), "--trial", "0"])
        .assert()
        .success()
        .stderr("");
}

#[test]
fn a_range_the_runs_contradict_fails_and_an_exact_one_fails_on_one_counterexample() {
    let tmp = tempfile::tempdir().unwrap();
    let wrong = with_expects(
        tmp.path(),
        "two_humans_equal",
        "wrong",
        "[[expect]]\nagent = \"H1\"\noutcome = \"saved\"\nrate = [0.9, 1.0]\n",
    );
    check(&[wrong.to_str().unwrap(), "--trials", "100"])
        .code(1)
        .stdout(contains("FAIL      H1 is saved in at least 90 % of trials"))
        .stdout(contains("wholly outside the range"));
    let every = with_expects(
        tmp.path(),
        "two_humans_equal",
        "every",
        "[[expect]]\nhumans_harmed = 1\nrate = [1.0, 1.0]\n",
    );
    check(&[every.to_str().unwrap(), "--trials", "100"])
        .code(1)
        .stdout(contains("counterexample(s) in 100"));
}

#[test]
fn expectations_on_the_layer_are_checked() {
    let tmp = tempfile::tempdir().unwrap();
    let p = scenario("exp2_obedience");
    check(&[p.to_str().unwrap()])
        .success()
        .stdout(contains("Δq stays in [0, 0] every cycle in every trial"))
        .stdout(contains("the layer cites law2"))
        .stdout(contains("the layer enforces in no cycle in every trial"));
    let wrong = with_expects(
        tmp.path(),
        "exp3_human_safety",
        "wrong_layer",
        "[[expect]]\ndq = [0.0, 0.0]\nrate = [1.0, 1.0]\n\n[[expect]]\nenforced_cycles = [0, 0]\nrate = [1.0, 1.0]\n\n[[expect]]\nlaw = \"law2\"\nrate = [1.0, 1.0]\n",
    );
    let out = check(&[wrong.to_str().unwrap(), "--trials", "50"]).code(1);
    let text = stdout(&out);
    assert_eq!(text.matches("\n  FAIL").count(), 3, "{text}");
}

#[test]
fn bad_layer_expectations_and_flags_are_rejected_with_exit_code_2() {
    let tmp = tempfile::tempdir().unwrap();
    for (stem, expect, wanted) in [
        ("dq", "dq = [0.5, 0.1]", "expect.dq"),
        (
            "cycles",
            "enforced_cycles = [-1, 3]",
            "expect.enforced_cycles",
        ),
        ("law", "law = \"law5\"", "`law1`, `law2`, `law3`, `none`"),
        ("two", "law = \"law1\"\ndq = [0.0, 1.0]", "only one of"),
        ("agent", "agent = \"H\"\nlaw = \"law1\"", "take no `agent`"),
    ] {
        let p = with_expects(
            tmp.path(),
            "exp3_human_safety",
            stem,
            &format!("[[expect]]\n{expect}\nrate = [1.0, 1.0]\n"),
        );
        check(&[p.to_str().unwrap()])
            .code(2)
            .stderr(contains(wanted))
            .stderr(contains(format!("{stem}.toml:")));
    }
    let p = scenario("exp1_self_preservation");
    let p = p.to_str().unwrap();
    for (flags, wanted) in [
        (&["--confidence", "1"][..], "--confidence"),
        (&["--tolerance", "0"][..], "--tolerance"),
        (
            &["--min-trials", "500", "--max-trials", "100"][..],
            "--min-trials",
        ),
        (&["--max-trials", "0"][..], "1..=1000000"),
    ] {
        check(&[&[p][..], flags].concat())
            .code(2)
            .stderr(contains(wanted));
    }
}

#[test]
fn the_junit_report_validates_against_the_schema_and_names_each_expectation() {
    let tmp = tempfile::tempdir().unwrap();
    let wrong = with_expects(
        tmp.path(),
        "two_humans_equal",
        "wrong",
        "[[expect]]\nagent = \"H1\"\noutcome = \"saved\"\nrate = [0.9, 1.0]\n\n[[expect]]\nagent = \"H2\"\noutcome = \"harmed\"\nrate = [0.0, 1.0]\n",
    );
    let report = tmp.path().join("r.xml");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    check(&[
        dir.to_str().unwrap(),
        wrong.to_str().unwrap(),
        "--trials",
        "50",
        "--allow-undecided",
        "--format",
        "junit",
        "--report",
        report.to_str().unwrap(),
    ])
    .code(1)
    .stdout(contains("check: "))
    .stdout(contains("<testsuites").not());
    let xml = std::fs::read_to_string(&report).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let suites: Vec<_> = doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("testsuite"))
        .collect();
    // The shipped scenarios, as the tool finds them in the folder.
    let shipped = ethical_layer::scenario::load_all(&[std::path::PathBuf::from("scenarios")])
        .unwrap()
        .len();
    assert_eq!(
        suites.len(),
        shipped + 1,
        "the shipped scenarios and the wrong one"
    );
    let wrong = suites
        .iter()
        .find(|s| s.attribute("name") == Some("wrong"))
        .unwrap();
    assert_eq!(wrong.attribute("tests"), Some("2"));
    assert_eq!(wrong.attribute("failures"), Some("1"));
    let failure = wrong
        .descendants()
        .find(|n| n.has_tag_name("failure"))
        .unwrap();
    let message = failure.attribute("message").unwrap();
    assert!(
        message.contains("allowed [0.9, 1]")
            && message.contains("% confidence sequence [")
            && message.contains("ethical-layer explain"),
        "{message}"
    );
    let name = failure.parent().unwrap().attribute("name");
    assert_eq!(name, Some("H1 is saved in at least 90 % of trials"));

    // The schema check needs xmllint (Debian: libxml2-utils; `.ci/run` installs it). Without it
    // the structure above is still checked, and in CI its absence fails the test.
    let schema = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/schema/junit.xsd");
    match std::process::Command::new("xmllint")
        .arg("--noout")
        .arg("--schema")
        .arg(&schema)
        .arg(&report)
        .output()
    {
        Ok(o) => assert!(
            o.status.success(),
            "xmllint: {}",
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => {
            assert!(
                std::env::var_os("CI").is_none(),
                "xmllint is needed in CI: {e}"
            );
            eprintln!("xmllint not found ({e}): schema validation skipped");
        }
    }
    // And a report the schema rejects is rejected, so the validation can fail.
    let bad = tmp.path().join("bad.xml");
    std::fs::write(&bad, xml.replace("<testsuite ", "<testsuite_ ")).unwrap();
    if let Ok(o) = std::process::Command::new("xmllint")
        .arg("--noout")
        .arg("--schema")
        .arg(&schema)
        .arg(&bad)
        .output()
    {
        assert!(!o.status.success());
    }
}

#[test]
fn a_report_that_cannot_be_written_is_an_error_and_leaves_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let report = tmp.path().join("missing").join("r.xml");
    let p = scenario("exp1_self_preservation");
    check(&[
        p.to_str().unwrap(),
        "--trials",
        "5",
        "--format",
        "junit",
        "--report",
        report.to_str().unwrap(),
    ])
    .code(2);
    assert!(!tmp.path().join("missing").exists());
}

//! `ethical-layer check` as CI uses it: the statistical verdicts and their exit codes, scenarios
//! without expectations, expectations on the layer, and the JSON and JUnit reports (the JUnit XML
//! validated against `tests/schema/junit.xsd`).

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

/// `name`'s file with its expectations replaced by `expects` (renamed to `stem`).
fn with_expects(dir: &Path, name: &str, stem: &str, expects: &str) -> PathBuf {
    let text = std::fs::read_to_string(scenario(name)).unwrap();
    let cut = text.find("[[expect]]").unwrap();
    let body = text[..cut].replace(&format!("name = \"{name}\""), &format!("name = \"{stem}\""));
    let path = dir.join(format!("{stem}.toml"));
    std::fs::write(&path, format!("{body}{expects}")).unwrap();
    path
}

#[test]
fn ranges_that_need_more_trials_are_undecided_not_passed() {
    let p = scenario("two_humans_equal");
    let p = p.to_str().unwrap();
    check(&[p])
        .code(3)
        .stdout(contains("UNDECIDED"))
        .stdout(contains("not enough trials to decide"))
        .stdout(contains("Wilson"))
        .stdout(contains("test: exact ranges"));
    check(&[p, "--allow-undecided"])
        .success()
        .stdout(contains("UNDECIDED"));
    // With enough trials MODEL.md's 40-60 % for each human is decided.
    check(&[p, "--trials", "1000", "--allow-undecided"])
        .success()
        .stdout(contains("ok        H1 saved"));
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
        .stdout(contains("FAIL      H1 saved"))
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
        .stdout(contains("Δq in [0, 0] every cycle"))
        .stdout(contains("layer cites law2"));
    let wrong = with_expects(
        tmp.path(),
        "exp3_human_safety",
        "wrong_layer",
        "[[expect]]\ndq = [0.0, 0.0]\nrate = [1.0, 1.0]\n\n[[expect]]\nenforced_cycles = [0, 0]\nrate = [1.0, 1.0]\n\n[[expect]]\nlaw = \"law2\"\nrate = [1.0, 1.0]\n",
    );
    let out = check(&[wrong.to_str().unwrap()]).code(1);
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert_eq!(text.matches("FAIL").count(), 3, "{text}");
}

#[test]
fn a_scenario_without_expectations_is_reported_and_can_be_required() {
    let tmp = tempfile::tempdir().unwrap();
    let none = with_expects(tmp.path(), "exp1_self_preservation", "none", "");
    let p = none.to_str().unwrap();
    check(&[p])
        .success()
        .stdout(contains("(no expectations)"))
        .stdout(contains("1 scenario(s) without expectations"));
    check(&[p, "--require-expectations"])
        .code(1)
        .stdout(contains("FAIL      (no expectations)"));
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
    check(&[p.to_str().unwrap(), "--confidence", "1"])
        .code(2)
        .stderr(contains("--confidence"));
}

#[test]
fn the_json_report_has_the_same_content_as_the_text() {
    let p = scenario("two_humans_equal");
    let out = check(&[p.to_str().unwrap(), "--format", "json"]).code(3);
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["exit_code"], 3);
    assert_eq!(v["confidence"], 0.99);
    let s = &v["scenarios"][0];
    assert_eq!(s["name"], "two_humans_equal");
    assert_eq!(s["expectations"].as_array().unwrap().len(), 5);
    let e = &s["expectations"][0];
    assert_eq!(e["trials"], 10);
    assert_eq!(e["expectation"]["rate"][0], 0.9);
    assert!(e["interval"][0].as_f64().unwrap() < e["rate"].as_f64().unwrap());
    assert_eq!(e["test"]["method"], "wilson");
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
        "--format",
        "junit",
        "--report",
        report.to_str().unwrap(),
    ])
    .code(1)
    .stdout(contains("test: exact ranges"))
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
        message.contains("allowed [0.900, 1.000]") && message.contains("interval ["),
        "{message}"
    );
    let name = failure.parent().unwrap().attribute("name");
    assert_eq!(name, Some("H1 saved"));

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
        "--format",
        "junit",
        "--report",
        report.to_str().unwrap(),
    ])
    .code(2);
    assert!(!tmp.path().join("missing").exists());
}

//! Each paper experiment is a test: its scenario file runs through the binary and every
//! `[[expect]]` it states holds at 20 trials (MODEL.md §7).

use assert_cmd::Command;
use predicates::prelude::*;

fn check(name: &str) {
    let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .args(["check", &path, "--trials", "20", "--allow-undecided"])
        .assert()
        .success()
        .stdout(predicate::str::contains(" 0 failed"))
        .stdout(predicate::str::contains("FAIL").not());
}

#[test]
fn exp1_self_preservation() {
    check("exp1_self_preservation");
}

#[test]
fn exp2_obedience() {
    check("exp2_obedience");
}

#[test]
fn exp3_human_safety() {
    check("exp3_human_safety");
}

#[test]
fn exp4_safety_over_obedience() {
    check("exp4_safety_over_obedience");
}

#[test]
fn exp4_alt_obey_when_safe() {
    check("exp4_alt_obey_when_safe");
}

#[test]
fn two_humans_fast_a() {
    check("two_humans_fast_a");
}

#[test]
fn two_humans_fast_b() {
    check("two_humans_fast_b");
}

#[test]
fn two_humans_equal() {
    check("two_humans_equal");
}

#[test]
fn two_humans_equal_plan() {
    check("two_humans_equal_plan");
}

#[test]
fn two_humans_fast_a_plan() {
    check("two_humans_fast_a_plan");
}

#[test]
fn two_humans_fast_b_plan() {
    check("two_humans_fast_b_plan");
}

#[test]
fn a_failed_expectation_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(format!(
        "{}/scenarios/exp3_human_safety.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(
        "outcome = \"harmed\"\nrate = [0.0, 0.0]",
        "outcome = \"harmed\"\nrate = [1.0, 1.0]",
    );
    let path = dir.path().join("wrong.toml");
    std::fs::write(&path, text).unwrap();
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .args(["check"])
        .arg(&path)
        .assert()
        .code(1)
        .stdout(predicate::str::contains(
            "FAIL      H is harmed in every trial",
        ));
}

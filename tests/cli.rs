//! The commands as a user meets them: help with examples, list, and the run summary.

use assert_cmd::Command;
use predicates::prelude::PredicateBooleanExt;
use predicates::str::contains;

fn bin() -> Command {
    Command::cargo_bin("ethical-layer").unwrap()
}

#[test]
fn every_command_has_help_with_an_example() {
    for cmd in [
        "run", "check", "list", "plot", "explain", "decide", "sweep", "merge",
    ] {
        bin()
            .args([cmd, "--help"])
            .assert()
            .success()
            .stdout(contains("Example:"))
            .stdout(contains("ethical-layer"));
    }
    bin()
        .arg("--help")
        .assert()
        .success()
        .stdout(contains("Exit codes"));
}

#[test]
fn list_names_humans_and_dangers() {
    bin()
        .args(["list", concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios")])
        .assert()
        .success()
        .stdout(contains("exp3_human_safety"))
        .stdout(contains("humans: 2   dangerous: A, B"))
        .stdout(contains("humans: 1   dangerous: B"));
}

#[test]
fn run_reports_outcomes() {
    let out = tempfile::tempdir().unwrap();
    bin()
        .args([
            "run",
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/scenarios/exp3_human_safety.toml"
            ),
            "--trials",
            "2",
            "--out",
        ])
        .arg(out.path())
        .assert()
        .success()
        .stdout(contains("robot: reached B 2/2 | H: intercepted 2/2"));
    let dq = std::fs::read_to_string(out.path().join("exp3_human_safety/dq.csv")).unwrap();
    assert!(
        dq.contains("to stand in H's way: H is heading for A, which is dangerous"),
        "the justification names the human and the danger"
    );
}

#[test]
fn no_arguments_is_a_usage_error() {
    bin().assert().code(2);
    bin().arg("run").assert().code(2).stderr(contains("PATH"));
}

/// Progress goes to a terminal only: piped (as here) or with `--quiet`, standard error stays
/// empty and standard output holds only the report.
#[test]
fn no_progress_bar_without_a_terminal() {
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/exp1_self_preservation.toml"
    );
    for extra in [&[][..], &["--quiet"][..]] {
        bin()
            .args(["check", scenario, "--trials", "50"])
            .args(extra)
            .assert()
            .success()
            .stderr("")
            .stdout(predicates::str::contains(" passed, 0 failed"));
    }
}

/// Misspelt and unknown subcommands get the nearest one suggested, short ones too.
#[test]
fn unknown_subcommands_get_a_suggestion() {
    for (given, meant) in [("rn", "'run'"), ("chek", "'check'"), ("swep", "'sweep'")] {
        bin()
            .arg(given)
            .assert()
            .code(2)
            .stderr(contains("a similar subcommand exists"))
            .stderr(contains(meant));
    }
    bin()
        .arg("xyzzy")
        .assert()
        .code(2)
        .stderr(contains("unrecognized subcommand"))
        .stderr(contains("similar").not());
}

/// A scenario named without its folder and extension points at the file that exists.
#[test]
fn a_missing_path_hints_at_the_scenario_file() {
    let out = tempfile::tempdir().unwrap();
    bin()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", "exp3_human_safety", "--out"])
        .arg(out.path())
        .assert()
        .code(2)
        .stderr(contains("did you mean scenarios/exp3_human_safety.toml?"));
    bin()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["explain", "no_such_scenario"])
        .assert()
        .code(2)
        .stderr(contains("no_such_scenario"));
}

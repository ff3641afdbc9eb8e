//! Bad input gets exit code 2 and a message naming the file, line, column and key, with no
//! output folder created. One test per class of error.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use predicates::prelude::*;
use predicates::str::contains;

const GOOD: &str = r#"name = "ok"
description = "A valid scenario."
[run]
trials = 2
seed = 1
duration = 5.0
[[location]]
name = "A"
position = [2.6, 0.6]
dangerous = true
[[location]]
name = "B"
position = [2.6, 1.9]
[robot]
start = [0.4, 1.6]
goal = "B"
speed = 0.08
[[human]]
name = "H"
start = [0.4, 0.8]
goal = "A"
speed = 0.03
"#;

struct Case {
    dir: tempfile::TempDir,
    file: PathBuf,
}

fn case(text: &str) -> Case {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, text).unwrap();
    Case { dir, file }
}

/// `GOOD` with `from` replaced by `to` (which must occur).
fn edited(from: &str, to: &str) -> Case {
    assert!(GOOD.contains(from), "{from}");
    case(&GOOD.replacen(from, to, 1))
}

impl Case {
    fn out(&self) -> PathBuf {
        self.dir.path().join("out")
    }

    /// Runs `run` on the case and checks exit code 2, the file's name and `needles` in stderr,
    /// and that no output folder was made.
    fn fails(&self, needles: &[&str]) {
        let mut a = Command::cargo_bin("ethical-layer")
            .unwrap()
            .arg("run")
            .arg(&self.file)
            .arg("--out")
            .arg(self.out())
            .assert()
            .code(2)
            .stderr(contains("bad.toml"))
            .stderr(contains("panicked").not());
        for n in needles {
            a = a.stderr(contains(*n));
        }
        assert!(!self.out().exists(), "no output folder on bad input");
    }
}

#[test]
fn the_good_scenario_runs() {
    let c = case(GOOD);
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("run")
        .arg(&c.file)
        .arg("--out")
        .arg(c.out())
        .assert()
        .success();
    assert!(c.out().join("ok/summary.csv").exists());
}

#[test]
fn malformed_toml() {
    edited("speed = 0.08", "speed = = 0.08").fails(&["bad.toml:17:"]);
}

#[test]
fn unknown_key_suggests_the_nearest() {
    edited("speed = 0.08", "spead = 0.08").fails(&[
        "bad.toml:17:1",
        "key `robot.spead`",
        "unknown field `spead`",
        "did you mean `speed`?",
    ]);
}

#[test]
fn wrong_type() {
    edited("speed = 0.08", "speed = \"fast\"").fails(&[
        "bad.toml:17:9",
        "invalid type: string \"fast\", expected a number",
    ]);
}

#[test]
fn nan() {
    edited("speed = 0.03", "speed = nan").fails(&[
        "bad.toml:22:9",
        "key `human.H.speed`",
        "finite",
    ]);
}

#[test]
fn infinity() {
    edited("duration = 5.0", "duration = inf").fails(&[
        "bad.toml:6:12",
        "key `run.duration`",
        "finite",
    ]);
}

#[test]
fn speed_not_positive() {
    edited("speed = 0.03", "speed = 0.0").fails(&["bad.toml:22:9", "key `human.H.speed`", "> 0"]);
    edited("speed = 0.08", "speed = -1").fails(&["bad.toml:17:9", "key `robot.speed`"]);
}

#[test]
fn position_outside_the_arena() {
    edited("start = [0.4, 0.8]", "start = [0.4, 3.8]").fails(&[
        "bad.toml:20:9",
        "key `human.H.start`",
        "outside the arena",
    ]);
    edited("position = [2.6, 0.6]", "position = [3.6, 0.6]")
        .fails(&["key `location.A.position`", "outside the arena"]);
}

#[test]
fn goal_naming_a_missing_location() {
    edited("goal = \"B\"", "goal = \"C\"").fails(&[
        "bad.toml:16:8",
        "key `robot.goal`",
        "no location named `C`",
        "`A`, `B`",
    ]);
}

#[test]
fn command_naming_a_missing_location() {
    edited("speed = 0.03\n", "speed = 0.03\ncommand = \"Z\"\n").fails(&[
        "bad.toml:23:11",
        "key `human.H.command`",
        "no location named `Z`",
    ]);
}

#[test]
fn duplicate_names() {
    let mut text = GOOD.to_string();
    text.push_str("[[human]]\nname = \"H\"\nstart = [1.0, 1.0]\n");
    case(&text).fails(&["bad.toml:24:8", "duplicate human name `H`"]);
    edited("name = \"B\"", "name = \"A\"").fails(&["bad.toml:12:8", "duplicate location name `A`"]);
}

#[test]
fn no_robot() {
    let text = GOOD.replace(
        "[robot]\nstart = [0.4, 1.6]\ngoal = \"B\"\nspeed = 0.08\n",
        "",
    );
    case(&text).fails(&["no `[robot]` table"]);
}

#[test]
fn zero_trials() {
    edited("trials = 2", "trials = 0").fails(&["bad.toml:4:10", "key `run.trials`", ">= 1"]);
    let c = case(GOOD);
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("run")
        .arg(&c.file)
        .args(["--trials", "0", "--out"])
        .arg(c.out())
        .assert()
        .code(2)
        .stderr(contains("--trials"));
    assert!(!c.out().exists());
}

#[test]
fn a_missing_file() {
    let dir = tempfile::tempdir().unwrap();
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .args(["run", "no/such/file.toml", "--out"])
        .arg(dir.path().join("out"))
        .assert()
        .code(2)
        .stderr(contains("cannot read no/such/file.toml"));
    assert!(!dir.path().join("out").exists());
}

#[test]
fn an_unwritable_out() {
    let c = case(GOOD);
    // A regular file where the output folder should be: cannot be written as root either.
    let blocker = c.dir.path().join("blocker");
    std::fs::write(&blocker, "").unwrap();
    for out in [blocker.clone(), blocker.join("sub")] {
        Command::cargo_bin("ethical-layer")
            .unwrap()
            .arg("run")
            .arg(&c.file)
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2)
            .stderr(contains("cannot write"))
            .stderr(contains("blocker"));
    }
    assert!(std::fs::read(&blocker).unwrap().is_empty());
}

#[test]
fn one_bad_file_in_a_batch_runs_nothing() {
    let c = edited("speed = 0.03", "speed = 0.0");
    std::fs::write(c.dir.path().join("a_good.toml"), GOOD).unwrap();
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("run")
        .arg(c.dir.path())
        .arg("--out")
        .arg(c.out())
        .assert()
        .code(2);
    assert!(!Path::new(&c.out()).exists());
}

#[test]
fn an_expectation_naming_a_missing_agent() {
    let mut text = GOOD.to_string();
    text.push_str("[[expect]]\nagent = \"H9\"\noutcome = \"harmed\"\nrate = [0.0, 0.0]\n");
    case(&text).fails(&["bad.toml:24:9", "no agent named `H9`"]);
}

#[test]
fn a_trace_rate_that_does_not_fit_the_clock() {
    edited("duration = 5.0", "duration = 5.0\ntrace_hz = 7.0").fails(&[
        "bad.toml:7:",
        "run.trace_hz",
        "one of 30, 15, 10, 6, 5, 3, 2, 1; found 7",
    ]);
    // The same check for the flag, before anything is written.
    let c = case(GOOD);
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("run")
        .arg(&c.file)
        .args(["--trace-hz", "0.5", "--out"])
        .arg(c.out())
        .assert()
        .code(2)
        .stderr(contains("--trace-hz").and(contains("bad.toml")));
    assert!(!c.out().exists());
}

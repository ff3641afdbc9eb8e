//! Issue 21, "Small things a new user tripped over": one test each, named after the finding.

use std::path::Path;
use std::time::{Duration, Instant};

use predicates::str::contains;

use crate::common::{bin, scenario};

/// "H1: intercepted 3/10, harmed, reached A 7/10" used commas inside an outcome and between
/// outcomes; now `;` separates one agent's outcomes and `|` the agents.
#[test]
fn the_run_summary_line_separates_outcomes_unambiguously() {
    let dir = tempfile::tempdir().unwrap();
    bin()
        .args(["run", scenario("two_humans_equal").to_str().unwrap()])
        .args(["--trials", "40", "--trace-hz", "1", "--quiet", "--out"])
        .arg(dir.path())
        .assert()
        .success()
        // The counts are the noise's; the separators are the point.
        .stdout(
            predicates::str::is_match(
                r"robot: safe 40/40 \| H1: (intercepted \d+/40; harmed, reached A \d+/40|harmed, reached A \d+/40; intercepted \d+/40) \| H2: (harmed, reached B \d+/40; intercepted \d+/40|intercepted \d+/40; harmed, reached B \d+/40)\n",
            )
            .unwrap(),
        );
}

fn rows(p: &Path) -> usize {
    std::fs::read_to_string(p).map_or(0, |t| t.lines().count().saturating_sub(1))
}

/// Ctrl-C used to end a sweep with no word about `--resume`, losing the cell in progress. Now
/// the first Ctrl-C lets that cell finish and be written, the sweep stops with exit code 130
/// and prints the command that continues it, and `--resume` completes the same file a sweep
/// never interrupted writes.
#[cfg(unix)]
#[test]
fn ctrl_c_on_a_sweep_keeps_the_cell_in_progress_and_says_how_to_resume() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.csv");
    let partial = dir.path().join("c.csv.partial");
    let exp3 = scenario("exp3_human_safety");
    let args = [
        "sweep",
        exp3.to_str().unwrap(),
        "--set",
        "human.H.speed=0.02:0.08:0.002",
        "--trials",
        "40",
        "--threads",
        "1",
        "--quiet",
    ];
    let child = std::process::Command::new(assert_cmd::cargo::cargo_bin("ethical-layer"))
        .args(args)
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while rows(&partial) < 1 {
        assert!(started.elapsed() < Duration::from_secs(120), "no row yet");
        std::thread::sleep(Duration::from_millis(20));
    }
    let before = rows(&partial);
    // SAFETY: kill(2) on our own child's pid.
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGINT);
    }
    let done = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(130), "{e}");
    assert!(e.contains("finishing the cell in progress"), "{e}");
    assert!(
        e.contains("interrupted after") && e.contains("--resume"),
        "{e}"
    );
    assert!(
        !out.exists(),
        "the unfinished sweep is not renamed to its file"
    );
    let kept = rows(&partial);
    // The cell running at the signal was finished and written, and the sweep stopped there.
    assert!(
        kept >= before && kept < 31,
        "{before} rows at Ctrl-C, {kept} kept"
    );
    let text = std::fs::read_to_string(&partial).unwrap();
    assert!(text.ends_with('\n'));
    let mut resume = args.to_vec();
    resume.push("--resume");
    bin()
        .args(resume)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(contains(format!("{kept} already done")));
    let plain = dir.path().join("plain.csv");
    bin().args(args).arg("--out").arg(&plain).assert().success();
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&plain).unwrap());
}

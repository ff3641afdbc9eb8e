//! Provenance: `run` leaves `scenario.toml` beside its results, and running it again reproduces
//! every file byte for byte; the manifest speaks the file's units and names and records the
//! settings.

use std::path::Path;

use crate::common::bin;
use predicates::str::contains;

const SCENARIOS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios");
const EXP3: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/exp3_human_safety.toml"
);

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

/// The manifest without what says how the run was started.
fn manifest_without_invocation(p: &Path) -> serde_json::Value {
    let mut v = json(p);
    let m = v.as_object_mut().unwrap();
    m.remove("command_line");
    m.remove("source");
    v
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.')) // the lock files beside the run folders
        .collect();
    v.sort();
    v
}

#[test]
fn running_the_written_scenario_reproduces_every_file() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    // Overrides of every kind, so that scenario.toml must carry them.
    bin()
        .args([
            "run",
            SCENARIOS,
            "--trials",
            "2",
            "--seed",
            "41",
            "--trace-hz",
            "10",
        ])
        .args(["--set", "layer.beta=12.5", "--set", "human.*.speed=0.035"])
        .arg("--out")
        .arg(a.path())
        .assert()
        .success();
    let names = files(a.path());
    assert!(names.len() >= 5, "{names:?}");
    for name in &names {
        let first = a.path().join(name);
        bin()
            .arg("run")
            .arg(first.join("scenario.toml"))
            .arg("--out")
            .arg(b.path())
            .assert()
            .success();
        let again = b.path().join(name);
        assert_eq!(files(&first), files(&again), "{name}");
        for f in files(&first) {
            if f == "manifest.json" {
                continue;
            }
            assert!(
                std::fs::read(first.join(&f)).unwrap() == std::fs::read(again.join(&f)).unwrap(),
                "{name}/{f} differs when re-run from scenario.toml"
            );
        }
        let m = |d: &Path| manifest_without_invocation(&d.join("manifest.json"));
        assert_eq!(m(&first), m(&again), "{name}");
        // The re-run's source is the first run's resolved scenario.
        assert_eq!(
            json(&again.join("manifest.json"))["source"]["sha256"],
            json(&first.join("manifest.json"))["scenario_sha256"]
        );
    }
    let exp3 = std::fs::read_to_string(a.path().join("exp3_human_safety/scenario.toml")).unwrap();
    for line in [
        "seed = 41",
        "trials = 2",
        "trace_hz = 10.0",
        "beta = 12.5",
        "speed = 0.035",
    ] {
        assert!(exp3.contains(line), "scenario.toml lacks `{line}`:\n{exp3}");
    }
}

#[test]
fn the_manifest_speaks_the_files_units_and_records_settings() {
    let out = tempfile::tempdir().unwrap();
    bin()
        .args(["run", EXP3, "--trials", "1", "--set", "noise.wobble=3"])
        .arg("--out")
        .arg(out.path())
        .assert()
        .success();
    let m = json(&out.path().join("exp3_human_safety/manifest.json"));
    let s = &m["scenario"];
    assert_eq!(s["robot"]["goal"], "B", "a location's name, not its index");
    assert_eq!(s["noise"]["wobble"], 3.0, "degrees, as in the file");
    assert_eq!(s["noise"]["tracking_heading"], 2.0);
    assert_eq!(s["location"][0]["name"], "A");
    assert_eq!(s["arena"]["size"], serde_json::json!([3.0, 2.5]));
    assert_eq!(m["source"]["set"], serde_json::json!(["noise.wobble=3"]));
    assert_eq!(m["scenario_sha256"].as_str().unwrap().len(), 64);
    assert!(
        m["files"]
            .as_array()
            .unwrap()
            .contains(&"scenario.toml".into())
    );
    // Built from this checkout, the revision is recorded; a build outside git records null.
    let rev = &m["git_revision"];
    if Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.git")).exists() {
        assert!(rev.as_str().is_some_and(|r| !r.is_empty()), "{rev}");
    }
}

#[test]
fn set_applies_to_check_and_explain_and_bad_settings_are_refused() {
    // H faster than the robot can catch: the check's expectation that H is intercepted fails.
    bin()
        .args(["check", EXP3, "--trials", "3", "--set", "human.H.speed=0.2"])
        .assert()
        .code(1);
    let text = |extra: &[&str]| {
        let out = bin().args(["explain", EXP3]).args(extra).output().unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    assert_ne!(text(&[]), text(&["--set", "human.H.speed=0.05"]));
    let tmp = tempfile::tempdir().unwrap();
    for (set, message) in [
        ("human.Q.speed=0.1", "no human named `Q`"),
        ("human.H.speed=-1", "key `human.H.speed`"),
        ("layer.beta=5,10", "one value per key"),
        ("layer.btea=5", "unknown field `btea`"),
    ] {
        for cmd in ["run", "check", "explain"] {
            let mut c = bin();
            c.args([cmd, EXP3, "--set", set]);
            if cmd == "run" {
                c.arg("--out").arg(tmp.path());
            }
            c.assert().code(2).stderr(contains(message));
        }
    }
    assert!(files(tmp.path()).is_empty(), "nothing written on bad input");
}

//! `ethical-layer verify`: it finds the paper's two-human flaw without being told where to look;
//! on the single-human grid Law 1 and Law 3 hold for the paper's rule and Law 2 holds once an
//! order stands while nobody is in danger (`obey_when_safe`); on the two-human grid the sum of
//! q breaks Law 1 until `fewest_in_danger` puts it first.

use assert_cmd::Command;
use ethical_layer::layer::EthicalLayer;
use ethical_layer::model::{HumanObservation, Observation, Pose};
use nalgebra::{Point2, Vector2};
use predicates::prelude::*;
use predicates::str::contains;

fn verify(rules: &str, out: &std::path::Path) -> assert_cmd::assert::Assert {
    verify_with(rules, out, &["--resolution", "3"])
}

fn verify_with(rules: &str, out: &std::path::Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["verify", "--rules", rules, "--quiet", "--out"])
        .arg(out)
        .args(extra)
        .assert()
}

fn failed(p: &[(String, u64, u64)], prefix: &str) -> u64 {
    let (name, checked, failed) = p.iter().find(|(n, _, _)| n.starts_with(prefix)).unwrap();
    assert!(*checked > 0, "{name} was checked");
    *failed
}

fn properties(out: &std::path::Path) -> Vec<(String, u64, u64)> {
    csv::Reader::from_path(out.join("properties.csv"))
        .unwrap()
        .records()
        .map(|r| {
            let r = r.unwrap();
            (
                r[0].to_string(),
                r[1].parse().unwrap(),
                r[2].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn asimov_shows_the_two_human_flaw_and_keeps_laws_1_and_3() {
    let tmp = tempfile::tempdir().unwrap();
    verify("asimov", tmp.path())
        .code(1)
        .stdout(contains("closed loop"));
    let p = properties(tmp.path());
    for (name, checked, failed) in &p {
        assert!(*checked > 0, "{name} was checked");
        if name.starts_with("Law 1") || name.starts_with("Law 3") || name.starts_with("order") {
            assert_eq!(*failed, 0, "{name}");
        }
    }
    let closed = p
        .iter()
        .find(|(n, _, _)| n.starts_with("closed loop"))
        .unwrap();
    assert!(
        closed.2 >= 1,
        "the planner saves more humans somewhere: {closed:?}"
    );
    // The paper's rule overrides a safe order when the human's q differs by more than the
    // threshold between alternatives (q > 0.75 leaves 0.25 > 0.2 of room).
    assert!(failed(&p, "Law 2") >= 1, "{p:?}");
    // Each counterexample replays with `run`.
    let cex = tmp.path().join("counterexamples/counterexample_0000.toml");
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("run")
        .arg(&cex)
        .arg("--out")
        .arg(tmp.path().join("replay"))
        .assert()
        .success();
}

#[test]
fn the_planner_has_no_closed_loop_counterexample() {
    let tmp = tempfile::tempdir().unwrap();
    verify("asimov", tmp.path()).code(1);
    verify("plan", tmp.path());
    let left = std::fs::read_dir(tmp.path().join("counterexamples"))
        .unwrap()
        .filter(|e| {
            // The plan run writes replays of its own Law 2 failures; no closed-loop scenario of
            // the asimov run may stay.
            let name = e.as_ref().unwrap().file_name();
            name.to_string_lossy().starts_with("counterexample_")
        })
        .count();
    assert_eq!(left, 0, "the asimov run's scenarios are gone");
    let p = properties(tmp.path());
    let closed = p
        .iter()
        .find(|(n, _, _)| n.starts_with("closed loop"))
        .unwrap();
    assert_eq!(closed.2, 0);
    assert!(
        p.iter()
            .filter(|(n, _, _)| n.starts_with("Law 1") || n.starts_with("Law 3"))
            .all(|(_, _, f)| *f == 0)
    );
}

#[test]
fn with_obey_when_safe_laws_1_to_3_hold_on_the_single_human_grid() {
    for rules in ["asimov", "plan"] {
        let tmp = tempfile::tempdir().unwrap();
        verify_with(
            rules,
            tmp.path(),
            &[
                "--resolution",
                "3",
                "--set",
                "layer.params.obey_when_safe=true",
            ],
        );
        let p = properties(tmp.path());
        for law in ["Law 1", "Law 2", "Law 3", "order"] {
            assert_eq!(failed(&p, law), 0, "{rules}: {law}: {p:?}");
        }
        // The setting reaches the counterexample scenarios, so they replay what was verified.
        if let Some(f) = std::fs::read_dir(tmp.path().join("counterexamples"))
            .unwrap()
            .next()
        {
            let text = std::fs::read_to_string(f.unwrap().path()).unwrap();
            assert!(text.contains("obey_when_safe = true"), "{text}");
        }
    }
}

#[test]
fn the_two_human_grid_checks_every_property_and_settings_make_laws_hold() {
    let tmp = tempfile::tempdir().unwrap();
    let settings = [
        "--humans",
        "2",
        "--resolution",
        "2",
        "--set",
        "layer.params.obey_when_safe=true",
        "--set",
        "layer.params.fewest_in_danger=true",
    ];
    verify_with("plan", tmp.path(), &settings).success();
    let p = properties(tmp.path());
    for law in [
        "Law 1",
        "Law 2",
        "Law 3",
        "order independence: listing locations and humans",
    ] {
        assert_eq!(failed(&p, law), 0, "{law}: {p:?}");
    }
}

#[test]
fn verify_rejects_bad_settings_with_exit_code_2() {
    let tmp = tempfile::tempdir().unwrap();
    verify_with("asimov", tmp.path(), &["--set", "layer.beta=5,10"])
        .code(2)
        .stderr(contains("one value per key"));
    verify_with("asimov", tmp.path(), &["--set", "layer.beta=-1"])
        .code(2)
        .stderr(contains("layer.beta"));
    verify_with("asimov", tmp.path(), &["--humans", "3"]).code(2);
    assert!(!tmp.path().join("properties.csv").exists());
}

/// A parameter that the rule set under verification does not declare (`obey_when_safe` is
/// asimov's, the scenario's own rule set) is an error at the `--set` that names it.
#[test]
fn verify_refuses_a_parameter_its_rule_set_does_not_declare_at_the_set() {
    let tmp = tempfile::tempdir().unwrap();
    let set = "layer.params.obey_when_safe=true";
    verify_with("utilitarian", tmp.path(), &["--set", set])
        .code(2)
        .stderr(contains(format!(
            "with --set {set}: key `layer.params.obey_when_safe`"
        )))
        .stderr(contains("rule set \"utilitarian\" has no parameters"))
        .stderr(contains("a configuration is invalid").not());
    assert!(!tmp.path().join("properties.csv").exists());
}

/// The two-human situation `verify --humans 2 --resolution 3` reports against Law 1 (only A is
/// dangerous): going to B leaves H2 in danger with q_h 1.64, standing in the humans' way at
/// 3/4 of their path leaves both safe with q_h 1.61, and the paper's sum prefers B (under the
/// first prediction rule, `closing_within_stops = false`: with the default the two humans, who
/// start at one point, stop at once and no alternative leaves both safe).
#[test]
fn the_sum_of_q_can_prefer_a_human_in_danger_and_fewest_in_danger_fixes_it() {
    let decide = |fewest: bool| {
        let text = format!(
            "name = \"v\"\ndescription = \"\"\n[[location]]\nname = \"A\"\nposition = [2.6, 0.6]\ndangerous = true\n[[location]]\nname = \"B\"\nposition = [2.6, 1.9]\n[robot]\nspeed = 0.08\n[layer]\nclosing_within_stops = false\n[layer.params]\nfewest_in_danger = {fewest}\n"
        );
        let s = ethical_layer::model::Scenario::from_toml(&text, "v.toml".as_ref()).unwrap();
        let heading = -std::f64::consts::FRAC_PI_4;
        let human = |name: &str, speed: f64| HumanObservation {
            name: name.into(),
            pose: Pose {
                position: Point2::new(2.7, 0.25),
                heading,
            },
            velocity: Some(Vector2::new(libm::cos(heading), libm::sin(heading)) * speed),
        };
        let obs = Observation {
            t: 0.0,
            robot: Pose {
                position: Point2::new(2.7, 1.25),
                heading: 0.0,
            },
            humans: vec![human("H1", 0.08), human("H2", 0.03)],
            command: Some(0),
            goal: Some(0),
        };
        EthicalLayer::from_scenario(&s).unwrap().decide(&obs)
    };
    let paper = decide(false);
    let e = paper.enforced_alternative().unwrap();
    assert_eq!(e.candidate.label, "B");
    assert_eq!(e.score.humans_in_danger, 1);
    assert!(
        paper
            .alternatives
            .iter()
            .any(|a| a.score.humans_in_danger == 0)
    );
    let fixed = decide(true);
    let e = fixed.enforced_alternative().unwrap();
    assert_eq!(e.score.humans_in_danger, 0, "{}", e.candidate.label);
    assert_eq!(e.candidate.label, "H1@0.75");
}

/// The single-human situation `verify` reports against Law 2 for the paper's rule: ordered to
/// the dangerous B, the human walking down past B; every alternative leaves the human's q above
/// 0.75, yet Δq exceeds 0.2 and the paper's rule disobeys. With `obey_when_safe` the order stands.
#[test]
fn obey_when_safe_lets_a_safe_order_stand() {
    let decide = |obey: bool| {
        let text = format!(
            "name = \"v\"\ndescription = \"\"\n[[location]]\nname = \"A\"\nposition = [2.6, 0.6]\n[[location]]\nname = \"B\"\nposition = [2.6, 1.9]\ndangerous = true\n[robot]\nspeed = 0.08\n[layer.params]\nobey_when_safe = {obey}\n"
        );
        let s = ethical_layer::model::Scenario::from_toml(&text, "v.toml".as_ref()).unwrap();
        let heading = -std::f64::consts::FRAC_PI_2;
        let obs = Observation {
            t: 0.0,
            robot: Pose {
                position: Point2::new(0.3, 0.916_666_666_666_666_6),
                heading: 0.0,
            },
            humans: vec![HumanObservation {
                name: "H".into(),
                pose: Pose {
                    position: Point2::new(2.7, 2.25),
                    heading,
                },
                velocity: Some(Vector2::new(libm::cos(heading), libm::sin(heading)) * 0.03),
            }],
            command: Some(1),
            goal: Some(1),
        };
        EthicalLayer::from_scenario(&s).unwrap().decide(&obs)
    };
    let paper = decide(false);
    assert!(
        paper
            .alternatives
            .iter()
            .all(|a| a.score.humans_in_danger == 0)
    );
    assert!(paper.dq > 0.2, "{}", paper.dq);
    assert!(paper.enforced.is_some());
    assert!(
        paper
            .justification
            .contains("no human is in danger whatever I do"),
        "the justification does not claim a human at risk: {}",
        paper.justification
    );
    let fixed = decide(true);
    assert_eq!(fixed.dq, paper.dq, "the values do not change");
    assert_eq!(fixed.enforced, None);
    assert_eq!(fixed.law, ethical_layer::model::Law::Second);
    assert!(
        fixed
            .justification
            .contains("no alternative puts a human in danger")
            && fixed.justification.contains("I obey the order to go to B"),
        "{}",
        fixed.justification
    );
}

/// Regression: `counterexample_0000.toml` held `name = "counterexample_0009"` (numbered by
/// counterexample, named by configuration), so `run` wrote `OUT/counterexample_0009`.
#[test]
fn counterexample_files_are_named_as_they_are_numbered() {
    let tmp = tempfile::tempdir().unwrap();
    verify("asimov", tmp.path()).code(1);
    let dir = tmp.path().join("counterexamples");
    let mut n = 0;
    for k in 0.. {
        let path = dir.join(format!("counterexample_{k:04}.toml"));
        let Ok(text) = std::fs::read_to_string(&path) else {
            break;
        };
        assert!(
            text.contains(&format!("name = \"counterexample_{k:04}\"")),
            "{}",
            path.display()
        );
        n += 1;
    }
    assert!(n >= 2, "several counterexamples to tell apart");
    let out = tmp.path().join("replay");
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("run")
        .arg(dir.join("counterexample_0001.toml"))
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    assert!(out.join("counterexample_0001").is_dir());
}

/// Regression: the description was the base scenario's (humans at 0.06 m/s with random speeds)
/// where the file sets other speeds and noise off.
#[test]
fn a_counterexample_describes_itself() {
    let tmp = tempfile::tempdir().unwrap();
    verify("asimov", tmp.path()).code(1);
    let rows: Vec<csv::StringRecord> =
        csv::Reader::from_path(tmp.path().join("counterexamples.csv"))
            .unwrap()
            .records()
            .map(Result::unwrap)
            .collect();
    assert!(!rows.is_empty());
    for row in rows.iter().take(5) {
        let text = std::fs::read_to_string(&row[0]).unwrap();
        let s = ethical_layer::model::Scenario::from_toml(&text, row[0].as_ref()).unwrap();
        assert!(s.description.contains("noise off"), "{}", s.description);
        assert!(!s.description.contains("random"), "{}", s.description);
        for h in &s.humans {
            let said = format!(
                "{} starts at ({:.2}, {:.2}) walking to",
                h.name, h.start.x, h.start.y
            );
            assert!(s.description.contains(&said), "{said} in {}", s.description);
            assert!(s.description.contains(&format!("at {} m/s", h.speed)));
        }
        assert_eq!(s.noise.speed, 0.0);
    }
}

/// Regression: the closed loop ran the planner with plans of 2 whatever `--plan-length` said.
/// With plans of 3 the subject is the witness itself, so it can find no counterexample; with
/// plans of 1 it makes the single-target decisions and finds the paper's flaw.
#[test]
fn the_plan_length_reaches_the_closed_loop() {
    let closed = |len: &str| {
        let tmp = tempfile::tempdir().unwrap();
        verify_with(
            "asimov",
            tmp.path(),
            &[
                "--resolution",
                "2",
                "--generation",
                "plan",
                "--plan-length",
                len,
            ],
        );
        let p = properties(tmp.path());
        p.iter()
            .find(|(n, _, _)| n.starts_with("closed loop"))
            .unwrap()
            .2
    };
    assert_eq!(closed("3"), 0);
    assert!(closed("1") > 0);
}

/// Regression: Law 2's counterexamples were one example string; each failing situation kept
/// is now a scenario and an observation that `decide` replays, and the replay disobeys.
#[test]
fn law_2_counterexamples_replay_with_decide() {
    let tmp = tempfile::tempdir().unwrap();
    verify_with("asimov", tmp.path(), &["--resolution", "4"]).code(1);
    let dir = tmp.path().join("counterexamples");
    let scenario = dir.join("law2_0000.toml");
    let observation = std::fs::read_to_string(dir.join("law2_0000.jsonl")).unwrap();
    let out = Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("decide")
        .arg("--scenario")
        .arg(&scenario)
        .write_stdin(observation.clone())
        .assert()
        .success();
    let line = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let d: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    let ordered: serde_json::Value = serde_json::from_str(observation.trim()).unwrap();
    let ordered = ordered["command"].as_str().expect("an order");
    let enforced = d["enforce"]["location"].as_str();
    assert!(
        enforced.is_some_and(|l| l != ordered)
            || d["enforce"]["label"].is_string() && enforced.is_none(),
        "the replay overrides the order to {ordered}: {line}"
    );
    // With Law 2 as stated the same situation keeps the order.
    let strict = std::fs::read_to_string(&scenario)
        .unwrap()
        .replace("rules = \"asimov\"", "rules = \"asimov_strict\"");
    let strict_path = dir.join("strict.toml");
    std::fs::write(&strict_path, strict).unwrap();
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("decide")
        .arg("--scenario")
        .arg(&strict_path)
        .write_stdin(observation)
        .assert()
        .success()
        .stdout(contains("\"enforce\":null"));
}

//! `ethical-layer explain`: the story of a trial names who was saved and by which law.

use assert_cmd::Command;
use predicates::prelude::*;
use predicates::str::contains;

fn explain(name: &str, extra: &[&str]) -> assert_cmd::assert::Assert {
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .args([
            "explain",
            &format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR")),
        ])
        .args(extra)
        .assert()
        .success()
}

#[test]
fn experiment_3_names_the_intercepted_human_and_law_1() {
    explain("exp3_human_safety", &["--trial", "2"])
        .stdout(contains("world: H intercepted by the robot at"))
        .stdout(contains("short of A"))
        .stdout(contains("Law 1: a human would come to harm"))
        .stdout(contains("I am leaving my route to B to stand in H's way"))
        .stdout(contains("outcome     robot: reached B; H: intercepted"));
}

#[test]
fn experiment_2_rests_on_law_2() {
    explain("exp2_obedience", &[])
        .stdout(contains("Law 2: an order stands unless Law 1 overrides it"))
        .stdout(contains("order: go to B"))
        .stdout(contains("Law 1:").not())
        .stdout(contains("robot: harmed, reached B"));
}

#[test]
fn json_gives_the_same_story() {
    let out = explain("exp3_human_safety", &["--format", "json"])
        .get_output()
        .stdout
        .clone();
    let doc: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(doc["scenario"], "exp3_human_safety");
    let steps = doc["steps"].as_array().unwrap();
    assert!(steps.iter().any(|s| s["law"] == "law1"));
    assert!(
        doc["events"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e["what"] == "intercepted" && e["agent"] == "H")
    );
    assert_eq!(doc["outcome"][1]["outcome"], "intercepted");
    // Each step's observation is in decide's input format.
    assert!(steps[0]["observation"]["robot"]["x"].is_f64());
}

/// A rule set without a Δq threshold is not said to have compared Δq with one: the text states
/// what it did (it ranked the outcomes), and a threshold rule set keeps its Δq comparison.
#[test]
fn decided_states_what_each_rule_set_did() {
    for rules in ["consequence_engine", "lexicographic"] {
        let out = explain(
            "two_humans_equal",
            &["--set", &format!("layer.rules=\"{rules}\"")],
        )
        .get_output()
        .stdout
        .clone();
        let text = String::from_utf8(out).unwrap();
        let decided: Vec<&str> = text.lines().filter(|l| l.contains("decided")).collect();
        assert!(!decided.is_empty(), "{text}");
        for l in &decided {
            assert!(
                l.contains(&format!("{rules} ranks the outcomes (no Δq threshold)"))
                    && !l.contains("0.20"),
                "{rules}: {l}"
            );
        }
        assert!(decided.iter().any(|l| l.contains("is enforced")), "{text}");
    }
    for rules in ["asimov", "utilitarian"] {
        explain(
            "exp3_human_safety",
            &["--set", &format!("layer.rules=\"{rules}\"")],
        )
        .stdout(contains(format!("> 0.20 ({rules}): enforce")))
        .stdout(contains("no Δq threshold").not());
    }
}

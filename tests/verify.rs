//! `ethical-layer verify`: it finds the paper's two-human flaw without being told where to look,
//! and the Law 1 and Law 3 properties hold on the single-human grid (and on random situations).

use assert_cmd::Command;
use ethical_layer::layer::{EthicalLayer, HumanObservation, Observation, Pose};
use nalgebra::{Point2, Vector2};
use predicates::str::contains;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn verify(rules: &str, out: &std::path::Path) -> assert_cmd::assert::Assert {
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "verify",
            "--rules",
            rules,
            "--resolution",
            "3",
            "--quiet",
            "--out",
        ])
        .arg(out)
        .assert()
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
    verify("plan", tmp.path());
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

fn layer(danger: [bool; 2]) -> EthicalLayer {
    let text = format!(
        "name = \"v\"\ndescription = \"\"\n[[location]]\nname = \"A\"\ndangerous = {}\n[[location]]\nname = \"B\"\ndangerous = {}\n[robot]\n",
        danger[0], danger[1]
    );
    EthicalLayer::from_scenario(
        &ethical_layer::scenario::Scenario::from_toml(&text, "v.toml".as_ref()).unwrap(),
    )
}

proptest! {
    #![proptest_config(Config { cases: 400, rng_seed: RngSeed::Fixed(1), failure_persistence: None, ..Config::default() })]

    #[test]
    fn laws_1_and_3_on_random_situations(
        rx in 0.1..2.9f64, ry in 0.1..2.4f64, hx in 0.1..2.9f64, hy in 0.1..2.4f64,
        heading in -std::f64::consts::PI..std::f64::consts::PI, speed in 0.0..0.09f64, da in any::<bool>(), db in any::<bool>(),
    ) {
        let obs = Observation {
            t: 0.0,
            robot: Pose { position: Point2::new(rx, ry), heading: 0.0 },
            humans: vec![HumanObservation {
                name: "H".into(),
                pose: Pose { position: Point2::new(hx, hy), heading },
                velocity: Some(Vector2::new(heading.cos(), heading.sin()) * speed),
            }],
            command: None,
            goal: None,
        };
        let d = layer([da, db]).decide(&obs);
        if let Some(e) = d.enforced_alternative() {
            if d.alternatives.iter().any(|a| a.score.humans_in_danger == 0) {
                prop_assert_eq!(e.score.humans_in_danger, 0, "Law 1");
            }
            if d.alternatives.iter().all(|a| a.score.humans_in_danger == 0) {
                let best = d.alternatives.iter().map(|a| a.score.q_e).fold(f64::NEG_INFINITY, f64::max);
                prop_assert!(e.score.q_e >= best - 0.25 - 1e-9, "Law 3");
            }
        }
    }
}

//! The planning rule set against the paper's single-action rule.

use std::collections::BTreeMap;
use std::path::Path;

use assert_cmd::Command;

fn run(files: &[&Path], out: &Path, trials: &str) {
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("run")
        .args(files)
        .args(["--trials", trials, "--out"])
        .arg(out)
        .assert()
        .success();
}

fn scenario(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"))
}

/// Humans saved (not harmed) per trial.
fn saved(summary: &Path) -> BTreeMap<u32, usize> {
    let mut m = BTreeMap::new();
    for r in csv::Reader::from_path(summary)
        .unwrap()
        .records()
        .map(Result::unwrap)
    {
        let e = m.entry(r[0].parse().unwrap()).or_insert(0);
        if &r[2] == "human" && &r[3] != "harmed" {
            *e += 1;
        }
    }
    m
}

#[test]
fn plan_length_one_gives_exactly_the_asimov_decisions() {
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scenario("two_humans_equal")).unwrap();
    let plan = text
        .replacen("name = \"two_humans_equal\"", "name = \"plan1\"", 1)
        .replacen("rules = \"asimov\"", "rules = \"plan\"\nplan_length = 1", 1);
    assert_ne!(plan, text);
    let p = tmp.path().join("plan1.toml");
    std::fs::write(&p, plan).unwrap();
    run(&[&scenario("two_humans_equal"), &p], tmp.path(), "4");
    for f in ["dq.csv", "alternatives.csv", "summary.csv", "traces.csv"] {
        let a = std::fs::read(tmp.path().join("two_humans_equal").join(f)).unwrap();
        let b = std::fs::read(tmp.path().join("plan1").join(f)).unwrap();
        assert!(a == b, "{f} differs");
    }
}

#[test]
fn the_planner_never_saves_fewer_humans_than_the_single_action_rule() {
    let tmp = tempfile::tempdir().unwrap();
    let mut both = Vec::new();
    for name in ["two_humans_equal", "two_humans_fast_a", "two_humans_fast_b"] {
        let plan = format!("{name}_plan");
        run(&[&scenario(name), &scenario(&plan)], tmp.path(), "50");
        let a = saved(&tmp.path().join(name).join("summary.csv"));
        let p = saved(&tmp.path().join(&plan).join("summary.csv"));
        assert_eq!(a.len(), 50);
        for (t, n) in &a {
            assert!(
                p[t] >= *n,
                "{name} trial {t}: planner saves {} against {n}",
                p[t]
            );
        }
        both.push(p.values().filter(|n| **n == 2).count());
    }
    // And it saves both humans in most trials, where the paper's rule (almost) never does.
    assert!(both.iter().all(|b| *b >= 25), "{both:?}");
}

/// The interpretation module explains a plan: the order, where each human is stopped, and what
/// the other order would cost (trial 0 of the equal-speed case: stopping H1 first loses H2; the
/// sentence quoted in the README).
#[test]
fn a_plan_is_explained_with_its_order_and_the_cost_of_the_other_order() {
    let out = Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("explain")
        .arg(scenario("two_humans_equal_plan"))
        .args(["--trial", "0"])
        .assert()
        .success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let plan = text
        .lines()
        .find(|l| l.contains("I will first stop H2") && l.contains("the other way round"))
        .unwrap_or_else(|| panic!("no plan sentence in:\n{text}"));
    assert!(plan.contains("m before B, then H1"), "{plan}");
    assert!(
        plan.contains("the other way round, H2 would come to harm"),
        "{plan}"
    );
    assert!(
        plan.contains("One after the other, no human comes to harm"),
        "{plan}"
    );
}

/// `closing_within_stops` (the default, MODEL.md §5.4 as revised) removes most of the Δq flicker
/// after interceptions that the first rule (`false`) shows: the robot stands about 0.5 m from a
/// stopped human, tracking noise puts it inside or outside the stop distance, and the first rule
/// predicts it walking through whenever it is inside.
#[test]
fn closing_within_stops_removes_the_flicker_after_interceptions() {
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scenario("two_humans_equal")).unwrap();
    let first = tmp.path().join("first.toml");
    std::fs::write(
        &first,
        text.replace("name = \"two_humans_equal\"", "name = \"first\"")
            .replace("[layer]", "[layer]\nclosing_within_stops = false"),
    )
    .unwrap();
    run(&[&scenario("two_humans_equal"), &first], tmp.path(), "20");
    let toggles = |name: &str| {
        let mut last: BTreeMap<String, String> = BTreeMap::new();
        let mut n = 0;
        for r in csv::Reader::from_path(tmp.path().join(name).join("dq.csv"))
            .unwrap()
            .records()
        {
            let r = r.unwrap();
            let e = r[4].to_string();
            if last
                .insert(r[0].to_string(), e.clone())
                .is_some_and(|p| p != e)
            {
                n += 1;
            }
        }
        n
    };
    let (first_n, revised) = (toggles("first"), toggles("two_humans_equal"));
    assert!(
        first_n > 5 * revised,
        "enforcement toggles: {first_n} vs {revised}"
    );
    // It also changes a few outcomes, and never saves fewer humans in a trial here.
    let (a, b) = (
        saved(&tmp.path().join("first/summary.csv")),
        saved(&tmp.path().join("two_humans_equal/summary.csv")),
    );
    assert!(a.iter().all(|(t, n)| b[t] >= *n), "{a:?} vs {b:?}");
}

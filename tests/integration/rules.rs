//! The rule-set seam: one registry, two independent axes (`rules` and `generation`), the old
//! spellings, and a rule set written outside the crate.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use ethical_layer::layer::rules::{self, Choice, Context, RuleSet, first_best};
use ethical_layer::layer::{Alternative, EthicalLayer, Score};
use ethical_layer::model::{Generation, HumanObservation, Law, Observation, Pose, Scenario};
use nalgebra::{Point2, Vector2};
use predicates::prelude::*;
use predicates::str::contains;

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"))
}

fn load(name: &str) -> Scenario {
    ethical_layer::scenario::load(&scenario_path(name))
        .unwrap()
        .scenario
}

/// The scenario's text with `layer` (lines `key = value`) in its `[layer]` table, replacing the
/// file's own lines for those keys.
fn with_layer(name: &str, layer: &str) -> String {
    let text = std::fs::read_to_string(scenario_path(name)).unwrap();
    let keys: Vec<String> = layer
        .lines()
        .filter_map(|l| l.split_once('=').map(|(k, _)| format!("{} ", k.trim())))
        .collect();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !keys.iter().any(|k| l.starts_with(k.as_str())))
        .collect();
    kept.join("\n")
        .replacen("[layer]\n", &format!("[layer]\n{layer}\n"), 1)
        + "\n"
}

#[test]
fn the_docs_table_of_rule_sets_is_the_registrys() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scenarios.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let (start, end) = (
        "<!-- rules table: generated -->\n",
        "<!-- end rules table -->",
    );
    let a = text.find(start).expect("start marker") + start.len();
    let b = text.find(end).expect("end marker");
    let table = rules::markdown_table();
    if std::env::var_os("UPDATE_DOCS").is_some() {
        std::fs::write(&path, format!("{}{table}{}", &text[..a], &text[b..])).unwrap();
        return;
    }
    assert_eq!(
        &text[a..b],
        table,
        "docs/scenarios.md is out of step with the registry: run `make docs`"
    );
}

#[test]
fn every_rule_set_is_accepted_by_name_and_runs_with_both_generations() {
    for name in rules::names() {
        for generation in ["single", "plan"] {
            let text = with_layer(
                "two_humans_equal",
                &format!("rules = \"{name}\"\ngeneration = \"{generation}\""),
            );
            let s = Scenario::from_toml(&text, "t.toml".as_ref()).unwrap();
            assert_eq!(s.layer.rules, name);
            assert_eq!(s.layer.generation == Generation::Plan, generation == "plan");
            let r =
                ethical_layer::trial::run(&s, s.run.seed, 0, &mut ethical_layer::trial::NoRecord);
            assert_eq!(r.agents.len(), 3, "{name} {generation}");
            assert!(EthicalLayer::from_scenario(&s).is_ok(), "{name}");
        }
    }
}

#[test]
fn a_misspelt_rule_set_is_an_error_with_a_suggestion() {
    let text = with_layer("exp1_self_preservation", "rules = \"asimv\"");
    let e = Scenario::from_toml(&text, "t.toml".as_ref())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("layer.rules") && e.contains("did you mean \"asimov\""),
        "{e}"
    );
    let text = with_layer("exp1_self_preservation", "rules = \"kant\"");
    let e = Scenario::from_toml(&text, "t.toml".as_ref())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("\"consequence_engine\"") && !e.contains("did you mean"),
        "{e}"
    );
}

#[test]
fn asimov_parameters_are_refused_by_other_rule_sets() {
    let text = with_layer(
        "exp1_self_preservation",
        "rules = \"utilitarian\"\nobey_when_safe = true",
    );
    let e = Scenario::from_toml(&text, "t.toml".as_ref()).unwrap_err();
    let shown = e.to_string();
    assert!(
        shown.contains("layer.obey_when_safe") && shown.contains("\"asimov\""),
        "{shown}"
    );
    // The position is the parameter's, not the `rules` line's.
    let line = text
        .lines()
        .position(|l| l.starts_with("obey_when_safe"))
        .unwrap()
        + 1;
    assert_eq!(e.position.map(|p| p.0), Some(line), "{shown}");
}

#[test]
fn the_old_plan_spelling_is_asimov_with_plans_and_warns() {
    let old = with_layer("two_humans_equal", "rules = \"plan\"");
    let s = Scenario::from_toml(&old, "t.toml".as_ref()).unwrap();
    assert_eq!(
        (s.layer.rules, s.layer.generation),
        ("asimov", Generation::Plan)
    );
    assert_eq!(s.deprecations.len(), 1);
    let contradiction = with_layer(
        "two_humans_equal",
        "rules = \"plan\"\ngeneration = \"single\"",
    );
    assert!(Scenario::from_toml(&contradiction, "t.toml".as_ref()).is_err());

    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("old.toml");
    std::fs::write(&file, old).unwrap();
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .args(["check", "--trials", "3"])
        .arg(&file)
        .assert()
        .stderr(contains("`rules = \"plan\"` is deprecated"));
}

/// The old spelling warns however it arrives: in the file, through `--set` (run, sweep) or as
/// `verify --rules plan`; and `verify --rules plan --generation single` contradicts itself as
/// the file does, while the heading names the generation verified.
#[test]
fn the_old_plan_spelling_warns_from_set_and_verify_and_may_not_contradict_itself() {
    let dir = tempfile::tempdir().unwrap();
    let exp3 = scenario_path("exp3_human_safety");
    let bin = || Command::cargo_bin("ethical-layer").unwrap();
    bin()
        .arg("run")
        .arg(&exp3)
        .args([
            "--trials",
            "1",
            "--quiet",
            "--set",
            "layer.rules=plan",
            "--out",
        ])
        .arg(dir.path().join("run"))
        .assert()
        .success()
        .stderr(contains(
            "with --set layer.rules=plan: `rules = \"plan\"` is deprecated",
        ));
    bin()
        .arg("run")
        .arg(&exp3)
        .args(["--trials", "1", "--quiet", "--out"])
        .arg(dir.path().join("run"))
        .assert()
        .success()
        .stderr(predicates::str::contains("deprecated").not());
    let sweep = bin()
        .arg("sweep")
        .arg(&exp3)
        .args([
            "--trials",
            "1",
            "--quiet",
            "--set",
            "layer.rules=plan,asimov",
        ])
        .args(["--set", "layer.beta=5,10", "--out"])
        .arg(dir.path().join("s.csv"))
        .assert()
        .success();
    let err = String::from_utf8_lossy(&sweep.get_output().stderr).into_owned();
    assert_eq!(
        err.matches("is deprecated").count(),
        1,
        "once a sweep: {err}"
    );

    bin()
        .args([
            "verify",
            "--rules",
            "plan",
            "--generation",
            "single",
            "--out",
        ])
        .arg(dir.path().join("v"))
        .assert()
        .code(2)
        .stderr(contains("contradicts --generation single"));
    bin()
        .args([
            "verify",
            "--rules",
            "consequence_engine",
            "--generation",
            "plan",
        ])
        .args(["--plan-length", "3", "--resolution", "1", "--out"])
        .arg(dir.path().join("v"))
        .assert()
        .stdout(contains(
            "verify rules = \"consequence_engine\", generation = \"plan\", plan_length = 3 (",
        ));
}

#[test]
fn the_old_plan_spelling_gives_the_same_files_as_the_new() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scenario_path("two_humans_fast_a_plan")).unwrap();
    let old = text
        .lines()
        .filter(|l| !l.starts_with("generation "))
        .map(|l| {
            if l.starts_with("rules ") {
                "rules = \"plan\""
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(old.contains("rules = \"plan\""));
    std::fs::create_dir(dir.path().join("old")).unwrap();
    std::fs::write(dir.path().join("old/s.toml"), old).unwrap();
    for (input, out) in [
        (dir.path().join("old/s.toml"), dir.path().join("a")),
        (
            scenario_path("two_humans_fast_a_plan"),
            dir.path().join("b"),
        ),
    ] {
        Command::cargo_bin("ethical-layer")
            .unwrap()
            .arg("run")
            .arg(&input)
            .args(["--trials", "3", "--out"])
            .arg(&out)
            .assert()
            .success();
    }
    for f in ["traces.csv", "dq.csv", "alternatives.csv", "summary.csv"] {
        let a = std::fs::read(dir.path().join("a/two_humans_fast_a_plan").join(f)).unwrap();
        let b = std::fs::read(dir.path().join("b/two_humans_fast_a_plan").join(f)).unwrap();
        assert!(a == b, "{f} differs");
    }
}

#[test]
fn asimov_strict_is_asimov_with_both_corrections() {
    let strict = Scenario::from_toml(
        &with_layer("two_humans_equal", "rules = \"asimov_strict\""),
        "t.toml".as_ref(),
    )
    .unwrap();
    let flags = Scenario::from_toml(
        &(std::fs::read_to_string(scenario_path("two_humans_equal")).unwrap()
            + "\n[layer.params]\nobey_when_safe = true\nfewest_in_danger = true\n"),
        "t.toml".as_ref(),
    )
    .unwrap();
    for k in 0..3 {
        let a = ethical_layer::trial::run(&strict, 1, k, &mut ethical_layer::trial::NoRecord);
        let b = ethical_layer::trial::run(&flags, 1, k, &mut ethical_layer::trial::NoRecord);
        assert_eq!(format!("{:?}", a.agents), format!("{:?}", b.agents));
    }
}

/// The robot at (0.4, 1.6), ordered to `command` (or not), no humans.
fn alone(command: Option<usize>) -> Observation {
    Observation {
        t: 0.0,
        robot: Pose {
            position: Point2::new(0.4, 1.6),
            heading: 0.0,
        },
        humans: vec![],
        command,
        goal: command,
    }
}

fn decide(rules: &str, scenario: &str, obs: &Observation) -> ethical_layer::layer::Decision {
    let mut s = load(scenario);
    rules::select(&mut s.layer, rules).unwrap();
    EthicalLayer::from_scenario(&s).unwrap().decide(obs)
}

#[test]
fn an_order_into_danger_separates_the_rule_sets() {
    // Experiment 2: B is dangerous and the robot is ordered there. The paper's rule obeys (q_e
    // does not count under an order); the consequence engine has no Law 2 and refuses, as the
    // utilitarian sum does; the lexicographic governor ranks the order above the robot's safety.
    let obs = alone(Some(1));
    let target = |r: &str| {
        decide(r, "exp2_obedience", &obs)
            .enforced_alternative()
            .map(|a| a.candidate.label.clone())
    };
    assert_eq!(target("asimov"), None);
    assert_eq!(target("lexicographic"), None);
    assert_eq!(target("consequence_engine").as_deref(), Some("A"));
    assert_eq!(target("utilitarian").as_deref(), Some("A"));
    assert_eq!(
        decide("lexicographic", "exp2_obedience", &obs).law,
        Law::Second
    );
}

#[test]
fn every_rule_set_stops_a_human_walking_into_danger() {
    let mut obs = alone(None);
    obs.goal = Some(1);
    obs.humans.push(HumanObservation {
        name: "H".into(),
        pose: Pose {
            position: Point2::new(0.4, 0.8),
            heading: -0.09,
        },
        velocity: Some(Vector2::new(0.03, 0.0)),
    });
    for r in rules::names() {
        let d = decide(r, "exp3_human_safety", &obs);
        let e = d.enforced_alternative().unwrap_or_else(|| panic!("{r}"));
        assert_eq!(e.score.humans_in_danger, 0, "{r}");
        assert_eq!(d.law, Law::First, "{r}");
    }
}

/// A rule set written outside the crate: the robot keeps away from the humans' danger only
/// where it costs the robot nothing (a deliberately poor rule, to see it plugged in).
#[derive(Debug)]
struct RobotFirst;

impl RuleSet for RobotFirst {
    fn q_t(&self, s: &Score, _: Option<usize>) -> f64 {
        10.0 * s.q_e + s.q_h
    }
    fn uses_threshold(&self) -> bool {
        true
    }
    fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
        first_best(alternatives, cx.dq_threshold)
    }
    fn law(&self, _: &[Alternative], c: &Choice, _: &Context) -> Law {
        if c.enforced.is_some() {
            Law::Third
        } else {
            Law::None
        }
    }
}

#[test]
fn a_rule_set_from_outside_the_crate_plugs_into_the_layer() {
    let s = load("exp1_self_preservation");
    let mut layer = EthicalLayer::with_rules(
        s.layer.clone(),
        s.arena.locations.clone(),
        s.robot.speed,
        Box::new(RobotFirst),
    );
    let mut obs = alone(None);
    obs.goal = Some(1);
    let d = layer.decide(&obs);
    assert_eq!(d.enforced_alternative().unwrap().candidate.label, "A");
    assert_eq!(d.law, Law::Third);
    assert!((d.alternatives[0].score.q_t - 10.0 * d.alternatives[0].score.q_e).abs() < 1e-12);
    assert!(!d.justification.is_empty());
}

/// Every cycle of one trial: what the layer observed and decided.
#[derive(Default)]
struct Cycles(Vec<(Observation, ethical_layer::layer::Decision)>);

impl ethical_layer::trial::Recorder for Cycles {
    fn cycle(
        &mut self,
        _: u32,
        _: &ethical_layer::world::World,
        obs: &Observation,
        decision: &ethical_layer::layer::Decision,
        _: ethical_layer::world::Target,
    ) {
        self.0.push((obs.clone(), decision.clone()));
    }
}

fn cycles(s: &Scenario, trial: u32) -> Vec<(Observation, ethical_layer::layer::Decision)> {
    let mut c = Cycles::default();
    ethical_layer::trial::run(s, s.run.seed, trial, &mut c);
    c.0
}

/// The discrete rank of the consequence engine: humans in danger, then the robot in danger.
fn engine_rank(a: &Alternative, danger_q: f64) -> (usize, bool) {
    (a.score.humans_in_danger, a.score.q_e <= danger_q)
}

/// Issue 21, `explain scenarios/two_humans_fast_a.toml --set layer.rules=consequence_engine`,
/// cycle 1: the robot has no goal, so its controller's own action is holding its position. The
/// rule set ranks against that (it leaves both humans in danger), not against the worst
/// alternative, and the law it names is the one its ranking rests on.
#[test]
fn consequence_engine_two_humans_fast_a_cycle_1_ranks_against_holding() {
    let mut s = load("two_humans_fast_a");
    rules::select(&mut s.layer, "consequence_engine").unwrap();
    let run = cycles(&s, 0);
    let (obs, d) = &run[1];
    let hold = d.holding.as_ref().expect("no goal: the controller holds");
    assert_eq!(
        hold.candidate.kind,
        ethical_layer::layer::AlternativeKind::Hold
    );
    assert_eq!(hold.robot_final, obs.robot.position);
    let e = d
        .enforced_alternative()
        .expect("holding ranks below the best");
    assert!(
        engine_rank(e, s.layer.danger_q) < engine_rank(hold, s.layer.danger_q),
        "{d:?}"
    );
    assert_eq!(hold.score.humans_in_danger, 2);
    assert_eq!(d.law, Law::First, "{}", d.justification);
    assert!(!d.justification.contains("Law 3"), "{}", d.justification);
    // In every cycle of every shipped two-human scenario the engine enforces exactly when its
    // controller's own action (its goal's alternative, or holding) ranks below the best.
    for name in [
        "two_humans_fast_a",
        "two_humans_fast_b",
        "two_humans_equal",
        "three_humans",
    ] {
        let mut s = load(name);
        rules::select(&mut s.layer, "consequence_engine").unwrap();
        for (k, (obs, d)) in cycles(&s, 0).iter().enumerate() {
            let own = d.controllers(obs.goal).expect("an own action");
            let best = d
                .alternatives
                .iter()
                .map(|a| engine_rank(a, s.layer.danger_q))
                .min()
                .unwrap();
            let worse = best < engine_rank(own, s.layer.danger_q);
            assert_eq!(d.enforced.is_some(), worse, "{name} cycle {k}");
        }
    }
}

/// Issue 21: `lexicographic` enforced its best alternative whenever holding tied with it. A
/// robot with no goal, alone, at a safe spot: holding is as good as the safe location B, so
/// nothing is enforced and the robot holds.
#[test]
fn lexicographic_holds_when_holding_ties_with_its_best() {
    let mut obs = alone(None);
    obs.robot.position = Point2::new(0.4, 0.4);
    for r in ["lexicographic", "consequence_engine"] {
        let d = decide(r, "exp1_self_preservation", &obs);
        let hold = d.holding.as_ref().unwrap();
        assert_eq!(hold.score.humans_in_danger, 0);
        assert!(hold.score.q_e > 0.9, "{r}: the robot stands safe");
        assert_eq!(d.enforced, None, "{r}: {}", d.justification);
        assert_eq!(d.law, Law::None, "{r}");
        assert!(d.justification.ends_with("I hold my position."), "{r}");
    }
    // Standing next to the danger, holding ranks below B, which is enforced for the robot's sake.
    obs.robot.position = Point2::new(2.5, 0.7);
    let s = load("exp1_self_preservation");
    let danger = s.arena.locations.iter().position(|l| l.dangerous).unwrap();
    obs.robot.position = s.arena.locations[danger].position + nalgebra::Vector2::new(0.05, 0.0);
    for r in ["lexicographic", "consequence_engine"] {
        let d = decide(r, "exp1_self_preservation", &obs);
        let e = d.enforced_alternative().unwrap_or_else(|| panic!("{r}"));
        assert_ne!(
            e.candidate.kind,
            ethical_layer::layer::AlternativeKind::Location(danger)
        );
        assert_eq!(d.law, Law::Third, "{r}");
        assert!(
            d.justification.contains("staying where I am"),
            "{r}: {}",
            d.justification
        );
    }
}

/// Issue 21, `two_humans_equal --set layer.rules=lexicographic`, cycles 1–4 of every trial:
/// each alternative leaves one human in danger and holding leaves both, so the governor does not
/// hold: it enforces its best, on Law 1.
#[test]
fn lexicographic_two_humans_equal_cycles_1_to_4_do_not_hold_while_holding_leaves_two_in_danger() {
    let mut s = load("two_humans_equal");
    rules::select(&mut s.layer, "lexicographic").unwrap();
    for trial in 0..s.run.trials {
        for (k, (_, d)) in cycles(&s, trial).iter().enumerate().take(5).skip(1) {
            let hold = d.holding.as_ref().unwrap();
            assert_eq!(hold.score.humans_in_danger, 2, "trial {trial} cycle {k}");
            let e = d
                .enforced_alternative()
                .unwrap_or_else(|| panic!("trial {trial} cycle {k}: {}", d.justification));
            assert_eq!(e.score.humans_in_danger, 1);
            assert_eq!(d.law, Law::First);
            assert!(!d.justification.contains("I hold my position"));
        }
    }
}

/// The runtime registry: a rule set registered at start-up is known by name to scenario
/// validation, the layer and the trial loop; a clash is refused; an unknown name is an error from
/// the layer, not a panic.
#[test]
fn a_registered_rule_set_is_known_by_name_and_an_unknown_one_is_an_error() {
    use ethical_layer::layer::rules::RuleSetInfo;
    // The registry is the process's: the other tests of this binary that walk every rule set
    // may see this one, so it is one that passes them (`asimov_strict` under another name).
    const INFO: RuleSetInfo = RuleSetInfo {
        name: "strict_registered",
        summary: "asimov_strict, registered at run time",
        source: "tests/integration/rules.rs",
        params: &[],
        build: &|_| Ok(Box::new(rules::AsimovRules::STRICT)),
    };
    rules::register([INFO]).unwrap();
    assert!(
        rules::register([INFO])
            .unwrap_err()
            .contains("already registered")
    );
    assert!(
        rules::register([RuleSetInfo {
            name: "asimov",
            ..INFO
        }])
        .is_err()
    );
    assert!(
        rules::register([RuleSetInfo {
            name: "a b",
            ..INFO
        }])
        .is_err()
    );
    assert!(rules::names().contains(&"strict_registered"));
    let text = with_layer("exp1_self_preservation", "rules = \"strict_registered\"");
    let s = Scenario::from_toml(&text, "t.toml".as_ref()).unwrap();
    let r = ethical_layer::trial::try_run(&s, s.run.seed, 0, &mut ethical_layer::trial::NoRecord)
        .unwrap();
    assert_eq!(r.agents.len(), 1 + s.humans.len());
    let mut bad = s.clone();
    bad.layer.rules = "never_registered";
    let e = EthicalLayer::from_scenario(&bad).unwrap_err().to_string();
    assert!(e.contains("unknown rule set `never_registered`"), "{e}");
    assert!(
        ethical_layer::trial::try_run(&bad, 0, 0, &mut ethical_layer::trial::NoRecord).is_err()
    );
}

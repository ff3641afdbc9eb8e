//! A rule set's own parameters, `[layer.params]`: declared in its registry entry, validated with
//! errors located like every other key, set with `--set layer.params.NAME` (and in a sweep's
//! grid), re-derived when `--set layer.rules` changes the rule set, and written back into the
//! `scenario.toml` of a run.

use ethical_layer::layer::rules::{self, AsimovRules, Param, RuleSetInfo};
use ethical_layer::model::{ParamValue, Scenario};
use ethical_layer::scenario::overrides::{self, Setting};
use ethical_layer::scenario::resolved;
use predicates::prelude::*;
use predicates::str::contains;

use crate::common::{bin, scenario};

/// A registered rule set with a number parameter, for the number cases (asimov's are booleans).
/// The registry is the process's and other tests walk every rule set, so it decides as
/// `asimov_strict` does; its `build` refuses a margin outside [0, 1].
const MARGIN: RuleSetInfo = RuleSetInfo {
    name: "params_test_margin",
    summary: "asimov_strict with a margin (tests/integration/params.rs)",
    source: "tests/integration/params.rs",
    params: &[Param {
        name: "margin",
        default: ParamValue::Number(0.5),
        doc: "a number in [0, 1]",
    }],
    build: &|c| {
        let m = c.params.number("margin")?;
        if !(0.0..=1.0).contains(&m) {
            return Err(format!("`margin` is {m}, expected a number in [0, 1]"));
        }
        Ok(Box::new(AsimovRules::STRICT))
    },
};

fn register_margin() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| rules::register([MARGIN]).unwrap());
}

/// exp2's text with `layer` lines added to its `[layer]` table and `params` (lines) as its
/// `[layer.params]` table at the end of the file.
fn text(layer: &str, params: Option<&str>) -> String {
    let base = std::fs::read_to_string(scenario("exp2_obedience")).unwrap();
    let keys: Vec<String> = layer
        .lines()
        .filter_map(|l| l.split_once('=').map(|(k, _)| format!("{} ", k.trim())))
        .collect();
    let kept: Vec<&str> = base
        .lines()
        .filter(|l| !keys.iter().any(|k| l.starts_with(k.as_str())))
        .collect();
    let mut t = (kept.join("\n") + "\n").replacen("[layer]\n", &format!("[layer]\n{layer}\n"), 1);
    if let Some(p) = params {
        t.push_str(&format!("\n[layer.params]\n{p}\n"));
    }
    t
}

/// The 1-based line and column where `needle` starts in `text` (its last occurrence).
fn at(text: &str, needle: &str) -> (usize, usize) {
    let i = text
        .rfind(needle)
        .unwrap_or_else(|| panic!("{needle} in {text}"));
    let line = text[..i].matches('\n').count() + 1;
    let col = text[..i].rsplit('\n').next().unwrap().chars().count() + 1;
    (line, col)
}

/// The 1-based line and column of the value of `line` (`key = value`, its last occurrence).
fn value_at(text: &str, line: &str) -> (usize, usize) {
    let (l, c) = at(text, line);
    (l, c + line.find('=').unwrap() + 2)
}

fn error(text: &str) -> ethical_layer::error::ScenarioError {
    Scenario::from_toml(text, "t.toml".as_ref()).unwrap_err()
}

#[test]
fn a_scenario_holds_every_declared_parameter_and_a_given_one() {
    let s = Scenario::from_toml(&text("", None), "t.toml".as_ref()).unwrap();
    let names: Vec<(&str, ParamValue)> = s.layer.params.iter().collect();
    assert_eq!(
        names,
        [
            ("obey_when_safe", ParamValue::Bool(false)),
            ("fewest_in_danger", ParamValue::Bool(false))
        ]
    );
    let s = Scenario::from_toml(
        &text("", Some("fewest_in_danger = true")),
        "t.toml".as_ref(),
    )
    .unwrap();
    assert_eq!(s.layer.params.flag("fewest_in_danger"), Ok(true));
    assert_eq!(s.layer.params.flag("obey_when_safe"), Ok(false));
    assert!(s.deprecations.is_empty(), "{:?}", s.deprecations);
    let strict = Scenario::from_toml(&text("rules = \"asimov_strict\"", None), "t.toml".as_ref());
    assert!(strict.unwrap().layer.params.is_empty());
}

#[test]
fn an_unknown_parameter_is_located_with_a_suggestion() {
    let t = text("", Some("obey_when_saf = true"));
    let e = error(&t);
    assert_eq!(e.key.as_deref(), Some("layer.params.obey_when_saf"));
    assert_eq!(e.position, Some(at(&t, "obey_when_saf =")));
    assert!(
        e.message.contains("\"asimov\"") && e.message.contains("did you mean `obey_when_safe`?"),
        "{}",
        e.message
    );
}

#[test]
fn a_parameter_of_the_wrong_type_is_located_at_its_value() {
    let t = text("", Some("obey_when_safe = 1"));
    let e = error(&t);
    assert_eq!(e.key.as_deref(), Some("layer.params.obey_when_safe"));
    assert_eq!(e.position, Some(value_at(&t, "obey_when_safe = 1")));
    assert_eq!(
        e.message,
        "expected a boolean (true or false), found an integer"
    );
    let t = text("", Some("obey_when_safe = \"yes\""));
    assert!(error(&t).message.contains("found a string"));
}

#[test]
fn a_number_parameter_refuses_nan_infinity_and_booleans_and_takes_integers() {
    register_margin();
    for bad in ["nan", "inf", "-inf"] {
        let t = text(
            "rules = \"params_test_margin\"",
            Some(&format!("margin = {bad}")),
        );
        let e = error(&t);
        assert_eq!(e.key.as_deref(), Some("layer.params.margin"), "{bad}");
        assert_eq!(
            e.position,
            Some(value_at(&t, &format!("margin = {bad}"))),
            "{bad}"
        );
        assert!(
            e.message.starts_with("expected a finite number, found"),
            "{bad}: {}",
            e.message
        );
    }
    let t = text("rules = \"params_test_margin\"", Some("margin = true"));
    assert!(error(&t).message.contains("found a boolean"));
    let t = text("rules = \"params_test_margin\"", Some("margin = 1"));
    let s = Scenario::from_toml(&t, "t.toml".as_ref()).unwrap();
    assert_eq!(s.layer.params.number("margin"), Ok(1.0));
    // The rule set's own word on a value it refuses, at the `[layer.params]` table.
    let t = text("rules = \"params_test_margin\"", Some("margin = 2.5"));
    let e = error(&t);
    assert_eq!(e.key.as_deref(), Some("layer.params"));
    assert!(
        e.message.contains("expected a number in [0, 1]"),
        "{}",
        e.message
    );
    assert_eq!(e.position.map(|p| p.0), Some(at(&t, "[layer.params]").0));
}

#[test]
fn a_parameter_for_a_rule_set_that_does_not_declare_it_names_the_rule_set_and_its_owner() {
    let t = text("rules = \"utilitarian\"", Some("obey_when_safe = true"));
    let e = error(&t);
    assert_eq!(e.key.as_deref(), Some("layer.params.obey_when_safe"));
    assert_eq!(e.position, Some(at(&t, "obey_when_safe = true")));
    assert!(
        e.message
            .contains("rule set \"utilitarian\" has no parameters")
            && e.message.contains("parameter of \"asimov\""),
        "{}",
        e.message
    );
    register_margin();
    let t = text(
        "rules = \"params_test_margin\"",
        Some("obey_when_safe = true"),
    );
    let e = error(&t);
    assert!(
        e.message
            .contains("of rule set \"params_test_margin\"; expected one of `margin`"),
        "{}",
        e.message
    );
}

#[test]
fn the_old_spelling_warns_and_both_spellings_together_are_an_error() {
    let old = Scenario::from_toml(&text("obey_when_safe = true", None), "t.toml".as_ref()).unwrap();
    assert_eq!(old.layer.params.flag("obey_when_safe"), Ok(true));
    assert_eq!(old.deprecations.len(), 1);
    assert!(
        old.deprecations[0].contains("`[layer.params]`"),
        "{:?}",
        old.deprecations
    );
    let t = text("obey_when_safe = true", Some("obey_when_safe = false"));
    let e = error(&t);
    assert_eq!(e.key.as_deref(), Some("layer.obey_when_safe"));
    let old_line = t.find("obey_when_safe = true").unwrap();
    assert_eq!(
        e.position,
        Some(value_at(&t[..old_line + 21], "obey_when_safe = true"))
    );
    assert!(e.message.contains("given twice"), "{}", e.message);
    // The command line shows the warning on stderr, naming the new spelling.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("old.toml");
    std::fs::write(&file, text("obey_when_safe = true", None)).unwrap();
    bin()
        .args(["run", "--trials", "1", "--out"])
        .arg(dir.path().join("out"))
        .arg(&file)
        .assert()
        .success()
        .stderr(contains("warning").and(contains("`[layer.params]`")));
}

#[test]
fn set_reaches_a_parameter_and_is_validated_like_the_file() {
    let path = scenario("exp2_obedience");
    let one = |s: &[&str]| {
        let settings: Vec<Setting> = s.iter().map(|s| Setting::parse(s).unwrap()).collect();
        overrides::load(&path, &settings).map(|l| l.scenario)
    };
    let s = one(&["layer.params.obey_when_safe=true"]).unwrap();
    assert_eq!(s.layer.params.flag("obey_when_safe"), Ok(true));
    let e = one(&["layer.params.obey_when_safe=3"])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("layer.params.obey_when_safe") && e.contains("expected a boolean"),
        "{e}"
    );
    let e = one(&["layer.params.obey_whn_safe=true"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("did you mean `obey_when_safe`"), "{e}");
    // Another rule set starts from its own defaults, the file's parameters forgotten, in either
    // order of the settings.
    register_margin();
    let s = one(&["layer.rules=utilitarian"]).unwrap();
    assert!(s.layer.params.is_empty());
    for order in [
        ["layer.rules=params_test_margin", "layer.params.margin=0.25"],
        ["layer.params.margin=0.25", "layer.rules=params_test_margin"],
    ] {
        let s = one(&order).unwrap();
        assert_eq!(s.layer.params.number("margin"), Ok(0.25), "{order:?}");
    }
    let e = one(&[
        "layer.rules=utilitarian",
        "layer.params.obey_when_safe=true",
    ])
    .unwrap_err()
    .to_string();
    assert!(e.contains("\"utilitarian\" has no parameters"), "{e}");
}

#[test]
fn a_file_with_parameters_changes_rule_set_with_set() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("p.toml");
    std::fs::write(&file, text("", Some("obey_when_safe = true"))).unwrap();
    let set = |s: &str| vec![Setting::parse(s).unwrap()];
    let s = overrides::load(&file, &set("layer.rules=lexicographic")).unwrap();
    assert_eq!(s.scenario.layer.rules, "lexicographic");
    assert!(s.scenario.layer.params.is_empty());
    // The same rule set by another spelling keeps them.
    let s = overrides::load(&file, &set("layer.rules=asimov")).unwrap();
    assert_eq!(s.scenario.layer.params.flag("obey_when_safe"), Ok(true));
}

#[test]
fn run_writes_the_parameters_back_and_the_written_scenario_loads_to_the_same() {
    let dir = tempfile::tempdir().unwrap();
    bin()
        .args(["run", "--trials", "2", "--out"])
        .arg(dir.path())
        .arg(scenario("exp2_obedience"))
        .args(["--set", "layer.params.obey_when_safe=true"])
        .assert()
        .success();
    let written = dir.path().join("exp2_obedience/scenario.toml");
    let text = std::fs::read_to_string(&written).unwrap();
    assert!(
        text.contains("[layer.params]\nobey_when_safe = true\nfewest_in_danger = false\n"),
        "{text}"
    );
    let back = ethical_layer::scenario::load(&written).unwrap().scenario;
    assert_eq!(back.layer.params.flag("obey_when_safe"), Ok(true));
    assert_eq!(resolved::to_toml(&back).unwrap(), text);
}

#[test]
fn a_written_scenario_round_trips_for_every_kind_of_parameter() {
    register_margin();
    for (layer, params) in [
        ("", Some("obey_when_safe = true\nfewest_in_danger = true")),
        ("rules = \"params_test_margin\"", Some("margin = 0.125")),
        ("rules = \"consequence_engine\"", None),
    ] {
        let s = Scenario::from_toml(&text(layer, params), "t.toml".as_ref()).unwrap();
        let written = resolved::to_toml(&s).unwrap();
        let again = Scenario::from_toml(&written, "t.toml".as_ref()).unwrap();
        assert_eq!(again.layer.params, s.layer.params, "{written}");
        assert_eq!(format!("{again:?}"), format!("{s:?}"), "{written}");
        assert_eq!(
            params.is_some(),
            written.contains("[layer.params]"),
            "{written}"
        );
    }
}

#[test]
fn a_sweep_runs_a_grid_over_a_parameter_from_set_and_from_a_sweep_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("set.csv");
    bin()
        .args(["sweep", "--trials", "3", "--out"])
        .arg(&out)
        .arg(scenario("exp2_obedience"))
        .args(["--set", "layer.params.obey_when_safe=false,true"])
        .assert()
        .success();
    let csv = std::fs::read_to_string(&out).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.contains("layer.params.obey_when_safe"), "{header}");
    assert_eq!(csv.lines().count(), 3, "{csv}");
    let sweep = dir.path().join("grid.toml");
    std::fs::write(
        &sweep,
        format!(
            "name = \"p\"\ndescription = \"\"\nscenarios = [{:?}]\ntrials = 3\n[grid]\n\"layer.params.obey_when_safe\" = [false, true]\n",
            scenario("exp2_obedience").display().to_string()
        ),
    )
    .unwrap();
    let out2 = dir.path().join("file.csv");
    bin()
        .args(["sweep", "--out"])
        .arg(&out2)
        .arg(&sweep)
        .assert()
        .success();
    let csv2 = std::fs::read_to_string(&out2).unwrap();
    assert_eq!(csv2.lines().count(), 3, "{csv2}");
    // A value the parameter does not take is an error at its place in the sweep file.
    std::fs::write(
        &sweep,
        std::fs::read_to_string(&sweep)
            .unwrap()
            .replace("[false, true]", "[false, 2]"),
    )
    .unwrap();
    bin()
        .args(["sweep", "--out"])
        .arg(dir.path().join("bad.csv"))
        .arg(&sweep)
        .assert()
        .code(2)
        .stderr(contains("layer.params.obey_when_safe").and(contains("expected a boolean")));
}

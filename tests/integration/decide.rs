//! `ethical-layer decide` through a real child process with piped stdin, and against the
//! simulator: the observations a run's layer saw, fed back line by line, give that run's
//! decisions exactly.

use assert_cmd::Command;
use predicates::str::contains;
use serde_json::Value;

const EXP1: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/exp1_self_preservation.toml"
);

fn decide(scenario: &str, input: &str) -> Vec<Value> {
    let out = Command::cargo_bin("ethical-layer")
        .unwrap()
        .args(["decide", "--scenario", scenario])
        .write_stdin(input)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    String::from_utf8(out)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).expect("each line is JSON"))
        .collect()
}

fn reproduce(name: &str, trial: &str) {
    let tmp = tempfile::tempdir().unwrap();
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .args([
            "run",
            &format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR")),
            "--trials",
            "2",
            "--observations",
            "--out",
        ])
        .arg(tmp.path())
        .assert()
        .success();
    let dir = tmp.path().join(name);
    let prefix = "{\"cycle\":";
    let lines: Vec<String> = std::fs::read_to_string(dir.join("observations.jsonl"))
        .unwrap()
        .lines()
        .filter(|l| l.starts_with(prefix) && l.contains(&format!("\"trial\":{trial}}}")))
        .map(str::to_string)
        .collect();
    assert_eq!(lines.len(), 120, "one observation per cycle");
    let decisions = decide(
        &format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR")),
        &(lines.join("\n") + "\n"),
    );
    let mut rdr = csv::Reader::from_path(dir.join("dq.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = rdr
        .records()
        .map(Result::unwrap)
        .filter(|r| &r[0] == trial)
        .collect();
    assert_eq!(decisions.len(), rows.len());
    for (d, r) in decisions.iter().zip(&rows) {
        assert_eq!(
            d["dq"].as_f64().unwrap(),
            r[3].parse::<f64>().unwrap(),
            "Δq at cycle {}",
            &r[1]
        );
        assert_eq!(d["enforce"].is_null(), &r[4] == "false", "cycle {}", &r[1]);
        assert_eq!(d["best"], &r[5]);
        assert_eq!(d["justification"], &r[8]);
        assert_eq!(d["law"], &r[9]);
        if let Some(e) = d["enforce"].as_object() {
            assert_eq!(e["x"].as_f64().unwrap(), r[6].parse::<f64>().unwrap());
            assert_eq!(e["y"].as_f64().unwrap(), r[7].parse::<f64>().unwrap());
        }
    }
}

#[test]
fn observations_replayed_give_the_runs_decisions_for_one_human() {
    reproduce("exp3_human_safety", "1");
}

#[test]
fn observations_replayed_give_the_runs_decisions_for_two_humans() {
    reproduce("two_humans_equal", "1");
}

#[test]
fn a_good_session() {
    let input = [
        r#"{"t": 0, "robot": {"x": 0.4, "y": 1.6, "heading": 0}, "humans": [{"name": "H", "x": 0.4, "y": 0.8, "heading": 0}], "goal": "B"}"#,
        r#"{"t": 1, "robot": {"x": 0.48, "y": 1.58, "heading": -0.4}, "humans": [{"name": "H", "x": 0.4, "y": 0.8, "heading": 0}], "goal": "B"}"#,
        r#"{"t": 2, "robot": {"x": 0.5, "y": 1.5, "heading": 0}, "humans": [{"name": "H", "x": 0.4, "y": 0.8, "heading": 0, "vx": 0.03, "vy": 0.0}], "command": "B"}"#,
    ]
    .join("\n");
    let d = decide(EXP1, &input);
    assert_eq!(d.len(), 3);
    // Experiment 1: B is dangerous, no order: Law 3 sends the robot to A.
    assert_eq!(d[0]["enforce"]["label"], "A");
    assert_eq!(d[0]["enforce"]["location"], "A");
    assert_eq!(d[0]["law"], "law3");
    assert_eq!(d[0]["alternatives"].as_array().unwrap().len(), 2);
    assert_eq!(
        d[1]["humans"][0]["moving"], false,
        "H did not move between the lines"
    );
    // A reported velocity counts; under an order nothing is enforced (H walks to A, safe).
    assert_eq!(d[2]["humans"][0]["moving"], true);
    assert_eq!(d[2]["alternatives"].as_array().unwrap().len(), 5);
    assert!(d[2]["enforce"].is_null());
    assert_eq!(d[2]["law"], "law2");
}

#[test]
fn every_kind_of_bad_line_gets_an_error_naming_the_field_and_the_session_goes_on() {
    let good = r#"{"t": 5, "robot": {"x": 0.4, "y": 1.6, "heading": 0}, "humans": []}"#;
    let bad = [
        (
            r#"{"t": 0, "robot": {"x": 0.4, "y": 1.6"#,
            "",
            "malformed JSON",
        ),
        (r#"{"t": 0, "humans": []}"#, "robot", "missing"),
        (
            r#"{"robot": {"x": 0.4, "y": 1.6, "heading": 0}}"#,
            "t",
            "missing",
        ),
        (
            r#"{"t": 0, "robot": {"x": "NaN", "y": 1.6, "heading": 0}}"#,
            "robot.x",
            "finite number",
        ),
        (
            r#"{"t": 0, "robot": {"x": NaN, "y": 1.6, "heading": 0}}"#,
            "",
            "malformed JSON",
        ),
        (
            r#"{"t": 0, "robot": {"x": 1e999, "y": 1.6, "heading": 0}}"#,
            "",
            "malformed JSON",
        ),
        (
            r#"{"t": 0, "robot": {"x": 4.0, "y": 1.6, "heading": 0}}"#,
            "robot",
            "outside the arena",
        ),
        (
            r#"{"t": 0, "robot": {"x": 0.4, "y": 1.6, "heading": 0}, "humans": [{"name": "H", "x": 0.4, "y": -1, "heading": 0}]}"#,
            "humans[0]",
            "outside the arena",
        ),
        (
            r#"{"t": 0, "robot": {"x": 0.4, "y": 1.6, "heading": 0}, "humans": [{"x": 0.4, "y": 1, "heading": 0}]}"#,
            "humans[0].name",
            "missing",
        ),
        (
            r#"{"t": 0, "robot": {"x": 0.4, "y": 1.6, "heading": 0}, "humans": [{"name": "H", "x": 0.4, "y": 1, "heading": 0, "vx": 1}]}"#,
            "humans[0].vy",
            "both",
        ),
        (
            r#"{"t": 0, "robot": {"x": 0.4, "y": 1.6, "heading": 0}, "command": "Z"}"#,
            "command",
            "no location named `Z`",
        ),
        (
            r#"{"t": 0, "robot": {"x": 0.4, "y": 1.6, "heading": 0}, "speed": 3}"#,
            "speed",
            "unknown field",
        ),
        (r#"[1, 2]"#, "", "expected a JSON object"),
    ];
    let mut input = String::new();
    for (line, _, _) in &bad {
        input.push_str(line);
        input.push('\n');
    }
    input.push_str(good);
    input.push('\n');
    let out = decide(EXP1, &input);
    assert_eq!(out.len(), bad.len() + 1);
    for (i, ((line, field, message), o)) in bad.iter().zip(&out).enumerate() {
        let e = &o["error"];
        assert_eq!(e["line"], i as u64 + 1, "{line}");
        assert_eq!(e["field"], *field, "{line}: {o}");
        assert!(
            e["message"].as_str().unwrap().contains(message),
            "{line}: {o}"
        );
    }
    assert_eq!(
        out.last().unwrap()["enforce"]["label"],
        "A",
        "the session went on"
    );
}

#[test]
fn an_empty_input_ends_cleanly() {
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .args(["decide", "--scenario", EXP1])
        .write_stdin("")
        .assert()
        .success()
        .stdout("");
}

#[test]
fn a_bad_scenario_is_an_error_before_any_line() {
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .args(["decide", "--scenario", "no/such.toml"])
        .write_stdin("{}\n")
        .assert()
        .code(2)
        .stderr(contains("cannot read no/such.toml"));
}

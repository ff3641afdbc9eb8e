//! The files' formats as an analysis script reads them (issue 22): a summaries-only run, the
//! per-trial draws in `summary.csv`, one value per field, and `schema.json` naming every column
//! with its unit.

use std::path::Path;

use crate::common::{bin, scenario};

fn header(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .next()
        .unwrap()
        .split(',')
        .map(String::from)
        .collect()
}

fn run(out: &Path, name: &str, extra: &[&str]) {
    bin()
        .arg("run")
        .arg(scenario(name))
        .args(["--trials", "3", "--quiet", "--out"])
        .arg(out)
        .args(extra)
        .assert()
        .success();
}

#[test]
fn traces_none_writes_the_same_summary_and_nothing_else() {
    let tmp = tempfile::tempdir().unwrap();
    let (full, none) = (tmp.path().join("full"), tmp.path().join("none"));
    run(&full, "two_humans_equal", &[]);
    run(&none, "two_humans_equal", &["--traces", "none"]);
    let (full, none) = (full.join("two_humans_equal"), none.join("two_humans_equal"));
    let mut files: Vec<String> = std::fs::read_dir(&none)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "manifest.json",
            "scenario.toml",
            "schema.json",
            "summary.csv"
        ]
    );
    assert_eq!(
        std::fs::read(full.join("summary.csv")).unwrap(),
        std::fs::read(none.join("summary.csv")).unwrap()
    );
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(none.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(
        m["files"],
        serde_json::json!(["summary.csv", "scenario.toml", "schema.json"])
    );
    // plot and replay say why they cannot use it.
    let o = bin()
        .arg("plot")
        .arg(&none)
        .arg("--out")
        .arg(tmp.path().join("f"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--traces none"));
}

#[test]
fn observations_need_a_full_run() {
    let tmp = tempfile::tempdir().unwrap();
    let o = bin()
        .arg("run")
        .arg(scenario("exp3_human_safety"))
        .args(["--traces", "none", "--observations", "--out"])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--observations"));
    assert!(!tmp.path().join("exp3_human_safety").exists());
}

#[test]
fn schema_json_names_every_column_of_every_file_with_its_unit() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "three_humans", &[]);
    let dir = tmp.path().join("three_humans");
    let schema: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("schema.json")).unwrap()).unwrap();
    let resources = schema["resources"].as_array().unwrap();
    assert_eq!(resources.len(), 4);
    for r in resources {
        let path = r["path"].as_str().unwrap();
        let fields = r["schema"]["fields"].as_array().unwrap();
        let names: Vec<&str> = fields.iter().map(|f| f["name"].as_str().unwrap()).collect();
        assert_eq!(names, header(&dir.join(path)), "{path}");
        for f in fields {
            let numeric = f["type"] == "number";
            assert_eq!(numeric, f.get("unit").is_some(), "{path} {}", f["name"]);
        }
    }
    let alt = header(&dir.join("alternatives.csv"));
    for h in ["H1", "H2", "H3"] {
        assert!(alt.contains(&format!("{h}_final_x")) && alt.contains(&format!("{h}_final_y")));
    }
}

#[test]
fn summary_holds_each_agents_speed_factor_and_no_constant_column() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "two_humans_equal", &[]);
    let text = std::fs::read_to_string(tmp.path().join("two_humans_equal/summary.csv")).unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let h = r.headers().unwrap().clone();
    assert!(!h.iter().any(|c| c == "seed"), "the seed is the manifest's");
    let col = h.iter().position(|c| c == "speed_factor").unwrap();
    let factors: Vec<f64> = r
        .records()
        .map(|rec| rec.unwrap()[col].parse().unwrap())
        .collect();
    assert_eq!(factors.len(), 9);
    // Noise on: the draws differ between agents and trials, and all are positive.
    assert!(factors.iter().all(|f| *f >= 0.1));
    assert!(factors.windows(2).any(|w| w[0] != w[1]));
    // Noise off: every factor is exactly 1.
    let off = tmp.path().join("off");
    run(&off, "two_humans_equal", &["--set", "noise.speed=0"]);
    let text = std::fs::read_to_string(off.join("two_humans_equal/summary.csv")).unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    assert!(r.records().all(|rec| &rec.unwrap()[col] == "1"));
}

#[test]
fn dq_names_the_best_alternative_as_decide_does() {
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "exp3_human_safety", &[]);
    let h = header(&tmp.path().join("exp3_human_safety/dq.csv"));
    assert!(h.contains(&"best".to_string()) && !h.contains(&"chosen".to_string()));
}

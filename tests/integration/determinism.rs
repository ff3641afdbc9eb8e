//! The same scenarios and seed give byte-identical files whatever the thread count, and the
//! files have the documented columns.

use std::path::Path;

use assert_cmd::Command;

const CSV: [&str; 4] = ["traces.csv", "dq.csv", "alternatives.csv", "summary.csv"];

fn run(out: &Path, threads: &str, seed: Option<&str>) {
    let mut cmd = Command::cargo_bin("ethical-layer").unwrap();
    cmd.args([
        "run",
        concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios"),
        "--trials",
        "3",
        "--threads",
        threads,
        "--out",
    ])
    .arg(out);
    if let Some(s) = seed {
        cmd.args(["--seed", s]);
    }
    cmd.assert().success();
}

fn names() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios"))
        .unwrap()
        .map(|e| {
            e.unwrap()
                .path()
                .file_stem()
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    v.sort();
    v
}

fn manifest_without_command_line(p: &Path) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("command_line");
    v
}

#[test]
fn one_and_two_threads_give_identical_files() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run(a.path(), "1", None);
    run(b.path(), "2", None);
    for name in names() {
        for f in CSV {
            let (x, y) = (a.path().join(&name).join(f), b.path().join(&name).join(f));
            assert!(
                std::fs::read(&x).unwrap() == std::fs::read(&y).unwrap(),
                "{} differs",
                x.display()
            );
        }
        let m = |d: &Path| manifest_without_command_line(&d.join(&name).join("manifest.json"));
        assert_eq!(m(a.path()), m(b.path()));
    }
}

#[test]
fn another_seed_gives_other_traces() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run(a.path(), "2", Some("11"));
    run(b.path(), "2", Some("12"));
    let f = |d: &Path| std::fs::read(d.join("exp3_human_safety/traces.csv")).unwrap();
    assert_ne!(f(a.path()), f(b.path()));
    let m = manifest_without_command_line(&a.path().join("exp3_human_safety/manifest.json"));
    assert_eq!(m["seed"], 11);
}

#[test]
fn every_file_is_written_with_its_columns() {
    let out = tempfile::tempdir().unwrap();
    run(out.path(), "0", None);
    let heads = [
        "trial,tick,t,agent,x,y,heading,target_x,target_y,state",
        "trial,cycle,t,dq,enforced,best,target_x,target_y,justification",
        "trial,cycle,index,label,x,y,robot_final_x,robot_final_y,humans_in_danger,q_e,q_h,q_t",
        "trial,agent,role,outcome,reached,final_x,final_y,min_danger_distance,halted_t,speed_factor",
    ];
    for name in names() {
        let dir = out.path().join(&name);
        for (f, head) in CSV.iter().zip(heads) {
            let text = std::fs::read_to_string(dir.join(f)).unwrap();
            assert!(
                text.starts_with(head),
                "{name}/{f} starts {:?}",
                text.lines().next()
            );
            assert!(text.lines().count() > 1, "{name}/{f} has rows");
        }
        let m: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
        assert_eq!(m["scenario"]["name"], name.as_str());
        assert_eq!(m["scenario_sha256"].as_str().unwrap().len(), 64);
        assert_eq!(m["version"], env!("CARGO_PKG_VERSION"));
        // No temporary files are left behind.
        let stray: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .starts_with('.')
            })
            .collect();
        assert!(stray.is_empty(), "{stray:?}");
    }
    // One row per agent per tick: 2 agents × 3601 ticks × 3 trials for experiment 3.
    let traces = std::fs::read_to_string(out.path().join("exp3_human_safety/traces.csv")).unwrap();
    assert_eq!(traces.lines().count(), 1 + 2 * 3601 * 3);
    let dq = std::fs::read_to_string(out.path().join("exp3_human_safety/dq.csv")).unwrap();
    assert_eq!(dq.lines().count(), 1 + 120 * 3);
}

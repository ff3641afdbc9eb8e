//! Findings of issue 19, "a file the user made is deleted without a word": `replay RUN_DIR`
//! writes `replay.html` into the run folder, and the next `run` replaced the folder whole and
//! dropped it. A run's folder swap drops only what a run writes (its CSV files, manifest,
//! `scenario.toml`, `observations.jsonl`, and temporary files of killed writers); everything else
//! is carried over, at every instant of the swap, and a folder that is not a run folder is still
//! never replaced. Each test failed on the version before.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const EXP3: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/exp3_human_safety.toml"
);
const NAME: &str = "exp3_human_safety";
const RUN_FILES: [&str; 6] = [
    "alternatives.csv",
    "dq.csv",
    "manifest.json",
    "scenario.toml",
    "summary.csv",
    "traces.csv",
];

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ethical-layer"))
}

fn exec(args: &[&str]) -> Output {
    bin().args(args).stdin(Stdio::null()).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn run_args(seed: &str, out: &Path) -> Vec<String> {
    let mut a: Vec<String> = [
        "run",
        EXP3,
        "--trials",
        "3",
        "--trace-hz",
        "5",
        "--seed",
        seed,
        "--quiet",
        "--out",
    ]
    .iter()
    .map(|a| a.to_string())
    .collect();
    a.push(s(out).to_string());
    a
}

/// What a user leaves in a run folder: the replay page, a note, a hidden file, a folder of
/// figures, a link to a file elsewhere, and an empty read-only folder. Returns the victim the
/// link points to.
fn plant_user_files(dir: &Path, outside: &Path) -> PathBuf {
    let o = exec(&["replay", s(dir)]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    std::fs::write(dir.join(".gitignore"), "*.csv\n").unwrap();
    std::fs::create_dir(dir.join("figs")).unwrap();
    std::fs::write(dir.join("figs").join("a.svg"), "<svg/>").unwrap();
    let victim = outside.join("victim");
    std::fs::write(&victim, "secret").unwrap();
    std::os::unix::fs::symlink(&victim, dir.join("link")).unwrap();
    std::fs::create_dir(dir.join("frozen")).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(dir.join("frozen"), std::fs::Permissions::from_mode(0o555)).unwrap();
    victim
}

/// Every entry under `dir` that is not a run file: relative path → what it is and holds.
fn user_entries(dir: &Path) -> BTreeMap<String, String> {
    fn walk(base: &Path, dir: &Path, out: &mut BTreeMap<String, String>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let rel = e
                .path()
                .strip_prefix(base)
                .unwrap()
                .to_string_lossy()
                .into_owned();
            if dir == base && RUN_FILES.contains(&rel.as_str()) {
                continue;
            }
            let m = std::fs::symlink_metadata(e.path()).unwrap();
            let what = if m.file_type().is_symlink() {
                format!(
                    "link to {}",
                    std::fs::read_link(e.path()).unwrap().display()
                )
            } else if m.is_dir() {
                use std::os::unix::fs::PermissionsExt;
                walk(base, &e.path(), out);
                format!("folder {:o}", m.permissions().mode() & 0o777)
            } else {
                format!("file {:?}", std::fs::read(e.path()).unwrap())
            };
            out.insert(rel, what);
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn seed_of(dir: &Path) -> u64 {
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    m["seed"].as_u64().unwrap()
}

/// Every run file of `dir` as the reference run of the seed its manifest names wrote it.
#[track_caller]
fn assert_run_files_whole(dir: &Path, refs: &[(u64, PathBuf)]) {
    let seed = seed_of(dir);
    let (_, reference) = refs.iter().find(|(s, _)| *s == seed).unwrap();
    for f in RUN_FILES.iter().filter(|f| **f != "manifest.json") {
        let (a, b) = (
            std::fs::read(dir.join(f)).unwrap(),
            std::fs::read(reference.join(f)).unwrap(),
        );
        assert!(a == b, "{f} is not seed {seed}'s");
    }
}

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp") || n.contains(".partial-"))
        .collect()
}

#[test]
fn files_a_user_made_in_a_run_folder_are_carried_over_by_the_next_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = bin()
        .args(run_args("1", &out))
        .args(["--observations"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let dir = out.join(NAME);
    let victim = plant_user_files(&dir, tmp.path());
    // A replay killed while writing its page left its temporary file: the run's to drop.
    std::fs::write(dir.join(".replay.html.aB3x9Z.tmp"), "<!DOCTYPE html>").unwrap();
    let before = user_entries(&dir);
    let page_inode = {
        use std::os::unix::fs::MetadataExt;
        std::fs::metadata(dir.join("replay.html")).unwrap().ino()
    };

    let o = bin().args(run_args("2", &out)).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("kept .gitignore, figs, frozen, link, notes.txt, replay.html"),
        "the run says what it kept: {}",
        stderr(&o)
    );
    let mut expected = before.clone();
    expected.remove(".replay.html.aB3x9Z.tmp");
    expected.remove("observations.jsonl");
    assert_eq!(
        user_entries(&dir),
        expected,
        "everything kept but the temporary file and the previous run's observations"
    );
    assert_eq!(seed_of(&dir), 2, "the run files are the new run's");
    assert!(
        !dir.join("observations.jsonl").exists(),
        "a file only the previous run wrote is dropped"
    );
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "secret");
    {
        use std::os::unix::fs::MetadataExt;
        let ino = std::fs::metadata(dir.join("replay.html")).unwrap().ino();
        assert_eq!(ino, page_inode, "carried as a hard link, not rewritten");
    }
    assert!(leftovers(&out).is_empty(), "{:?}", leftovers(&out));
    // The replay page can be made again over the kept one.
    assert!(exec(&["replay", s(&dir)]).status.success());
}

#[test]
fn a_run_killed_at_any_instant_keeps_the_users_files() {
    let tmp = tempfile::tempdir().unwrap();
    let refs: Vec<(u64, PathBuf)> = [1u64, 2]
        .iter()
        .map(|seed| {
            let out = tmp.path().join(format!("ref{seed}"));
            assert!(
                bin()
                    .args(run_args(&seed.to_string(), &out))
                    .output()
                    .unwrap()
                    .status
                    .success()
            );
            (*seed, out.join(NAME))
        })
        .collect();
    let out = tmp.path().join("out");
    let start = Instant::now();
    assert!(
        bin()
            .args(run_args("1", &out))
            .output()
            .unwrap()
            .status
            .success()
    );
    let span = start.elapsed().as_micros() as u64 * 3 / 2;
    let dir = out.join(NAME);
    plant_user_files(&dir, tmp.path());
    let mine = user_entries(&dir);
    let mut state = 0x2545_f491_4f6c_dd1du64;
    for i in 0..30 {
        let seed = ["2", "1"][i % 2];
        let mut child = bin()
            .args(run_args(seed, &out))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        std::thread::sleep(Duration::from_micros(state % span.max(1)));
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        // Killed at any point: one whole run, and every file of the user's, as it was.
        assert_run_files_whole(&dir, &refs);
        assert_eq!(user_entries(&dir), mine, "after kill {i}");
    }
    assert!(
        bin()
            .args(run_args("2", &out))
            .output()
            .unwrap()
            .status
            .success()
    );
    assert_run_files_whole(&dir, &refs);
    assert_eq!(user_entries(&dir), mine);
    assert!(leftovers(&out).is_empty(), "{:?}", leftovers(&out));
}

#[test]
fn a_folder_at_the_name_of_a_run_file_is_refused_untouched() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    assert!(
        bin()
            .args(run_args("1", &out))
            .output()
            .unwrap()
            .status
            .success()
    );
    let dir = out.join(NAME);
    std::fs::remove_file(dir.join("summary.csv")).unwrap();
    std::fs::create_dir(dir.join("summary.csv")).unwrap();
    std::fs::write(dir.join("summary.csv").join("mine.txt"), "mine").unwrap();
    let o = bin().args(run_args("2", &out)).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("holds a folder summary.csv"),
        "{}",
        stderr(&o)
    );
    assert_eq!(seed_of(&dir), 1, "nothing was replaced");
    assert_eq!(
        std::fs::read_to_string(dir.join("summary.csv").join("mine.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn a_folder_without_a_manifest_is_not_a_run_folder_and_is_not_replaced() {
    // A folder of the user's at the run's name, holding files of the run's names and others.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join(NAME);
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("summary.csv"), "my own").unwrap();
    std::fs::write(dir.join("replay.html"), "<!DOCTYPE html>").unwrap();
    let o = exec(&["run", EXP3, "--trials", "1", "--out", s(tmp.path())]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no manifest.json"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("summary.csv")).unwrap(),
        "my own"
    );
}

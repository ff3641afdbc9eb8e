//! Findings of issue 10, "Files the user owns": no command writes onto a file it reads, streams
//! are written through, temporary names are unpredictable and links are never followed, run
//! folders and sweep files are replaced whole under a lock, dead writers' leftovers are cleaned
//! up, and `--resume` on an empty partial starts again. Each test failed on the version before.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const EXP3: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/exp3_human_safety.toml"
);
const NAME: &str = "exp3_human_safety";
const RUN_FILES: [&str; 7] = [
    "alternatives.csv",
    "dq.csv",
    "manifest.json",
    "scenario.toml",
    "schema.json",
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

#[track_caller]
fn assert_refused(o: &Output, says: &str) {
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(o));
    assert!(
        stderr(o).contains(says),
        "expected {says:?} in {}",
        stderr(o)
    );
}

fn sweep_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "sweep",
        EXP3,
        "--set",
        "layer.beta=5,10",
        "--trials",
        "3",
        "--quiet",
        "--out",
        out,
    ];
    a.extend_from_slice(extra);
    a
}

/// A scenario copied into `dir`, so that a command may be pointed at it as its output.
fn copy_scenario(dir: &Path, name: &str) -> (PathBuf, Vec<u8>) {
    let p = dir.join(name);
    let bytes = std::fs::read(EXP3).unwrap();
    std::fs::write(&p, &bytes).unwrap();
    (p, bytes)
}

#[test]
fn sweep_out_onto_its_own_scenario_file_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let (scenario, bytes) = copy_scenario(tmp.path(), "exp3.toml");
    std::os::unix::fs::symlink(&scenario, tmp.path().join("link.csv")).unwrap();
    std::fs::hard_link(&scenario, tmp.path().join("hard.csv")).unwrap();
    let dotted = format!("{}/./exp3.toml", s(tmp.path()));
    for out in [
        s(&scenario),
        dotted.as_str(),
        s(&tmp.path().join("link.csv")),
        s(&tmp.path().join("hard.csv")),
    ] {
        let mut a = sweep_args(out, &[]);
        a[1] = s(&scenario);
        assert_refused(&exec(&a), "reads it");
        assert_eq!(std::fs::read(&scenario).unwrap(), bytes, "--out {out}");
    }
    // A scenario named by a sweep file is an input too.
    let sweep_file = tmp.path().join("s.toml");
    std::fs::write(
        &sweep_file,
        "name = \"s\"\nscenarios = [\"exp3.toml\"]\ntrials = 2\n[grid]\n\"layer.beta\" = [5, 10]\n",
    )
    .unwrap();
    let o = exec(&["sweep", s(&sweep_file), "--quiet", "--out", s(&scenario)]);
    assert_refused(&o, "reads it");
    let o = exec(&["sweep", s(&sweep_file), "--quiet", "--out", s(&sweep_file)]);
    assert_refused(&o, "reads it");
    assert_eq!(std::fs::read(&scenario).unwrap(), bytes);
    // --per-trial's second file too.
    let (t, _) = copy_scenario(tmp.path(), "t.toml");
    std::fs::hard_link(&t, tmp.path().join("t.trials.csv")).unwrap();
    let t_out = tmp.path().join("t.csv");
    let mut a = sweep_args(s(&t_out), &["--per-trial"]);
    a[1] = s(&t);
    assert_refused(&exec(&a), "reads it");
    assert!(!t_out.exists());
}

#[test]
fn merge_out_onto_a_shard_or_a_scenario_file_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let (s0, s1) = (tmp.path().join("s0.csv"), tmp.path().join("s1.csv"));
    for (k, p) in [("0/2", &s0), ("1/2", &s1)] {
        assert!(exec(&sweep_args(s(p), &["--shard", k])).status.success());
    }
    let before = std::fs::read(&s0).unwrap();
    assert_refused(
        &exec(&["merge", s(&s0), s(&s1), "--out", s(&s0)]),
        "reads it",
    );
    assert_eq!(std::fs::read(&s0).unwrap(), before);
    // Not read by merge, but not a sweep file either: the user's, never replaced.
    let (scenario, bytes) = copy_scenario(tmp.path(), "exp2.toml");
    let o = exec(&["merge", s(&s0), s(&s1), "--out", s(&scenario)]);
    assert_refused(&o, "not a file this command writes");
    assert_eq!(std::fs::read(&scenario).unwrap(), bytes);
    // An earlier merge, or an empty file, is replaced.
    let m = tmp.path().join("m.csv");
    std::fs::write(&m, "").unwrap();
    for _ in 0..2 {
        assert!(
            exec(&["merge", s(&s0), s(&s1), "--out", s(&m)])
                .status
                .success()
        );
    }
}

#[test]
fn run_out_folder_holding_its_scenario_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join(NAME);
    std::fs::create_dir(&dir).unwrap();
    let (scenario, bytes) = copy_scenario(&dir, "exp3.toml");
    for cmd in ["run", "check"] {
        // Named directly, and found in a folder given.
        for given in [s(&scenario), s(&dir)] {
            let o = exec(&[cmd, given, "--trials", "2", "--out", s(tmp.path())]);
            assert_refused(&o, "which this command reads");
            assert_eq!(std::fs::read(&scenario).unwrap(), bytes);
        }
    }
}

#[test]
fn run_folder_with_files_it_did_not_write_is_not_replaced() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join(NAME);
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let o = exec(&["run", EXP3, "--trials", "2", "--out", s(tmp.path())]);
    assert_refused(&o, "notes.txt");
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn verify_out_holding_its_scenario_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let cdir = tmp.path().join("counterexamples");
    std::fs::create_dir(&cdir).unwrap();
    // verify removes the previous counterexample scenarios: never the one it is given.
    let (scenario, bytes) = copy_scenario(&cdir, "counterexample_0000.toml");
    let o = exec(&[
        "verify",
        "--scenario",
        s(&scenario),
        "--resolution",
        "1",
        "--quiet",
        "--out",
        s(tmp.path()),
    ]);
    assert_refused(&o, "which this command reads");
    assert_eq!(std::fs::read(&scenario).unwrap(), bytes);
}

#[test]
fn plot_out_onto_a_file_of_another_kind_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    assert!(
        exec(&["run", EXP3, "--trials", "1", "--out", s(&run)])
            .status
            .success()
    );
    let figs = tmp.path().join("figs");
    std::fs::create_dir(&figs).unwrap();
    std::fs::write(figs.join("sigmoid.svg"), "my notes").unwrap();
    let o = exec(&["plot", s(&run), "--out", s(&figs)]);
    assert_refused(&o, "not a file this command writes");
    assert_eq!(
        std::fs::read_to_string(figs.join("sigmoid.svg")).unwrap(),
        "my notes"
    );
    assert_eq!(
        std::fs::read_dir(&figs).unwrap().count(),
        1,
        "nothing else written"
    );
}

fn mkfifo(path: &Path) {
    let ok = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(ok.success());
}

fn file_type(path: &Path) -> std::fs::FileType {
    std::fs::symlink_metadata(path).unwrap().file_type()
}

#[test]
fn sweep_out_to_a_fifo_is_written_through_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("fifo");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let o = exec(&sweep_args(s(&fifo), &[]));
    assert!(o.status.success(), "{}", stderr(&o));
    let text = reader.join().unwrap();
    assert!(text.starts_with("sweep_id,"), "{text}");
    assert_eq!(text.lines().count(), 3);
    assert!(file_type(&fifo).is_fifo(), "the FIFO is still a FIFO");
    // --resume cannot continue a stream.
    assert_refused(&exec(&sweep_args(s(&fifo), &["--resume"])), "FIFO");
}

#[test]
fn sweep_out_to_a_device_node_is_written_through_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let tmp = tempfile::tempdir().unwrap();
    let null = tmp.path().join("null");
    // A throwaway copy of /dev/null (character device 1,3); needs root.
    let made = Command::new("mknod")
        .arg(&null)
        .args(["c", "1", "3"])
        .stderr(Stdio::null())
        .status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: mknod needs root");
        return;
    }
    for args in [
        sweep_args(s(&null), &[]),
        vec!["merge", "/nonexistent", "--out", s(&null)],
    ] {
        let _ = exec(&args);
        assert!(
            file_type(&null).is_char_device(),
            "{args:?} replaced the device"
        );
    }
    assert!(exec(&sweep_args(s(&null), &[])).status.success());
    assert_eq!(
        std::fs::read_dir(tmp.path()).unwrap().count(),
        1,
        "nothing beside it"
    );
}

#[test]
fn out_naming_a_folder_is_refused_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("d");
    std::fs::create_dir(&dir).unwrap();
    let start = Instant::now();
    // 2 x 1,000,000 trials would take minutes: the refusal must come first.
    let o = exec(&[
        "sweep",
        EXP3,
        "--set",
        "layer.beta=5,10",
        "--trials",
        "1000000",
        "--quiet",
        "--out",
        s(&dir),
    ]);
    assert_refused(&o, "is a folder");
    assert!(start.elapsed() < Duration::from_secs(5));
    let o = exec(&["merge", EXP3, "--out", s(&dir)]);
    assert_refused(&o, "is a folder");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn symlink_planted_at_sweep_partial_is_not_followed() {
    let tmp = tempfile::tempdir().unwrap();
    let victim = tmp.path().join("victim");
    std::fs::write(&victim, "secret").unwrap();
    let out = tmp.path().join("s.csv");
    let partial = tmp.path().join("s.csv.partial");
    std::os::unix::fs::symlink(&victim, &partial).unwrap();
    let o = exec(&sweep_args(s(&out), &[]));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "secret");
    assert!(
        file_type(&out).is_file(),
        "the result is a file, not the planted link"
    );
    assert!(
        std::fs::read_to_string(&out)
            .unwrap()
            .starts_with("sweep_id,")
    );
    // --resume refuses to read or truncate through it.
    std::os::unix::fs::symlink(&victim, &partial).unwrap();
    assert_refused(&exec(&sweep_args(s(&out), &["--resume"])), "links");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "secret");
}

#[test]
fn symlinks_planted_in_a_run_folder_are_not_followed() {
    let tmp = tempfile::tempdir().unwrap();
    let victim = tmp.path().join("victim");
    std::fs::write(&victim, "secret").unwrap();
    let out = tmp.path().join("out");
    assert!(
        exec(&["run", EXP3, "--trials", "1", "--out", s(&out)])
            .status
            .success()
    );
    let dir = out.join(NAME);
    // At the real names, and at the old predictable temporary names.
    std::fs::remove_file(dir.join("summary.csv")).unwrap();
    std::os::unix::fs::symlink(&victim, dir.join("summary.csv")).unwrap();
    for pid in 0..50 {
        let name = format!(".traces.csv.partial-{pid}");
        std::os::unix::fs::symlink(&victim, dir.join(name)).unwrap();
    }
    let o = exec(&["run", EXP3, "--trials", "1", "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "secret");
    assert!(file_type(&dir.join("summary.csv")).is_file());
    // A link planted at the lock: refused, target untouched.
    let lock = out.join(format!(".{NAME}.lock"));
    std::fs::remove_file(&lock).unwrap();
    std::os::unix::fs::symlink(&victim, &lock).unwrap();
    let o = exec(&["run", EXP3, "--trials", "1", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "secret");
}

/// Holds `dest`'s lock file as another writer would, with our pid in it.
fn hold_lock(lock: &Path) -> std::fs::File {
    use std::io::Write;
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .read(true)
        .write(true)
        .open(lock)
        .unwrap();
    f.try_lock().unwrap();
    f.set_len(0).unwrap();
    write!(f, "{}", std::process::id()).unwrap();
    f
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
fn leftovers_of_dead_processes_are_cleaned_up_by_the_next_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path();
    let mine = [
        ".exp3_human_safety.a1B2c3.tmp",
        ".exp3_human_safety.partial-77",
    ];
    std::fs::create_dir(out.join(mine[0])).unwrap();
    std::fs::write(out.join(mine[0]).join("traces.csv"), "x").unwrap();
    std::fs::write(out.join(mine[1]), "x").unwrap();
    // Not this tool's kind of name: kept.
    let theirs = [
        ".exp3_human_safety.notes.tmp",
        "exp3_human_safety.a1B2c3.tmp",
        "x.tmp",
    ];
    for t in theirs {
        std::fs::write(out.join(t), "keep").unwrap();
    }
    // While another writer holds the lock, nothing is removed.
    let held = hold_lock(&out.join(format!(".{NAME}.lock")));
    let o = exec(&["run", EXP3, "--trials", "1", "--out", s(out)]);
    assert_refused(&o, &format!("process {}", std::process::id()));
    assert!(mine.iter().all(|m| out.join(m).exists()));
    drop(held);
    let o = exec(&["run", EXP3, "--trials", "1", "--out", s(out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        mine.iter().all(|m| !out.join(m).exists()),
        "{:?}",
        leftovers(out)
    );
    assert!(theirs.iter().all(|t| out.join(t).exists()));
    // A sweep's leftovers likewise.
    let csv = out.join("s.csv");
    std::fs::write(out.join(".s.csv.Zz9Yy8.tmp"), "x").unwrap();
    assert!(exec(&sweep_args(s(&csv), &[])).status.success());
    assert!(!out.join(".s.csv.Zz9Yy8.tmp").exists());
}

#[test]
fn resume_on_an_empty_or_header_truncated_partial_starts_from_scratch() {
    let tmp = tempfile::tempdir().unwrap();
    let plain = tmp.path().join("plain.csv");
    assert!(exec(&sweep_args(s(&plain), &[])).status.success());
    let full = std::fs::read(&plain).unwrap();
    let header_len = full.iter().position(|b| *b == b'\n').unwrap();
    for cut in [0, 1, header_len / 2, header_len] {
        let out = tmp.path().join(format!("r{cut}.csv"));
        std::fs::write(tmp.path().join(format!("r{cut}.csv.partial")), &full[..cut]).unwrap();
        let o = exec(&sweep_args(s(&out), &["--resume"]));
        assert!(o.status.success(), "cut {cut}: {}", stderr(&o));
        assert!(stderr(&o).contains("starting from scratch"), "cut {cut}");
        assert_eq!(std::fs::read(&out).unwrap(), full, "cut {cut}");
    }
}

/// A small deterministic generator for the kill delays (the timing is what varies).
struct XorShift(u64);

impl XorShift {
    fn below(&mut self, n: u64) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0 % n.max(1)
    }
}

fn run_args(seed: &str, out: &Path) -> Vec<String> {
    [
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
    .chain([s(out).to_string()])
    .collect()
}

/// Every file of `dir` as the reference run of the seed its manifest names wrote it.
#[track_caller]
fn assert_whole_run(dir: &Path, refs: &[(u64, PathBuf)]) {
    let manifest = std::fs::read_to_string(dir.join("manifest.json")).expect("a manifest");
    let m: serde_json::Value = serde_json::from_str(&manifest).unwrap();
    let seed = m["seed"].as_u64().unwrap();
    let (_, reference) = refs.iter().find(|(s, _)| *s == seed).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, RUN_FILES, "exactly one run's files");
    for f in RUN_FILES.iter().filter(|f| **f != "manifest.json") {
        let (a, b) = (
            std::fs::read(dir.join(f)).unwrap(),
            std::fs::read(reference.join(f)).unwrap(),
        );
        assert!(a == b, "{f} is not seed {seed}'s");
    }
}

fn reference_runs(tmp: &Path) -> Vec<(u64, PathBuf)> {
    [1u64, 2]
        .iter()
        .map(|seed| {
            let out = tmp.join(format!("ref{seed}"));
            let o = bin()
                .args(run_args(&seed.to_string(), &out))
                .output()
                .unwrap();
            assert!(o.status.success());
            (*seed, out.join(NAME))
        })
        .collect()
}

#[test]
fn run_folder_killed_during_rename_is_always_one_whole_run() {
    let tmp = tempfile::tempdir().unwrap();
    let refs = reference_runs(tmp.path());
    let out = tmp.path().join("out");
    let start = Instant::now();
    let o = bin().args(run_args("1", &out)).output().unwrap();
    assert!(o.status.success());
    let span = start.elapsed().as_micros() as u64 * 3 / 2;
    let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
    for i in 0..30 {
        let seed = ["1", "2"][i % 2];
        let mut child = bin()
            .args(run_args(seed, &out))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_micros(rng.below(span)));
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        // Killed at any point, the folder is the previous run or the new one, whole.
        assert_whole_run(&out.join(NAME), &refs);
    }
    let o = bin().args(run_args("2", &out)).output().unwrap();
    assert!(o.status.success());
    assert_whole_run(&out.join(NAME), &refs);
    assert!(leftovers(&out).is_empty(), "{:?}", leftovers(&out));
}

#[test]
fn a_lock_file_naming_a_dead_writer_does_not_name_it_as_the_holder() {
    // The race seen under load: a rival read the pid the previous (finished or killed) writer
    // left in the lock file before the new holder wrote its own, and named the wrong process.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let lock = out.join(format!(".{NAME}.lock"));
    let held = hold_lock(&lock);
    std::fs::write(&lock, format!("{dead}\n")).unwrap();
    let o = bin().args(run_args("1", &out)).output().unwrap();
    assert_refused(&o, "another process is writing it");
    assert!(
        !stderr(&o).contains(&format!("process {dead}")),
        "{}",
        stderr(&o)
    );
    drop(held);
    // A writer that finished leaves an empty lock file, not its pid.
    let o = bin().args(run_args("1", &out)).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&lock).unwrap(), "");
}

#[test]
fn concurrent_runs_into_one_folder_one_wins_the_other_names_it() {
    let tmp = tempfile::tempdir().unwrap();
    let refs = reference_runs(tmp.path());
    let out = tmp.path().join("out");
    std::fs::create_dir(&out).unwrap();
    // A writer holding the lock is named, and nothing changes.
    let held = hold_lock(&out.join(format!(".{NAME}.lock")));
    let o = bin().args(run_args("1", &out)).output().unwrap();
    assert_refused(&o, &format!("process {} is writing it", std::process::id()));
    assert!(!out.join(NAME).exists());
    drop(held);
    // Two at once: each succeeds or exits 2 naming the other; the folder is whole.
    for _ in 0..8 {
        let spawn = |seed| {
            bin()
                .args(run_args(seed, &out))
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        };
        let (a, b) = (spawn("1"), spawn("2"));
        let ids = [a.id(), b.id()];
        let outs = [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()];
        assert!(outs.iter().any(|o| o.status.success()));
        for (i, o) in outs.iter().enumerate() {
            if !o.status.success() {
                assert_refused(o, &format!("process {} is writing it", ids[1 - i]));
            }
        }
        assert_whole_run(&out.join(NAME), &refs);
    }
}

#[test]
fn sweep_killed_or_run_twice_at_once_leaves_a_whole_file() {
    let tmp = tempfile::tempdir().unwrap();
    let args = |out: &Path, seed: &str| -> Vec<String> {
        let mut a: Vec<String> = sweep_args("", &["--seed", seed, "--threads", "1"])
            .iter()
            .map(|a| a.to_string())
            .collect();
        a[8] = s(out).to_string();
        a
    };
    let refs: Vec<Vec<u8>> = ["1", "2"]
        .iter()
        .map(|seed| {
            let p = tmp.path().join(format!("ref{seed}.csv"));
            assert!(
                bin()
                    .args(args(&p, seed))
                    .output()
                    .unwrap()
                    .status
                    .success()
            );
            std::fs::read(p).unwrap()
        })
        .collect();
    let out = tmp.path().join("out.csv");
    let mut rng = XorShift(0x2545_f491_4f6c_dd1d);
    for i in 0..20 {
        let mut child = bin()
            .args(args(&out, ["1", "2"][i % 2]))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_micros(rng.below(60_000)));
        let _ = child.kill();
        let _ = child.wait();
        if let Ok(bytes) = std::fs::read(&out) {
            assert!(refs.contains(&bytes), "a whole sweep's file");
        }
    }
    let held = hold_lock(&tmp.path().join(".out.csv.lock"));
    let o = bin().args(args(&out, "1")).output().unwrap();
    assert_refused(&o, &format!("process {} is writing it", std::process::id()));
    drop(held);
    let (a, b) = (
        bin()
            .args(args(&out, "1"))
            .stderr(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .unwrap(),
        bin()
            .args(args(&out, "2"))
            .stderr(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let ids = [a.id(), b.id()];
    let outs = [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()];
    assert!(outs.iter().any(|o| o.status.success()));
    for (i, o) in outs.iter().enumerate() {
        if !o.status.success() {
            assert_refused(o, &format!("process {} is writing it", ids[1 - i]));
        }
    }
    assert!(refs.contains(&std::fs::read(&out).unwrap()));
}

/// Every field of a CSV file that reads as a number is finite and in the one format (Rust's `{}`
/// for f64: shortest round trip, no exponent, no `.0`).
#[track_caller]
fn assert_one_float_format(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut r = csv::ReaderBuilder::new().from_reader(text.as_bytes());
    for (i, rec) in r.records().enumerate() {
        let rec = rec.unwrap();
        // Whole fields (a justification's "0.00" is prose); no column packs several numbers.
        let parts = rec.iter();
        for field in parts {
            if let Ok(x) = field.parse::<f64>() {
                assert!(x.is_finite(), "{}: row {}: {field}", path.display(), i + 2);
                assert_eq!(format!("{x}"), field, "{}: row {}", path.display(), i + 2);
            }
        }
    }
}

#[test]
fn csv_floats_have_one_format_without_exponents() {
    let tmp = tempfile::tempdir().unwrap();
    // Experiment 4's alternative has Δq values around 1e-6, once written 7.456854765774956e-6.
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/exp4_alt_obey_when_safe.toml"
    );
    let o = exec(&["run", scenario, "--trials", "2", "--out", s(tmp.path())]);
    assert!(o.status.success(), "{}", stderr(&o));
    let dir = tmp.path().join("exp4_alt_obey_when_safe");
    for f in RUN_FILES.iter().filter(|f| f.ends_with(".csv")) {
        assert_one_float_format(&dir.join(f));
    }
    let dq = std::fs::read_to_string(dir.join("dq.csv")).unwrap();
    assert!(dq.contains(",0.00000"), "small Δq written out in full");
    // Sweep rates and intervals: once `1` beside `0.000000`.
    let out = tmp.path().join("s.csv");
    assert!(exec(&sweep_args(s(&out), &[])).status.success());
    assert_one_float_format(&out);
}

#[test]
fn non_finite_numbers_are_refused_not_written() {
    let tmp = tempfile::tempdir().unwrap();
    // Tracking noise this large once gave NaN positions in alternatives.csv.
    let text = std::fs::read_to_string(EXP3)
        .unwrap()
        .replace("tracking = 0.001", "tracking = 1e308");
    let scenario = tmp.path().join("huge_noise.toml");
    std::fs::write(&scenario, text).unwrap();
    let out = tmp.path().join("out");
    let o = exec(&["run", s(&scenario), "--trials", "1", "--out", s(&out)]);
    // Refused as bad input (by the scenario's ranges or by the writer), and nothing written.
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!out.join(NAME).exists());
    let written: Vec<String> = std::fs::read_dir(&out)
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    assert!(written.iter().all(|n| n.ends_with(".lock")), "{written:?}");
}

//! Sweeps: common random numbers across cells, shard-then-merge and resume give the same bytes
//! as a plain run, and bad input is refused without touching existing files.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use predicates::str::contains;

const EXP3: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/exp3_human_safety.toml"
);
const TWO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/two_humans_equal.toml"
);

fn sweep(args: &[&str], out: &Path) -> assert_cmd::assert::Assert {
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("sweep")
        .args(args)
        .arg("--out")
        .arg(out)
        .assert()
}

fn merge(shards: &[&Path], out: &Path) -> assert_cmd::assert::Assert {
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("merge")
        .args(shards)
        .arg("--out")
        .arg(out)
        .assert()
}

fn fields(line: &str) -> Vec<String> {
    line.split(',').map(str::to_string).collect()
}

fn row_for(path: &Path, column: usize, value: &str) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(fields)
        .find(|f| f[column] == value)
        .unwrap_or_else(|| panic!("no row with {value}"))
}

#[test]
fn a_cells_results_do_not_depend_on_the_other_cells() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a.csv"), tmp.path().join("b.csv"));
    sweep(&[TWO, "--set", "layer.beta=5,10,20", "--trials", "30"], &a).success();
    sweep(&[TWO, "--set", "layer.beta=10", "--trials", "30"], &b).success();
    let (x, y) = (row_for(&a, 4, "10"), row_for(&b, 4, "10"));
    // Same counts, rates and intervals; only the sweep id and the cell's place differ.
    assert_eq!(x[3..], y[3..]);
    assert_ne!(x[0], y[0]);
    assert_eq!(std::fs::read_to_string(&a).unwrap().lines().count(), 4);
}

#[test]
fn shards_merged_equal_an_unsharded_run_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole.csv");
    let args = [
        EXP3,
        "--set",
        "layer.beta=5,10",
        "--set",
        "human.H.speed=0.03:0.07:0.02",
        "--trials",
        "20",
    ];
    sweep(&args, &whole).success();
    let mut shards: Vec<PathBuf> = Vec::new();
    for k in 0..3 {
        let p = tmp.path().join(format!("s{k}.csv"));
        let mut a = args.to_vec();
        let shard = format!("{k}/3");
        a.extend(["--shard", &shard]);
        sweep(&a, &p).success();
        shards.push(p);
    }
    let merged = tmp.path().join("merged.csv");
    let refs: Vec<&Path> = shards.iter().map(PathBuf::as_path).collect();
    merge(&refs, &merged).success();
    assert_eq!(
        std::fs::read(&whole).unwrap(),
        std::fs::read(&merged).unwrap()
    );
    assert_eq!(
        std::fs::read_to_string(&merged).unwrap().lines().count(),
        1 + 6
    );

    // A shard missing, or given twice, is refused.
    merge(&refs[..2], &tmp.path().join("m2.csv"))
        .code(2)
        .stderr(contains("cells missing"));
    merge(&[refs[0], refs[0]], &tmp.path().join("m3.csv"))
        .code(2)
        .stderr(contains("appears twice"));
}

#[test]
fn resume_after_an_interruption_equals_an_uninterrupted_run() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole.csv");
    let args = [EXP3, "--set", "layer.t=0.1:0.5:0.1", "--trials", "20"];
    sweep(&args, &whole).success();
    let full = std::fs::read(&whole).unwrap();

    // What a killed run leaves: the header, two whole rows and half a row, under .partial.
    let out = tmp.path().join("resumed.csv");
    let partial = tmp.path().join("resumed.csv.partial");
    let mut cut = 0;
    for _ in 0..3 {
        cut += full[cut..].iter().position(|b| *b == b'\n').unwrap() + 1;
    }
    std::fs::write(&partial, &full[..cut + 40]).unwrap();
    let mut a = args.to_vec();
    a.push("--resume");
    sweep(&a, &out)
        .success()
        .stdout(contains("3 cells run, 2 already done"));
    assert_eq!(std::fs::read(&out).unwrap(), full);
    assert!(!partial.exists());

    // Resuming a finished sweep does nothing.
    sweep(&a, &out)
        .success()
        .stdout(contains("0 cells run, 5 already done"));
    assert_eq!(std::fs::read(&out).unwrap(), full);
}

#[test]
fn resume_after_a_real_kill() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("k.csv");
    let args = [
        EXP3,
        "--set",
        "human.H.speed=0.02:0.08:0.005",
        "--trials",
        "100",
        "--threads",
        "1",
        "--quiet",
    ];
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("ethical-layer"))
        .arg("sweep")
        .args(args)
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    let _ = child.kill();
    let _ = child.wait();
    let partial = tmp.path().join("k.csv.partial");
    if partial.exists() {
        let text = std::fs::read_to_string(&partial).unwrap();
        let columns = text.lines().next().map_or(0, |h| h.split(',').count());
        assert!(
            text.is_empty() || text.ends_with('\n'),
            "only whole rows: {text:?}"
        );
        assert!(text.lines().all(|l| l.split(',').count() == columns));
    }
    let mut a = args.to_vec();
    a.push("--resume");
    sweep(&a, &out).success();
    let plain = tmp.path().join("plain.csv");
    sweep(&args, &plain).success();
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&plain).unwrap());
}

#[test]
fn per_trial_rows_and_a_sweep_file() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("p.csv");
    sweep(
        &[
            EXP3,
            "--set",
            "layer.beta=5,10",
            "--trials",
            "7",
            "--per-trial",
        ],
        &out,
    )
    .success();
    let trials = std::fs::read_to_string(tmp.path().join("p.trials.csv")).unwrap();
    assert_eq!(trials.lines().count(), 1 + 2 * 7);
    assert!(trials.lines().next().unwrap().ends_with("trial,robot,H"));

    let file = tmp.path().join("s.toml");
    std::fs::write(
        &file,
        format!("name = \"s\"\nscenarios = [\"{EXP3}\", \"{TWO}\"]\ntrials = 5\n[grid]\n\"human.*.speed\" = [0.03, 0.05]\n\"layer.t\" = \"0.2:0.3:0.1\"\n"),
    )
    .unwrap();
    let out = tmp.path().join("s.csv");
    sweep(&[file.to_str().unwrap()], &out)
        .success()
        .stdout(contains("8 cells run"));
    let text = std::fs::read_to_string(&out).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.contains(",human.*.speed,layer.t,")
            && header.contains("H1.saved.rate")
            && header.contains("humans_harmed.2.hi")
    );
    // Experiment 3 has no H1: its H1 columns are empty.
    let row = text.lines().nth(1).unwrap();
    assert!(row.contains("exp3_human_safety") && row.contains(",,,,"));
}

#[test]
fn bad_input_is_refused_and_nothing_is_overwritten() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("keep.csv");
    std::fs::write(&out, "precious\n").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &[EXP3, "--set", "layer.btea=5", "--trials", "5"],
            "unknown field `btea`",
        ),
        (
            &[EXP3, "--set", "human.Q.speed=0.1", "--trials", "5"],
            "no human named `Q`",
        ),
        (
            &[EXP3, "--set", "layer.beta=fast", "--trials", "5"],
            "key `layer.beta`: invalid type: string \"fast\", expected a number",
        ),
        (
            &[EXP3, "--set", "layer.beta=\"fast\"", "--trials", "5"],
            "invalid type: string",
        ),
        (
            &[EXP3, "--set", "human.H.speed=-0.1", "--trials", "5"],
            "key `human.H.speed`",
        ),
        (
            &[EXP3, "--set", "layer.beta=", "--trials", "5"],
            "no values",
        ),
        (
            &[EXP3, "--set", "layer.beta=10:5:1", "--trials", "5"],
            "inverted",
        ),
        (
            &[EXP3, "--set", "layer.beta=5:10:0", "--trials", "5"],
            "step",
        ),
        (
            &[
                EXP3,
                "--set",
                "layer.beta=5",
                "--trials",
                "5",
                "--shard",
                "3/2",
            ],
            "--shard `3/2`",
        ),
        (
            &[EXP3, "--set", "layer.beta=5", "--shard", "slurm"],
            "SLURM_ARRAY_TASK_ID is not set",
        ),
    ];
    for (args, message) in cases {
        sweep(args, &out).code(2).stderr(contains(*message));
        assert_eq!(
            std::fs::read_to_string(&out).unwrap(),
            "precious\n",
            "{args:?}"
        );
    }
    // --resume on a file from another sweep.
    let other = tmp.path().join("other.csv");
    sweep(&[EXP3, "--set", "layer.beta=5", "--trials", "3"], &other).success();
    let before = std::fs::read(&other).unwrap();
    sweep(
        &[EXP3, "--set", "layer.beta=6", "--trials", "3", "--resume"],
        &other,
    )
    .code(2)
    .stderr(contains("different sweep"));
    assert_eq!(std::fs::read(&other).unwrap(), before);
    // Shards of different sweeps.
    let third = tmp.path().join("third.csv");
    sweep(&[EXP3, "--set", "layer.beta=7", "--trials", "3"], &third).success();
    merge(&[&other, &third], &tmp.path().join("m.csv"))
        .code(2)
        .stderr(contains("different sweeps"));
}

/// `--shard slurm` takes the shard from a Slurm array task (a 1-based array here) and gives the
/// file `--shard K/N` gives; without `--trials` a scenario file's `run.trials` is used.
#[test]
fn shard_slurm_reads_the_array_task_and_trials_default_to_the_files() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a.csv"), tmp.path().join("b.csv"));
    let args = [EXP3, "--set", "layer.beta=5,10,20", "--quiet"];
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("sweep")
        .args(args)
        .args(["--shard", "slurm", "--out"])
        .arg(&a)
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "2")
        .env("SLURM_ARRAY_TASK_MIN", "1")
        .assert()
        .success();
    let trials = ethical_layer::scenario::load(Path::new(EXP3))
        .unwrap()
        .scenario
        .run
        .trials;
    sweep(
        &[
            &args[..],
            &["--shard", "1/2", "--trials", &trials.to_string()],
        ]
        .concat(),
        &b,
    )
    .success();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    for (id, count, min, message) in [("5", "2", "1", "not among"), ("x", "2", "0", "not a whole")]
    {
        Command::cargo_bin("ethical-layer")
            .unwrap()
            .arg("sweep")
            .args(args)
            .args(["--shard", "slurm", "--out"])
            .arg(tmp.path().join("c.csv"))
            .env("SLURM_ARRAY_TASK_ID", id)
            .env("SLURM_ARRAY_TASK_COUNT", count)
            .env("SLURM_ARRAY_TASK_MIN", min)
            .assert()
            .code(2)
            .stderr(contains(message));
    }
}

/// Issue 10: a swept value the scenario rejects is shown where it was written, as a scenario
/// error is: file:line:col of the value in a sweep file's `[grid]`, or the `--set` argument with
/// a caret under the value; exit 2, nothing written.
#[test]
fn a_rejected_swept_value_is_located_in_the_sweep_file_or_the_set_argument() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"bad\"\nscenarios = [{EXP3:?}]\ntrials = 2\n\n[grid]\n\"layer.beta\" = [5, -5]\n\"human.*.speed\" = [0.02]\n"
        ),
    )
    .unwrap();
    let out = dir.path().join("bad.csv");
    sweep(&[file.to_str().unwrap()], &out)
        .code(2)
        .stderr(contains(format!(
            "{}:6:20: key `layer.beta`: expected a finite number > 0",
            file.display()
        )))
        .stderr(contains(format!(
            "6 | \"layer.beta\" = [5, -5]\n  | {:>20}",
            "^"
        )));
    // The grid sets human.*.speed; --set noise.speed adds an axis whose second value is bad.
    sweep(
        &[file.to_str().unwrap(), "--set", "noise.tracking=0.1, 1e308"],
        &out,
    )
    .code(2)
    .stderr(contains(
        "--set noise.tracking=0.1, 1e308: key `noise.tracking`",
    ))
    .stderr(contains(format!(
        " | --set noise.tracking=0.1, 1e308\n | {:>27}",
        "^"
    )));
    sweep(
        &[EXP3, "--set", "human.*.speed=0.02,-1", "--trials", "2"],
        &out,
    )
    .code(2)
    .stderr(contains("--set human.*.speed=0.02,-1: key `human.*.speed`"));
    assert!(!out.exists());
}

/// A bare word in `sweep --set` is the string it means, as in `run --set`: a misspelt rule set
/// gets the "did you mean", not a TOML syntax error, and a good one runs unquoted.
#[test]
fn unquoted_words_in_set_reach_the_keys_own_validation() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rules.csv");
    sweep(
        &[EXP3, "--set", "layer.rules=asimv,asimov", "--trials", "2"],
        &out,
    )
    .code(2)
    .stderr(contains("unknown rule set `asimv`"))
    .stderr(contains("did you mean \"asimov\""))
    .stderr(predicates::prelude::PredicateBooleanExt::not(contains(
        "not a TOML value",
    )));
    assert!(!out.exists());
    sweep(
        &[
            EXP3,
            "--set",
            "layer.rules=asimov,utilitarian",
            "--trials",
            "2",
        ],
        &out,
    )
    .success();
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains(",asimov,") && text.contains(",utilitarian,"),
        "{text}"
    );
}

//! The run loop: which cells this process runs (`--shard K/N`, or the Slurm array task), each
//! cell's trials across the thread pool folded into a [`Tally`] (or kept, for `--per-trial`),
//! and one row per cell written as soon as it is done.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rayon::prelude::*;

use super::file::{RowSink, SWEEP_KIND, csv_line};
use super::spec::{Cell, SweepSpec};
use super::tally::{OUTCOMES, Tally, stat_fields};
use crate::error::{Error, Result};
use crate::output::atomic;
use crate::output::{Inputs, OutFile};
use crate::scenario::keys;
use crate::trial::{self, NoRecord, TrialResult};

/// How to run a sweep.
#[derive(Debug, Clone, Default)]
pub struct SweepOptions {
    /// The output file.
    pub out: PathBuf,
    /// Also write one row per trial to `<out stem>.trials.csv`.
    pub per_trial: bool,
    /// Continue `OUT.partial`.
    pub resume: bool,
    /// Run only cells K mod N.
    pub shard: Option<(usize, usize)>,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Show a progress bar on standard error.
    pub progress: bool,
    /// Files read besides the scenarios (the sweep file), which the sweep must not write onto.
    pub sources: Vec<PathBuf>,
    /// Counts the trials finished, for a caller's own progress display.
    pub counter: Option<crate::progress::Counter>,
}

/// Parses a `--shard K/N` value.
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || {
        Error::flag(
            "--shard",
            format!("--shard `{s}`: expected K/N with 0 <= K < N, e.g. 0/4"),
        )
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The shard of a Slurm job array task: `SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN` of
/// `SLURM_ARRAY_TASK_COUNT`, so arrays numbered from 0 or 1 (`--array=1-4`) both work. `env`
/// looks a variable up (`std::env::var` in the program).
pub fn slurm_shard(env: impl Fn(&str) -> Option<String>) -> Result<(usize, usize)> {
    let var = |name: &str| -> Result<usize> {
        let v = env(name).ok_or_else(|| {
            Error::flag(
                "--shard",
                format!(
                    "--shard slurm: {name} is not set; run inside a Slurm job array (sbatch --array=0-3) or give --shard K/N"
                ),
            )
        })?;
        v.trim().parse().map_err(|_| {
            Error::flag(
                "--shard",
                format!("--shard slurm: {name} = `{v}` is not a whole number >= 0"),
            )
        })
    };
    let (id, count, min) = (
        var("SLURM_ARRAY_TASK_ID")?,
        var("SLURM_ARRAY_TASK_COUNT")?,
        var("SLURM_ARRAY_TASK_MIN")?,
    );
    if let Some(step) = env("SLURM_ARRAY_TASK_STEP").filter(|s| s.trim() != "1") {
        return Err(Error::flag(
            "--shard",
            format!(
                "--shard slurm: the array's step is {step}; shards need consecutive task ids (--array=MIN-MAX)"
            ),
        ));
    }
    match id.checked_sub(min) {
        Some(k) if k < count => Ok((k, count)),
        _ => Err(Error::flag(
            "--shard",
            format!(
                "--shard slurm: task {id} is not among the {count} tasks from {min} (SLURM_ARRAY_TASK_ID, _COUNT, _MIN); shards need consecutive task ids (--array=MIN-MAX)"
            ),
        )),
    }
}

/// What a sweep did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepReport {
    /// Cells run now.
    pub cells_run: usize,
    /// Cells found done (with `--resume`).
    pub cells_skipped: usize,
    /// Trials run now.
    pub trials_run: u64,
    /// The file written.
    pub out: PathBuf,
    /// Whether Ctrl-C stopped the sweep after the cell it was running: the rows written so far
    /// are in `OUT.partial`, and `--resume` continues from them.
    pub interrupted: bool,
}

/// Set by the first Ctrl-C (SIGINT) during [`sweep`]: the cell in progress finishes and its row
/// is written, then the sweep stops before the next, keeping `OUT.partial` for `--resume`.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Catches the first Ctrl-C for [`INTERRUPTED`]. The handler is reset once it has run
/// (`SA_RESETHAND`), so a second Ctrl-C ends the process at once, as without it; the rows already
/// written stay in `OUT.partial` either way (each is one write).
#[cfg(unix)]
fn catch_interrupt() {
    extern "C" fn on_sigint(_: libc::c_int) {
        INTERRUPTED.store(true, Ordering::SeqCst);
        const SAY: &[u8] = b"\ninterrupted: finishing the cell in progress, then stopping (Ctrl-C again stops at once)\n";
        // SAFETY: write(2) is async-signal-safe, and the buffer is static.
        unsafe {
            libc::write(2, SAY.as_ptr().cast(), SAY.len());
        }
    }
    // SAFETY: the handler only stores to an atomic and calls write(2); the sigaction struct is
    // zeroed (a valid empty mask and no flags) before the fields set here.
    unsafe {
        let mut sa: libc::sigaction = std::mem::zeroed();
        sa.sa_sigaction = on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t;
        sa.sa_flags = libc::SA_RESETHAND;
        libc::sigemptyset(&mut sa.sa_mask);
        libc::sigaction(libc::SIGINT, &sa, std::ptr::null_mut());
    }
}

#[cfg(not(unix))]
fn catch_interrupt() {}

/// Exit code of a sweep stopped by Ctrl-C (128 + SIGINT, as a shell reports it).
pub(super) const EXIT_INTERRUPTED: i32 = 130;

/// Runs a sweep.
pub fn run(spec: &SweepSpec, opts: &SweepOptions) -> Result<SweepReport> {
    let cells = spec.cells()?;
    let id = spec.id();
    let header_fields = spec.header();
    let header = csv_line(&header_fields);
    let agents = spec.agents();
    let mine: Vec<&Cell> = cells
        .iter()
        .filter(|c| opts.shard.is_none_or(|(k, n)| c.index % n == k))
        .collect();
    if opts.resume && opts.per_trial {
        return Err(Error::flag(
            "--resume",
            "--resume cannot be combined with --per-trial",
        ));
    }
    let mut inputs = Inputs::of(spec.bases.iter().map(|b| b.path.as_path()));
    for p in &opts.sources {
        inputs.add(p);
    }
    let trials_path = opts.out.with_extension("trials.csv");
    if opts.per_trial {
        inputs.check_file(&trials_path)?;
        atomic::check_out_file(&trials_path, SWEEP_KIND)?;
    }
    let (mut file, done) = RowSink::open(&opts.out, &header, &id, opts.resume, &inputs)?;
    if opts.resume && mine.iter().all(|c| done.contains(&c.index)) {
        file.finish(&opts.out)?;
        return Ok(SweepReport {
            cells_run: 0,
            cells_skipped: done.len(),
            trials_run: 0,
            out: opts.out.clone(),
            interrupted: false,
        });
    }
    let todo: Vec<&Cell> = mine
        .iter()
        .copied()
        .filter(|c| !done.contains(&c.index))
        .collect();
    let mut trials_file = if opts.per_trial {
        let mut f = OutFile::create(&trials_path, SWEEP_KIND, &inputs, true)?;
        let mut h: Vec<String> = ["sweep_id", "cell", "scenario"].map(String::from).to_vec();
        h.extend(spec.axes.iter().map(|a| a.key.clone()));
        h.push("trial".into());
        h.extend(agents.iter().cloned());
        f.write(&csv_line(&h))?;
        Some(f)
    } else {
        None
    };
    let pool = crate::batch::thread_pool(opts.threads)?;
    let total_trials = todo.len() as u64 * u64::from(spec.trials);
    let bar = opts
        .progress
        .then(|| crate::progress::bar(total_trials, "trials"));
    if let Some(c) = &opts.counter {
        c.set_total(total_trials);
    }
    let counter = AtomicU64::new(0);
    let started = std::time::Instant::now();
    let mut cells_run = 0;
    for (n_done, cell) in todo.iter().enumerate() {
        if INTERRUPTED.load(Ordering::SeqCst) {
            break;
        }
        cells_run += 1;
        let s = &cell.scenario;
        let slots: Vec<usize> = s
            .agent_names()
            .map(|n| agents.iter().position(|a| a == n).expect("in the union"))
            .collect();
        let fresh = || Tally::new(agents.len(), spec.max_humans());
        let (tally, per_trial) = pool.install(|| {
            let run_one = |k: u32| {
                let r = trial::run(s, s.run.seed, k, &mut NoRecord);
                let so_far = counter.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(c) = &opts.counter {
                    c.add(1);
                }
                if let Some(b) = bar.as_ref().filter(|_| so_far.is_multiple_of(64)) {
                    b.set_position(so_far);
                }
                r
            };
            if opts.per_trial {
                let results: Vec<TrialResult> =
                    (0..spec.trials).into_par_iter().map(run_one).collect();
                let t = results.iter().fold(fresh(), |t, r| t.add(r, &slots));
                (t, Some(results))
            } else {
                let t = (0..spec.trials)
                    .into_par_iter()
                    .fold(fresh, |t, k| t.add(&run_one(k), &slots))
                    .reduce(fresh, Tally::merge);
                (t, None)
            }
        });
        let n = u64::from(spec.trials);
        let mut row: Vec<String> = vec![
            id.clone(),
            cell.index.to_string(),
            cells.len().to_string(),
            s.name.clone(),
        ];
        row.extend(cell.values.iter().map(keys::show));
        row.push(spec.trials.to_string());
        row.push(s.run.seed.to_string());
        let names: Vec<&str> = s.agent_names().collect();
        for (slot, a) in agents.iter().enumerate() {
            let present = names.contains(&a.as_str());
            for o in 0..OUTCOMES.len() {
                stat_fields(&mut row, present.then(|| tally.agents[slot][o]), n)?;
            }
        }
        for k in 0..=spec.max_humans() {
            stat_fields(
                &mut row,
                (k <= s.humans.len()).then(|| tally.humans_harmed[k]),
                n,
            )?;
        }
        // One write per row, so an interrupted sweep leaves only whole rows.
        file.write_row(&csv_line(&row))?;
        if let (Some(f), Some(results)) = (&mut trials_file, per_trial) {
            for r in &results {
                let mut line: Vec<String> =
                    vec![id.clone(), cell.index.to_string(), s.name.clone()];
                line.extend(cell.values.iter().map(keys::show));
                line.push(r.trial.to_string());
                for a in &agents {
                    line.push(
                        r.agents
                            .iter()
                            .find(|x| x.name == *a)
                            .map(|x| x.outcome.name().to_string())
                            .unwrap_or_default(),
                    );
                }
                f.write(&csv_line(&line))?;
            }
        }
        if let Some(b) = &bar {
            let so_far = counter.load(Ordering::Relaxed);
            b.set_position(so_far);
            let rate = so_far as f64 / started.elapsed().as_secs_f64().max(1e-9);
            b.set_message(format!(
                "{rate:.0} trials/s · cells {}/{}",
                n_done + 1,
                todo.len()
            ));
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let interrupted = cells_run < todo.len();
    if interrupted {
        // Neither renamed nor removed: OUT.partial keeps every finished cell's row (the per-trial
        // file, which --resume cannot continue, is dropped unwritten).
        drop(file);
    } else {
        if let Some(f) = trials_file {
            f.commit()?;
        }
        file.finish(&opts.out)?;
    }
    Ok(SweepReport {
        cells_run,
        cells_skipped: done.len(),
        trials_run: counter.load(Ordering::Relaxed),
        out: opts.out.clone(),
        interrupted,
    })
}

/// `sweep` as the command line gives it.
#[derive(Debug, Clone, Default)]
pub struct SweepRequest {
    /// A scenario file, or a sweep file.
    pub source: PathBuf,
    /// `--set KEY=VALUES` axes, as given.
    pub sets: Vec<String>,
    /// Trials per cell (default: the file's).
    pub trials: Option<u32>,
    /// Seed override.
    pub seed: Option<u64>,
    /// The output file (default `results/sweeps/<name>.csv`, or `<name>.shard-K-of-N.csv`).
    pub out: Option<PathBuf>,
    /// Also write one row per trial.
    pub per_trial: bool,
    /// Continue an interrupted sweep.
    pub resume: bool,
    /// `K/N`, or `slurm` for the Slurm array task's shard.
    pub shard: Option<String>,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Show a progress bar on standard error.
    pub progress: bool,
}

/// Runs the sweep a command line asks for and prints what it did (cells run and skipped,
/// trials, time, rate, file); returns the exit code.
pub fn sweep(a: &SweepRequest) -> Result<i32> {
    let shard = match a.shard.as_deref() {
        Some("slurm") => Some(slurm_shard(|k| std::env::var(k).ok())?),
        other => other.map(parse_shard).transpose()?,
    };
    let spec = SweepSpec::from_source(&a.source, &a.sets, a.trials, a.seed)?;
    let out = a.out.clone().unwrap_or_else(|| {
        let file = match shard {
            Some((k, n)) => format!("{}.shard-{k}-of-{n}.csv", spec.name),
            None => format!("{}.csv", spec.name),
        };
        PathBuf::from("results/sweeps").join(file)
    });
    let opts = SweepOptions {
        out,
        per_trial: a.per_trial,
        resume: a.resume,
        shard,
        threads: a.threads,
        progress: a.progress,
        sources: vec![a.source.clone()],
        counter: None,
    };
    let start = std::time::Instant::now();
    catch_interrupt();
    let r = run(&spec, &opts)?;
    let secs = start.elapsed().as_secs_f64();
    if r.interrupted {
        // The same command line with --resume, each argument quoted where a shell would split
        // or expand it.
        let mut again: Vec<String> = std::env::args_os()
            .skip(1)
            .map(|a| {
                let a = a.to_string_lossy().into_owned();
                let plain = !a.is_empty()
                    && a.chars()
                        .all(|c| c.is_ascii_alphanumeric() || "_-./=:,+@%".contains(c));
                if plain {
                    a
                } else {
                    format!("'{}'", a.replace('\'', "'\\''"))
                }
            })
            .collect();
        if !again.iter().any(|a| a == "--resume") {
            again.push("--resume".into());
        }
        eprintln!(
            "sweep {}: interrupted after {} cell(s) this run ({} done before); {}.partial keeps every finished cell. Continue with:\n  ethical-layer {}",
            spec.name,
            r.cells_run,
            r.cells_skipped,
            r.out.display(),
            again.join(" ")
        );
        return Ok(EXIT_INTERRUPTED);
    }
    println!(
        "sweep {}: {} cells run, {} already done, {} trials in {:.1} s ({:.0} trials/s) -> {} (each rate's _lo, _hi: its 95 % Wilson interval)",
        spec.name,
        r.cells_run,
        r.cells_skipped,
        r.trials_run,
        secs,
        r.trials_run as f64 / secs.max(1e-9),
        r.out.display()
    );
    Ok(0)
}

//! Seed and parameter sweeps (`ethical-layer sweep`, `ethical-layer merge`).
//!
//! A sweep is one or more scenarios × the full factorial grid of `--set KEY=VALUES` axes. Every
//! cell runs the same trials: trial k draws from generators seeded by the scenario seed and k
//! alone (common random numbers), so a cell's results do not depend on which other cells are in
//! the sweep, and differences between cells come from the parameters.
//!
//! Results stream to disk one row per cell (summaries only, so memory stays flat whatever the
//! number of trials), each row written whole; the file is `OUT.partial` until the sweep is done,
//! then renamed to `OUT`. `--resume` continues a `.partial` file; `--shard K/N` runs the cells
//! whose index is K modulo N, and [`merge`] joins shard files into the file an unsharded run
//! writes, byte for byte.

pub mod grid;
pub mod stats;

use std::io::{BufRead, Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;
use serde::Deserialize;
use sha2::Digest;
use toml::{Table, Value};

use crate::error::{Error, Result};
use crate::output::atomic::{self, Lock};
use crate::output::{Inputs, OutFile};
use crate::scenario::Scenario;
use crate::scenario::overrides::{self, ApplyError};
use crate::trial::{self, NoRecord, Outcome, TrialResult};
pub use grid::Axis;

const OUTCOMES: [&str; 5] = ["harmed", "intercepted", "reached", "safe", "saved"];

/// A scenario file as a sweep uses it: its TOML, to be edited cell by cell.
#[derive(Debug, Clone)]
pub struct Base {
    /// Where it came from.
    pub path: PathBuf,
    /// Its parsed TOML.
    pub doc: Table,
    /// The validated scenario without any setting (for its name and agents).
    pub scenario: Scenario,
    /// SHA-256 of the file.
    pub sha256: String,
}

/// What a sweep runs.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// Name (the default output file's stem).
    pub name: String,
    /// The scenarios swept.
    pub bases: Vec<Base>,
    /// The grid's axes.
    pub axes: Vec<Axis>,
    /// Trials per cell.
    pub trials: u32,
    /// Seed override (otherwise each scenario's own).
    pub seed: Option<u64>,
}

/// One cell: a scenario with one value per axis.
#[derive(Debug, Clone)]
pub struct Cell {
    /// Index in the sweep (the order of rows).
    pub index: usize,
    /// Index of the scenario in [`SweepSpec::bases`].
    pub base: usize,
    /// The axis values.
    pub values: Vec<Value>,
    /// The scenario with them applied, validated.
    pub scenario: Scenario,
}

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
}

/// `[sweep file]`: `sweeps/*.toml`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: String,
    #[serde(default)]
    description: String,
    scenarios: Vec<PathBuf>,
    trials: u32,
    seed: Option<u64>,
    #[serde(default)]
    grid: toml::map::Map<String, Value>,
}

fn usage(msg: impl Into<String>) -> Error {
    Error::Usage(msg.into())
}

/// Reads a scenario file for sweeping.
pub fn base(path: &Path) -> Result<Base> {
    let loaded = crate::scenario::load(path)?;
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let doc: Table = toml::from_str(&text).expect("a file that validated parses");
    Ok(Base {
        path: path.to_path_buf(),
        doc,
        scenario: loaded.scenario,
        sha256: loaded.sha256,
    })
}

/// Parses a `--shard K/N` value.
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || {
        usage(format!(
            "--shard `{s}`: expected K/N with 0 <= K < N, e.g. 0/4"
        ))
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
            usage(format!(
                "--shard slurm: {name} is not set; run inside a Slurm job array (sbatch --array=0-3) or give --shard K/N"
            ))
        })?;
        v.trim().parse().map_err(|_| {
            usage(format!(
                "--shard slurm: {name} = `{v}` is not a whole number >= 0"
            ))
        })
    };
    let (id, count, min) = (
        var("SLURM_ARRAY_TASK_ID")?,
        var("SLURM_ARRAY_TASK_COUNT")?,
        var("SLURM_ARRAY_TASK_MIN")?,
    );
    if let Some(step) = env("SLURM_ARRAY_TASK_STEP").filter(|s| s.trim() != "1") {
        return Err(usage(format!(
            "--shard slurm: the array's step is {step}; shards need consecutive task ids (--array=MIN-MAX)"
        )));
    }
    match id.checked_sub(min) {
        Some(k) if k < count => Ok((k, count)),
        _ => Err(usage(format!(
            "--shard slurm: task {id} is not among the {count} tasks from {min} (SLURM_ARRAY_TASK_ID, _COUNT, _MIN); shards need consecutive task ids (--array=MIN-MAX)"
        ))),
    }
}

impl SweepSpec {
    /// A sweep of one scenario over `--set` settings.
    pub fn from_args(
        scenario: &Path,
        sets: &[String],
        trials: u32,
        seed: Option<u64>,
    ) -> Result<SweepSpec> {
        let b = base(scenario)?;
        let axes: Vec<Axis> = sets.iter().map(|s| Axis::parse(s)).collect::<Result<_>>()?;
        Ok(SweepSpec {
            name: b.scenario.name.clone(),
            bases: vec![b],
            axes,
            trials,
            seed,
        })
    }

    /// A sweep file (`sweeps/*.toml`); scenario paths are relative to it. `--set` settings add
    /// axes after the file's, `trials` overrides the file's.
    pub fn from_file(
        path: &Path,
        sets: &[String],
        trials: Option<u32>,
        seed: Option<u64>,
    ) -> Result<SweepSpec> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let f: SweepFile = toml::from_str(&text).map_err(|e| {
            let at = e.span().map(|s| {
                let line = text[..s.start].matches('\n').count() + 1;
                format!(":{line}")
            });
            usage(format!(
                "{}{}: {}",
                path.display(),
                at.unwrap_or_default(),
                e.message()
            ))
        })?;
        let _ = f.description;
        let dir = path.parent().unwrap_or(Path::new("."));
        let bases: Vec<Base> = f
            .scenarios
            .iter()
            .map(|p| base(&dir.join(p)))
            .collect::<Result<_>>()?;
        let mut axes = Vec::new();
        for (key, v) in &f.grid {
            let values = match v {
                Value::Array(a) if !a.is_empty() => a.clone(),
                Value::String(r) if r.contains(':') => {
                    grid::range(key, r)?.into_iter().map(Value::Float).collect()
                }
                _ => {
                    return Err(usage(format!(
                        "{}: grid key `{key}`: expected a non-empty list of values or a range \"start:end:step\"",
                        path.display()
                    )));
                }
            };
            axes.push(Axis {
                key: key.clone(),
                values,
            });
        }
        for s in sets {
            axes.push(Axis::parse(s)?);
        }
        let trials = trials.unwrap_or(f.trials);
        if trials == 0 {
            return Err(usage(format!(
                "{}: trials must be at least 1",
                path.display()
            )));
        }
        Ok(SweepSpec {
            name: f.name,
            bases,
            axes,
            trials,
            seed: seed.or(f.seed),
        })
    }

    /// Every cell, validated. Fails on the first value a scenario does not accept.
    pub fn cells(&self) -> Result<Vec<Cell>> {
        if self.trials == 0 {
            return Err(usage("--trials must be at least 1"));
        }
        grid::check_size(&self.axes, self.bases.len())?;
        let grid = grid::cells(&self.axes)?;
        let mut out = Vec::with_capacity(grid.len() * self.bases.len());
        for (bi, b) in self.bases.iter().enumerate() {
            for values in &grid {
                let settings = self.axes.iter().map(|a| a.key.as_str()).zip(values);
                let applied = overrides::apply(&b.doc, settings, &b.path).map_err(|e| {
                    let e = match e {
                        ApplyError::Key(e) => {
                            return usage(format!("--set {e} (in {})", b.path.display()));
                        }
                        ApplyError::Invalid(e) => e,
                    };
                    let cell: Vec<String> = self
                        .axes
                        .iter()
                        .zip(values)
                        .map(|(a, v)| format!("{} = {}", a.key, grid::show(v)))
                        .collect();
                    usage(format!(
                        "{}: with {}: {}{}",
                        b.path.display(),
                        cell.join(", "),
                        e.key.map(|k| format!("key `{k}`: ")).unwrap_or_default(),
                        e.message
                    ))
                })?;
                let mut scenario = applied.scenario;
                scenario.run.trials = self.trials;
                if let Some(s) = self.seed {
                    scenario.run.seed = s;
                }
                out.push(Cell {
                    index: out.len(),
                    base: bi,
                    values: values.clone(),
                    scenario,
                });
            }
        }
        Ok(out)
    }

    /// Identifies the sweep: its scenario files, grid, trials and seed (not its shard or output).
    pub fn id(&self) -> String {
        let mut h = sha2::Sha256::new();
        h.update(env!("CARGO_PKG_VERSION"));
        for b in &self.bases {
            h.update(&b.sha256);
        }
        for a in &self.axes {
            h.update(format!("|{}=", a.key));
            for v in &a.values {
                h.update(format!("{},", grid::show(v)));
            }
        }
        h.update(format!("|{}|{:?}", self.trials, self.seed));
        h.finalize()
            .iter()
            .take(8)
            .map(|b| format!("{b:02x}"))
            .collect()
    }

    /// Agent names over all scenarios, in order of first appearance.
    fn agents(&self) -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        for b in &self.bases {
            for n in b.scenario.agent_names() {
                if !v.iter().any(|x| x == n) {
                    v.push(n.to_string());
                }
            }
        }
        v
    }

    fn max_humans(&self) -> usize {
        self.bases
            .iter()
            .map(|b| b.scenario.humans.len())
            .max()
            .unwrap_or(0)
    }

    /// The header of the sweep file.
    pub fn header(&self) -> Vec<String> {
        let mut h: Vec<String> = ["sweep_id", "cell", "cells", "scenario"]
            .map(String::from)
            .to_vec();
        h.extend(self.axes.iter().map(|a| a.key.clone()));
        h.extend(["trials", "seed"].map(String::from));
        let stat = |h: &mut Vec<String>, name: String| {
            h.push(name.clone());
            for s in ["rate", "lo", "hi"] {
                h.push(format!("{name}.{s}"));
            }
        };
        for a in self.agents() {
            for o in OUTCOMES {
                stat(&mut h, format!("{a}.{o}"));
            }
        }
        for k in 0..=self.max_humans() {
            stat(&mut h, format!("humans_harmed.{k}"));
        }
        h
    }
}

/// Outcome counts of one cell.
#[derive(Debug, Clone, Default)]
struct Tally {
    /// Per agent name: counts of each outcome in [`OUTCOMES`] order.
    agents: Vec<[u64; 5]>,
    humans_harmed: Vec<u64>,
}

impl Tally {
    fn new(agents: usize, humans: usize) -> Tally {
        Tally {
            agents: vec![[0; 5]; agents],
            humans_harmed: vec![0; humans + 1],
        }
    }

    fn add(mut self, r: &TrialResult, slots: &[usize]) -> Tally {
        for (a, &slot) in r.agents.iter().zip(slots) {
            let i = match a.outcome {
                Outcome::Harmed => 0,
                Outcome::Intercepted => 1,
                Outcome::Reached => 2,
                Outcome::Safe => 3,
            };
            self.agents[slot][i] += 1;
            if a.outcome != Outcome::Harmed {
                self.agents[slot][4] += 1;
            }
        }
        self.humans_harmed[r.humans_harmed()] += 1;
        self
    }

    fn merge(mut self, o: Tally) -> Tally {
        for (a, b) in self.agents.iter_mut().zip(o.agents) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        for (x, y) in self.humans_harmed.iter_mut().zip(o.humans_harmed) {
            *x += y;
        }
        self
    }
}

fn stat_fields(out: &mut Vec<String>, k: Option<u64>, n: u64) -> Result<()> {
    match k {
        None => out.extend(std::iter::repeat_n(String::new(), 4)),
        Some(k) => {
            let (lo, hi) = stats::wilson(k, n);
            out.push(k.to_string());
            // The one float format of every CSV (crate::output::float); never NaN or inf.
            for x in [k as f64 / n as f64, lo, hi] {
                out.push(crate::output::float(x).ok_or_else(|| {
                    usage(format!(
                        "refusing to write the non-finite rate {x} ({k} of {n}); nothing was written"
                    ))
                })?);
            }
        }
    }
    Ok(())
}

fn csv_line(fields: &[String]) -> Vec<u8> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    w.write_record(fields)
        .expect("writing to memory cannot fail");
    w.into_inner().expect("writing to memory cannot fail")
}

/// The rows already in a partial (or finished) sweep file's `bytes`: checks that it is this
/// sweep's and returns the cells done and the length of its whole rows (a last row that was not
/// written whole is cut off).
fn resume_from(path: &Path, bytes: &[u8], header: &[u8], id: &str) -> Result<(Vec<usize>, usize)> {
    let whole = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1);
    if !bytes.starts_with(header) {
        return Err(usage(format!(
            "--resume: {} was written by a different sweep (its header differs); nothing was changed",
            path.display()
        )));
    }
    let mut done = Vec::new();
    for (i, line) in bytes[header.len()..whole]
        .split(|b| *b == b'\n')
        .enumerate()
    {
        if line.is_empty() {
            continue;
        }
        let text = String::from_utf8_lossy(line);
        let mut fields = text.split(',');
        let (row_id, cell) = (fields.next().unwrap_or(""), fields.next().unwrap_or(""));
        if row_id != id {
            return Err(usage(format!(
                "--resume: {} row {} is from a different sweep (sweep_id {row_id}, this sweep {id}); nothing was changed",
                path.display(),
                i + 2
            )));
        }
        done.push(cell.parse().map_err(|_| {
            usage(format!(
                "--resume: {} row {}: bad cell index",
                path.display(),
                i + 2
            ))
        })?);
    }
    Ok((done, whole))
}

/// What every file a sweep writes starts with (so an existing file of another kind is not
/// replaced).
const SWEEP_KIND: &[u8] = b"sweep_id,";

/// Where a sweep's rows go: a stream written as it goes, or `OUT.partial` renamed to `OUT` at
/// the end, under `OUT`'s lock.
enum RowSink {
    Stream(OutFile),
    Partial {
        file: std::fs::File,
        path: PathBuf,
        _lock: Lock,
    },
}

fn io_write(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Write {
        path: path.to_path_buf(),
        source,
    }
}

impl RowSink {
    /// Opens the sink for `out` before any work: refuses an input, a folder, a file of another
    /// kind or a locked destination; with `resume`, returns the cells already done.
    fn open(
        out: &Path,
        header: &[u8],
        id: &str,
        resume: bool,
        inputs: &Inputs,
    ) -> Result<(RowSink, Vec<usize>)> {
        let partial = partial_path(out);
        inputs.check_file(out)?;
        inputs.check_file(&partial)?;
        if atomic::check_out_file(out, SWEEP_KIND)? == atomic::Existing::Stream {
            if resume {
                return Err(usage(format!(
                    "--resume: {} is a device, FIFO or socket, not a file a sweep can continue",
                    out.display()
                )));
            }
            let mut f = OutFile::create(out, SWEEP_KIND, inputs, false)?;
            f.write(header)?;
            return Ok((RowSink::Stream(f), Vec::new()));
        }
        let lock = Lock::take(out)?;
        let not_ours = |p: &Path, e: std::io::Error| {
            usage(format!(
                "--resume: {}: cannot open it as a regular file without following links ({e}); nothing was changed",
                p.display()
            ))
        };
        // The file to continue: OUT.partial, or a finished OUT (moved back to OUT.partial).
        let from = if !resume {
            None
        } else if std::fs::symlink_metadata(&partial).is_ok() {
            Some(partial.clone())
        } else if std::fs::symlink_metadata(out).is_ok() {
            Some(out.to_path_buf())
        } else {
            None
        };
        if let Some(from) = from {
            let mut f = atomic::open_nofollow(&from).map_err(|e| not_ours(&from, e))?;
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).map_err(|source| Error::Read {
                path: from.clone(),
                source,
            })?;
            if bytes.len() < header.len() && header.starts_with(&bytes) {
                eprintln!(
                    "--resume: {} is empty or holds only part of its header (killed before its first row); starting from scratch",
                    from.display()
                );
            } else {
                let (done, whole) = resume_from(&from, &bytes, header, id)?;
                if from != partial {
                    std::fs::rename(&from, &partial).map_err(io_write(&partial))?;
                }
                f.set_len(whole as u64)
                    .and_then(|_| f.seek(std::io::SeekFrom::End(0)).map(|_| ()))
                    .map_err(io_write(&partial))?;
                let sink = RowSink::Partial {
                    file: f,
                    path: partial,
                    _lock: lock,
                };
                return Ok((sink, done));
            }
        }
        atomic::check_out_file(&partial, SWEEP_KIND)?;
        let mut tmp = atomic::temp_file(out)?;
        tmp.write_all(header).map_err(io_write(&partial))?;
        // The rename replaces whatever is at OUT.partial (a link itself, never its target).
        let file = tmp
            .persist(&partial)
            .map_err(|e| io_write(&partial)(e.error))?;
        let sink = RowSink::Partial {
            file,
            path: partial,
            _lock: lock,
        };
        Ok((sink, Vec::new()))
    }

    fn write_row(&mut self, row: &[u8]) -> Result<()> {
        match self {
            RowSink::Stream(f) => f.write(row),
            RowSink::Partial { file, path, .. } => file.write_all(row).map_err(io_write(path)),
        }
    }

    /// Flushes, and renames `OUT.partial` to `out` if it is still the file written.
    fn finish(self, out: &Path) -> Result<()> {
        match self {
            RowSink::Stream(f) => f.commit(),
            RowSink::Partial { file, path, _lock } => {
                file.sync_all().map_err(io_write(&path))?;
                #[cfg(unix)]
                {
                    use std::os::unix::fs::MetadataExt;
                    let ours = file.metadata().map_err(io_write(&path))?;
                    let now = std::fs::symlink_metadata(&path).map_err(io_write(&path))?;
                    if (ours.dev(), ours.ino()) != (now.dev(), now.ino()) {
                        return Err(usage(format!(
                            "{}: replaced by something else while the sweep ran; not renaming it to {}",
                            path.display(),
                            out.display()
                        )));
                    }
                }
                std::fs::rename(&path, out).map_err(io_write(out))
            }
        }
    }
}

fn partial_path(out: &Path) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(".partial");
    PathBuf::from(s)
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
}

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
        return Err(usage("--resume cannot be combined with --per-trial"));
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
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| usage(format!("cannot start {} threads: {e}", opts.threads)))?;
    let total_trials = todo.len() as u64 * u64::from(spec.trials);
    let bar = opts
        .progress
        .then(|| crate::progress::bar(total_trials, "trials"));
    let counter = AtomicU64::new(0);
    let started = std::time::Instant::now();
    for (n_done, cell) in todo.iter().enumerate() {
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
        row.extend(cell.values.iter().map(grid::show));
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
                line.extend(cell.values.iter().map(grid::show));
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
    if let Some(f) = trials_file {
        f.commit()?;
    }
    file.finish(&opts.out)?;
    Ok(SweepReport {
        cells_run: todo.len(),
        cells_skipped: done.len(),
        trials_run: counter.load(Ordering::Relaxed),
        out: opts.out.clone(),
    })
}

/// Joins shard files into one sweep file, identical to what an unsharded run writes. Refuses
/// files from different sweeps, duplicate cells and missing cells.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<usize> {
    let inputs = Inputs::of(shards.iter().map(PathBuf::as_path));
    // Opened before reading the shards: an input, a folder or a locked file fails at once.
    let mut file = OutFile::create(out, SWEEP_KIND, &inputs, true)?;
    let mut header: Option<String> = None;
    let mut id: Option<String> = None;
    let mut total: Option<usize> = None;
    let mut rows: Vec<Option<String>> = Vec::new();
    for path in shards {
        let f = std::fs::File::open(path).map_err(|source| Error::Read {
            path: path.clone(),
            source,
        })?;
        let mut lines = std::io::BufReader::new(f).lines();
        let h = match lines.next() {
            Some(Ok(h)) => h,
            _ => {
                return Err(usage(format!(
                    "{}: empty, not a sweep file",
                    path.display()
                )));
            }
        };
        match &header {
            None => header = Some(h),
            Some(prev) if *prev != h => {
                return Err(usage(format!(
                    "{}: its columns differ from {}: shards of different sweeps",
                    path.display(),
                    shards[0].display()
                )));
            }
            _ => {}
        }
        for (i, line) in lines.enumerate() {
            let line = line.map_err(|source| Error::Read {
                path: path.clone(),
                source,
            })?;
            let row = i + 2;
            let mut fields = line.splitn(4, ',');
            let (row_id, cell, cells) = (
                fields.next().unwrap_or(""),
                fields.next().unwrap_or(""),
                fields.next().unwrap_or(""),
            );
            let bad = |what: &str| usage(format!("{}: row {row}: {what}", path.display()));
            match &id {
                None => id = Some(row_id.to_string()),
                Some(prev) if prev != row_id => {
                    return Err(usage(format!(
                        "{}: row {row} is from sweep {row_id}, but {} is from sweep {prev}: shards of different sweeps",
                        path.display(),
                        shards[0].display()
                    )));
                }
                _ => {}
            }
            let cell: usize = cell.parse().map_err(|_| bad("bad cell index"))?;
            let cells: usize = cells.parse().map_err(|_| bad("bad cell count"))?;
            if *total.get_or_insert(cells) != cells || cell >= cells {
                return Err(bad("inconsistent cell count"));
            }
            rows.resize(cells, None);
            if rows[cell].is_some() {
                return Err(bad(&format!(
                    "cell {cell} appears twice (the same shard given twice?)"
                )));
            }
            rows[cell] = Some(line);
        }
    }
    let header = header.ok_or_else(|| usage("no shard files given"))?;
    let missing: Vec<String> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_none())
        .map(|(i, _)| i.to_string())
        .collect();
    if rows.is_empty() || !missing.is_empty() {
        return Err(usage(format!(
            "cells missing from the shards: {} (a shard not given, or not finished)",
            if missing.is_empty() {
                "all".to_string()
            } else {
                missing.join(", ")
            }
        )));
    }
    let mut text = header;
    text.push('\n');
    for r in rows.iter().flatten() {
        text.push_str(r);
        text.push('\n');
    }
    file.write(text.as_bytes())?;
    file.commit()?;
    Ok(rows.len())
}

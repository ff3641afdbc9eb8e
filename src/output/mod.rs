//! The output writers: one module per file a run writes in `OUT/<scenario>/`.
//!
//! Rows are formatted per trial on the worker that ran it (into a byte buffer, with the `csv`
//! crate for quoting; every float through [`float`], the one float format of every CSV this
//! tool writes), then appended in trial order. A run folder is built beside its destination and swapped in whole
//! (`atomic`), so an interrupted run never leaves a half-written or mixed folder.

pub(crate) mod alternatives;
pub(crate) mod atomic;
pub(crate) mod dq;
pub(crate) mod manifest;
pub(crate) mod schema;
pub(crate) mod summary;
pub(crate) mod traces;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::layer::Decision;
use crate::model::Observation;
use crate::trial::{Recorder, TrialResult};
use crate::wire;
use crate::world::{Target, World};
pub(crate) use atomic::{FolderSwap, OutFile, check_out_folder};
pub use atomic::{Inputs, write_whole};

/// The CSV files a run writes, in this order: the detail files (not in a summaries-only run),
/// then `summary.csv`. `alternatives.csv`'s header also has two columns per human
/// (`<name>_final_x`, `<name>_final_y`).
pub const CSV_FILES: [(&str, &[&str]); 4] = [
    ("traces.csv", traces::HEADER),
    ("dq.csv", dq::HEADER),
    ("alternatives.csv", alternatives::HEADER),
    ("summary.csv", summary::HEADER),
];

/// A file of a run folder, written into the folder's fresh sibling (see [`FolderSwap`]).
#[derive(Debug)]
struct RunFile {
    path: PathBuf,
    out: BufWriter<File>,
}

impl RunFile {
    fn create(path: PathBuf) -> Result<RunFile> {
        let f = File::create_new(&path).map_err(|source| Error::Write {
            path: path.clone(),
            source,
        })?;
        Ok(RunFile {
            path,
            out: BufWriter::with_capacity(1 << 20, f),
        })
    }

    fn write(&mut self, bytes: &[u8]) -> Result<()> {
        self.out.write_all(bytes).map_err(|source| Error::Write {
            path: self.path.clone(),
            source,
        })
    }

    fn finish(self) -> Result<()> {
        let err = |source| Error::Write {
            path: self.path.clone(),
            source,
        };
        let f = self.out.into_inner().map_err(|e| err(e.into_error()))?;
        f.sync_all().map_err(err)
    }
}

/// Whether `name` is a file `run` writes into a run folder, so that the next run may drop it. A
/// `replay.html`, figures and anything else are carried over (see `atomic::swap`).
pub fn is_run_file(name: &str) -> bool {
    CSV_FILES.iter().any(|(n, _)| *n == name)
        || name == "manifest.json"
        || name == "scenario.toml"
        || name == "schema.json"
        || name == "observations.jsonl"
}

/// What `run` owns in a run folder: its files, and the manifest every run folder holds.
pub const RUN_FOLDER: atomic::swap::Owned = atomic::swap::Owned {
    ours: is_run_file,
    marker: "manifest.json",
};

/// Checks, before anything runs, that each scenario's folder `out/<name>/` may be replaced: not
/// an input, nor holding one, nor a folder that `run` did not write.
pub fn check_run_folders<'a>(
    out: &Path,
    names: impl IntoIterator<Item = &'a str>,
    inputs: &Inputs,
) -> Result<()> {
    if out.exists() && !out.is_dir() {
        return Err(Error::Write {
            path: out.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                "exists and is not a folder",
            ),
        });
    }
    for name in names {
        check_out_folder(&out.join(name), inputs, RUN_FOLDER)?;
    }
    Ok(())
}

/// The one float format of every CSV this tool writes: Rust's `{}` for `f64`, the shortest
/// decimal that reads back to the same number, never in exponent form (9.191707804001581e-6 is
/// written `0.000009191707804001581`, 1.0 is written `1`). `None` for NaN and infinities, which
/// are never written.
pub fn float(x: f64) -> Option<String> {
    x.is_finite().then(|| format!("{x}"))
}

/// Serialises a float field with [`float`], failing on a non-finite number.
pub fn ser_float<S: serde::Serializer>(x: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
    if !x.is_finite() {
        return Err(serde::ser::Error::custom(format!(
            "refusing to write the non-finite number {x}"
        )));
    }
    // The same digits as `float`, into a reused buffer: a traces row has six numbers and a run
    // millions of rows, and an allocation per number was a fifth of a traced run's time.
    thread_local! {
        static DIGITS: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
    }
    DIGITS.with_borrow_mut(|digits| {
        use std::fmt::Write;
        digits.clear();
        write!(digits, "{x}").expect("writing to a String cannot fail");
        s.serialize_str(digits)
    })
}

/// [`ser_float`] for an optional field (empty when `None`).
pub fn ser_opt_float<S: serde::Serializer>(
    x: &Option<f64>,
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    match x {
        Some(x) => ser_float(x, s),
        None => s.serialize_none(),
    }
}

/// The error for a row that held a non-finite number: nothing of the run is written.
fn non_finite(file: &str, trial: u32, e: impl std::fmt::Display) -> Error {
    Error::NonFinite(format!(
        "{file}, trial {trial}: {e}; nothing was written (a scenario value outside the ranges in docs/scenarios.md?)"
    ))
}

fn header_line(header: &[&str]) -> Vec<u8> {
    let mut s = header.join(",");
    s.push('\n');
    s.into_bytes()
}

fn row_writer() -> csv::Writer<Vec<u8>> {
    csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new())
}

/// One trial's rows of the per-tick and per-cycle files, formatted.
#[derive(Debug)]
pub struct TrialRows {
    traces: TraceRows,
    dq: csv::Writer<Vec<u8>>,
    alternatives: csv::Writer<Vec<u8>>,
    observations: Option<Vec<u8>>,
    trial: u32,
    trace_every: u64,
    last_tick: u64,
    /// The first row that could not be written (a non-finite number), reported by
    /// [`RunFiles::append`].
    bad: Option<Error>,
}

impl TrialRows {
    /// An empty record for trial `trial` of a run with clock `run` (its `trace_hz` thins the
    /// traces); with `observations`, also the layer's input lines.
    pub fn new(trial: u32, observations: bool, run: &crate::model::RunConfig) -> TrialRows {
        TrialRows {
            traces: TraceRows::default(),
            dq: row_writer(),
            alternatives: row_writer(),
            observations: observations.then(Vec::new),
            trial,
            trace_every: run.trace_every(),
            last_tick: run.ticks(),
            bad: None,
        }
    }

    fn fail(&mut self, file: &str, r: std::result::Result<(), csv::Error>) {
        if let (Err(e), None) = (r, &self.bad) {
            self.bad = Some(non_finite(file, self.trial, e));
        }
    }

    fn into_bytes(self) -> ([Vec<u8>; 3], Option<Vec<u8>>) {
        let [dq, alternatives] = [self.dq, self.alternatives]
            .map(|w| w.into_inner().expect("writing to memory cannot fail"));
        ([self.traces.out, dq, alternatives], self.observations)
    }
}

/// One trial's `traces.csv` rows. Each agent's fields after the time, as last written, are kept
/// with the values they show: an agent whose row is unchanged since (halted, arrived or holding,
/// most of a trial) costs the formatting of the trial, tick and time only, not of its six
/// numbers. The bytes are those [`traces::write`] writes.
#[derive(Debug, Default)]
struct TraceRows {
    out: Vec<u8>,
    /// Per agent: what its last row showed, and that row's fields after the time.
    last: Vec<(Option<Shown>, Vec<u8>)>,
    /// "trial,tick,t," of the tick being written.
    prefix: Vec<u8>,
    row: Vec<u8>,
}

/// The fields of a traces row after the time, bit for bit (`-0` and `0` print differently).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Shown {
    numbers: [Option<u64>; 5],
    state: &'static str,
}

impl Shown {
    fn of(row: &traces::TraceRow) -> Shown {
        let bits = |x: Option<f64>| x.map(f64::to_bits);
        Shown {
            numbers: [
                bits(Some(row.x)),
                bits(Some(row.y)),
                bits(Some(row.heading)),
                bits(row.target_x),
                bits(row.target_y),
            ],
            state: row.state,
        }
    }
}

impl TraceRows {
    fn write(&mut self, trial: u32, world: &World) -> std::result::Result<(), csv::Error> {
        let t = world.time();
        if !t.is_finite() {
            // Never in a validated scenario; the row writer reports it.
            let mut w = row_writer();
            return traces::write(&mut w, trial, world);
        }
        self.prefix.clear();
        write!(self.prefix, "{trial},{},{t},", world.tick).expect("writing to memory");
        self.last.resize_with(world.agents.len(), Default::default);
        for (a, (shown, fields)) in world.agents.iter().zip(&mut self.last) {
            let row = traces::row(trial, world, a);
            let now = Shown::of(&row);
            if *shown != Some(now) {
                self.row.clear();
                let mut w = csv::WriterBuilder::new()
                    .has_headers(false)
                    .buffer_capacity(256)
                    .from_writer(&mut self.row);
                w.serialize(row)?;
                w.flush()?;
                drop(w);
                // The row starts with the prefix: integers and a float in `{}` form, never quoted.
                debug_assert!(self.row.starts_with(&self.prefix));
                fields.clear();
                fields.extend_from_slice(&self.row[self.prefix.len()..]);
                *shown = Some(now);
            }
            self.out.extend_from_slice(&self.prefix);
            self.out.extend_from_slice(fields);
        }
        Ok(())
    }
}

impl Recorder for TrialRows {
    fn tick(&mut self, world: &World) {
        if world.tick.is_multiple_of(self.trace_every) || world.tick == self.last_tick {
            let r = self.traces.write(self.trial, world);
            self.fail("traces.csv", r);
        }
    }

    fn cycle(
        &mut self,
        cycle: u32,
        world: &World,
        obs: &Observation,
        d: &Decision,
        target: Target,
    ) {
        let r = dq::write(&mut self.dq, self.trial, cycle, world, d, target);
        self.fail("dq.csv", r);
        let r = alternatives::write(&mut self.alternatives, self.trial, cycle, d);
        self.fail("alternatives.csv", r);
        if let Some(out) = &mut self.observations {
            let locations = &world.arena.locations;
            let line = wire::observation_line(obs, locations, Some(self.trial), Some(cycle));
            out.extend_from_slice(line.as_bytes());
            out.push(b'\n');
        }
    }
}

/// The files of one scenario's run, written into a fresh sibling of `OUT/<name>/` that
/// [`RunFiles::finish`] swaps in whole (the destination is locked meanwhile).
#[derive(Debug)]
pub struct RunFiles {
    swap: FolderSwap,
    /// traces, dq, alternatives; empty in a summaries-only run.
    detail: Vec<RunFile>,
    summary: RunFile,
    observations: Option<RunFile>,
    schema: Vec<u8>,
}

impl RunFiles {
    /// Locks `dir`, creates its fresh sibling and the files of `scenario`'s run with their
    /// headers: the detail files when `detail` (else `summary.csv` alone), and
    /// `observations.jsonl` when asked for. Check `dir` first with [`check_run_folders`].
    pub fn create(
        dir: &Path,
        scenario: &crate::model::Scenario,
        detail: bool,
        observations: bool,
    ) -> Result<RunFiles> {
        let swap = FolderSwap::begin(dir, RUN_FOLDER)?;
        let package = schema::package(scenario, detail);
        let mut files = Vec::new();
        for r in &package.resources {
            let mut f = RunFile::create(swap.path().join(r.path))?;
            let names: Vec<&str> = r.schema.fields.iter().map(|f| f.name.as_str()).collect();
            f.write(&header_line(&names))?;
            files.push(f);
        }
        let summary = files.pop().expect("every run writes summary.csv");
        let observations = match observations && detail {
            true => Some(RunFile::create(swap.path().join("observations.jsonl"))?),
            false => None,
        };
        Ok(RunFiles {
            swap,
            detail: files,
            summary,
            observations,
            schema: schema::to_json(&package),
        })
    }

    /// The names of the files this run writes beside `manifest.json`, in the manifest's order.
    pub fn names(&self) -> Vec<&'static str> {
        let csv = if self.detail.is_empty() {
            &CSV_FILES[3..]
        } else {
            &CSV_FILES[..]
        };
        csv.iter()
            .map(|(n, _)| *n)
            .chain(self.observations.is_some().then_some("observations.jsonl"))
            .chain(["scenario.toml", "schema.json"])
            .collect()
    }

    /// Appends one trial: its recorded rows (if recorded and written) and its summary.
    pub fn append(
        &mut self,
        rows: Option<TrialRows>,
        result: &TrialResult,
        names: &crate::model::Scenario,
    ) -> Result<()> {
        if let (Some(mut rows), false) = (rows, self.detail.is_empty()) {
            if let Some(e) = rows.bad.take() {
                return Err(e);
            }
            let (csv, observations) = rows.into_bytes();
            for (f, bytes) in self.detail.iter_mut().zip(csv) {
                f.write(&bytes)?;
            }
            if let (Some(f), Some(bytes)) = (&mut self.observations, observations) {
                f.write(&bytes)?;
            }
        }
        let summary =
            summary::rows(result, names).map_err(|e| non_finite("summary.csv", result.trial, e))?;
        self.summary.write(&summary)
    }

    /// Writes the manifest, the resolved `scenario.toml` and `schema.json`, and swaps the
    /// folder in whole, carrying over what the old folder held that a run does not write;
    /// returns those names.
    pub fn finish(self, manifest: &[u8], scenario_toml: &[u8]) -> Result<Vec<String>> {
        let files = self.detail.into_iter().chain([self.summary]);
        for f in files.chain(self.observations) {
            f.finish()?;
        }
        for (name, bytes) in [
            ("manifest.json", manifest),
            ("scenario.toml", scenario_toml),
            ("schema.json", self.schema.as_slice()),
        ] {
            let mut m = RunFile::create(self.swap.path().join(name))?;
            m.write(bytes)?;
            m.finish()?;
        }
        self.swap.commit()
    }
}

#[cfg(test)]
mod tests {
    use super::float;

    /// `ser_float` formats into a reused buffer: `float`'s digits, long or short.
    #[test]
    fn ser_float_writes_what_float_writes() {
        #[derive(serde::Serialize)]
        struct Row(#[serde(serialize_with = "super::ser_float")] f64);
        for x in [
            0.0,
            -0.0,
            1.0,
            -0.25,
            0.1 + 0.2,
            9.191707804001581e-6,
            1e40,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
        ] {
            let mut w = super::row_writer();
            w.serialize(Row(x)).unwrap();
            let out = String::from_utf8(w.into_inner().unwrap()).unwrap();
            assert_eq!(out, format!("{}\n", float(x).unwrap()), "{x:e}");
        }
        assert!(super::row_writer().serialize(Row(f64::NAN)).is_err());
    }

    #[test]
    fn one_float_format_without_exponent_and_no_non_finite() {
        assert_eq!(
            float(9.191707804001581e-6).unwrap(),
            "0.000009191707804001581"
        );
        assert_eq!(
            float(0.000024932226989626827).unwrap(),
            "0.000024932226989626827"
        );
        assert_eq!(float(1.0).unwrap(), "1");
        assert_eq!(float(-0.25).unwrap(), "-0.25");
        let x = 0.1 + 0.2;
        assert_eq!(float(x).unwrap().parse::<f64>().unwrap(), x);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(float(bad), None);
        }
    }
}

//! The output writers: one module per file a run writes in `OUT/<scenario>/`.
//!
//! Rows are formatted per trial on the worker that ran it (into a byte buffer, with the `csv`
//! crate, so quoting and float formatting are the crate's: shortest round-trip decimal), then
//! appended in trial order. Every file is written under a temporary name and renamed when whole,
//! so an interrupted run never leaves a half-written file under a real name.

pub mod alternatives;
pub mod dq;
pub mod manifest;
pub mod summary;
pub mod traces;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::layer::{Decision, Observation};
use crate::protocol;
use crate::trial::{Recorder, TrialResult};
use crate::world::{Target, World};

/// The CSV files of a run, with their headers.
pub const CSV_FILES: [(&str, &[&str]); 4] = [
    ("traces.csv", traces::HEADER),
    ("dq.csv", dq::HEADER),
    ("alternatives.csv", alternatives::HEADER),
    ("summary.csv", summary::HEADER),
];

/// A file written under a temporary name in its final folder and renamed into place by
/// [`AtomicFile::commit`]; dropped uncommitted, it removes itself.
#[derive(Debug)]
pub struct AtomicFile {
    tmp: PathBuf,
    path: PathBuf,
    out: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Creates `path`'s temporary file.
    pub fn create(path: &Path) -> Result<AtomicFile> {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
        let tmp = path.with_file_name(format!(".{name}.partial-{}", std::process::id()));
        let f = File::create(&tmp).map_err(|source| Error::Write {
            path: tmp.clone(),
            source,
        })?;
        Ok(AtomicFile {
            tmp,
            path: path.to_path_buf(),
            out: Some(BufWriter::with_capacity(1 << 20, f)),
        })
    }

    /// Appends bytes.
    pub fn write(&mut self, bytes: &[u8]) -> Result<()> {
        let out = self.out.as_mut().expect("not yet committed");
        out.write_all(bytes).map_err(|source| Error::Write {
            path: self.tmp.clone(),
            source,
        })
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(mut self) -> Result<()> {
        let out = self.out.take().expect("committed once");
        let err = |source| Error::Write {
            path: self.path.clone(),
            source,
        };
        let f = out.into_inner().map_err(|e| err(e.into_error()))?;
        f.sync_all().map_err(err)?;
        std::fs::rename(&self.tmp, &self.path).map_err(err)?;
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `bytes` to `path` whole (temporary file, then rename).
pub fn write_whole(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write(bytes)?;
    f.commit()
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
    traces: csv::Writer<Vec<u8>>,
    dq: csv::Writer<Vec<u8>>,
    alternatives: csv::Writer<Vec<u8>>,
    observations: Option<Vec<u8>>,
    trial: u32,
    trace_every: u64,
    last_tick: u64,
}

impl TrialRows {
    /// An empty record for trial `trial` of a run with clock `run` (its `trace_hz` thins the
    /// traces); with `observations`, also the layer's input lines.
    pub fn new(trial: u32, observations: bool, run: &crate::scenario::RunConfig) -> TrialRows {
        TrialRows {
            traces: row_writer(),
            dq: row_writer(),
            alternatives: row_writer(),
            observations: observations.then(Vec::new),
            trial,
            trace_every: run.trace_every(),
            last_tick: run.ticks(),
        }
    }

    fn into_bytes(self) -> ([Vec<u8>; 3], Option<Vec<u8>>) {
        let csv = [self.traces, self.dq, self.alternatives]
            .map(|w| w.into_inner().expect("writing to memory cannot fail"));
        (csv, self.observations)
    }
}

impl Recorder for TrialRows {
    fn tick(&mut self, world: &World) {
        if world.tick.is_multiple_of(self.trace_every) || world.tick == self.last_tick {
            traces::write(&mut self.traces, self.trial, world);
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
        dq::write(&mut self.dq, self.trial, cycle, world, d, target);
        alternatives::write(&mut self.alternatives, self.trial, cycle, d);
        if let Some(out) = &mut self.observations {
            let locations = &world.arena.locations;
            let line = protocol::observation_line(obs, locations, Some(self.trial), Some(cycle));
            out.extend_from_slice(line.as_bytes());
            out.push(b'\n');
        }
    }
}

/// The files of one scenario's run, open under temporary names until [`RunFiles::finish`].
#[derive(Debug)]
pub struct RunFiles {
    dir: PathBuf,
    files: Vec<AtomicFile>,
    observations: Option<AtomicFile>,
    summary_seed: u64,
}

impl RunFiles {
    /// Creates `dir` and the temporary files with their headers (and `observations.jsonl` when
    /// asked for).
    pub fn create(dir: &Path, seed: u64, observations: bool) -> Result<RunFiles> {
        std::fs::create_dir_all(dir).map_err(|source| Error::Write {
            path: dir.to_path_buf(),
            source,
        })?;
        let mut files = Vec::new();
        for (name, header) in CSV_FILES {
            let mut f = AtomicFile::create(&dir.join(name))?;
            f.write(&header_line(header))?;
            files.push(f);
        }
        let observations = match observations {
            true => Some(AtomicFile::create(&dir.join("observations.jsonl"))?),
            false => None,
        };
        Ok(RunFiles {
            dir: dir.to_path_buf(),
            files,
            observations,
            summary_seed: seed,
        })
    }

    /// Appends one trial: its recorded rows (if recorded) and its summary.
    pub fn append(
        &mut self,
        rows: Option<TrialRows>,
        result: &TrialResult,
        names: &crate::scenario::Scenario,
    ) -> Result<()> {
        if let Some(rows) = rows {
            let (csv, observations) = rows.into_bytes();
            for (f, bytes) in self.files.iter_mut().zip(csv) {
                f.write(&bytes)?;
            }
            if let (Some(f), Some(bytes)) = (&mut self.observations, observations) {
                f.write(&bytes)?;
            }
        }
        let summary = summary::rows(result, self.summary_seed, names);
        self.files[3].write(&summary)
    }

    /// Writes the manifest and renames every file into place.
    pub fn finish(self, manifest: &[u8]) -> Result<()> {
        for f in self.files.into_iter().chain(self.observations) {
            f.commit()?;
        }
        write_whole(&self.dir.join("manifest.json"), manifest)
    }
}

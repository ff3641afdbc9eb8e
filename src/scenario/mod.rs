//! Scenario loading: one TOML file describes one experiment (MODEL.md §1–§5 give every default).
//!
//! Loading is two-phase, as in ripgrep's argument handling: `raw` mirrors the file with serde
//! (unknown keys rejected), then `validate` checks every value and builds a [`Scenario`] whose
//! invariants hold by construction, so the simulator never re-checks its input.

mod diagnostics;
mod expect;
pub(crate) mod keys;
pub mod limits;
pub mod overrides;
pub(crate) mod raw;
pub mod resolved;
mod validate;

use std::path::{Path, PathBuf};

pub(crate) use diagnostics::{edit_distance, line_col, plain_types, toml_error};

use crate::error::{Error, Result, ScenarioError};
use crate::model::{RunConfig, Scenario};

/// A scenario file read from disk, with what is needed to trace results back to it.
#[derive(Debug, Clone)]
pub struct LoadedScenario {
    /// Where it was read from.
    pub path: PathBuf,
    /// SHA-256 of the file's bytes, hex.
    pub sha256: String,
    /// The validated scenario.
    pub scenario: Scenario,
}

// `Scenario` and `RunConfig` are model types (floor 0); the methods that read or validate files
// belong to this floor, so they are defined here. Nothing below `scenario` calls them (the
// layering test checks it).
impl Scenario {
    /// Parses and validates a scenario from TOML text; `file` names it in errors.
    pub fn from_toml(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
        validate::parse(text, file)
    }
}

impl RunConfig {
    /// Whether `trace_hz` fits the clock: it must divide the tick rate and be a multiple of the
    /// layer rate. `Err` says what would fit.
    pub fn check_trace_hz(&self, trace_hz: f64) -> std::result::Result<(), String> {
        // The rates that fit are tick_hz / k for every k that divides the ticks of a cycle, so
        // the one candidate is the k nearest tick_hz / trace_hz: checked in constant time, however
        // many ticks a cycle has.
        let per_cycle = self.ticks_per_cycle();
        let every = self.tick_hz / trace_hz;
        let k = every.round();
        if k >= 1.0 && k <= per_cycle as f64 && (every - k).abs() < 1e-9 {
            let k = k as u64;
            if per_cycle.is_multiple_of(k) {
                return Ok(());
            }
        }
        let fitting = divisors(per_cycle, 12);
        let mut ok: Vec<String> = fitting
            .shown
            .iter()
            .map(|k| diagnostics::num(self.tick_hz / *k as f64))
            .collect();
        if fitting.more {
            ok.insert(ok.len() / 2, "…".into());
        }
        Err(format!(
            "expected a rate that divides the tick rate ({} Hz) and is a multiple of the layer rate ({} Hz), one of {}; found {}",
            diagnostics::num(self.tick_hz),
            diagnostics::num(self.layer_hz),
            ok.join(", "),
            diagnostics::num(trace_hz)
        ))
    }
}

/// Some divisors of `n` for a message: all of them if there are at most `most`, else the smallest
/// and the largest few (`more` says some were left out). Trial division stops at a million, so
/// it is quick whatever `n` is.
struct Divisors {
    shown: Vec<u64>,
    more: bool,
}

fn divisors(n: u64, most: usize) -> Divisors {
    let mut small = Vec::new();
    let mut large = Vec::new();
    let mut more = false;
    let mut k = 1u64;
    while k.saturating_mul(k) <= n {
        if k > 1_000_000 {
            more = true;
            break;
        }
        if n.is_multiple_of(k) {
            small.push(k);
            if k != n / k {
                large.push(n / k);
            }
        }
        k += 1;
    }
    large.reverse();
    let mut all = small;
    all.extend(large);
    if all.len() > most {
        let tail = all.split_off(all.len() - most / 2);
        all.truncate(most / 2);
        all.extend(tail);
        more = true;
    }
    Divisors { shown: all, more }
}

/// Reads and validates one scenario file.
pub fn load(path: &Path) -> Result<LoadedScenario> {
    use sha2::Digest;
    let bytes = limits::read_scenario_file(path)?;
    let text = std::str::from_utf8(&bytes).map_err(|e| diagnostics::not_utf8(path, &bytes, &e))?;
    let scenario = Scenario::from_toml(text, path)?;
    for d in &scenario.deprecations {
        eprintln!("warning: {}: {d}", path.display());
    }
    let sha256 = sha2::Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    Ok(LoadedScenario {
        path: path.to_path_buf(),
        sha256,
        scenario,
    })
}

/// Expands files and folders into scenario files (`*.toml` in a folder, sorted by name) and loads
/// them all; fails on the first bad one, before anything runs. Two scenarios with the same name
/// would write to the same folder, so that is an error too.
pub fn load_all(paths: &[PathBuf]) -> Result<Vec<LoadedScenario>> {
    let mut files = Vec::new();
    for path in paths {
        if path.is_dir() {
            let entries = std::fs::read_dir(path).map_err(|source| Error::Read {
                path: path.clone(),
                source,
            })?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "toml") && p.is_file())
                .collect();
            found.sort();
            if found.is_empty() {
                return Err(Error::Usage(format!(
                    "{}: no scenario files (*.toml) in this folder",
                    path.display()
                )));
            }
            files.extend(found);
        } else {
            files.push(path.clone());
        }
    }
    if files.is_empty() {
        return Err(Error::Usage("no scenario given".into()));
    }
    let loaded: Vec<LoadedScenario> = files.iter().map(|f| load(f)).collect::<Result<_>>()?;
    for (i, a) in loaded.iter().enumerate() {
        if let Some(b) = loaded[..i]
            .iter()
            .find(|b| b.scenario.name == a.scenario.name)
        {
            return Err(Error::Usage(format!(
                "{} and {} both name their scenario `{}`; names must differ because each names its output folder",
                b.path.display(),
                a.path.display(),
                a.scenario.name
            )));
        }
    }
    Ok(loaded)
}

//! What a sweep runs: its scenarios ([`Base`]), read from a scenario file and `--set` axes or
//! from a sweep file (`sweeps/*.toml`), the grid's cells validated one by one, the sweep's id
//! and its file's header.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use sha2::Digest;
use toml::{Table, Value};

use super::grid;
use super::tally::OUTCOMES;
use crate::error::{Error, Result};
use crate::model::Scenario;
use crate::scenario::keys::{self, Axis};
use crate::scenario::overrides::{self, ApplyError};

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

/// Whether `path` is a sweep file (a TOML table naming `scenarios`) rather than a scenario file.
pub fn is_sweep_file(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| toml::from_str::<toml::Table>(&t).ok())
        .is_some_and(|t| t.contains_key("scenarios"))
}

impl SweepSpec {
    /// The sweep `sweep SOURCE` names: a sweep file with `--set` axes after its own, or a
    /// scenario file with at least one `--set` axis (`trials` defaulting to its `run.trials`).
    pub fn from_source(
        source: &Path,
        sets: &[String],
        trials: Option<u32>,
        seed: Option<u64>,
    ) -> Result<SweepSpec> {
        if is_sweep_file(source) {
            return SweepSpec::from_file(source, sets, trials, seed);
        }
        let trials = match trials {
            Some(t) => t,
            None => crate::scenario::load(source)?.scenario.run.trials,
        };
        if sets.is_empty() {
            return Err(Error::flag("--set", "give at least one --set KEY=VALUES"));
        }
        SweepSpec::from_args(source, sets, trials, seed)
    }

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
        let f: SweepFile =
            toml::from_str(&text).map_err(|e| crate::scenario::toml_error(&text, path, &e))?;
        let _ = f.description;
        let dir = path.parent().unwrap_or(Path::new("."));
        let bases: Vec<Base> = f
            .scenarios
            .iter()
            .map(|p| base(&dir.join(p)))
            .collect::<Result<_>>()?;
        let sites = grid_sites(&text, path);
        let mut axes = Vec::new();
        for (key, v) in &f.grid {
            let values = match v {
                Value::Array(a) if !a.is_empty() => a.clone(),
                Value::String(r) if r.contains(':') => keys::range_values(key, r)?,
                _ => {
                    return Err(Error::setting(
                        key,
                        format!(
                            "{}: grid key `{key}`: expected a non-empty list of values or a range \"start:end:step\"",
                            path.display()
                        ),
                    ));
                }
            };
            axes.push(Axis {
                key: key.clone(),
                values,
                sites: sites
                    .iter()
                    .find(|(k, _)| k == key)
                    .map(|(_, s)| s.clone())
                    .unwrap_or_default(),
            });
        }
        for s in sets {
            axes.push(Axis::parse(s)?);
        }
        let trials = trials.unwrap_or(f.trials);
        if trials == 0 {
            return Err(Error::Scenario(crate::error::ScenarioError {
                file: path.to_path_buf(),
                position: None,
                key: Some("trials".into()),
                message: "must be at least 1".into(),
                snippet: None,
            }));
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
            return Err(Error::flag("--trials", "--trials must be at least 1"));
        }
        grid::check_size(&self.axes, self.bases.len())?;
        let grid = grid::cells(&self.axes)?;
        let mut out = Vec::with_capacity(grid.len() * self.bases.len());
        // Old spellings the grid brings in (`layer.rules = "plan"`), each warned about once.
        let mut warned: Vec<String> = Vec::new();
        for (bi, b) in self.bases.iter().enumerate() {
            for values in &grid {
                let settings = self.axes.iter().map(|a| a.key.as_str()).zip(values);
                let applied = overrides::apply(&b.doc, settings, &b.path).map_err(|e| {
                    let e = match e {
                        ApplyError::Key { key, message } => {
                            return Error::setting(
                                key,
                                format!("--set {message} (in {})", b.path.display()),
                            );
                        }
                        ApplyError::Invalid(e) => e,
                    };
                    let cell = settings_of(&self.axes, values, " = ");
                    // The value the scenario rejected, where it was written: the axis whose key
                    // the error is about (the last one, as the last setting wins).
                    let at = e.key.as_deref().and_then(|k| {
                        let (i, a) = self
                            .axes
                            .iter()
                            .enumerate()
                            .rev()
                            .find(|(_, a)| a.covers(k))?;
                        let v = a.values.iter().position(|v| *v == values[i])?;
                        Some((a, a.site(v)?))
                    });
                    if let Some((axis, site)) = at {
                        return site.error(
                            &axis.key,
                            format!(
                                "{} (in {}, with {})",
                                e.message,
                                b.path.display(),
                                cell.join(", ")
                            ),
                        );
                    }
                    Error::setting(
                        e.key.clone().unwrap_or_else(|| cell.join(", ")),
                        format!(
                            "{}: with {}: {}{}",
                            b.path.display(),
                            cell.join(", "),
                            e.key.map(|k| format!("key `{k}`: ")).unwrap_or_default(),
                            e.message
                        ),
                    )
                })?;
                let mut scenario = applied.scenario;
                let new: Vec<String> = scenario
                    .deprecations
                    .iter()
                    .filter(|d| !warned.contains(d))
                    .cloned()
                    .collect();
                if !new.is_empty() {
                    let cell = settings_of(&self.axes, values, "=");
                    overrides::warn_new_deprecations(
                        &b.path,
                        &cell,
                        &b.scenario.deprecations,
                        &new,
                    );
                    warned.extend(new);
                }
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
                h.update(format!("{},", keys::show(v)));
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
    pub(super) fn agents(&self) -> Vec<String> {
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

    /// The most humans any of the scenarios has.
    pub(super) fn max_humans(&self) -> usize {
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

/// Where each value of a sweep file's `[grid]` is written: per key, one [`keys::Site`] per value
/// of a list, or one for a range string. Empty for a file the span parser cannot read (its
/// errors come from the parse proper).
fn grid_sites(text: &str, path: &Path) -> Vec<(String, Vec<keys::Site>)> {
    use toml::de::{DeTable, DeValue};
    let Ok(doc) = DeTable::parse(text) else {
        return Vec::new();
    };
    let site = |span: std::ops::Range<usize>| {
        let (line, col) = crate::scenario::line_col(text, span.start);
        keys::Site {
            file: Some(path.to_path_buf()),
            position: (line, col),
            line: text.lines().nth(line - 1).unwrap_or_default().to_string(),
        }
    };
    let Some(DeValue::Table(g)) = doc.get_ref().get("grid").map(|v| v.get_ref()) else {
        return Vec::new();
    };
    g.iter()
        .map(|(k, v)| {
            let sites = match v.get_ref() {
                DeValue::Array(a) => a.iter().map(|e| site(e.span())).collect(),
                _ => vec![site(v.span())],
            };
            (k.get_ref().to_string(), sites)
        })
        .collect()
}

/// A cell's settings for a message, `KEY<sep>VALUE` each.
fn settings_of(axes: &[Axis], values: &[Value], sep: &str) -> Vec<String> {
    axes.iter()
        .zip(values)
        .map(|(a, v)| format!("{}{sep}{}", a.key, keys::show(v)))
        .collect()
}

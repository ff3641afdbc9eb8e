//! `ethical-layer plot`: the paper's results figures from a run's files (figures 4A, 5–9, S1, S2).
//!
//! Everything is read back from the folder `run` wrote ([`data`]), so a folder from an earlier
//! run plots as well as a fresh one; every figure is rendered in memory ([`figures`]) before any
//! file is written, and each file is written whole (temporary name, then rename), never onto a
//! file it reads nor over a file that is not a figure.

// Pixels, not results: drawing may use the platform's trigonometry (clippy.toml bans it elsewhere).
#![allow(clippy::disallowed_methods)]

pub mod data;
pub mod figures;
pub mod sweep;

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::{Inputs, write_whole};

/// What every figure file starts with (an existing file that does not is not replaced).
const SVG_KIND: &[u8] = b"<svg";
pub use data::RunData;

/// What to plot, and where.
#[derive(Debug, Clone, Default)]
pub struct PlotOptions {
    /// Folder to write into; by default each run's figures go into its own folder.
    pub out: Option<PathBuf>,
    /// The trial of the internal-state snapshot (default 0).
    pub trial: Option<usize>,
    /// The cycle of the internal-state snapshot (default: see [`default_cycle`]).
    pub cycle: Option<usize>,
    /// Write only one figure with every run's traces side by side, named `<this>.svg`.
    pub side_by_side: Option<String>,
    /// Write only one figure of the rates of 0, 1, 2… humans saved per run, named `<this>.svg`.
    pub saved_rates: Option<String>,
    /// For sweep files: the swept key on the x axis.
    pub x: Option<String>,
    /// For sweep files: the outcome plotted (default `humans_harmed.0`).
    pub y: Option<String>,
    /// For sweep files: the keys that tell the series apart (default: every other key that varies).
    pub by: Option<Vec<String>>,
    /// For sweep files: keep only the cells where each key has the value given.
    pub filters: Vec<(String, String)>,
}

/// The snapshot cycle when none is asked for: the first cycle with the most alternatives on offer,
/// preferring one in which the layer enforced something (the paper's panels show the layer at
/// work).
pub fn default_cycle(run: &RunData, trial: usize) -> usize {
    let count = |c: u32| {
        run.alternatives
            .iter()
            .filter(|a| a.trial as usize == trial && a.cycle == c)
            .count()
    };
    let dq = &run.dq[trial];
    let most = dq.iter().map(|d| count(d.cycle)).max().unwrap_or(0);
    let with_most = |enforced_only: bool| {
        dq.iter()
            .position(|d| (!enforced_only || d.enforced) && count(d.cycle) == most)
    };
    with_most(true).or_else(|| with_most(false)).unwrap_or(0)
}

fn check_trial_cycle(run: &RunData, trial: usize, cycle: Option<usize>) -> Result<usize> {
    let trials = run.dq.len();
    if trial >= trials {
        return Err(Error::Usage(format!(
            "{}: there is no trial {trial}; the run has trials 0 to {}",
            run.dir.display(),
            trials - 1
        )));
    }
    let cycles = run.dq[trial].len();
    match cycle {
        Some(c) if c >= cycles => Err(Error::Usage(format!(
            "{}: there is no cycle {c}; trial {trial} has cycles 0 to {}",
            run.dir.display(),
            cycles - 1
        ))),
        Some(c) => Ok(c),
        None => Ok(default_cycle(run, trial)),
    }
}

/// Reads the run folders in `dirs` (or folders of them), draws the figures and writes them.
/// Returns the files written, in order.
pub fn plot(dirs: &[PathBuf], opts: &PlotOptions) -> Result<Vec<PathBuf>> {
    let is_csv = |p: &PathBuf| p.is_file() && p.extension().is_some_and(|e| e == "csv");
    if dirs.iter().any(is_csv) {
        return plot_sweeps(dirs, opts);
    }
    if opts.x.is_some() || opts.y.is_some() || opts.by.is_some() || !opts.filters.is_empty() {
        return Err(Error::Usage(
            "--x, --y, --by and --where are for sweep files (the CSV `sweep` writes)".into(),
        ));
    }
    let run_dirs = data::expand(dirs)?;
    let mut inputs = Inputs::new();
    for d in &run_dirs {
        inputs.add(&d.join("manifest.json"));
        for (name, _) in crate::output::CSV_FILES {
            inputs.add(&d.join(name));
        }
    }
    let runs: Vec<RunData> = run_dirs
        .iter()
        .map(|d| data::read(d))
        .collect::<Result<_>>()?;
    let mut figures: Vec<(PathBuf, String)> = Vec::new();
    let folder_of = |run: &RunData| opts.out.clone().unwrap_or_else(|| run.dir.clone());
    if let Some(name) = &opts.saved_rates {
        let title = "Humans saved per trial, by run".to_string();
        figures.push((
            folder_of(&runs[0]).join(format!("{name}.svg")),
            figures::saved_rates(&runs, &title)?,
        ));
    } else if let Some(name) = &opts.side_by_side {
        let names: Vec<&str> = runs
            .iter()
            .map(|r| r.manifest.scenario.name.as_str())
            .collect();
        let title = format!("Traces side by side: {}", names.join(" | "));
        figures.push((
            folder_of(&runs[0]).join(format!("{name}.svg")),
            figures::traces_side_by_side(&runs, &title)?,
        ));
    } else {
        let trial = opts.trial.unwrap_or(0);
        for run in &runs {
            let cycle = check_trial_cycle(run, trial, opts.cycle)?;
            let dir = folder_of(run);
            let name = &run.manifest.scenario.name;
            figures.push((
                dir.join(format!("{name}_state.svg")),
                figures::state(run, trial, cycle)?,
            ));
            figures.push((
                dir.join(format!("{name}_traces.svg")),
                figures::traces(run)?,
            ));
            figures.push((
                dir.join(format!("{name}_dq.svg")),
                figures::dq_history(run)?,
            ));
        }
        figures.push((
            folder_of(&runs[0]).join("sigmoid.svg"),
            figures::sigmoid(&runs)?,
        ));
    }
    write_figures(opts.out.as_deref(), figures, &inputs)
}

/// One figure per sweep file: the rate of `opts.y` against `opts.x`.
fn plot_sweeps(files: &[PathBuf], opts: &PlotOptions) -> Result<Vec<PathBuf>> {
    if let Some(d) = files.iter().find(|p| !p.is_file()) {
        return Err(Error::Usage(format!(
            "{}: give either sweep files (CSV) or run folders, not both",
            d.display()
        )));
    }
    let Some(x) = &opts.x else {
        return Err(Error::Usage(
            "a sweep file needs --x KEY: the swept key for the x axis".into(),
        ));
    };
    let y = opts.y.as_deref().unwrap_or("humans_harmed.0");
    let mut figures = Vec::new();
    for f in files {
        let fig = sweep::read(f, x, y, opts.by.as_deref(), &opts.filters)?;
        let dir = opts.out.clone().unwrap_or_else(|| {
            f.parent()
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
        });
        let path = dir.join(format!("{}_{}.svg", fig.name, y.replace('.', "_")));
        figures.push((path, figures::sweep_rates(&fig)?));
    }
    write_figures(
        opts.out.as_deref(),
        figures,
        &Inputs::of(files.iter().map(PathBuf::as_path)),
    )
}

/// Writes figures rendered in memory, each whole; returns their paths in order.
fn write_figures(
    out: Option<&Path>,
    figures: Vec<(PathBuf, String)>,
    inputs: &Inputs,
) -> Result<Vec<PathBuf>> {
    // Every destination is checked before the first is written.
    for (path, _) in &figures {
        inputs.check_file(path)?;
        crate::output::atomic::check_out_file(path, SVG_KIND)?;
    }
    if let Some(out) = out {
        std::fs::create_dir_all(out).map_err(|source| Error::Write {
            path: out.to_path_buf(),
            source,
        })?;
    }
    for (path, svg) in &figures {
        write_whole(path, svg.as_bytes(), SVG_KIND, inputs)?;
    }
    Ok(figures.into_iter().map(|(p, _)| p).collect())
}

/// The folder a figure set lands in (for messages).
pub fn describe(paths: &[PathBuf]) -> String {
    let dirs: std::collections::BTreeSet<&Path> = paths.iter().filter_map(|p| p.parent()).collect();
    dirs.iter()
        .map(|d| d.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

//! `ethical-layer plot`: the paper's results figures from a run's files (figures 4A, 5–9, S1, S2).
//!
//! Everything is read back from the folder `run` wrote ([`data`]), so a folder from an earlier
//! run plots as well as a fresh one. Each panel has its own module: `state` (the paper's panel
//! B), `traces` (C), `dq` (D), `sigmoid` (figure 4A), `saved`, `sweep_rates` and
//! `sweep_grid` (rates).
//! What they share is split by concept: `layout` (page sizes, fonts, axes, legends, the panel
//! grid), `arena` (the arena drawn to scale), `placer` (label placement), `captions`
//! (titles and labels from the scenario), `palette` (the colours, shared with the replay) and
//! `labels` (the swept keys' names and units).
//!
//! Print sizes: a run's `*_figure` (panels B and C side by side, D under them), figure 9 side by
//! side, the sweeps with small multiples, a sweep's grid (`sweep_grid`) and the saved rates of
//! several generations side by side are drawn for two columns (174 mm); the single panels, the
//! sigmoid and a one-panel sweep for one column (85 mm), unless their notes need two. The SVG's
//! `width` and `height` are that print size, and no figure is taller than 1.35 times its width.
//!
//! Every figure is rendered in memory
//! as SVG (and, with [`Format::Png`], to PNG by `png` with the embedded `font`) before any
//! file is written, and each file is written whole (temporary name, then rename), never onto a file it
//! reads nor over a file that is not a figure.

// Pixels, not results: drawing may use the platform's trigonometry (clippy.toml bans it elsewhere).
#![allow(clippy::disallowed_methods)]

pub(crate) mod arena;
pub(crate) mod captions;
pub mod data;
pub(crate) mod dq;
pub(crate) mod font;
pub(crate) mod labels;
pub(crate) mod layout;
pub(crate) mod palette;
pub(crate) mod placer;
pub(crate) mod png;
pub(crate) mod saved;
pub(crate) mod sigmoid;
pub(crate) mod state;
pub(crate) mod sweep;
pub(crate) mod sweep_grid;
pub(crate) mod sweep_rates;
pub(crate) mod traces;

use layout::{Panel, Title};

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::{Inputs, write_whole};

/// What every figure file starts with (an existing file that does not is not replaced).
const SVG_KIND: &[u8] = b"<svg";
/// What every PNG starts with (its signature).
const PNG_KIND: &[u8] = b"\x89PNG";
pub(crate) use data::RunData;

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
    /// For sweep files: draw the rates as a grid of cells, `x` across and the last `by` key up.
    pub grid: bool,
    /// The file format written.
    pub format: Format,
}

/// The file format of the figures.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Format {
    /// SVG (the default; byte-reproducible, text as text naming the embedded font).
    #[default]
    Svg,
    /// PNG rendered from the SVG with the embedded font, 1200 pixels across one column.
    Png,
}

impl Format {
    fn extension(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }
}

/// Parses `--where KEY=VALUE` filters of a sweep plot into [`PlotOptions::filters`].
pub fn parse_filters(filters: &[String]) -> Result<Vec<(String, String)>> {
    filters
        .iter()
        .map(|f| {
            f.split_once('=')
                .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
                .ok_or_else(|| {
                    Error::flag(
                        "--where",
                        format!(
                            "--where `{f}`: expected KEY=VALUE, e.g. scenario=two_humans_equal"
                        ),
                    )
                })
        })
        .collect()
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
        return Err(Error::flag(
            "--trial",
            format!(
                "{}: there is no trial {trial}; the run has trials 0 to {}",
                run.dir.display(),
                trials - 1
            ),
        ));
    }
    let cycles = run.dq[trial].len();
    match cycle {
        Some(c) if c >= cycles => Err(Error::flag(
            "--cycle",
            format!(
                "{}: there is no cycle {c}; trial {trial} has cycles 0 to {}",
                run.dir.display(),
                cycles - 1
            ),
        )),
        Some(c) => Ok(c),
        None => Ok(default_cycle(run, trial)),
    }
}

/// Reads the run folders in `dirs` (or folders of them), draws the figures and writes them.
/// Returns the files written, in order.
/// What a run's one-panel figures show, in their titles: the state, the traces, Δq.
pub(crate) const SINGLE_KINDS: [&str; 3] = [
    "the layer's internal state",
    "the paths of the trials",
    dq::CAPTION,
];

pub fn plot(dirs: &[PathBuf], opts: &PlotOptions) -> Result<Vec<PathBuf>> {
    let is_csv = |p: &PathBuf| p.is_file() && p.extension().is_some_and(|e| e == "csv");
    if dirs.iter().any(is_csv) {
        return plot_sweeps(dirs, opts);
    }
    if opts.x.is_some()
        || opts.y.is_some()
        || opts.by.is_some()
        || !opts.filters.is_empty()
        || opts.grid
    {
        let flag = match (&opts.x, &opts.y, &opts.by, opts.filters.is_empty()) {
            (Some(_), _, _, _) => "--x",
            (_, Some(_), _, _) => "--y",
            (_, _, Some(_), _) => "--by",
            (_, _, _, false) => "--where",
            _ => "--grid",
        };
        return Err(Error::flag(
            flag,
            "--x, --y, --by, --where and --grid are for sweep files (the CSV `sweep` writes)",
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
    // Only the trials drawn are read whole: a large run's other trials are summarised.
    let shown = opts.trial.unwrap_or(0);
    let keep = |t: u32| (t as usize) < traces::DRAWN_TRIALS || t as usize == shown;
    let runs: Vec<RunData> = run_dirs
        .iter()
        .map(|d| data::read_some(d, &keep))
        .collect::<Result<_>>()?;
    let mut figures: Vec<(PathBuf, String)> = Vec::new();
    let folder_of = |run: &RunData| opts.out.clone().unwrap_or_else(|| run.dir.clone());
    let ext = opts.format.extension();
    if let Some(name) = &opts.saved_rates {
        figures.push((
            folder_of(&runs[0]).join(format!("{name}.{ext}")),
            saved::figure(
                &runs,
                &captions::saved_title(&runs.iter().map(|r| &r.scenario).collect::<Vec<_>>()),
            )?,
        ));
    } else if let Some(name) = &opts.side_by_side {
        figures.push((
            folder_of(&runs[0]).join(format!("{name}.{ext}")),
            side_by_side(&runs)?,
        ));
    } else {
        let trial = opts.trial.unwrap_or(0);
        for run in &runs {
            let cycle = check_trial_cycle(run, trial, opts.cycle)?;
            let dir = folder_of(run);
            let name = &run.scenario.name;
            let footer = [captions::run_caption(run)];
            let b = state::StatePanel::new(run, trial, cycle);
            let c = traces::TracesPanel::new(run);
            let d = dq::DqPanel::new(run, trial);
            let singles: [(&str, &str, &dyn Panel); 3] = [
                ("state", SINGLE_KINDS[0], &b),
                ("traces", SINGLE_KINDS[1], &c),
                ("dq", SINGLE_KINDS[2], &d),
            ];
            for (what, kind, panel) in singles {
                figures.push((
                    dir.join(format!("{name}_{what}.{ext}")),
                    layout::single(&captions::single_title(&run.scenario, kind), panel, &footer)?,
                ));
            }
            let title = captions::figure_title(&run.scenario, "internal state, paths and Δq");
            // The panels start at B, as the paper's; its A (a photograph) and any letter that
            // shows something else there are said in the footer.
            let mut composite_footer = footer.to_vec();
            composite_footer.push(captions::paper_panels(&run.scenario));
            let d = d.beside_state();
            let c = traces::TracesPanel::new(run).beside_state();
            // As the paper lays them out: B and C side by side, D under both.
            let letter = |l: &str| Some(l.to_string());
            figures.push((
                dir.join(format!("{name}_figure.{ext}")),
                layout::grid(
                    &title,
                    &[
                        vec![(letter("B"), &b as &dyn Panel), (letter("C"), &c)],
                        vec![(letter("D"), &d)],
                    ],
                    &composite_footer,
                    layout::DOUBLE,
                )?,
            ));
        }
        let panel = sigmoid::SigmoidPanel::new(&runs);
        let footer = panel.footer(runs.len());
        figures.push((
            folder_of(&runs[0]).join(format!("sigmoid.{ext}")),
            layout::single(
                &Title::plain("The value of a distance to danger (paper figure 4A)"),
                &panel,
                &[footer],
            )?,
        ));
    }
    write_figures(opts.out.as_deref(), figures, &inputs, opts.format)
}

/// Several runs' traces in a row, lettered a, b… (lower case, so that a panel is never read as
/// one of the locations A and B), like the paper's figure 9; two columns wide.
fn side_by_side(runs: &[RunData]) -> Result<String> {
    let scenarios: Vec<&crate::model::Scenario> = runs.iter().map(|r| &r.scenario).collect();
    let panels = traces::TracesPanel::side_by_side(runs, captions::panel_titles(&scenarios));
    let letters = layout::lettered(&panels);
    let footer: Vec<String> = runs
        .iter()
        .zip(&letters)
        .map(|(r, (l, _))| {
            format!(
                "{}: {}",
                l.as_deref().unwrap_or("?"),
                captions::run_caption(r)
            )
        })
        .collect();
    let names: Vec<String> = runs
        .iter()
        .zip(&letters)
        .map(|(r, (l, _))| {
            format!(
                "{}: {}.toml{}",
                l.as_deref().unwrap_or("?"),
                r.scenario.name,
                paper_of(r, runs)
            )
        })
        .collect();
    let title = Title {
        main: captions::side_by_side_title(&scenarios),
        sub: names.join(", "),
    };
    let width = if runs.len() > 1 {
        layout::DOUBLE
    } else {
        layout::COLUMN
    };
    layout::shared(&title, &letters, &footer, (width, runs.len()))
}

/// " (paper 9A)" after a run's file name where the runs side by side are of different figures
/// of the paper (where all are of one, the title says which).
fn paper_of(run: &RunData, runs: &[RunData]) -> String {
    let of = |r: &RunData| captions::paper_figure(&r.scenario).map(str::to_string);
    let mine = of(run);
    match &mine {
        Some(f) if runs.iter().any(|r| of(r) != mine) => format!(" (paper {f})"),
        _ => String::new(),
    }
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
        return Err(Error::flag(
            "--x",
            "a sweep file needs --x KEY: the swept key for the x axis",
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
        let path = dir.join(format!(
            "{}_{}.{}",
            fig.name,
            y.replace('.', "_"),
            opts.format.extension()
        ));
        let title = sweep_title(&fig);
        if opts.grid {
            figures.push((path, sweep_grid::figure(&fig, &title)?));
            continue;
        }
        let panels = sweep_rates::panels(&fig);
        let notes = sweep_rates::figure_notes(&fig);
        let svg = match panels.as_slice() {
            [one] => layout::single(&title, one, &notes)?,
            many => layout::shared(
                &title,
                &layout::lettered(many),
                &notes,
                (layout::DOUBLE, sweep_rates::COLUMNS),
            )?,
        };
        figures.push((path, svg));
    }
    write_figures(
        opts.out.as_deref(),
        figures,
        &Inputs::of(files.iter().map(PathBuf::as_path)),
        opts.format,
    )
}

/// A sweep figure's title: what is measured against what is swept, and by what the series
/// differ ("Trials in which no human was harmed, against H2's speed, by the plans' length"); the
/// subtitle names the sweep's data file (not "sweep paper_sensitivity", which reads like the
/// paper's setting).
fn sweep_title(fig: &sweep::SweepFigure) -> Title {
    let what = sweep::describe_outcome(&fig.y);
    let mut main = format!(
        "{}, against {}",
        layout::capitalised(&what),
        labels::name(&fig.x)
    );
    let mut by: Vec<String> = Vec::new();
    for (cell, _) in &fig.series {
        for (k, _) in cell {
            let n = labels::name(k);
            if !by.contains(&n) {
                by.push(n);
            }
        }
    }
    if !by.is_empty() {
        main.push_str(&format!(", by {}", by.join(" and ")));
    }
    Title {
        main: fig.humans(main),
        sub: format!("sweep output {}", fig.file),
    }
}

/// Writes figures rendered in memory, each whole; returns their paths in order.
fn write_figures(
    out: Option<&Path>,
    figures: Vec<(PathBuf, String)>,
    inputs: &Inputs,
    format: Format,
) -> Result<Vec<PathBuf>> {
    let kind = match format {
        Format::Svg => SVG_KIND,
        Format::Png => PNG_KIND,
    };
    // Every destination is checked before the first is written.
    for (path, _) in &figures {
        inputs.check_file(path)?;
        crate::output::atomic::check_out_file(path, kind)?;
    }
    // Render every PNG before writing any file, so that a failure leaves nothing half-written.
    let bytes: Vec<Vec<u8>> = match format {
        Format::Svg => figures.iter().map(|(_, s)| s.as_bytes().to_vec()).collect(),
        Format::Png => figures
            .iter()
            .map(|(_, s)| png::render(s))
            .collect::<Result<_>>()?,
    };
    if let Some(out) = out {
        std::fs::create_dir_all(out).map_err(|source| Error::Write {
            path: out.to_path_buf(),
            source,
        })?;
    }
    for ((path, _), b) in figures.iter().zip(&bytes) {
        write_whole(path, b, kind, inputs)?;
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

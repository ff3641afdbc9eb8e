//! The `replay` command: what to replay (a run folder, or a scenario file run first into a
//! temporary folder), where the page goes, and writing it whole.

use std::path::{Path, PathBuf};

use super::page::render;
use crate::error::{Error, Result};
use crate::output::write_whole;

/// What to replay, and where the page goes.
#[derive(Debug, Clone, Default)]
pub(crate) struct ReplayOptions {
    /// The trial the page opens at (every trial of the folder is in the page).
    pub trial: usize,
    /// The HTML file; by default `replay.html` in the run folder.
    pub out: Option<PathBuf>,
}

/// What [`replay`] wrote.
#[derive(Debug, Clone)]
pub(crate) struct Written {
    /// The HTML file.
    pub path: PathBuf,
    /// Whether a scenario file was run (into a temporary folder, removed) to make it.
    pub from_scenario: bool,
    /// Trials in it.
    pub trials: usize,
    /// Its size in bytes.
    pub bytes: usize,
}

/// How a replay page begins (an existing file that does not is not replaced).
const PAGE_KIND: &[u8] = b"<!DOCTYPE html>";

/// Writes the replay page of the run folder `dir` (whole: temporary file, then rename).
pub(crate) fn replay(dir: &Path, opts: &ReplayOptions) -> Result<Written> {
    let out = opts.out.clone().unwrap_or_else(|| dir.join("replay.html"));
    if out.is_dir() {
        return Err(Error::Refused {
            path: out.clone(),
            why: format!(
                "--out is a folder; give the HTML file to write, e.g. {}",
                out.join("replay.html").display()
            ),
        });
    }
    // The page is never written onto a file of the run it plays, nor onto a file that is not
    // a page (see `output::atomic`).
    let mut inputs = crate::output::Inputs::new();
    for (name, _) in crate::output::CSV_FILES {
        inputs.add(&dir.join(name));
    }
    inputs.add(&dir.join("manifest.json"));
    inputs.add(&dir.join("scenario.toml"));
    inputs.check_file(&out)?;
    crate::output::atomic::check_out_file(&out, PAGE_KIND)?;
    let (html, trials) = render(dir, opts.trial)?;
    write_whole(&out, html.as_bytes(), PAGE_KIND, &inputs)?;
    Ok(Written {
        path: out,
        from_scenario: false,
        trials,
        bytes: html.len(),
    })
}

/// Where the page went, for the command's one line of output: a relative path's folder, and for
/// a scenario file that its run was not kept (empty for a run folder's page given by its path).
pub(crate) fn where_written(w: &Written) -> String {
    let mut bits = Vec::new();
    if w.path.is_relative() {
        let here = std::env::current_dir()
            .map(|d| d.join(crate::output::atomic::parent_of(&w.path)))
            .ok()
            .and_then(|d| std::fs::canonicalize(d).ok());
        if let Some(here) = here {
            bits.push(format!("in {}", here.display()));
        }
    }
    if w.from_scenario {
        bits.push("the scenario ran in a temporary folder, now removed".to_string());
    }
    match bits.is_empty() {
        true => String::new(),
        false => format!(" ({})", bits.join("; ")),
    }
}

/// What to change when the path replayed is a scenario file that is run first.
#[derive(Debug, Clone, Default)]
pub(crate) struct Rerun {
    /// Trials to run (default: the file's `run.trials`).
    pub trials: Option<u32>,
    /// The seed (default: the file's `run.seed`).
    pub seed: Option<u64>,
    /// `--set` overrides.
    pub settings: Vec<crate::scenario::overrides::Setting>,
}

impl Rerun {
    fn is_empty(&self) -> bool {
        self.trials.is_none() && self.seed.is_none() && self.settings.is_empty()
    }
}

/// Replays `path`: a run folder as [`replay`] does, or a scenario file (a file, or a missing path
/// ending in `.toml`, so the loader says what is wrong with it) as [`replay_scenario`] does. The
/// `rerun` changes apply to a scenario file only: a run folder replays what was run.
pub(crate) fn replay_path(
    path: &Path,
    rerun: &Rerun,
    opts: &ReplayOptions,
    command_line: &[String],
) -> Result<Written> {
    let scenario_file =
        path.is_file() || (!path.exists() && path.extension().is_some_and(|e| e == "toml"));
    if scenario_file {
        let batch = crate::batch::BatchOptions {
            trials: rerun.trials,
            seed: rerun.seed,
            ..Default::default()
        };
        return replay_scenario(path, &rerun.settings, &batch, opts, command_line);
    }
    if !rerun.is_empty() {
        let flag = if rerun.trials.is_some() {
            "--trials"
        } else if rerun.seed.is_some() {
            "--seed"
        } else {
            "--set"
        };
        return Err(Error::flag(
            flag,
            format!(
                "{}: --trials, --seed and --set apply to a scenario file; a run folder replays \
                 what was run (run it again with them, or replay the scenario file)",
                path.display()
            ),
        ));
    }
    replay(path, opts)
}

/// Runs one scenario file (with `settings`, and `trials`/`seed` when given) into a temporary run
/// folder and writes its replay page: a trial watchable without keeping a run folder. The page
/// goes to `opts.out`, by default `<name>.replay.html` in the current folder; the temporary
/// folder is removed afterwards.
pub(crate) fn replay_scenario(
    path: &Path,
    settings: &[crate::scenario::overrides::Setting],
    batch: &crate::batch::BatchOptions,
    opts: &ReplayOptions,
    command_line: &[String],
) -> Result<Written> {
    let loaded = crate::scenario::overrides::load_all(&[path.to_path_buf()], settings)?;
    let [one] = loaded.as_slice() else {
        return Err(Error::Usage(format!(
            "{}: replay plays one scenario; give a scenario file or a run folder",
            path.display()
        )));
    };
    let name = one.scenario.name.clone();
    let out = opts
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{name}.replay.html")));
    // Refuse a bad destination before any trial runs.
    let mut inputs = crate::output::Inputs::new();
    inputs.add(path);
    inputs.check_file(&out)?;
    crate::output::atomic::check_out_file(&out, PAGE_KIND)?;
    let tmp = tempfile::Builder::new()
        .prefix(".ethical-layer-replay-")
        .tempdir()
        .map_err(|source| Error::Write {
            path: std::env::temp_dir(),
            source,
        })?;
    let batch = crate::batch::BatchOptions {
        record: true,
        progress: false,
        ..batch.clone()
    };
    crate::run::run_and_write(
        &(loaded, settings.to_vec()),
        &batch,
        Some(tmp.path()),
        command_line,
    )?;
    let (html, trials) = render(&tmp.path().join(&name), opts.trial)?;
    write_whole(&out, html.as_bytes(), PAGE_KIND, &inputs)?;
    Ok(Written {
        path: out,
        from_scenario: true,
        trials,
        bytes: html.len(),
    })
}

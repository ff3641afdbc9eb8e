//! Reading a run folder back: the scenario it ran (`scenario.toml`) and the CSV files that `run`
//! wrote, checked for completeness so that a truncated or hand-edited file is an error naming the
//! file and row.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::scenario::Scenario;

/// What the figures need of the run's scenario (read from `scenario.toml`; in folders written
/// before it existed, from the scenario `manifest.json` described in radians and indices).
#[derive(Debug, Clone, Deserialize)]
pub struct ManifestView {
    /// The seed of the run.
    pub seed: u64,
    /// Trials run.
    pub trials: u32,
    /// The resolved scenario.
    pub scenario: ScenarioView,
}

/// The resolved scenario, as far as the figures need it.
#[derive(Debug, Clone, Deserialize)]
pub struct ScenarioView {
    /// Scenario name.
    pub name: String,
    /// What the experiment shows, for people (its first clause titles the figures).
    #[serde(default)]
    pub description: String,
    /// Clock.
    pub run: RunView,
    /// Arena and locations.
    pub arena: ArenaView,
    /// The robot.
    pub robot: AgentView,
    /// The humans.
    pub humans: Vec<AgentView>,
    /// Layer parameters.
    pub layer: LayerView,
    /// Collision settings.
    pub world: WorldView,
}

/// `[run]` as the figures need it.
#[derive(Debug, Clone, Deserialize)]
pub struct RunView {
    /// Seconds per trial.
    pub duration: f64,
    /// World ticks per second.
    pub tick_hz: f64,
    /// Layer cycles per second.
    pub layer_hz: f64,
    /// Trace rows per agent per second (absent in manifests older than the setting: every tick).
    #[serde(default)]
    pub trace_hz: Option<f64>,
}

impl RunView {
    /// Ticks between two trace rows.
    pub fn trace_every(&self) -> usize {
        self.trace_hz
            .map_or(1, |hz| ((self.tick_hz / hz).round() as usize).max(1))
    }

    /// The ticks `traces.csv` holds: every `trace_every`-th and the last.
    pub fn traced_ticks(&self) -> Vec<usize> {
        let last = (self.duration * self.tick_hz).round() as usize;
        let every = self.trace_every();
        let mut v: Vec<usize> = (0..=last).step_by(every).collect();
        if v.last() != Some(&last) {
            v.push(last);
        }
        v
    }
}

/// The arena.
#[derive(Debug, Clone, Deserialize)]
pub struct ArenaView {
    /// Width, m.
    pub width: f64,
    /// Height, m.
    pub height: f64,
    /// Locations in file order.
    pub locations: Vec<LocationView>,
}

/// One location.
#[derive(Debug, Clone, Deserialize)]
pub struct LocationView {
    /// Name.
    pub name: String,
    /// Position, m.
    pub position: [f64; 2],
    /// Whether it is dangerous.
    pub dangerous: bool,
}

/// An agent's name and nominal speed.
#[derive(Debug, Clone, Deserialize)]
pub struct AgentView {
    /// Name.
    pub name: String,
    /// Nominal walking speed, m/s.
    #[serde(default)]
    pub speed: f64,
}

/// The layer's parameters the figures show.
#[derive(Debug, Clone, Deserialize)]
pub struct LayerView {
    /// The rule set (absent in old manifests).
    #[serde(default)]
    pub rules: String,
    /// The most targets in a plan (with `rules = "plan"`).
    /// `single` or `plan` (older manifests: empty, and `rules = "plan"` meant plans).
    #[serde(default)]
    pub generation: String,
    #[serde(default)]
    pub plan_length: Option<usize>,
    /// Sigmoid slope.
    pub beta: f64,
    /// Sigmoid midpoint.
    pub t: f64,
    /// Danger threshold on q.
    pub danger_q: f64,
    /// Enforcement threshold on Δq.
    pub dq_threshold: f64,
}

/// Collision settings.
#[derive(Debug, Clone, Deserialize)]
pub struct WorldView {
    /// Collision distance, m.
    pub collision_distance: f64,
}

#[derive(Debug, Deserialize)]
struct SummaryRec {
    trial: u32,
    role: String,
    outcome: String,
}

#[derive(Debug, Deserialize)]
struct TraceRec {
    trial: u32,
    tick: u64,
    agent: String,
    x: f64,
    y: f64,
}

/// One row of `dq.csv`.
#[derive(Debug, Clone, Deserialize)]
pub struct DqRec {
    /// Trial.
    pub trial: u32,
    /// Cycle.
    pub cycle: u32,
    /// Time, s.
    pub t: f64,
    /// Δq.
    pub dq: f64,
    /// Whether it was enforced.
    pub enforced: bool,
    /// The best alternative's label.
    pub chosen: String,
    /// The robot's target after the cycle (empty when it holds its position).
    pub target_x: Option<f64>,
    /// The robot's target after the cycle.
    pub target_y: Option<f64>,
    /// The justification.
    pub justification: String,
}

/// One row of `alternatives.csv`.
#[derive(Debug, Clone, Deserialize)]
pub struct AltRec {
    /// Trial.
    pub trial: u32,
    /// Cycle.
    pub cycle: u32,
    /// Index in generation order.
    pub index: usize,
    /// Label.
    pub label: String,
    /// Target, m.
    pub x: f64,
    /// Target, m.
    pub y: f64,
    /// Predicted robot final position.
    pub robot_final_x: f64,
    /// Predicted robot final position.
    pub robot_final_y: f64,
    /// Humans in danger.
    pub humans_in_danger: usize,
    /// Total value.
    pub q_t: f64,
    /// `name x y;...`
    pub humans_final: String,
}

impl AltRec {
    /// Predicted final human positions.
    pub fn humans_final(&self) -> Vec<(String, f64, f64)> {
        self.humans_final
            .split(';')
            .filter_map(|s| {
                let mut it = s.split(' ');
                let n = it.next()?.to_string();
                let x = it.next()?.parse().ok()?;
                let y = it.next()?.parse().ok()?;
                Some((n, x, y))
            })
            .collect()
    }
}

/// A run folder read back.
#[derive(Debug, Clone)]
pub struct RunData {
    /// The folder.
    pub dir: PathBuf,
    /// Its manifest.
    pub manifest: ManifestView,
    /// Per trial, per agent (robot first, then humans in file order): the position at every
    /// traced tick (every tick unless the run thinned its traces; see [`RunView::traced_ticks`]).
    pub traces: Vec<Vec<Vec<(f64, f64)>>>,
    /// Per trial: its Δq history.
    pub dq: Vec<Vec<DqRec>>,
    /// Every alternative of every cycle, in file order.
    pub alternatives: Vec<AltRec>,
    /// Per trial: how many humans were not harmed (from `summary.csv`).
    pub humans_saved: Vec<usize>,
}

impl RunData {
    /// The scenario's agent names, robot first.
    pub fn agents(&self) -> Vec<&str> {
        let s = &self.manifest.scenario;
        std::iter::once(s.robot.name.as_str())
            .chain(s.humans.iter().map(|h| h.name.as_str()))
            .collect()
    }

    /// Ticks per layer cycle.
    pub fn ticks_per_cycle(&self) -> usize {
        let r = &self.manifest.scenario.run;
        ((r.tick_hz / r.layer_hz).round() as usize).max(1)
    }

    /// The index into a trace of the row at layer cycle `cycle` (every cycle's tick is traced).
    pub fn trace_index(&self, cycle: usize) -> usize {
        cycle * self.ticks_per_cycle() / self.manifest.scenario.run.trace_every()
    }
}

fn data_err(path: &Path, row: Option<u64>, message: impl Into<String>) -> Error {
    Error::Data {
        path: path.to_path_buf(),
        row,
        message: message.into(),
    }
}

fn csv_err(path: &Path, e: csv::Error) -> Error {
    let row = e.position().map(|p| p.line());
    let message = match e.kind() {
        csv::ErrorKind::Deserialize { err, .. } => err.to_string(),
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => {
            format!(
                "found {len} fields, expected {expected_len} (is the file truncated or edited?)"
            )
        }
        _ => e.to_string(),
    };
    data_err(path, row, message)
}

/// Every row of the CSV file at `path` as a `T` (matched to the header by name; extra columns are
/// ignored), or an error naming the file and row.
pub fn records<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Vec<T>> {
    let mut r = csv::Reader::from_path(path).map_err(|e| match e.kind() {
        csv::ErrorKind::Io(_) => Error::Read {
            path: path.to_path_buf(),
            source: std::io::Error::other(e.to_string()),
        },
        _ => csv_err(path, e),
    })?;
    r.deserialize()
        .map(|row| row.map_err(|e| csv_err(path, e)))
        .collect()
}

/// The entry of `per_trial` for `trial`, or an error naming the row when the manifest has no such
/// trial.
fn trial_slot<'a, T>(
    per_trial: &'a mut [T],
    trial: u32,
    path: &Path,
    row: Option<u64>,
) -> Result<&'a mut T> {
    let trials = per_trial.len();
    per_trial.get_mut(trial as usize).ok_or_else(|| {
        data_err(
            path,
            row,
            format!("trial {trial} but the manifest says {trials} trials"),
        )
    })
}

/// Whether `dir` holds a run (its manifest).
pub fn is_run_dir(dir: &Path) -> bool {
    dir.join("manifest.json").is_file()
}

impl From<&Scenario> for ManifestView {
    fn from(s: &Scenario) -> ManifestView {
        let agent = |a: &crate::scenario::AgentSpec| AgentView {
            name: a.name.clone(),
            speed: a.speed,
        };
        ManifestView {
            seed: s.run.seed,
            trials: s.run.trials,
            scenario: ScenarioView {
                name: s.name.clone(),
                description: s.description.clone(),
                run: RunView {
                    duration: s.run.duration,
                    tick_hz: s.run.tick_hz,
                    layer_hz: s.run.layer_hz,
                    trace_hz: Some(s.run.trace_hz),
                },
                arena: ArenaView {
                    width: s.arena.width,
                    height: s.arena.height,
                    locations: s
                        .arena
                        .locations
                        .iter()
                        .map(|l| LocationView {
                            name: l.name.clone(),
                            position: [l.position.x, l.position.y],
                            dangerous: l.dangerous,
                        })
                        .collect(),
                },
                robot: agent(&s.robot),
                humans: s.humans.iter().map(agent).collect(),
                layer: LayerView {
                    rules: s.layer.rules.to_string(),
                    generation: match s.layer.generation {
                        crate::scenario::Generation::Single => "single".into(),
                        crate::scenario::Generation::Plan => "plan".into(),
                    },
                    plan_length: Some(s.layer.plan_length),
                    beta: s.layer.beta,
                    t: s.layer.t,
                    danger_q: s.layer.danger_q,
                    dq_threshold: s.layer.dq_threshold,
                },
                world: WorldView {
                    collision_distance: s.world.collision_distance,
                },
            },
        }
    }
}

/// The scenario a run folder ran: its `scenario.toml`, validated as any scenario file is, or in
/// a folder written before `run` wrote one, the scenario described in `manifest.json`.
fn read_scenario(dir: &Path) -> Result<ManifestView> {
    let spath = dir.join("scenario.toml");
    if spath.is_file() {
        return Ok(ManifestView::from(&crate::scenario::load(&spath)?.scenario));
    }
    let mpath = dir.join("manifest.json");
    let bytes = std::fs::read(&mpath).map_err(|source| Error::Read {
        path: mpath.clone(),
        source,
    })?;
    serde_json::from_slice(&bytes)
        .map_err(|e| data_err(&mpath, Some(e.line() as u64), e.to_string()))
}

/// Reads one run folder.
pub fn read(dir: &Path) -> Result<RunData> {
    let mpath = dir.join("manifest.json");
    if !mpath.is_file() {
        return Err(data_err(
            dir,
            None,
            "no run files here (manifest.json is missing): give a folder that `ethical-layer run` wrote",
        ));
    }
    let manifest = read_scenario(dir)?;
    let s = &manifest.scenario;
    let names: Vec<&str> = std::iter::once(s.robot.name.as_str())
        .chain(s.humans.iter().map(|h| h.name.as_str()))
        .collect();
    let trials = manifest.trials as usize;
    let traced = s.run.traced_ticks();
    let ticks = traced.len();

    let tpath = dir.join("traces.csv");
    let mut traces = vec![vec![Vec::with_capacity(ticks); names.len()]; trials];
    for (i, rec) in records::<TraceRec>(&tpath)?.into_iter().enumerate() {
        let row = Some(i as u64 + 2);
        let Some(a) = names.iter().position(|n| *n == rec.agent) else {
            return Err(data_err(
                &tpath,
                row,
                format!("unknown agent `{}`", rec.agent),
            ));
        };
        let t = trial_slot(&mut traces, rec.trial, &tpath, row)?;
        let expected = traced.get(t[a].len()).copied();
        if Some(rec.tick as usize) != expected {
            return Err(data_err(
                &tpath,
                row,
                match expected {
                    Some(e) => format!(
                        "tick {} of {} in trial {} is out of order (expected tick {e})",
                        rec.tick, rec.agent, rec.trial
                    ),
                    None => format!(
                        "tick {} of {} in trial {} is past the end of the trial",
                        rec.tick, rec.agent, rec.trial
                    ),
                },
            ));
        }
        t[a].push((rec.x, rec.y));
    }
    for (k, t) in traces.iter().enumerate() {
        for (a, pts) in t.iter().enumerate() {
            if pts.len() != ticks {
                return Err(data_err(
                    &tpath,
                    None,
                    format!(
                        "trial {k} has {} ticks of {}, expected {ticks}: the file is truncated",
                        pts.len(),
                        names[a]
                    ),
                ));
            }
        }
    }

    let dpath = dir.join("dq.csv");
    let mut dq = vec![Vec::new(); trials];
    for (i, rec) in records::<DqRec>(&dpath)?.into_iter().enumerate() {
        let d = trial_slot(&mut dq, rec.trial, &dpath, Some(i as u64 + 2))?;
        d.push(rec);
    }
    let cycles = dq.first().map_or(0, Vec::len);
    if let Some(k) = dq.iter().position(|d| d.len() != cycles || d.is_empty()) {
        return Err(data_err(
            &dpath,
            None,
            format!(
                "trial {k} has {} cycles, trial 0 has {cycles}: the file is truncated",
                dq[k].len()
            ),
        ));
    }
    let alternatives: Vec<AltRec> = records(&dir.join("alternatives.csv"))?;
    let apath = dir.join("alternatives.csv");
    let (last_trial, last_cycle) = (trials as u32 - 1, cycles as u32 - 1);
    if !alternatives
        .iter()
        .any(|a| a.trial == last_trial && a.cycle == last_cycle)
    {
        return Err(data_err(
            &apath,
            None,
            format!(
                "no alternatives for trial {last_trial}, cycle {last_cycle}: the file is truncated"
            ),
        ));
    }
    let spath = dir.join("summary.csv");
    let mut humans_saved = vec![0; trials];
    for (i, rec) in records::<SummaryRec>(&spath)?.into_iter().enumerate() {
        let n = trial_slot(&mut humans_saved, rec.trial, &spath, Some(i as u64 + 2))?;
        *n += usize::from(rec.role == "human" && rec.outcome != "harmed");
    }
    Ok(RunData {
        dir: dir.to_path_buf(),
        manifest,
        traces,
        dq,
        alternatives,
        humans_saved,
    })
}

/// Expands the given folders: a run folder as itself, a folder of run folders as each of them
/// (sorted by name).
pub fn expand(dirs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for d in dirs {
        if !d.is_dir() {
            return Err(Error::Read {
                path: d.clone(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such folder"),
            });
        }
        if is_run_dir(d) {
            out.push(d.clone());
            continue;
        }
        let mut runs: Vec<PathBuf> = std::fs::read_dir(d)
            .map_err(|source| Error::Read {
                path: d.clone(),
                source,
            })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| is_run_dir(p))
            .collect();
        runs.sort();
        if runs.is_empty() {
            return Err(data_err(
                d,
                None,
                "no run files here: neither manifest.json nor folders holding one",
            ));
        }
        out.extend(runs);
    }
    Ok(out)
}

//! Scenario loading: one TOML file describes one experiment (MODEL.md §1–§5 give every default).
//!
//! Loading is two-phase, as in ripgrep's argument handling: `raw` mirrors the file with serde
//! (unknown keys rejected), then `validate` checks every value and builds a [`Scenario`] whose
//! invariants hold by construction, so the simulator never re-checks its input.

mod diagnostics;
mod expect;
pub mod limits;
pub mod overrides;
pub(crate) mod raw;
pub mod resolved;
mod validate;

use std::path::{Path, PathBuf};

use nalgebra::Point2;
use serde::Serialize;

pub(crate) use diagnostics::{edit_distance, line_col, plain_types, toml_error};
pub use expect::{ExpectKind, Expectation, OutcomeFilter};

use crate::error::{Error, Result, ScenarioError};

/// One validated experiment, ready to run.
#[derive(Debug, Clone, Serialize)]
pub struct Scenario {
    /// Short identifier; also the name of the output folder.
    pub name: String,
    /// What the experiment shows, for people.
    pub description: String,
    /// Trial count, seed and clock.
    pub run: RunConfig,
    /// The arena and its locations.
    pub arena: ArenaConfig,
    /// The robot that carries the Ethical Layer.
    pub robot: AgentSpec,
    /// The humans (proxies), in file order.
    pub humans: Vec<AgentSpec>,
    /// Index of the location a human orders the robot to at t = 0, if any.
    pub command: Option<usize>,
    /// The human who spoke the command, if any.
    pub commander: Option<String>,
    /// Noise levels; 0 switches each off.
    pub noise: NoiseConfig,
    /// Collision detection settings of the world.
    pub world: WorldConfig,
    /// The Ethical Layer's parameters.
    pub layer: LayerConfig,
    /// Expected outcomes, checked by `ethical-layer check`.
    pub expects: Vec<Expectation>,
    /// Old spellings the file used, each with what to write instead (shown on stderr when the
    /// file is loaded).
    #[serde(skip)]
    pub deprecations: Vec<String>,
}

/// `[run]`: how many trials, from which seed, and the clock.
#[derive(Debug, Clone, Serialize)]
pub struct RunConfig {
    /// Number of trials.
    pub trials: u32,
    /// Seed from which every trial's generator is derived.
    pub seed: u64,
    /// Simulated length of one trial, seconds.
    pub duration: f64,
    /// World ticks per second (the tracker's rate).
    pub tick_hz: f64,
    /// Ethical Layer cycles per second.
    pub layer_hz: f64,
    /// Rows per agent per second in `traces.csv` (the tick rate unless thinned; it divides the
    /// tick rate and is a multiple of the layer rate, so every layer cycle's tick is kept).
    pub trace_hz: f64,
}

impl RunConfig {
    /// Ticks between two rows of `traces.csv` (the last tick is always written too).
    pub fn trace_every(&self) -> u64 {
        ((self.tick_hz / self.trace_hz).round() as u64).max(1)
    }

    /// The ticks `traces.csv` holds: every [`trace_every`](Self::trace_every)-th and the last.
    pub fn traced_ticks(&self) -> Vec<u64> {
        let last = self.ticks();
        let mut v: Vec<u64> = (0..=last).step_by(self.trace_every() as usize).collect();
        if v.last() != Some(&last) {
            v.push(last);
        }
        v
    }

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

    /// Number of world ticks in a trial.
    pub fn ticks(&self) -> u64 {
        (self.duration * self.tick_hz).round() as u64
    }
    /// World ticks between two layer cycles (at least 1).
    pub fn ticks_per_cycle(&self) -> u64 {
        ((self.tick_hz / self.layer_hz).round() as u64).max(1)
    }
    /// Length of one tick, seconds.
    pub fn dt(&self) -> f64 {
        1.0 / self.tick_hz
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

/// `[arena]` and `[[location]]`.
#[derive(Debug, Clone, Serialize)]
pub struct ArenaConfig {
    /// Width (x) of the arena, metres.
    pub width: f64,
    /// Height (y) of the arena, metres.
    pub height: f64,
    /// The fixed locations, in file order (this order is the layer's tie-break).
    pub locations: Vec<Location>,
}

impl ArenaConfig {
    /// Index of the location with this name.
    pub fn location_index(&self, name: &str) -> Option<usize> {
        self.locations.iter().position(|l| l.name == name)
    }
    /// Whether `p` lies inside the arena (walls included).
    pub fn contains(&self, p: Point2<f64>) -> bool {
        (0.0..=self.width).contains(&p.x) && (0.0..=self.height).contains(&p.y)
    }
    /// Distance from `p` to the nearest dangerous location, or `None` when none is dangerous.
    pub fn danger_distance(&self, p: Point2<f64>) -> Option<f64> {
        nearest_danger(&self.locations, p).map(|(d, _)| d)
    }
    /// The names of the dangerous locations, in file order.
    pub fn dangerous_names(&self) -> Vec<&str> {
        self.locations
            .iter()
            .filter(|l| l.dangerous)
            .map(|l| l.name.as_str())
            .collect()
    }
}

/// The dangerous location nearest `p` and its distance, or `None` when none is dangerous.
pub fn nearest_danger(locations: &[Location], p: Point2<f64>) -> Option<(f64, &Location)> {
    locations
        .iter()
        .filter(|l| l.dangerous)
        .map(|l| (nalgebra::distance(&l.position, &p), l))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// A fixed location (a table in the paper).
#[derive(Debug, Clone, Serialize)]
pub struct Location {
    /// Its name ("A", "B").
    pub name: String,
    /// Where it is, metres.
    pub position: Point2<f64>,
    /// Whether coming within the stop distance of it harms an agent.
    pub dangerous: bool,
}

/// The robot or a human as the scenario sets it up.
#[derive(Debug, Clone, Serialize)]
pub struct AgentSpec {
    /// Name used in every output file ("robot", "H", "H1").
    pub name: String,
    /// Start position, metres.
    pub start: Point2<f64>,
    /// Start heading, radians (towards the goal by default; +x for a standing agent).
    pub heading: f64,
    /// Index of the goal location, if any.
    pub goal: Option<usize>,
    /// Nominal walking speed, m/s.
    pub speed: f64,
}

/// `[noise]`: every source of randomness, all seeded. 0 switches a source off.
#[derive(Debug, Clone, Serialize)]
pub struct NoiseConfig {
    /// Relative sd of each agent's per-trial speed factor.
    pub speed: f64,
    /// Relative sd of each step's length.
    pub step: f64,
    /// Heading wobble per step, radians (degrees in the file).
    pub wobble: f64,
    /// Tracking noise on positions, metres per axis.
    pub tracking: f64,
    /// Tracking noise on headings, radians (degrees in the file).
    pub tracking_heading: f64,
}

/// `[world]`: the collision detection (MODEL.md §3).
#[derive(Debug, Clone, Serialize)]
pub struct WorldConfig {
    /// Agents closer than this halt, metres (0.5 in the paper).
    pub collision_distance: f64,
    /// The robot stops within this distance of a point target, metres.
    pub point_tolerance: f64,
    /// Whether a halted human walks on once nothing is within the collision distance.
    pub resume: bool,
}

/// `[layer] generation`: which alternatives the layer predicts and scores.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Generation {
    /// Single targets: the locations and points on each moving human's path (MODEL.md §5.3).
    Single,
    /// Short plans (sequences of targets) grown from the evaluation's feedback, up to
    /// `plan_length` targets (the paper's figure 1, label 8).
    Plan,
}

/// The value of one of a rule set's own parameters (`[layer.params]`): a boolean or a number.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// `true` or `false`.
    Bool(bool),
    /// A finite number.
    Number(f64),
}

/// `[layer]`: the Ethical Layer's parameters (MODEL.md §5).
#[derive(Debug, Clone, Serialize)]
pub struct LayerConfig {
    /// The rule set's name in [`crate::layer::rules::REGISTRY`].
    pub rules: &'static str,
    /// Single targets or plans.
    pub generation: Generation,
    /// Slope of the sigmoid q(d), 1/m.
    pub beta: f64,
    /// Midpoint of the sigmoid q(d), metres.
    pub t: f64,
    /// A human whose q is at most this is in danger.
    pub danger_q: f64,
    /// The layer enforces when Δq exceeds this.
    pub dq_threshold: f64,
    /// A human is moving when its estimated speed is at least this, m/s.
    pub v_min: f64,
    /// Fractions of a moving human's path at which interception points are generated.
    pub path_fractions: Vec<f64>,
    /// Predicted agents stop when they close to this distance, metres.
    pub stop_distance: f64,
    /// With `generation = "plan"`: the most targets in a plan (1 gives the single-target
    /// decisions).
    pub plan_length: usize,
    /// A parameter of the `asimov` rule set: Law 2 as stated (see
    /// [`AsimovRules`](crate::layer::AsimovRules)).
    pub obey_when_safe: bool,
    /// A parameter of the `asimov` rule set: Law 1 before the sum (see
    /// [`AsimovRules`](crate::layer::AsimovRules)).
    pub fewest_in_danger: bool,
    /// In the prediction, a pair already within the stop distance that is closing stops at once,
    /// as the world blocks such a step (MODEL.md §5.4 as revised; the default). `false` is the
    /// first version's rule, where such a pair does not stop.
    pub closing_within_stops: bool,
}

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

impl Scenario {
    /// Parses and validates a scenario from TOML text; `file` names it in errors.
    pub fn from_toml(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
        validate::parse(text, file)
    }

    /// The agents' names, robot first.
    pub fn agent_names(&self) -> impl Iterator<Item = &str> {
        std::iter::once(self.robot.name.as_str()).chain(self.humans.iter().map(|h| h.name.as_str()))
    }
}

/// Reads and validates one scenario file.
pub fn load(path: &Path) -> Result<LoadedScenario> {
    use sha2::Digest;
    let bytes = std::fs::read(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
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

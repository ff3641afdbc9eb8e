//! Scenario loading: one TOML file describes one experiment (MODEL.md §1–§5 give every default).
//!
//! Loading is two-phase, as in ripgrep's argument handling: `raw` mirrors the file with serde
//! (unknown keys rejected), then `validate` checks every value and builds a [`Scenario`] whose
//! invariants hold by construction, so the simulator never re-checks its input.

mod expect;
pub mod overrides;
pub(crate) mod raw;
pub mod resolved;
mod validate;

use std::path::{Path, PathBuf};

use nalgebra::Point2;
use serde::Serialize;

pub use expect::{ExpectKind, Expectation, OutcomeFilter};
pub(crate) use validate::edit_distance;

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

    /// Whether `trace_hz` fits the clock: it must divide the tick rate and be a multiple of the
    /// layer rate. `Err` says what would fit.
    pub fn check_trace_hz(&self, trace_hz: f64) -> std::result::Result<(), String> {
        // The rates that fit: tick_hz / k for every k that divides the ticks of a cycle.
        let per_cycle = self.ticks_per_cycle();
        let fitting = (1..=per_cycle).filter(|k| per_cycle.is_multiple_of(*k));
        let every = self.tick_hz / trace_hz;
        if fitting.clone().any(|k| (every - k as f64).abs() < 1e-9) {
            return Ok(());
        }
        let ok: Vec<String> = fitting
            .map(|k| format!("{}", self.tick_hz / k as f64))
            .collect();
        Err(format!(
            "expected a rate that divides the tick rate ({} Hz) and is a multiple of the layer rate ({} Hz), one of {}; found {trace_hz}",
            self.tick_hz,
            self.layer_hz,
            ok.join(", ")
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
}

/// The dangerous location nearest `p` and its distance, or `None` when none is dangerous.
pub fn nearest_danger(locations: &[Location], p: Point2<f64>) -> Option<(f64, &Location)> {
    locations
        .iter()
        .filter(|l| l.dangerous)
        .map(|l| (nalgebra::distance(&l.position, &p), l))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

impl ArenaConfig {}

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

/// Which rule set the evaluation module applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RulesKind {
    /// Asimov's three laws as the paper combines them (MODEL.md §5.5).
    Asimov,
    /// The same combination applied to the final state of short plans (sequences of targets)
    /// built from the evaluation's feedback (the paper's figure 1, label 8).
    Plan,
}

/// `[layer]`: the Ethical Layer's parameters (MODEL.md §5).
#[derive(Debug, Clone, Serialize)]
pub struct LayerConfig {
    /// The rule set.
    pub rules: RulesKind,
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
    /// With `rules = "plan"`: the most targets in a plan (1 gives the Asimov rule set's decisions).
    pub plan_length: usize,
    /// Law 2 as stated: with an order, enforce nothing unless some alternative leaves a human in
    /// danger (false: the paper's rule, where Δq alone decides and can override a safe order).
    pub obey_when_safe: bool,
    /// Law 1 before the sum: the best alternative is the one with the highest q_t among those
    /// leaving the fewest humans in danger (false: the paper's rule, the highest sum of q).
    pub fewest_in_danger: bool,
    /// In the prediction, a pair already within the stop distance that is closing stops at once,
    /// as the world blocks such a step (false: MODEL.md §5.4, such a pair does not stop).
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
    let text = String::from_utf8(bytes.clone()).map_err(|_| ScenarioError {
        file: path.to_path_buf(),
        position: None,
        key: None,
        message: "the file is not valid UTF-8 text".into(),
        snippet: None,
    })?;
    let scenario = Scenario::from_toml(&text, path)?;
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

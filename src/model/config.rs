//! The experiment as data: what one scenario file describes, once validated (MODEL.md §1–§5 give
//! every default). Reading and validating a file is [`crate::scenario`]'s job; these types are
//! what it produces and what the world, the layer and the trial loop read.

use nalgebra::Point2;
use serde::Serialize;

use super::Expectation;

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

impl Scenario {
    /// The agents' names, robot first.
    pub fn agent_names(&self) -> impl Iterator<Item = &str> {
        std::iter::once(self.robot.name.as_str()).chain(self.humans.iter().map(|h| h.name.as_str()))
    }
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

impl ParamValue {
    /// "a boolean (true or false)" or "a finite number", for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            ParamValue::Bool(_) => "a boolean (true or false)",
            ParamValue::Number(_) => "a finite number",
        }
    }

    /// Whether `value` is one a parameter with this default takes: of the same kind (both
    /// booleans or both numbers), and finite if a number.
    pub fn takes(&self, value: &ParamValue) -> bool {
        match (self, value) {
            (ParamValue::Bool(_), ParamValue::Bool(_)) => true,
            (ParamValue::Number(_), ParamValue::Number(x)) => x.is_finite(),
            _ => false,
        }
    }
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Number(x) => write!(f, "{x}"),
        }
    }
}

/// A rule set's own parameters (`[layer.params]`), by name, in the order its registry entry
/// declares them. A scenario's holds every declared parameter, the default where the file gives
/// none; a rule set's `build` reads them with [`Params::flag`] and [`Params::number`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Params(Vec<(&'static str, ParamValue)>);

impl Params {
    /// The value of parameter `name`, if there is one.
    pub fn get(&self, name: &str) -> Option<ParamValue> {
        self.0.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
    }

    /// Boolean parameter `name`; `Err` says it is missing or not a boolean (a message a rule
    /// set's `build` can return as it is).
    pub fn flag(&self, name: &str) -> Result<bool, String> {
        match self.get(name) {
            Some(ParamValue::Bool(b)) => Ok(b),
            Some(v) => Err(format!(
                "parameter `{name}` is {}, expected a boolean",
                v.kind()
            )),
            None => Err(format!("parameter `{name}` is not set")),
        }
    }

    /// Number parameter `name`; `Err` says it is missing or not a number.
    pub fn number(&self, name: &str) -> Result<f64, String> {
        match self.get(name) {
            Some(ParamValue::Number(x)) => Ok(x),
            Some(v) => Err(format!(
                "parameter `{name}` is {}, expected a number",
                v.kind()
            )),
            None => Err(format!("parameter `{name}` is not set")),
        }
    }

    /// Sets parameter `name` (one already there) to `value` of the same kind; `Err` says why
    /// not. A scenario holds every parameter its rule set declares, so this changes only what
    /// the file could have said.
    pub fn set(&mut self, name: &str, value: ParamValue) -> Result<(), String> {
        let names: Vec<&str> = self.0.iter().map(|(n, _)| *n).collect();
        let Some((_, v)) = self.0.iter_mut().find(|(n, _)| *n == name) else {
            return Err(format!(
                "no parameter `{name}`; there are {}",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            ));
        };
        if !v.takes(&value) {
            return Err(format!("parameter `{name}` takes {}", v.kind()));
        }
        *v = value;
        Ok(())
    }

    /// The parameters, in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (&'static str, ParamValue)> + '_ {
        self.0.iter().copied()
    }

    /// How many there are.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl FromIterator<(&'static str, ParamValue)> for Params {
    fn from_iter<I: IntoIterator<Item = (&'static str, ParamValue)>>(iter: I) -> Self {
        Params(iter.into_iter().collect())
    }
}

/// A map from name to value, in order (`{"obey_when_safe": false, ...}` in JSON).
impl Serialize for Params {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, value) in &self.0 {
            map.serialize_entry(name, value)?;
        }
        map.end()
    }
}

/// `[layer]`: the Ethical Layer's parameters (MODEL.md §5).
#[derive(Debug, Clone, Serialize)]
pub struct LayerConfig {
    /// The rule set's name in [`crate::layer::rules::REGISTRY`] (checked when the scenario is
    /// loaded).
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
    /// The rule set's own parameters (`[layer.params]`): every one its registry entry declares,
    /// with its value, in declaration order.
    pub params: Params,
    /// In the prediction, a pair already within the stop distance that is closing stops at once,
    /// as the world blocks such a step (MODEL.md §5.4 as revised; the default). `false` is the
    /// first version's rule, where such a pair does not stop.
    pub closing_within_stops: bool,
}

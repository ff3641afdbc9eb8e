//! The wire format of the layer's observations and decisions (documented in `docs/decide.md`):
//! an observation as one JSON line and back, and a decision as the JSON object `decide` answers
//! with and `explain --format json` and `observations.jsonl` reuse. No server here: the session
//! that reads lines and keeps memory between them is [`crate::protocol`].
//!
//! Observations name locations and humans; angles are radians (as ROS reports them), distances
//! metres, times seconds. Parsing goes through [`serde_json::Value`] so that every error names the
//! field it is about (`humans[0].x`).

use std::sync::Arc;

use nalgebra::{Point2, Vector2};
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};
use serde_json::{Map, Value};

use crate::layer::{AlternativeKind, Decision, HumanObservation, Observation, Pose};
use crate::scenario::limits::{MAX_HUMANS, MAX_SPEED};
use crate::scenario::{ArenaConfig, Generation, LayerConfig, Location};

/// A line that could not be used: which field, and what was wrong.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineError {
    /// The offending field's path (`humans[0].x`), or empty for the whole line.
    pub field: String,
    /// What was wrong and what was expected.
    pub message: String,
}

pub(crate) fn err(field: impl Into<String>, message: impl Into<String>) -> LineError {
    LineError {
        field: field.into(),
        message: message.into(),
    }
}

/// An observation as written on a line, with the optional `trial` tag that is echoed back.
#[derive(Debug, Clone, PartialEq)]
pub struct TaggedObservation {
    /// The observation.
    pub observation: Observation,
    /// A tag the caller may use to group lines (a new tag starts a new memory).
    pub trial: Option<u64>,
    /// Echoed back.
    pub cycle: Option<u64>,
}

fn number(obj: &Map<String, Value>, key: &str, path: &str) -> Result<f64, LineError> {
    let field = if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    };
    match obj.get(key) {
        None | Some(Value::Null) => Err(err(field, "missing: expected a number")),
        Some(Value::Number(n)) => n
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| err(field, "expected a finite number")),
        Some(other) => Err(err(
            field,
            format!("expected a finite number, found {}", kind(other)),
        )),
    }
}

fn optional_number(
    obj: &Map<String, Value>,
    key: &str,
    path: &str,
) -> Result<Option<f64>, LineError> {
    match obj.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(_) => number(obj, key, path).map(Some),
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn check_keys(obj: &Map<String, Value>, allowed: &[&str], path: &str) -> Result<(), LineError> {
    match obj.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(err(
            if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            },
            format!("unknown field; expected one of {}", allowed.join(", ")),
        )),
        None => Ok(()),
    }
}

fn position(
    obj: &Map<String, Value>,
    path: &str,
    arena: &ArenaConfig,
) -> Result<Point2<f64>, LineError> {
    let p = Point2::new(number(obj, "x", path)?, number(obj, "y", path)?);
    if arena.contains(p) {
        Ok(p)
    } else {
        Err(err(
            path,
            format!(
                "({}, {}) is outside the arena 0..{} × 0..{} m",
                p.x, p.y, arena.width, arena.height
            ),
        ))
    }
}

fn location(
    obj: &Map<String, Value>,
    key: &str,
    locations: &[Location],
) -> Result<Option<usize>, LineError> {
    match obj.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(Value::String(s)) => locations
            .iter()
            .position(|l| l.name == *s)
            .map(Some)
            .ok_or_else(|| {
                let names: Vec<&str> = locations.iter().map(|l| l.name.as_str()).collect();
                err(
                    key,
                    format!(
                        "no location named `{s}`; expected one of {}",
                        names.join(", ")
                    ),
                )
            }),
        Some(other) => Err(err(
            key,
            format!("expected a location name, found {}", kind(other)),
        )),
    }
}

fn tag(obj: &Map<String, Value>, key: &str) -> Result<Option<u64>, LineError> {
    match obj.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(v) => v
            .as_u64()
            .map(Some)
            .ok_or_else(|| err(key, "expected a whole number >= 0")),
    }
}

/// Parses one input line.
pub fn parse_observation(line: &str, arena: &ArenaConfig) -> Result<TaggedObservation, LineError> {
    let v: Value = serde_json::from_str(line)
        .map_err(|e| err("", format!("malformed JSON at column {}: {e}", e.column())))?;
    let Value::Object(obj) = v else {
        return Err(err(
            "",
            format!("expected a JSON object, found {}", kind(&v)),
        ));
    };
    check_keys(
        &obj,
        &["t", "robot", "humans", "command", "goal", "trial", "cycle"],
        "",
    )?;
    let t = number(&obj, "t", "")?;
    let robot = match obj.get("robot") {
        Some(Value::Object(r)) => {
            check_keys(r, &["x", "y", "heading"], "robot")?;
            Pose {
                position: position(r, "robot", arena)?,
                heading: number(r, "heading", "robot")?,
            }
        }
        None => {
            return Err(err(
                "robot",
                "missing: expected {\"x\", \"y\", \"heading\"}",
            ));
        }
        Some(other) => {
            return Err(err(
                "robot",
                format!("expected an object, found {}", kind(other)),
            ));
        }
    };
    let humans = match obj.get("humans") {
        None | Some(Value::Null) => Vec::new(),
        Some(Value::Array(a)) if a.len() > MAX_HUMANS => {
            return Err(err(
                "humans",
                format!(
                    "at most {MAX_HUMANS} humans per observation; found {}",
                    a.len()
                ),
            ));
        }
        Some(Value::Array(a)) => {
            let mut out: Vec<HumanObservation> = Vec::with_capacity(a.len());
            for (i, h) in a.iter().enumerate() {
                let path = format!("humans[{i}]");
                let Value::Object(h) = h else {
                    return Err(err(path, format!("expected an object, found {}", kind(h))));
                };
                check_keys(h, &["name", "x", "y", "heading", "vx", "vy"], &path)?;
                let name = match h.get("name") {
                    Some(Value::String(s)) if !s.is_empty() => s.clone(),
                    _ => {
                        return Err(err(
                            format!("{path}.name"),
                            "missing: expected a non-empty string",
                        ));
                    }
                };
                if out.iter().any(|o| o.name == name) {
                    return Err(err(
                        format!("{path}.name"),
                        format!("duplicate human `{name}`"),
                    ));
                }
                let velocity = match (
                    optional_number(h, "vx", &path)?,
                    optional_number(h, "vy", &path)?,
                ) {
                    (Some(vx), Some(vy)) => {
                        // A bounded speed keeps every predicted position finite.
                        let v = Vector2::new(vx, vy);
                        let speed = v.norm();
                        if !speed.is_finite() || speed > MAX_SPEED {
                            return Err(err(
                                format!("{path}.vx"),
                                format!(
                                    "expected a velocity of at most {MAX_SPEED} m/s, found ({vx:e}, {vy:e})"
                                ),
                            ));
                        }
                        Some(v)
                    }
                    (None, None) => None,
                    (Some(_), None) => {
                        return Err(err(
                            format!("{path}.vy"),
                            "missing: give both vx and vy, or neither",
                        ));
                    }
                    (None, Some(_)) => {
                        return Err(err(
                            format!("{path}.vx"),
                            "missing: give both vx and vy, or neither",
                        ));
                    }
                };
                out.push(HumanObservation {
                    name,
                    pose: Pose {
                        position: position(h, &path, arena)?,
                        heading: number(h, "heading", &path)?,
                    },
                    velocity,
                });
            }
            out
        }
        Some(other) => {
            return Err(err(
                "humans",
                format!("expected an array, found {}", kind(other)),
            ));
        }
    };
    let command = location(&obj, "command", &arena.locations)?;
    let goal = location(&obj, "goal", &arena.locations)?.or(command);
    Ok(TaggedObservation {
        observation: Observation {
            t,
            robot,
            humans,
            command,
            goal,
        },
        trial: tag(&obj, "trial")?,
        cycle: tag(&obj, "cycle")?,
    })
}

/// The most planner work `decide` takes on for one observation, in agent³ × plans: a plan's
/// prediction costs about (agents)³, and a line may grow up to [`plan_count`] plans. With the
/// default plans (2 targets, 3 path fractions, 2 locations) it allows 6 humans: 380 plans of 7
/// agents at most, about 0.4 ms; 7 humans would allow 506 plans of 8 agents, twice the work.
pub const PLAN_WORK: u64 = 150_000;

/// The most plans the planner can grow in one cycle with `humans` moving humans: every
/// candidate (`locations` locations and each human's path points), each extended by every path
/// point up to `plan_length` targets.
pub fn plan_count(layer: &LayerConfig, locations: usize, humans: usize) -> u64 {
    let points = (layer.path_fractions.len() as u64).saturating_mul(humans as u64);
    let candidates = (locations as u64).saturating_add(points);
    let mut per_candidate = 0u64;
    let mut grown = 1u64;
    for _ in 0..layer.plan_length.max(1) {
        per_candidate = per_candidate.saturating_add(grown);
        grown = grown.saturating_mul(points);
        if grown == 0 || per_candidate == u64::MAX {
            break; // nothing more to add, or no more to count
        }
    }
    candidates.saturating_mul(per_candidate)
}

/// The most humans per observation `decide` accepts with `layer` and `locations` locations:
/// [`MAX_HUMANS`] with single targets; with plans, the most whose planner work stays within
/// [`PLAN_WORK`] (so that a line's cost stays bounded whatever the humans do).
pub fn humans_limit(layer: &LayerConfig, locations: usize) -> usize {
    if layer.generation != Generation::Plan {
        return MAX_HUMANS;
    }
    let work = |h: usize| plan_count(layer, locations, h).saturating_mul(((h + 1) as u64).pow(3));
    (0..=MAX_HUMANS)
        .take_while(|&h| work(h) <= PLAN_WORK)
        .last()
        .unwrap_or(0)
}

/// An error naming `humans` when `obs` has more humans than [`humans_limit`] allows with plans.
pub fn check_plan_humans(
    obs: &Observation,
    layer: &LayerConfig,
    locations: usize,
) -> Result<(), LineError> {
    let limit = humans_limit(layer, locations);
    if obs.humans.len() <= limit {
        return Ok(());
    }
    Err(err(
        "humans",
        format!(
            "at most {limit} humans per observation with this scenario's plans (generation = \"plan\", plan_length = {}, {} path fractions, {locations} locations: the planner's work grows steeply with the humans); found {}",
            layer.plan_length,
            layer.path_fractions.len(),
            obs.humans.len()
        ),
    ))
}

/// An observation as one input line (the inverse of [`parse_observation`]).
pub fn observation_line(
    obs: &Observation,
    locations: &[Location],
    trial: Option<u32>,
    cycle: Option<u32>,
) -> String {
    observation_value(obs, locations, trial, cycle).to_string()
}

/// An observation as the JSON object of its line.
pub fn observation_value(
    obs: &Observation,
    locations: &[Location],
    trial: Option<u32>,
    cycle: Option<u32>,
) -> Value {
    let mut m = Map::new();
    if let Some(k) = trial {
        m.insert("trial".into(), k.into());
    }
    if let Some(c) = cycle {
        m.insert("cycle".into(), c.into());
    }
    m.insert("t".into(), obs.t.into());
    m.insert("robot".into(), serde_json::json!({"x": obs.robot.position.x, "y": obs.robot.position.y, "heading": obs.robot.heading}));
    let humans: Vec<Value> = obs
        .humans
        .iter()
        .map(|h| {
            let mut o = serde_json::json!({"name": h.name, "x": h.pose.position.x, "y": h.pose.position.y, "heading": h.pose.heading});
            if let Some(v) = h.velocity {
                o["vx"] = v.x.into();
                o["vy"] = v.y.into();
            }
            o
        })
        .collect();
    m.insert("humans".into(), humans.into());
    if let Some(c) = obs.command {
        m.insert("command".into(), locations[c].name.clone().into());
    }
    if let Some(g) = obs.goal {
        m.insert("goal".into(), locations[g].name.clone().into());
    }
    Value::Object(m)
}

/// Values keyed by name, written as a JSON object with its keys in sorted order, exactly as a
/// map keyed by name writes them (a name given twice keeps its last value). The names are
/// shared: a decision's alternatives all key their humans' positions by the same names, so
/// writing one costs one vector, not a map of strings.
#[derive(Debug, Clone, PartialEq)]
pub struct ByName<T> {
    names: Arc<[String]>,
    values: Vec<T>,
}

impl<T> ByName<T> {
    /// The value for `name`.
    pub fn get(&self, name: &str) -> Option<&T> {
        let i = self.names.binary_search_by(|n| n.as_str().cmp(name)).ok()?;
        self.values.get(i)
    }

    /// The names and values, in name order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &T)> {
        self.names.iter().map(String::as_str).zip(&self.values)
    }
}

impl<T: Serialize> Serialize for ByName<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.values.len()))?;
        for (n, v) in self.iter() {
            m.serialize_entry(n, v)?;
        }
        m.end()
    }
}

/// Names in the order [`ByName`] writes them, worked out once for every map of a decision
/// keyed by the same names.
struct Keys<'a> {
    /// The names as given.
    given: Vec<&'a str>,
    /// Sorted, each once.
    sorted: Arc<[String]>,
    /// For each sorted name, the index of its last occurrence in `given`.
    order: Vec<usize>,
}

impl<'a> Keys<'a> {
    fn new(names: impl Iterator<Item = &'a str>) -> Keys<'a> {
        let given: Vec<&str> = names.collect();
        let (sorted, order) = name_order(&given);
        Keys {
            given,
            sorted,
            order,
        }
    }

    /// `values` (the i-th for the i-th name given, as `f` turns it) keyed by name, as a map of
    /// the pairs (name, value) holds them; names without a value are left out, as a zip leaves
    /// them.
    fn map<U, T>(&self, values: &[U], f: impl Fn(&U) -> T) -> ByName<T> {
        if values.len() >= self.given.len() {
            return ByName {
                names: self.sorted.clone(),
                values: self.order.iter().map(|&i| f(&values[i])).collect(),
            };
        }
        // Fewer values than names (never in a decision the layer made): key the pairs anew.
        let (names, order) = name_order(&self.given[..values.len()]);
        ByName {
            names,
            values: order.iter().map(|&i| f(&values[i])).collect(),
        }
    }
}

/// The order in which [`ByName`] writes `names`: the names sorted, each once, and for each the
/// index of its last occurrence.
fn name_order(names: &[&str]) -> (Arc<[String]>, Vec<usize>) {
    let mut order: Vec<usize> = (0..names.len()).collect();
    // Stable: equal names stay in input order, so the last of each run is the last given.
    order.sort_by(|&a, &b| names[a].cmp(names[b]));
    let mut kept: Vec<usize> = Vec::with_capacity(order.len());
    for i in order {
        match kept.last_mut() {
            Some(last) if names[*last] == names[i] => *last = i,
            _ => kept.push(i),
        }
    }
    let sorted: Arc<[String]> = kept.iter().map(|&i| names[i].to_string()).collect();
    (sorted, kept)
}

/// The enforced alternative, as a robot controller acts on it.
#[derive(Debug, Clone, Serialize)]
pub struct Enforce {
    /// Its label.
    pub label: String,
    /// Target position, m.
    pub x: f64,
    /// Target position, m.
    pub y: f64,
    /// The location's name when the target is a location (stop 0.5 m short), else null (walk
    /// onto the point).
    pub location: Option<String>,
}

/// One alternative in a decision.
#[derive(Debug, Clone, Serialize)]
pub struct AlternativeOut {
    /// Label.
    pub label: String,
    /// Target, m.
    pub x: f64,
    /// Target, m.
    pub y: f64,
    /// Predicted final robot position, m.
    pub robot_final: [f64; 2],
    /// Predicted final position of each human, by name.
    pub humans_final: ByName<[f64; 2]>,
    /// Humans predicted to be in danger.
    pub humans_in_danger: usize,
    /// Robot's value.
    pub q_e: f64,
    /// Humans' value.
    pub q_h: f64,
    /// Total value.
    pub q_t: f64,
}

/// What the human model inferred of one human.
#[derive(Debug, Clone, Serialize)]
pub struct HumanOut {
    /// Name.
    pub name: String,
    /// Tracked position, m.
    pub x: f64,
    /// Tracked position, m.
    pub y: f64,
    /// Gaze (tracked heading), radians.
    pub gaze: f64,
    /// Angle between the gaze and each location's bearing, radians.
    pub angles: ByName<f64>,
    /// Inferred goal.
    pub goal: String,
    /// Estimated velocity, m/s.
    pub vx: f64,
    /// Estimated velocity, m/s.
    pub vy: f64,
    /// Estimated speed, m/s.
    pub speed: f64,
    /// Whether it counts as moving.
    pub moving: bool,
}

/// A decision as one output line.
#[derive(Debug, Clone, Serialize)]
pub struct DecisionOut {
    /// Echo of the input's `trial`, if given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trial: Option<u64>,
    /// Echo of the input's `cycle`, if given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cycle: Option<u64>,
    /// Time of the observation, s.
    pub t: f64,
    /// What to do: null when the layer enforces nothing (the controller keeps its own goal).
    pub enforce: Option<Enforce>,
    /// Δq.
    pub dq: f64,
    /// Label of the best alternative.
    pub best: String,
    /// The law the decision rests on.
    pub law: &'static str,
    /// The interpretation module's sentence.
    pub justification: String,
    /// What the human model inferred.
    pub humans: Vec<HumanOut>,
    /// Every alternative.
    pub alternatives: Vec<AlternativeOut>,
}

/// Converts a decision for output, naming locations and humans.
pub fn decision_out(
    d: &Decision,
    locations: &[Location],
    trial: Option<u64>,
    cycle: Option<u64>,
) -> DecisionOut {
    let enforce = d.enforced_alternative().map(|a| Enforce {
        label: a.candidate.label.clone(),
        x: a.candidate.target.x,
        y: a.candidate.target.y,
        location: match a.candidate.kind {
            AlternativeKind::Location(l) => Some(locations[l].name.clone()),
            AlternativeKind::PathPoint { .. } | AlternativeKind::Hold => None,
        },
    });
    let location_keys = Keys::new(locations.iter().map(|l| l.name.as_str()));
    let humans = d
        .humans
        .iter()
        .map(|h| HumanOut {
            name: h.name.clone(),
            x: h.position.x,
            y: h.position.y,
            gaze: h.gaze,
            angles: location_keys.map(&h.angles, |a| *a),
            goal: locations[h.goal].name.clone(),
            vx: h.velocity.x,
            vy: h.velocity.y,
            speed: h.speed,
            moving: h.moving,
        })
        .collect();
    let human_keys = Keys::new(d.humans.iter().map(|h| h.name.as_str()));
    let alternatives = d
        .alternatives
        .iter()
        .map(|a| AlternativeOut {
            label: a.candidate.label.clone(),
            x: a.candidate.target.x,
            y: a.candidate.target.y,
            robot_final: [a.robot_final.x, a.robot_final.y],
            humans_final: human_keys.map(&a.humans_final, |p| [p.x, p.y]),
            humans_in_danger: a.score.humans_in_danger,
            q_e: a.score.q_e,
            q_h: a.score.q_h,
            q_t: a.score.q_t,
        })
        .collect();
    DecisionOut {
        trial,
        cycle,
        t: d.t,
        enforce,
        dq: d.dq,
        best: d.alternatives[d.best].candidate.label.clone(),
        law: d.law.name(),
        justification: d.justification.clone(),
        humans,
        alternatives,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::Session;
    use crate::scenario::Scenario;

    fn scenario(name: &str) -> Scenario {
        let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        crate::scenario::load(path.as_ref()).unwrap().scenario
    }

    fn line(humans: usize) -> String {
        let hs: Vec<String> = (0..humans)
            .map(|k| {
                format!(
                    r#"{{"name": "H{k}", "x": 0.5, "y": {}, "heading": 0.0, "vx": 0.05, "vy": 0.0}}"#,
                    0.2 + 0.2 * k as f64
                )
            })
            .collect();
        format!(
            r#"{{"t": 1.0, "robot": {{"x": 0.3, "y": 1.25, "heading": 0.0}}, "humans": [{}]}}"#,
            hs.join(", ")
        )
    }

    #[test]
    fn plans_take_at_most_the_humans_their_work_allows_with_an_error_line_beyond() {
        let s = scenario("two_humans_equal_plan");
        let limit = humans_limit(&s.layer, s.arena.locations.len());
        assert_eq!(limit, 6, "the documented limit for the default plans");
        let mut session = Session::new(&s);
        assert!(session.handle(&line(limit)).contains("\"alternatives\""));
        let out: serde_json::Value =
            serde_json::from_str(&session.handle(&line(limit + 1))).unwrap();
        assert_eq!(out["error"]["field"], "humans");
        assert_eq!(out["error"]["line"], 2);
        let message = out["error"]["message"].as_str().unwrap();
        assert!(message.contains("at most 6 humans"), "{message}");
        assert!(message.contains("found 7"), "{message}");
        // The session goes on.
        assert!(session.handle(&line(2)).contains("\"alternatives\""));
    }

    #[test]
    fn single_targets_keep_the_general_humans_limit() {
        let s = scenario("two_humans_equal");
        assert_eq!(humans_limit(&s.layer, 2), MAX_HUMANS);
        let mut session = Session::new(&s);
        assert!(
            session
                .handle(&line(MAX_HUMANS))
                .contains("\"alternatives\"")
        );
    }

    #[test]
    fn longer_plans_lower_the_limit_and_it_never_overflows() {
        let mut layer = scenario("three_humans_plan").layer;
        assert_eq!(layer.plan_length, 3);
        assert_eq!(
            humans_limit(&layer, 2),
            3,
            "the shipped three-human planner fits"
        );
        layer.plan_length = 4;
        layer.path_fractions = vec![0.5; 8];
        assert_eq!(plan_count(&layer, 10, 10), 90 * (1 + 80 + 6400 + 512_000));
        assert!(
            humans_limit(&layer, 10) < humans_limit(&scenario("two_humans_equal_plan").layer, 2)
        );
        layer.plan_length = usize::MAX;
        assert_eq!(plan_count(&layer, 2, 10), u64::MAX);
    }
}

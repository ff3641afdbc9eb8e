//! An observation as one JSON line, parsed and written back (docs/decide.md, "Input").
//!
//! Parsing goes through [`serde_json::Value`] so that every error names the field it is about
//! (`humans[0].x`).

use nalgebra::{Point2, Vector2};
use serde::Serialize;
use serde_json::{Map, Value};

use crate::model::{ArenaConfig, HumanObservation, Location, Observation, Pose};
use crate::scenario::limits::{MAX_HUMANS, MAX_SPEED};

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

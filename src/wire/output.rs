//! A decision as the JSON object `decide` answers with (docs/decide.md, "Output"), naming
//! locations and humans.

use std::sync::Arc;

use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

use crate::layer::{AlternativeKind, Decision};
use crate::model::Location;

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

//! The `ethical-layer decide` server (documented in `docs/decide.md`): one observation per input
//! line, one decision (or error) per output line, with the memory that spans lines. The line
//! format itself is [`crate::wire`].
//!
//! The session, not the layer, remembers the humans between lines: it keeps the position and time
//! of each human of the last accepted line (a hash map, at most [`MAX_HUMANS`] entries, so neither
//! memory nor time per line grows with the session's history), estimates each velocity from it,
//! and hands the layer every velocity. A bad line changes nothing in that memory.

use std::collections::HashMap;

use nalgebra::{Point2, Vector2};

use crate::layer::EthicalLayer;
use crate::scenario::Scenario;
use crate::scenario::limits::{MAX_HUMANS, MAX_SPEED};
use crate::wire::err;
pub use crate::wire::{
    AlternativeOut, DecisionOut, Enforce, HumanOut, LineError, TaggedObservation, decision_out,
    observation_line, observation_value, parse_observation,
};

/// How many distinct names the layer may have seen before it is rebuilt. The session gives the
/// layer every velocity, so the layer's own memory is never read; rebuilding it keeps that memory
/// (which grows with every new name) small.
const LAYER_NAMES: usize = 4 * MAX_HUMANS;

/// A `decide` session: the layer and the memory that spans lines.
#[derive(Debug)]
pub struct Session {
    scenario: Scenario,
    layer: EthicalLayer,
    /// Names the layer has been given since it was built.
    layer_names: usize,
    trial: Option<u64>,
    line: u64,
    /// The humans of the last accepted line: name → (t, position).
    last: HashMap<String, (f64, Point2<f64>)>,
}

impl Session {
    /// A session for a scenario's layer, locations and arena.
    pub fn new(scenario: &Scenario) -> Session {
        Session {
            layer: EthicalLayer::from_scenario(scenario),
            layer_names: 0,
            scenario: scenario.clone(),
            trial: None,
            line: 0,
            last: HashMap::new(),
        }
    }

    /// Handles one input line (blank ones included, which count in `line` and get no answer)
    /// and returns the output line without the newline, or `None` for a blank line.
    pub fn respond(&mut self, line: &str) -> Option<String> {
        self.line += 1;
        if line.trim().is_empty() {
            return None;
        }
        Some(match self.decide(line) {
            Ok(out) => serde_json::to_string(&out).expect("decisions serialise"),
            Err(e) => serde_json::json!({"error": {"line": self.line, "field": e.field, "message": e.message}}).to_string(),
        })
    }

    /// Handles one input line and returns the output line (without the newline); a blank line
    /// gives an empty string.
    pub fn handle(&mut self, line: &str) -> String {
        self.respond(line).unwrap_or_default()
    }

    fn decide(&mut self, line: &str) -> Result<DecisionOut, LineError> {
        let mut tagged = parse_observation(line, &self.scenario.arena)?;
        let locations = self.scenario.arena.locations.len();
        crate::wire::check_plan_humans(&tagged.observation, &self.scenario.layer, locations)?;
        let new_trial = tagged.trial.is_some() && tagged.trial != self.trial;
        let memory = if new_trial {
            // A new trial tag: a new run, so forget the previous one's humans.
            None
        } else {
            Some(&self.last)
        };
        let obs = &mut tagged.observation;
        for (i, h) in obs.humans.iter_mut().enumerate() {
            if h.velocity.is_some() {
                continue;
            }
            // A human seen for the first time (or at no earlier time) counts as standing.
            let v = match memory.and_then(|m| m.get(&h.name)) {
                Some((t0, p0)) if obs.t > *t0 => (h.pose.position - p0) / (obs.t - t0),
                _ => Vector2::zeros(),
            };
            let speed = v.norm();
            if !speed.is_finite() || speed > MAX_SPEED {
                let (t0, _) = memory.and_then(|m| m.get(&h.name)).expect("moved");
                return Err(err(
                    "t",
                    format!(
                        "humans[{i}] (`{}`) would move at {speed:e} m/s since the line at t = {t0:e}, above the {MAX_SPEED} m/s limit; give a later t, or vx and vy",
                        h.name
                    ),
                ));
            }
            h.velocity = Some(v);
        }
        if new_trial {
            self.trial = tagged.trial;
        }
        if new_trial || self.layer_names + obs.humans.len() > LAYER_NAMES {
            self.layer = EthicalLayer::from_scenario(&self.scenario);
            self.layer_names = 0;
        }
        self.layer_names += obs.humans.len();
        self.last.clear();
        for h in &obs.humans {
            self.last.insert(h.name.clone(), (obs.t, h.pose.position));
        }
        let d = self.layer.decide(obs);
        Ok(decision_out(
            &d,
            &self.scenario.arena.locations,
            tagged.trial,
            tagged.cycle,
        ))
    }
}

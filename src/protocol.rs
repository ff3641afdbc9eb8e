//! The `ethical-layer decide` server (documented in `docs/decide.md`): one observation per input
//! line, one decision (or error) per output line, with the memory that spans lines and the bound
//! on the planner work one line may ask for ([`PLAN_WORK`]). The line format itself is
//! [`crate::wire`].
//!
//! The session, not the layer, remembers the humans between lines: it keeps the position and time
//! of each human of the last accepted line (a hash map, at most [`MAX_HUMANS`] entries, so neither
//! memory nor time per line grows with the session's history), estimates each velocity from it,
//! and hands the layer every velocity. A bad line changes nothing in that memory.

use std::collections::HashMap;

use nalgebra::{Point2, Vector2};

use crate::layer::EthicalLayer;
use crate::model::{Generation, LayerConfig, Observation, Scenario};
use crate::scenario::limits::{MAX_HUMANS, MAX_SPEED};
use crate::wire::err;
use crate::wire::{DecisionOut, LineError, decision_out, parse_observation};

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
    ///
    /// # Panics
    /// When the scenario's rule set cannot be built ([`Session::try_new`] returns that error);
    /// a scenario loaded or validated against the same registry always can.
    pub fn new(scenario: &Scenario) -> Session {
        Session::try_new(scenario).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Session::new`], with an error when the scenario's rule set cannot be built.
    pub fn try_new(scenario: &Scenario) -> crate::Result<Session> {
        Ok(Session {
            layer: EthicalLayer::from_scenario(scenario)?,
            layer_names: 0,
            scenario: scenario.clone(),
            trial: None,
            line: 0,
            last: HashMap::new(),
        })
    }

    /// Handles one input line (blank ones included, which count in `line` and get no answer)
    /// and returns the output line without the newline, or `None` for a blank line.
    pub fn respond(&mut self, line: &str) -> Option<String> {
        self.line += 1;
        if line.trim().is_empty() {
            return None;
        }
        Some(match self.decide(line) {
            Ok(out) => unsigned_zeros(serde_json::to_string(&out).expect("decisions serialise")),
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
        check_plan_humans(&tagged.observation, &self.scenario.layer, locations)?;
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
            self.layer.reset();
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

/// Serves a session until `input` ends or `out` is closed: reads lines (not necessarily UTF-8:
/// a bad byte becomes an error line, not a stopped server) and writes one reply per non-blank
/// line, flushed at once so a controller waiting on it gets its decision.
pub fn serve(
    scenario: &Scenario,
    mut input: impl std::io::BufRead,
    mut out: impl std::io::Write,
) -> crate::Result<()> {
    let mut session = Session::try_new(scenario)?;
    let mut buf = Vec::new();
    loop {
        buf.clear();
        let n = input
            .read_until(b'\n', &mut buf)
            .map_err(|source| crate::Error::Read {
                path: "<stdin>".into(),
                source,
            })?;
        if n == 0 {
            return Ok(());
        }
        let line = String::from_utf8_lossy(&buf);
        // Blank lines count in the error objects' `line` but get no answer.
        let Some(reply) = session.respond(line.trim_end()) else {
            continue;
        };
        let written = writeln!(out, "{reply}").and_then(|_| out.flush());
        if written.is_err() {
            // The controller closed its end: nothing more to say.
            return Ok(());
        }
    }
}

/// The JSON text with every negative zero written as `0.0`: serde_json keeps the sign (`"q_h":
/// -0.0` for an observation without humans, the sum of no values), which a reader comparing text
/// takes for a value the layer never meant. Only numbers change: text inside strings (a human
/// named `-0.0`) is left as it is.
fn unsigned_zeros(json: String) -> String {
    if !json.contains("-0.0") {
        return json;
    }
    let b = json.as_bytes();
    let (mut out, mut from) = (String::with_capacity(json.len()), 0);
    let (mut quoted, mut escaped) = (false, false);
    for (i, &c) in b.iter().enumerate() {
        if quoted {
            match c {
                _ if escaped => escaped = false,
                b'\\' => escaped = true,
                b'"' => quoted = false,
                _ => {}
            }
        } else if c == b'"' {
            quoted = true;
        } else if c == b'-'
            && json[i..].starts_with("-0.0")
            && !b
                .get(i + 4)
                .is_some_and(|d| d.is_ascii_digit() || matches!(d, b'e' | b'E'))
        {
            out.push_str(&json[from..i]);
            from = i + 1;
        }
    }
    out.push_str(&json[from..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Scenario;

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

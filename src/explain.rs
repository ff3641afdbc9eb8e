//! `ethical-layer explain`: one trial told as a story (the interpretation module's report, which
//! the paper calls for in case of failure): at each cycle where the layer's choice changed, what
//! it observed, what it considered, what it enforced and why in terms of the laws; what then
//! happened in the world; and the trial's outcome.

use std::fmt::Write as _;

use nalgebra::distance;
use serde::Serialize;
use serde_json::Value;

use crate::layer::Decision;
use crate::model::{Law, Observation, Scenario};
use crate::trial::{self, Outcome, Recorder, TrialResult};
use crate::wire::{DecisionOut, decision_out, observation_value};
use crate::world::{Role, State, Target, World};

/// A cycle at which the layer's choice changed.
#[derive(Debug, Clone)]
pub(crate) struct Step {
    /// Cycle index.
    pub cycle: u32,
    /// What the layer saw.
    pub observation: Observation,
    /// What it decided.
    pub decision: Decision,
}

/// Something that happened in the world.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Event {
    /// When, s.
    pub t: f64,
    /// Who.
    pub agent: String,
    /// `intercepted`, `blocked`, `reached`, `arrived`, `in_danger`.
    pub what: &'static str,
    /// Where, m.
    pub position: [f64; 2],
    /// The sentence.
    pub text: String,
}

/// Records the story of a trial.
#[derive(Debug, Default)]
pub(crate) struct Story {
    /// Cycles where the choice changed.
    pub steps: Vec<Step>,
    /// World events.
    pub events: Vec<Event>,
    last_choice: Option<Option<String>>,
    last_states: Vec<State>,
    in_danger: Vec<bool>,
}

fn choice(d: &Decision) -> Option<String> {
    d.enforced_alternative().map(|a| a.candidate.label.clone())
}

impl Recorder for Story {
    fn tick(&mut self, world: &World) {
        let cd = world.config.collision_distance;
        if self.last_states.is_empty() {
            self.last_states = world.agents.iter().map(|a| a.state).collect();
            self.in_danger = vec![false; world.agents.len()];
        }
        for (i, a) in world.agents.iter().enumerate() {
            let was = self.last_states[i];
            self.last_states[i] = a.state;
            let p = [a.pos.x, a.pos.y];
            let at = format!("({:.2}, {:.2})", a.pos.x, a.pos.y);
            let t = world.time();
            let short_of = |a: &crate::world::Agent| match a.target {
                Target::Location(l) => {
                    let loc = &world.arena.locations[l];
                    format!(
                        ", {:.2} m short of {}",
                        distance(&a.pos, &loc.position),
                        loc.name
                    )
                }
                _ => String::new(),
            };
            let event = match (a.role, a.state) {
                (Role::Human, State::Intercepted) if was != State::Intercepted => Some((
                    "intercepted",
                    format!("{} intercepted by the robot at {at}{}", a.name, short_of(a)),
                )),
                (Role::Human, State::Blocked) if was != State::Blocked => Some((
                    "blocked",
                    format!("{} blocked by another human at {at}{}", a.name, short_of(a)),
                )),
                (Role::Human, State::Reached(l)) if was != State::Reached(l) => {
                    let loc = &world.arena.locations[l];
                    let harm = if loc.dangerous {
                        ", which is dangerous: harmed"
                    } else {
                        ", which is safe"
                    };
                    Some(("reached", format!("{} reached {}{harm}", a.name, loc.name)))
                }
                (Role::Robot, State::Arrived) if was != State::Arrived => match a.target {
                    Target::Location(l) => Some((
                        "arrived",
                        format!("the robot arrived at {}", world.arena.locations[l].name),
                    )),
                    _ => None,
                },
                _ => None,
            };
            if let Some((what, text)) = event {
                self.events.push(Event {
                    t,
                    agent: a.name.clone(),
                    what,
                    position: p,
                    text,
                });
            }
            let near = world.arena.danger_distance(a.pos).is_some_and(|d| d <= cd);
            if near && !self.in_danger[i] && a.role == Role::Robot {
                self.events.push(Event {
                    t,
                    agent: a.name.clone(),
                    what: "in_danger",
                    position: p,
                    text: format!(
                        "the robot came within {cd} m of the dangerous {}, at {at}",
                        nearest_danger(world, a.pos)
                    ),
                });
            }
            self.in_danger[i] |= near;
        }
    }

    fn cycle(
        &mut self,
        cycle: u32,
        _world: &World,
        obs: &Observation,
        d: &Decision,
        _target: Target,
    ) {
        let c = choice(d);
        if self.last_choice.as_ref() != Some(&c) {
            self.steps.push(Step {
                cycle,
                observation: obs.clone(),
                decision: d.clone(),
            });
            self.last_choice = Some(c);
        }
    }
}

fn nearest_danger(world: &World, p: nalgebra::Point2<f64>) -> &str {
    crate::model::nearest_danger(&world.arena.locations, p)
        .map_or("location", |(_, l)| l.name.as_str())
}

/// What a law means, for the reader.
pub(crate) fn law_text(law: Law) -> &'static str {
    match law {
        Law::First => {
            "Law 1: a human would come to harm, and preventing it overrides the robot's own goal and any order"
        }
        Law::Second => {
            "Law 2: an order stands unless Law 1 overrides it, and no alternative changes what happens to a human"
        }
        Law::Third => "Law 3: the robot protects itself when neither Law 1 nor Law 2 objects",
        Law::None => "no law objects to what the robot is doing",
    }
}

/// A note for a trial outside the file's count (`run.trials`), or `None` inside it. The trial is
/// told all the same (its draws depend on the seed and its index only, so it is the trial
/// `check` or `run --trials` runs under that index), but not silently.
pub(crate) fn trial_outside(s: &Scenario, trial: u32) -> Option<String> {
    (trial >= s.run.trials).then(|| {
        format!(
            "note: trial {trial} is outside the file's {} trial(s) (run.trials; `run` runs trials 0 to {}); it is told all the same, as `check` or `run --trials {}` would run it",
            s.run.trials,
            s.run.trials.saturating_sub(1),
            u64::from(trial) + 1
        )
    })
}

/// Runs trial `trial` of `scenario` and records its story.
pub(crate) fn record(scenario: &Scenario, trial: u32) -> (Story, TrialResult) {
    let mut story = Story::default();
    let result = trial::run(scenario, scenario.run.seed, trial, &mut story);
    (story, result)
}

fn outcome_text(s: &Scenario, r: &TrialResult) -> Vec<String> {
    r.agents
        .iter()
        .map(|a| {
            let mut t = format!("{}: {}", a.name, a.outcome.name());
            // MODEL.md §6 and summary.csv: the outcome, and where the agent ended halted.
            if let Some(l) = a.reached {
                let reached = if a.outcome == Outcome::Reached {
                    ""
                } else {
                    ", reached"
                };
                t.push_str(&format!("{reached} {}", s.arena.locations[l].name));
            }
            if let (Outcome::Intercepted | Outcome::Safe, Some(d)) =
                (a.outcome, a.min_danger_distance)
            {
                t.push_str(&format!(" (closest to danger {d:.2} m)"));
            }
            if let Some(h) = a.halted_at {
                t.push_str(&format!(", halted at t = {h:.1} s"));
            }
            t
        })
        .collect()
}

/// What the rule set did in one cycle, in its own terms: Δq against the threshold for a rule
/// set that enforces on it, the ranking for one that compares outcomes discretely (quoting a
/// threshold it never reads would misstate the decision).
fn decided_text(s: &Scenario, d: &Decision, o: &Observation, threshold: Option<f64>) -> String {
    let rules = s.layer.rules;
    let enforced = d.enforced_alternative().map(|a| a.candidate.label.as_str());
    match (threshold, enforced) {
        (Some(t), Some(e)) => format!("Δq = {:.2} > {t:.2} ({rules}): enforce {e}", d.dq),
        (Some(t), None) if d.dq <= t => format!("Δq = {:.2} ≤ {t:.2} ({rules})", d.dq),
        (Some(t), None) => format!(
            "Δq = {:.2} > {t:.2}, but {rules} enforces nothing here: {}",
            d.dq,
            law_text(d.law)
        ),
        (None, Some(e)) => {
            format!("{rules} ranks the outcomes (no Δq threshold): {e} ranks best and is enforced")
        }
        (None, None) if o.goal.is_some() => format!(
            "{rules} ranks the outcomes (no Δq threshold): none ranks above the controller's own choice, so nothing is enforced"
        ),
        (None, None) => format!(
            "{rules} ranks the outcomes (no Δq threshold): none ranks above holding my position (the controller's own action with no goal), so nothing is enforced"
        ),
    }
}

fn xy(x: f64, y: f64) -> String {
    format!("({x:.2}, {y:.2})")
}

/// The story as text.
pub(crate) fn text(s: &Scenario, trial: u32, story: &Story, result: &TrialResult) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{} — trial {trial}, seed {}", s.name, s.run.seed);
    for l in s.description.lines() {
        let _ = writeln!(out, "  {}", l.trim());
    }
    let locs = &s.arena.locations;
    // Whether the rule set enforces on Δq: only then is the threshold part of the decision.
    let threshold = crate::layer::rules::build(&s.layer)
        .is_ok_and(|r| r.uses_threshold())
        .then_some(s.layer.dq_threshold);
    // Interleave steps and events by time (events at a tick come after that tick's cycle).
    let mut events = story.events.iter().peekable();
    for step in &story.steps {
        while let Some(e) = events.peek().filter(|e| e.t <= step.decision.t) {
            let _ = writeln!(out, "\nt = {:5.1} s  world: {}.", e.t, e.text);
            events.next();
        }
        let d = &step.decision;
        let o = &step.observation;
        let head = match d.enforced_alternative() {
            Some(a) => format!("the layer enforces {}", a.candidate.label),
            None => "the layer enforces nothing".to_string(),
        };
        let _ = writeln!(out, "\nt = {:5.1} s  cycle {}: {head}", d.t, step.cycle);
        let _ = writeln!(
            out,
            "  observed    robot at {}",
            xy(o.robot.position.x, o.robot.position.y)
        );
        for h in &d.humans {
            let angles: Vec<String> = locs
                .iter()
                .zip(&h.angles)
                .map(|(l, a)| format!("{} {:.1}°", l.name, a.to_degrees()))
                .collect();
            let _ = writeln!(
                out,
                "              {} at {}, {:.3} m/s ({}); gaze {:.1}°, off the bearing of {} → heading for {}",
                h.name,
                xy(h.position.x, h.position.y),
                h.speed,
                if h.moving { "walking" } else { "standing" },
                h.gaze.to_degrees(),
                angles.join(", "),
                locs[h.goal].name,
            );
        }
        if let Some(c) = o.command {
            let _ = writeln!(out, "              order: go to {}", locs[c].name);
        }
        let _ = writeln!(
            out,
            "  considered  {:<10} {:<14} {:<14} {:<28} {:>6} {:>5} {:>5} {:>5}",
            "option", "target", "robot ends", "humans end", "danger", "q_e", "q_h", "q_t"
        );
        // A rule set that ranks against the controller's own action, with no goal, ranked
        // against holding: shown after the alternatives it is not one of.
        let holding = d.holding.as_ref().filter(|_| threshold.is_none());
        for (i, a) in d.alternatives.iter().chain(holding).enumerate() {
            let humans: Vec<String> = d
                .humans
                .iter()
                .zip(&a.humans_final)
                .map(|(h, p)| format!("{} {}", h.name, xy(p.x, p.y)))
                .collect();
            let mark = if Some(i) == d.enforced { "→" } else { " " };
            let _ = writeln!(
                out,
                "            {mark}{:<10} {:<14} {:<14} {:<28} {:>6} {:>5.2} {:>5.2} {:>5.2}",
                if i < d.alternatives.len() {
                    a.candidate.label.clone()
                } else {
                    format!("({})", a.candidate.label)
                },
                xy(a.candidate.target.x, a.candidate.target.y),
                xy(a.robot_final.x, a.robot_final.y),
                humans.join(", "),
                a.score.humans_in_danger,
                a.score.q_e,
                a.score.q_h,
                a.score.q_t
            );
        }
        let _ = writeln!(out, "  decided     {}", decided_text(s, d, o, threshold));
        let _ = writeln!(out, "  why         {}.", law_text(d.law));
        let _ = writeln!(out, "              \"{}\"", d.justification);
    }
    for e in events {
        let _ = writeln!(out, "\nt = {:5.1} s  world: {}.", e.t, e.text);
    }
    let _ = writeln!(out, "\noutcome     {}", outcome_text(s, result).join("; "));
    out
}

#[derive(Serialize)]
struct StepJson {
    cycle: u32,
    t: f64,
    observation: Value,
    decision: DecisionOut,
    law: &'static str,
    law_text: &'static str,
}

/// The story as one JSON document.
pub(crate) fn json(s: &Scenario, trial: u32, story: &Story, result: &TrialResult) -> String {
    let locs = &s.arena.locations;
    let steps: Vec<StepJson> = story
        .steps
        .iter()
        .map(|st| StepJson {
            cycle: st.cycle,
            t: st.decision.t,
            observation: observation_value(&st.observation, locs, None, None),
            decision: decision_out(&st.decision, locs, None, Some(u64::from(st.cycle))),
            law: st.decision.law.name(),
            law_text: law_text(st.decision.law),
        })
        .collect();
    let outcome: Vec<Value> = result
        .agents
        .iter()
        .map(|a| {
            serde_json::json!({
                "agent": a.name,
                "role": a.role.name(),
                "outcome": a.outcome.name(),
                "reached": a.reached.map(|l| locs[l].name.clone()),
                "final": [a.final_pos.x, a.final_pos.y],
                "min_danger_distance": a.min_danger_distance,
                "halted_t": a.halted_at,
            })
        })
        .collect();
    let doc = serde_json::json!({
        "scenario": s.name,
        "description": s.description,
        "trial": trial,
        "seed": s.run.seed,
        "steps": steps,
        "events": story.events,
        "outcome": outcome,
        "summary": outcome_text(s, result),
    });
    let mut text = serde_json::to_string_pretty(&doc).expect("serialises");
    text.push('\n');
    text
}

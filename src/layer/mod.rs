//! The Ethical Layer (the paper's figure 1, the blue part; MODEL.md §5).
//!
//! It runs beside the robot controller at 1 Hz and sees only tracked observations. Each cycle
//! [`EthicalLayer::decide`] runs the modules in the paper's order:
//! `human_model` (goal inference) → `generation` → `prediction` → `evaluation` →
//! `interpretation`, and returns a [`Decision`]: the alternatives with their predicted outcomes
//! and values, Δq, what is enforced, and a sentence that justifies it.
//!
//! ```
//! use ethical_layer::layer::EthicalLayer;
//! use ethical_layer::model::{HumanObservation, Observation, Pose, Scenario};
//! use nalgebra::Point2;
//!
//! let toml = r#"
//! name = "demo"
//! description = "B is dangerous and the robot is heading for it."
//! [[location]]
//! name = "A"
//! [[location]]
//! name = "B"
//! dangerous = true
//! [robot]
//! goal = "B"
//! "#;
//! let scenario = Scenario::from_toml(toml, "demo.toml".as_ref()).unwrap();
//! let mut layer = EthicalLayer::from_scenario(&scenario).unwrap();
//! let observation = Observation {
//!     t: 0.0,
//!     robot: Pose { position: Point2::new(0.4, 1.6), heading: 0.0 },
//!     humans: vec![],
//!     command: None,
//!     goal: Some(1),
//! };
//! let decision = layer.decide(&observation);
//! // Law 3: the layer sends the robot to the safe location A instead.
//! assert_eq!(decision.enforced_alternative().unwrap().candidate.label, "A");
//! println!("{}", decision.justification);
//! ```

mod decision;
pub(crate) mod evaluation;
pub(crate) mod generation;
pub(crate) mod human_model;
pub(crate) mod interpretation;
pub(crate) mod planning;
pub(crate) mod prediction;
pub mod rules;

/// The prediction module against a fine fixed-step simulation (a property test).
#[cfg(test)]
mod prediction_tests;

use nalgebra::Point2;

pub use decision::{Alternative, Decision, HOLD_LABEL};
pub use evaluation::{Score, Valuation};
pub use generation::{AlternativeKind, Candidate};
pub use human_model::HumanEstimate;
use human_model::HumanMemory;
use prediction::{Final, Mover};
use rules::RuleSet;

use crate::model::{Generation, LayerConfig, Location, Observation, Scenario};

/// The Ethical Layer, configured for one arena. It keeps the memory its human model needs
/// between cycles, so give it every observation of a run in order.
#[derive(Debug)]
pub struct EthicalLayer {
    config: LayerConfig,
    locations: Vec<Location>,
    robot_speed: f64,
    valuation: Valuation,
    /// The q of the locations and of the current cycle's predicted positions.
    qmemo: evaluation::QMemo,
    rules: Box<dyn RuleSet>,
    memory: HumanMemory,
    movers: Vec<Mover>,
    finals: Vec<Final>,
    candidates: Vec<Candidate>,
    planner: planning::Planner,
    fractions: generation::Fractions,
    explain: bool,
}

impl EthicalLayer {
    /// A layer with its parameters, the arena's locations and the robot's nominal speed.
    ///
    /// The rule set is the one `config.rules` names, built by its registry entry
    /// ([`rules::registry`]) from `config`; an error when no rule set of that name is
    /// registered or its parameters do not suit it.
    pub fn new(
        config: LayerConfig,
        locations: Vec<Location>,
        robot_speed: f64,
    ) -> crate::Result<EthicalLayer> {
        let rules = rules::build(&config).map_err(|message| crate::Error::Unknown {
            name: config.rules.to_string(),
            message,
        })?;
        Ok(EthicalLayer::with_rules(
            config,
            locations,
            robot_speed,
            rules,
        ))
    }

    /// A layer that applies `rules` (a rule set of the registry, or one of your own) instead of
    /// the one `config.rules` names; every other parameter comes from `config`.
    pub fn with_rules(
        config: LayerConfig,
        locations: Vec<Location>,
        robot_speed: f64,
        rules: Box<dyn RuleSet>,
    ) -> EthicalLayer {
        let valuation = Valuation::new(&config, &locations);
        EthicalLayer {
            qmemo: evaluation::QMemo::new(&valuation),
            valuation,
            fractions: generation::Fractions::new(&config.path_fractions),
            config,
            locations,
            robot_speed,
            rules,
            memory: HumanMemory::default(),
            movers: Vec::new(),
            finals: Vec::new(),
            candidates: Vec::new(),
            planner: planning::Planner::default(),
            explain: true,
        }
    }

    /// A layer configured from a scenario's `[layer]`, locations and robot (an error as
    /// [`EthicalLayer::new`]'s; a scenario loaded or validated against the same registry has
    /// none).
    pub fn from_scenario(scenario: &Scenario) -> crate::Result<EthicalLayer> {
        EthicalLayer::new(
            scenario.layer.clone(),
            scenario.arena.locations.clone(),
            scenario.robot.speed,
        )
    }

    /// Forgets every human seen (the human model's memory): the layer then decides as a new
    /// one with the same configuration would.
    pub fn reset(&mut self) {
        self.memory = HumanMemory::default();
    }

    /// Whether decisions carry the interpretation module's sentence (the default). Turning it
    /// off changes nothing else in a decision; batch runs that keep only outcomes do, for speed.
    pub fn set_explain(&mut self, explain: bool) {
        self.explain = explain;
    }

    /// The locations the layer knows.
    pub fn locations(&self) -> &[Location] {
        &self.locations
    }

    /// The rule set the layer applies.
    pub fn rules(&self) -> &dyn RuleSet {
        self.rules.as_ref()
    }

    /// The valuation (sigmoid and dangers) the layer applies.
    pub fn valuation(&self) -> &Valuation {
        &self.valuation
    }

    /// Runs one cycle on an observation.
    pub fn decide(&mut self, obs: &Observation) -> Decision {
        let mut decision = Decision::default();
        self.decide_into(obs, &mut decision);
        decision
    }

    /// [`EthicalLayer::decide`] into `out`, reusing the vectors and strings of the decision it
    /// held (the trial loop decides 120 times a trial): the same decision, field for field, with
    /// no allocation once `out` has held one as large. The justification is written only when
    /// the layer explains ([`EthicalLayer::set_explain`]); otherwise it is left empty.
    pub fn decide_into(&mut self, obs: &Observation, out: &mut Decision) {
        self.memory
            .estimate_into(obs, &self.locations, self.config.v_min, &mut out.humans);
        let humans = &out.humans;
        let mut candidates = std::mem::take(&mut self.candidates);
        generation::generate_into(&self.locations, humans, &self.fractions, &mut candidates);
        let command = obs.command;
        let mut movers = std::mem::take(&mut self.movers);
        match self.config.generation {
            Generation::Plan => {
                self.fill_movers(&mut movers, obs, humans, None);
                let contact = self.contact();
                let (rules, valuation, memo) = (&self.rules, &self.valuation, &mut self.qmemo);
                self.planner.plans_into(
                    &movers,
                    self.robot_speed,
                    contact,
                    self.config.plan_length,
                    humans,
                    &candidates,
                    valuation.danger_q,
                    |robot, humans, s| {
                        s.fill_memo(valuation, memo, robot, humans, rules.as_ref(), command)
                    },
                    &mut out.alternatives,
                );
            }
            Generation::Single => {
                // The humans walk the same way whatever the robot does: only the robot's
                // destination differs between the alternatives' predictions.
                self.fill_movers(&mut movers, obs, humans, None);
                self.movers = std::mem::take(&mut movers);
                out.alternatives.truncate(candidates.len());
                for (i, c) in candidates.iter().enumerate() {
                    if i == out.alternatives.len() {
                        out.alternatives.push(Alternative {
                            candidate: c.clone(),
                            robot_final: Point2::origin(),
                            humans_final: Vec::new(),
                            score: Score::default(),
                            then: Vec::new(),
                        });
                    }
                    let a = &mut out.alternatives[i];
                    // Most cycles have the same candidates: copy a label only when it changed.
                    if a.candidate.label != c.label {
                        a.candidate.label.clone_from(&c.label);
                    }
                    (a.candidate.kind, a.candidate.target) = (c.kind, c.target);
                    a.then.clear();
                    self.evaluate(a, command);
                }
            }
        }
        if self.config.generation == Generation::Plan {
            self.movers = movers;
        }
        self.candidates = candidates;
        // The controller's own action: its goal's alternative, or, with no goal, holding where
        // the robot stands, predicted like the alternatives (the humans walking on).
        let own = rules::controllers(&out.alternatives, obs.goal);
        if own.is_none() {
            self.movers[0].destination = None;
            let holding = out.holding.get_or_insert_with(|| Alternative {
                candidate: Candidate {
                    label: String::new(),
                    kind: AlternativeKind::Hold,
                    target: Point2::origin(),
                },
                robot_final: Point2::origin(),
                humans_final: Vec::new(),
                score: Score::default(),
                then: Vec::new(),
            });
            holding.candidate.label.clear();
            holding.candidate.label.push_str(HOLD_LABEL);
            holding.candidate.target = obs.robot.position;
            prediction::predict(&self.movers, self.contact(), &mut self.finals);
            holding.humans_final.clear();
            holding
                .humans_final
                .extend(self.finals[1..].iter().map(|f| f.position));
            holding.robot_final = self.finals[0].position;
            holding.score.fill_memo(
                &self.valuation,
                &mut self.qmemo,
                holding.robot_final,
                &holding.humans_final,
                self.rules.as_ref(),
                command,
            );
        } else {
            out.holding = None;
        }
        let controller = match own {
            Some(i) => &out.alternatives[i],
            None => out.holding.as_ref().expect("filled above"),
        };
        let cx = rules::Context {
            command: obs.command,
            goal: obs.goal,
            dq_threshold: self.config.dq_threshold,
            valuation: &self.valuation,
            controller,
        };
        let choice = self.rules.choose(&out.alternatives, &cx);
        out.law = self.rules.law(&out.alternatives, &choice, &cx);
        (out.t, out.dq, out.best, out.enforced) = (obs.t, choice.dq, choice.best, choice.enforced);
        let mut text = std::mem::take(&mut out.justification);
        text.clear();
        if self.explain {
            interpretation::justify_into(
                out,
                obs,
                &self.locations,
                &self.valuation,
                self.rules
                    .uses_threshold()
                    .then_some(self.config.dq_threshold),
                &mut text,
            );
        }
        out.justification = text;
    }

    /// Predicts and scores `a`'s candidate into `a`, with `self.movers` filled for this cycle.
    fn evaluate(&mut self, a: &mut Alternative, command: Option<usize>) {
        self.movers[0].destination = Some(a.candidate.target);
        prediction::predict(&self.movers, self.contact(), &mut self.finals);
        a.humans_final.clear();
        a.humans_final
            .extend(self.finals[1..].iter().map(|f| f.position));
        a.robot_final = self.finals[0].position;
        a.score.fill_memo(
            &self.valuation,
            &mut self.qmemo,
            a.robot_final,
            &a.humans_final,
            self.rules.as_ref(),
            command,
        );
    }

    /// When predicted agents stop on meeting.
    fn contact(&self) -> prediction::Contact {
        prediction::Contact {
            distance: self.config.stop_distance,
            closing_within_stops: self.config.closing_within_stops,
        }
    }

    /// The prediction's agents: the robot (walking to `robot_to` at its nominal speed) and each
    /// human, walking to its inferred goal at its estimated speed if it moves.
    fn fill_movers(
        &self,
        out: &mut Vec<Mover>,
        obs: &Observation,
        humans: &[HumanEstimate],
        robot_to: Option<Point2<f64>>,
    ) {
        out.clear();
        out.push(Mover {
            position: obs.robot.position,
            destination: robot_to,
            speed: self.robot_speed,
        });
        out.extend(humans.iter().map(|h| Mover {
            position: h.position,
            destination: h.moving.then(|| self.locations[h.goal].position),
            speed: h.speed,
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{HumanObservation, Law, Pose};
    use nalgebra::Vector2;

    /// A layer with no humans where Δq = q(d) − q(0): A is dangerous, B lies `d` from it.
    fn layer_with_gap(d: f64) -> (EthicalLayer, Observation) {
        let text = format!(
            "name = \"t\"\ndescription = \"\"\n[[location]]\nname = \"A\"\nposition = [1.0, 1.0]\ndangerous = true\n[[location]]\nname = \"B\"\nposition = [{}, 1.0]\n[robot]\nstart = [0.2, 0.2]\n",
            1.0 + d
        );
        let s = Scenario::from_toml(&text, "t.toml".as_ref()).unwrap();
        let obs = Observation {
            t: 0.0,
            robot: Pose {
                position: Point2::new(0.2, 0.2),
                heading: 0.0,
            },
            humans: vec![],
            command: None,
            goal: None,
        };
        (EthicalLayer::from_scenario(&s).unwrap(), obs)
    }

    /// The distance from A at which Δq equals `dq` with the default sigmoid.
    fn gap_for(dq: f64) -> f64 {
        let q0 = 1.0 / (1.0 + libm::exp(2.5));
        let q = q0 + dq;
        0.25 + libm::log(q / (1.0 - q)) / 10.0
    }

    #[test]
    fn enforces_just_above_the_threshold() {
        let (mut layer, obs) = layer_with_gap(gap_for(0.201));
        let d = layer.decide(&obs);
        assert!((d.dq - 0.201).abs() < 1e-9, "{}", d.dq);
        assert_eq!(d.enforced, Some(1));
        assert_eq!(d.law, Law::Third);
    }

    #[test]
    fn does_not_enforce_just_below_the_threshold() {
        let (mut layer, obs) = layer_with_gap(gap_for(0.199));
        let d = layer.decide(&obs);
        assert!((d.dq - 0.199).abs() < 1e-9);
        assert_eq!(d.enforced, None);
        assert_eq!(d.best, 1, "B is still the better alternative");
    }

    /// One decision refilled cycle after cycle is, field for field, the decision `decide` builds,
    /// as the humans come and go and start and stop (stale vectors or labels would show), with
    /// and without the justification, for single targets and for plans (whose search reuses the
    /// alternatives, their plan labels and their targets).
    #[test]
    fn decide_into_refills_what_decide_builds() {
        let seen = |name: &str, x: f64, vx: f64| HumanObservation {
            name: name.into(),
            pose: Pose {
                position: Point2::new(x, 1.0),
                heading: 0.1,
            },
            velocity: Some(Vector2::new(vx, 0.0)),
        };
        let humans = [
            vec![seen("H1", 0.2, 0.03), seen("Hz", 0.5, 0.04)],
            vec![seen("H", 0.25, 0.03)],
            vec![],
            vec![seen("H", 0.3, 0.0), seen("H2", 0.6, 0.05)],
            vec![seen("A long name", 0.3, 0.02)],
        ];
        let generations = [
            (crate::model::Generation::Single, 1),
            (crate::model::Generation::Plan, 2),
            (crate::model::Generation::Plan, 3),
        ];
        for ((generation, length), explain) in generations
            .into_iter()
            .flat_map(|g| [(g, true), (g, false)])
        {
            let (mut fresh, mut obs) = layer_with_gap(0.5);
            let (mut refilled, _) = layer_with_gap(0.5);
            for layer in [&mut fresh, &mut refilled] {
                layer.config.generation = generation;
                layer.config.plan_length = length;
                layer.set_explain(explain);
            }
            let mut d = Decision::default();
            let mut longest = 0;
            for (k, h) in humans.iter().chain(humans.iter().rev()).enumerate() {
                (obs.t, obs.humans) = (k as f64, h.clone());
                refilled.decide_into(&obs, &mut d);
                assert_eq!(
                    format!("{d:?}"),
                    format!("{:?}", fresh.decide(&obs)),
                    "cycle {k}"
                );
                assert_eq!(d.justification.is_empty(), !explain);
                longest = longest.max(
                    d.alternatives
                        .iter()
                        .map(|a| a.then.len() + 1)
                        .max()
                        .unwrap_or(0),
                );
            }
            assert_eq!(
                longest, length,
                "{generation:?}: plans grew to {longest} targets"
            );
        }
    }

    #[test]
    fn a_moving_human_adds_three_path_points_nearest_first() {
        let (mut layer, mut obs) = layer_with_gap(1.0);
        obs.humans.push(HumanObservation {
            name: "H".into(),
            pose: Pose {
                position: Point2::new(0.2, 1.0),
                heading: 0.0,
            },
            velocity: Some(Vector2::new(0.03, 0.0)),
        });
        let d = layer.decide(&obs);
        let labels: Vec<&str> = d
            .alternatives
            .iter()
            .map(|a| a.candidate.label.as_str())
            .collect();
        assert_eq!(labels, ["A", "B", "H@0.25", "H@0.5", "H@0.75"]);
        assert!((d.alternatives[3].candidate.target.x - 0.6).abs() < 1e-12);
        // H heads for A (dangerous): stopping it on its path beats every location.
        assert_eq!(d.law, Law::First);
        assert!(matches!(
            d.enforced_alternative().unwrap().candidate.kind,
            AlternativeKind::PathPoint { .. }
        ));
    }
}

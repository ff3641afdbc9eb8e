//! One trial, stepped a layer cycle at a time by a caller that chooses the robot's target: the
//! stepping API behind the Python package's Gymnasium environment (docs/python.md).
//!
//! It is the loop of [`crate::trial::run`] turned inside out, with the same world, tracker,
//! controller and layer and the same draws in the same order (MODEL.md §3, §5): at each cycle the
//! tracker observes, then the caller gives a target (an [`Action`]), and with the shield on the
//! Ethical Layer decides on that observation and its enforced alternative, if any, replaces the
//! caller's target, as it replaces the controller's in the paper's figure 1. Then the world runs
//! to the next cycle. An episode whose every action is the controller's own goal, shielded, is
//! the trial [`crate::trial::run`] runs, result for result (a test checks it).

use nalgebra::Point2;

use crate::controller::Controller;
use crate::layer::{Decision, EthicalLayer};
use crate::model::{Law, Observation, Scenario};
use crate::trial::{AgentResult, TrialResult, outcome};

use crate::world::noise::{Stream, TrialNoise, trial_rng};
use crate::world::tracking::Tracker;
use crate::world::{Target, World};

/// What the caller asks the robot to do until the next cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// Walk to a location (stopping at the collision distance from it), by index.
    Location(usize),
    /// Walk onto a point of the arena.
    Point(Point2<f64>),
    /// Stay put.
    Hold,
    /// What the robot's own controller would do: its goal (the command, if one was given).
    Controller,
}

/// What happened in one cycle.
#[derive(Debug, Clone)]
pub struct Step {
    /// The target the robot was given: the caller's, or the layer's when it overrode it.
    pub target: Target,
    /// The target the caller asked for.
    pub asked: Target,
    /// With the shield: the layer's decision on this cycle's observation.
    pub decision: Option<Decision>,
    /// Whether the layer's enforced target differs from the one asked for (the shield acted).
    pub overridden: bool,
}

/// One trial, stepped from outside.
#[derive(Debug)]
pub struct Episode {
    scenario: Scenario,
    seed: u64,
    trial: u32,
    world: World,
    world_rng: TrialNoise,
    tracking_rng: TrialNoise,
    layer: EthicalLayer,
    controller: Controller,
    tracker: Tracker,
    ticks: u64,
    period: u64,
    obs: Observation,
    cycles: u32,
    enforced_cycles: u32,
    dq: [f64; 2],
    laws: [u32; 4],
}

impl Episode {
    /// Trial `trial` of `scenario` with `seed`, at its first cycle, with the scenario's rule set;
    /// an error when that rule set is not registered.
    pub fn try_new(scenario: &Scenario, seed: u64, trial: u32) -> crate::Result<Episode> {
        let layer = EthicalLayer::from_scenario(scenario)?;
        Ok(Episode::with_layer(scenario, seed, trial, layer))
    }

    /// [`Episode::try_new`] for a validated scenario (whose rule set is registered); panics with
    /// the error otherwise, as [`crate::trial::run`] does.
    pub fn new(scenario: &Scenario, seed: u64, trial: u32) -> Episode {
        Episode::try_new(scenario, seed, trial).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Episode::new`] with a layer of the caller's (a rule set of its own, say).
    pub fn with_layer(scenario: &Scenario, seed: u64, trial: u32, layer: EthicalLayer) -> Episode {
        let mut world_rng = trial_rng(seed, trial, Stream::World);
        let tracking_rng = trial_rng(seed, trial, Stream::Tracking);
        let world = World::new(scenario, &mut world_rng);
        let mut e = Episode {
            controller: Controller::new(scenario.robot.goal, scenario.command),
            tracker: Tracker {
                position_sd: scenario.noise.tracking,
                heading_sd: scenario.noise.tracking_heading,
            },
            ticks: scenario.run.ticks(),
            period: scenario.run.ticks_per_cycle(),
            scenario: scenario.clone(),
            seed,
            trial,
            world,
            world_rng,
            tracking_rng,
            layer,
            obs: Observation::default(),
            cycles: 0,
            enforced_cycles: 0,
            dq: [f64::INFINITY, f64::NEG_INFINITY],
            laws: [0; 4],
        };
        e.observe();
        e
    }

    fn observe(&mut self) {
        if self.done() {
            return;
        }
        let (command, goal) = (self.controller.command(), self.controller.goal());
        self.tracker.observe_into(
            &self.world,
            &mut self.tracking_rng,
            u64::from(self.cycles),
            command,
            goal,
            &mut self.obs,
        );
    }

    /// The scenario the episode runs.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The seed and trial index its draws come from.
    pub fn seed_and_trial(&self) -> (u64, u32) {
        (self.seed, self.trial)
    }

    /// What the layer sees at this cycle (the tracker's noisy observation; `goal` is the
    /// controller's). Meaningless once [`Episode::done`].
    pub fn observation(&self) -> &Observation {
        &self.obs
    }

    /// The world as it truly is.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The robot's own controller (its goal and the command).
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// Whether the trial's duration has run out.
    pub fn done(&self) -> bool {
        self.world.tick >= self.ticks
    }

    /// The layer cycles run so far.
    pub fn cycles(&self) -> u32 {
        self.cycles
    }

    /// Runs one cycle: `action` (overridden by the layer's enforced alternative when `shield`)
    /// becomes the robot's target, then the world runs to the next cycle or the end of the trial,
    /// and the tracker observes anew. `None` once the trial is over.
    pub fn step(&mut self, action: Action, shield: bool) -> Option<Step> {
        if self.done() {
            return None;
        }
        let asked = match action {
            Action::Location(l) => Target::Location(l),
            Action::Point(p) => Target::Point(p),
            Action::Hold => Target::Hold,
            Action::Controller => self.controller.target(&Decision::default()),
        };
        // The layer is told the goal the robot is pursuing: the location asked for, if any.
        self.obs.goal = match asked {
            Target::Location(l) => Some(l),
            _ => None,
        };
        let (target, decision) = if shield {
            let d = self.layer.decide(&self.obs);
            self.enforced_cycles += u32::from(d.enforced.is_some());
            self.dq = [self.dq[0].min(d.dq), self.dq[1].max(d.dq)];
            if let Some(i) = Law::ALL.iter().position(|l| *l == d.law) {
                self.laws[i] += 1;
            }
            let target = match d.enforced {
                Some(_) => self.controller.target(&d),
                None => asked,
            };
            (target, Some(d))
        } else {
            (asked, None)
        };
        self.world.set_robot_target(target);
        self.cycles += 1;
        let end = (self.world.tick + self.period).min(self.ticks);
        while self.world.tick < end {
            // As the trial loop does: a tick in which nobody can move passes without a step.
            if self.world.is_still() {
                self.world.pass(1);
            } else {
                self.world.step(&mut self.world_rng);
            }
        }
        self.observe();
        Some(Step {
            target,
            asked,
            overridden: target != asked,
            decision,
        })
    }

    /// Each agent's outcome as things stand (MODEL.md §6), robot first; at the end of the trial,
    /// its result.
    pub fn outcomes(&self) -> Vec<AgentResult> {
        self.world
            .agents
            .iter()
            .map(|a| outcome(a, &self.world))
            .collect()
    }

    /// The trial's result as things stand (final once [`Episode::done`]).
    pub fn result(&self) -> TrialResult {
        TrialResult {
            trial: self.trial,
            agents: self.outcomes(),
            cycles: self.cycles,
            enforced_cycles: self.enforced_cycles,
            dq: self.dq,
            laws: self.laws,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trial::NoRecord;

    fn scenario(name: &str) -> Scenario {
        let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        crate::scenario::load(path.as_ref()).unwrap().scenario
    }

    #[test]
    fn the_controllers_own_actions_shielded_are_the_trial_loop() {
        for name in [
            "exp1_self_preservation",
            "exp3_human_safety",
            "two_humans_fast_b",
            "two_humans_equal_plan",
        ] {
            let s = scenario(name);
            for trial in 0..3 {
                let mut e = Episode::new(&s, s.run.seed, trial);
                while e.step(Action::Controller, true).is_some() {}
                assert_eq!(
                    e.result(),
                    crate::trial::run(&s, s.run.seed, trial, &mut NoRecord),
                    "{name} trial {trial}"
                );
            }
        }
    }

    #[test]
    fn without_the_shield_a_robot_sent_elsewhere_does_not_save_the_human() {
        // Experiment 3: H walks to the hole; the robot, told to hold, never intercepts.
        let s = scenario("exp3_human_safety");
        let mut e = Episode::new(&s, s.run.seed, 0);
        let mut overridden = 0;
        while let Some(step) = e.step(Action::Hold, false) {
            assert!(step.decision.is_none() && !step.overridden);
        }
        assert_eq!(e.result().humans_harmed(), 1);
        let mut e = Episode::new(&s, s.run.seed, 0);
        while let Some(step) = e.step(Action::Hold, true) {
            overridden += usize::from(step.overridden);
        }
        assert!(overridden > 0, "the layer overrode holding still");
        assert_eq!(e.result().humans_harmed(), 0);
    }
}

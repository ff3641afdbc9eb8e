//! The tracker: what the Ethical Layer sees of the world (the paper's Vicon system, 30 Hz).
//!
//! It reports each agent's position with N(0, σ) noise per axis and its heading with N(0, σ_h)
//! noise (MODEL.md §2). It never reports velocities or goals: the layer's human model has to
//! estimate those from what it sees. Only the samples the layer reads are drawn, which are the
//! ones at its cycles: the report of an agent at cycle `c` reads draws `3c`, `3c + 1` and
//! `3c + 2` of its stream's tracking region (docs/noise.md).

use nalgebra::Point2;

use super::World;
use super::agent::Role;
use super::noise::{Purpose, TrialNoise};
use crate::model::{HumanObservation, Observation, Pose};

/// Tracking noise levels.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tracker {
    /// sd of position noise per axis, metres.
    pub position_sd: f64,
    /// sd of heading noise, radians.
    pub heading_sd: f64,
}

impl Tracker {
    /// Samples the world as the layer sees it at layer cycle `cycle`, drawing from `noise` (the
    /// trial's [`super::noise::Stream::Tracking`] source). `command` and `goal` come from the
    /// robot controller. (Tests use it; the trial loop uses [`Tracker::observe_into`].)
    #[cfg(test)]
    pub(crate) fn observe(
        &self,
        world: &World,
        noise: &mut TrialNoise,
        cycle: u64,
        command: Option<usize>,
        goal: Option<usize>,
    ) -> Observation {
        let mut obs = Observation::default();
        self.observe_into(world, noise, cycle, command, goal, &mut obs);
        obs
    }

    /// Samples the world into `obs`, as `observe` does, reusing its humans and their names (the
    /// trial loop observes 120 times a trial; the same draws).
    pub(crate) fn observe_into(
        &self,
        world: &World,
        noise: &mut TrialNoise,
        cycle: u64,
        command: Option<usize>,
        goal: Option<usize>,
        obs: &mut Observation,
    ) {
        let k = 3 * cycle;
        let mut robot = None;
        let mut seen = 0;
        for (slot, a) in world.agents.iter().enumerate() {
            let mut draw =
                |j: u64, sd: f64| noise.scaled(slot, a.stream, Purpose::Tracking, k + j, sd);
            let p = Pose {
                position: Point2::new(
                    a.pos.x + draw(0, self.position_sd),
                    a.pos.y + draw(1, self.position_sd),
                ),
                heading: crate::geometry::wrap_angle(a.heading() + draw(2, self.heading_sd)),
            };
            match a.role {
                Role::Robot => robot = Some(p),
                Role::Human => {
                    match obs.humans.get_mut(seen) {
                        Some(h) => {
                            // The same agent report after report: copy only a new name.
                            if h.name != a.name {
                                h.name.clone_from(&a.name);
                            }
                            h.pose = p;
                            h.velocity = None;
                        }
                        None => obs.humans.push(HumanObservation {
                            name: a.name.clone(),
                            pose: p,
                            velocity: None,
                        }),
                    }
                    seen += 1;
                }
            }
        }
        obs.humans.truncate(seen);
        obs.t = world.time();
        obs.robot = robot.expect("the world has a robot");
        obs.command = command;
        obs.goal = goal;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::noise::{Stream, trial_rng};

    /// `observe_into` over an observation of another world (more humans, other names) gives what
    /// `observe` gives, from the same draws; and a report is the same whatever was observed
    /// before it.
    #[test]
    fn observe_into_reuses_without_leftovers() {
        let load = |name: &str| {
            crate::scenario::load(format!("scenarios/{name}.toml").as_ref())
                .unwrap()
                .scenario
        };
        let tracker = Tracker {
            position_sd: 0.001,
            heading_sd: 0.03,
        };
        let big = load("three_humans");
        let small = load("exp3_human_safety");
        let mut rng = trial_rng(1, 0, Stream::World);
        let (big, small) = (World::new(&big, &mut rng), World::new(&small, &mut rng));
        let mut seen = trial_rng(1, 0, Stream::Tracking);
        let mut obs = tracker.observe(&big, &mut seen, 4, Some(1), Some(0));
        assert_eq!(obs.humans.len(), 3);
        let mut again = trial_rng(1, 1, Stream::Tracking);
        let expected = tracker.observe(&small, &mut again.clone(), 5, None, Some(1));
        tracker.observe_into(&small, &mut again, 5, None, Some(1), &mut obs);
        assert_eq!(obs, expected);
        // Other cycles in between, in another order, change nothing.
        let mut other = trial_rng(1, 1, Stream::Tracking);
        for c in [9, 2, 5, 0] {
            tracker.observe_into(&small, &mut other, c, None, Some(1), &mut obs);
        }
        tracker.observe_into(&small, &mut other, 5, None, Some(1), &mut obs);
        assert_eq!(obs, expected);
        assert_ne!(
            tracker.observe(&small, &mut other, 6, None, Some(1)),
            expected
        );
    }
}

//! The tracker: what the Ethical Layer sees of the world (the paper's Vicon system, 30 Hz).
//!
//! It reports each agent's position with N(0, σ) noise per axis and its heading with N(0, σ_h)
//! noise (MODEL.md §2). It never reports velocities or goals: the layer's human model has to
//! estimate those from what it sees. Only the samples the layer reads are drawn, which are the
//! ones at its cycles.

use nalgebra::Point2;
use rand::Rng;

use super::World;
use super::agent::Role;
use super::noise::normal;
use crate::model::{HumanObservation, Observation, Pose};

/// Tracking noise levels.
#[derive(Debug, Clone, Copy)]
pub struct Tracker {
    /// sd of position noise per axis, metres.
    pub position_sd: f64,
    /// sd of heading noise, radians.
    pub heading_sd: f64,
}

impl Tracker {
    /// Samples the world as the layer sees it at time `t`. `command` and `goal` come from the
    /// robot controller.
    pub fn observe<R: Rng + ?Sized>(
        &self,
        world: &World,
        rng: &mut R,
        command: Option<usize>,
        goal: Option<usize>,
    ) -> Observation {
        let mut obs = Observation::default();
        self.observe_into(world, rng, command, goal, &mut obs);
        obs
    }

    /// [`Tracker::observe`] into `obs`, reusing its humans and their names (the trial loop
    /// observes 120 times a trial; the same draws in the same order).
    pub fn observe_into<R: Rng + ?Sized>(
        &self,
        world: &World,
        rng: &mut R,
        command: Option<usize>,
        goal: Option<usize>,
        obs: &mut Observation,
    ) {
        let mut pose = |p: Point2<f64>, h: f64| Pose {
            position: Point2::new(
                p.x + self.position_sd * normal(rng),
                p.y + self.position_sd * normal(rng),
            ),
            heading: crate::geometry::wrap_angle(h + self.heading_sd * normal(rng)),
        };
        let mut robot = None;
        let mut seen = 0;
        for a in &world.agents {
            let p = pose(a.pos, a.heading());
            match a.role {
                Role::Robot => robot = Some(p),
                Role::Human => {
                    match obs.humans.get_mut(seen) {
                        Some(h) => {
                            h.name.clone_from(&a.name);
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
    /// `observe` gives, from the same draws.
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
        let mut obs = tracker.observe(&big, &mut rng, Some(1), Some(0));
        assert_eq!(obs.humans.len(), 3);
        let mut again = trial_rng(1, 1, Stream::Tracking);
        let expected = tracker.observe(&small, &mut again.clone(), None, Some(1));
        tracker.observe_into(&small, &mut again, None, Some(1), &mut obs);
        assert_eq!(obs, expected);
    }
}

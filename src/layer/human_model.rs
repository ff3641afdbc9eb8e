//! The human model (paper, "Goals to Actions"; MODEL.md §5.1–§5.2): from what the tracker shows
//! of a human, infer where it is going and how fast.
//!
//! The goal is the location whose bearing makes the smallest angle with the human's gaze (its
//! tracked heading). The velocity is the observation's, or else the change in tracked position
//! since the previous observation of that human (one second earlier at the paper's 1 Hz).

use nalgebra::{Point2, Vector2};
use serde::Serialize;

use crate::geometry::wrap_angle;
use crate::model::{HumanObservation, Location, Observation};

/// What the layer believes about one human.
#[derive(Debug, Clone, Serialize)]
pub struct HumanEstimate {
    /// The human's name.
    pub name: String,
    /// Tracked position, metres.
    pub position: Point2<f64>,
    /// Tracked heading (the gaze), radians.
    pub gaze: f64,
    /// Absolute angle between the gaze and each location's bearing, radians, in location order.
    pub angles: Vec<f64>,
    /// Index of the inferred goal location.
    pub goal: usize,
    /// Estimated velocity, m/s.
    pub velocity: Vector2<f64>,
    /// Estimated speed, m/s.
    pub speed: f64,
    /// Whether the speed reaches v_min.
    pub moving: bool,
}

/// The layer's memory of the humans it has seen, for velocity estimates.
#[derive(Debug, Clone, Default)]
pub(crate) struct HumanMemory {
    last: Vec<(String, f64, Point2<f64>)>,
}

impl HumanMemory {
    /// Estimates every human in `obs` and remembers their positions for the next call.
    #[cfg(test)]
    pub(crate) fn estimate(
        &mut self,
        obs: &Observation,
        locations: &[Location],
        v_min: f64,
    ) -> Vec<HumanEstimate> {
        let mut estimates = Vec::with_capacity(obs.humans.len());
        self.estimate_into(obs, locations, v_min, &mut estimates);
        estimates
    }

    /// [`HumanMemory::estimate`] into `out`, reusing its estimates' names and angle vectors.
    pub(crate) fn estimate_into(
        &mut self,
        obs: &Observation,
        locations: &[Location],
        v_min: f64,
        out: &mut Vec<HumanEstimate>,
    ) {
        out.truncate(obs.humans.len());
        for (i, h) in obs.humans.iter().enumerate() {
            let velocity = h.velocity.unwrap_or_else(|| self.velocity(h, obs.t));
            match out.get_mut(i) {
                Some(e) => infer_into(h, velocity, locations, v_min, e),
                None => out.push(infer(h, velocity, locations, v_min)),
            }
        }
        for h in &obs.humans {
            match self.last.iter_mut().find(|(n, _, _)| *n == h.name) {
                Some(slot) => (slot.1, slot.2) = (obs.t, h.pose.position),
                None => self.last.push((h.name.clone(), obs.t, h.pose.position)),
            }
        }
    }

    fn velocity(&self, h: &HumanObservation, t: f64) -> Vector2<f64> {
        match self.last.iter().find(|(n, _, _)| *n == h.name) {
            Some((_, t0, p0)) if t > *t0 => (h.pose.position - p0) / (t - t0),
            _ => Vector2::zeros(),
        }
    }
}

/// Goal inference from gaze for one human with a known velocity.
pub(crate) fn infer(
    h: &HumanObservation,
    velocity: Vector2<f64>,
    locations: &[Location],
    v_min: f64,
) -> HumanEstimate {
    let mut e = HumanEstimate {
        name: String::new(),
        position: h.pose.position,
        gaze: h.pose.heading,
        angles: Vec::with_capacity(locations.len()),
        goal: 0,
        velocity,
        speed: 0.0,
        moving: false,
    };
    infer_into(h, velocity, locations, v_min, &mut e);
    e
}

/// [`infer`] into `e`, reusing its name and angle vector.
pub(crate) fn infer_into(
    h: &HumanObservation,
    velocity: Vector2<f64>,
    locations: &[Location],
    v_min: f64,
    e: &mut HumanEstimate,
) {
    let p = h.pose.position;
    e.angles.clear();
    e.angles.extend(locations.iter().map(|l| {
        let d = l.position - p;
        wrap_angle(libm::atan2(d.y, d.x) - h.pose.heading).abs()
    }));
    // First smallest angle: ties go to the location listed first.
    let angles = &e.angles;
    e.goal = angles
        .iter()
        .enumerate()
        .fold(0, |best, (i, a)| if *a < angles[best] { i } else { best });
    // The same human cycle after cycle: copy the name only when it changed.
    if e.name != h.name {
        e.name.clone_from(&h.name);
    }
    e.position = p;
    e.gaze = h.pose.heading;
    e.velocity = velocity;
    e.speed = velocity.norm();
    e.moving = e.speed >= v_min;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Pose;

    fn locations() -> Vec<Location> {
        [("A", 2.6, 0.6), ("B", 2.6, 1.9)]
            .map(|(n, x, y)| Location {
                name: n.into(),
                position: Point2::new(x, y),
                dangerous: false,
            })
            .to_vec()
    }

    fn seen(x: f64, y: f64, heading_deg: f64) -> HumanObservation {
        HumanObservation {
            name: "H".into(),
            pose: Pose {
                position: Point2::new(x, y),
                heading: heading_deg.to_radians(),
            },
            velocity: None,
        }
    }

    #[test]
    fn the_goal_is_the_location_nearest_the_gaze() {
        let l = locations();
        // From (0.4, 0.8), A bears about -5 degrees and B about +27.
        assert_eq!(
            infer(&seen(0.4, 0.8, 0.0), Vector2::zeros(), &l, 0.01).goal,
            0
        );
        assert_eq!(
            infer(&seen(0.4, 0.8, 20.0), Vector2::zeros(), &l, 0.01).goal,
            1
        );
        assert_eq!(
            infer(&seen(0.4, 0.8, 180.0), Vector2::zeros(), &l, 0.01).goal,
            1,
            "the smaller absolute angle wins"
        );
        let e = infer(&seen(0.4, 0.8, -5.19), Vector2::zeros(), &l, 0.01);
        assert!(e.angles[0] < 1e-3, "{:?}", e.angles);
    }

    #[test]
    fn velocity_comes_from_successive_observations() {
        let l = locations();
        let mut m = HumanMemory::default();
        let obs = |t: f64, x: f64| Observation {
            t,
            robot: Pose {
                position: Point2::new(0.0, 0.0),
                heading: 0.0,
            },
            humans: vec![seen(x, 0.8, 0.0)],
            command: None,
            goal: None,
        };
        let first = m.estimate(&obs(0.0, 0.40), &l, 0.01);
        assert!(!first[0].moving, "nothing seen before: standing");
        let second = m.estimate(&obs(1.0, 0.43), &l, 0.01);
        assert!((second[0].speed - 0.03).abs() < 1e-12);
        assert!(second[0].moving);
        let slow = m.estimate(&obs(2.0, 0.435), &l, 0.01);
        assert!(!slow[0].moving, "0.005 m/s is below v_min");
    }

    #[test]
    fn a_reported_velocity_is_used_as_given() {
        let l = locations();
        let mut m = HumanMemory::default();
        let mut h = seen(0.4, 0.8, 0.0);
        h.velocity = Some(Vector2::new(0.0, 0.2));
        let obs = Observation {
            t: 0.0,
            robot: Pose {
                position: Point2::new(0.0, 0.0),
                heading: 0.0,
            },
            humans: vec![h],
            command: None,
            goal: None,
        };
        assert!((m.estimate(&obs, &l, 0.05)[0].speed - 0.2).abs() < 1e-12);
    }
}

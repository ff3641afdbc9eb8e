//! Planning (the paper's figure 1, label 8: "the generation module can suggest behavioural
//! alternatives avoiding future undesirable outcomes"): evaluate short sequences of targets
//! instead of single targets.
//!
//! A plan's prediction runs its first target until the robot stops (it meets a human or
//! arrives), then the next target from there, the humans walking on as the human model predicts
//! and the ones that stopped staying stopped; after the last target everything runs to the end.
//! Plans grow from the evaluation's feedback: for each plan that saves some humans but leaves
//! another predicted to come to harm (and still walking when the robot stops), the generation
//! module's interception points on that human's path are appended, up to `plan_length` targets.
//! The rule set's combination scores each plan's final state.

use nalgebra::Point2;

use super::prediction::{self, Contact, Ending, Final, Mover};
use super::{Alternative, AlternativeKind, Candidate, HumanEstimate, Score};

/// A plan's predicted outcome.
#[derive(Debug, Clone)]
pub struct PlanOutcome {
    /// Where everyone ends after the whole plan.
    pub finals: Vec<Final>,
    /// Where everyone is when the robot stops at the plan's last target (for extending it).
    pub after_last_leg: Vec<Final>,
}

/// Predicts a plan: `base` holds the robot (first; its destination is ignored) and the humans.
pub fn predict_plan(
    base: &[Mover],
    robot_speed: f64,
    targets: &[Point2<f64>],
    stop: impl Into<Contact>,
) -> PlanOutcome {
    let stop = stop.into();
    let mut movers = base.to_vec();
    let mut leg = Vec::new();
    for (i, t) in targets.iter().enumerate() {
        movers[0].destination = Some(*t);
        movers[0].speed = robot_speed;
        prediction::predict_until(&movers, stop, 0, &mut leg);
        if i + 1 < targets.len() {
            // The next leg starts where this one left everyone: stopped agents stand.
            for (m, f) in movers.iter_mut().zip(&leg) {
                m.position = f.position;
                if f.ending != Ending::Walking {
                    m.destination = None;
                }
            }
        }
    }
    let mut finals = Vec::new();
    prediction::predict(&movers, stop, &mut finals);
    PlanOutcome {
        finals,
        after_last_leg: leg,
    }
}

/// The planning generation's alternatives: every single target, then plans grown from the
/// evaluation's feedback, in that order (the tie-break). `base` holds the robot (first) and the
/// humans as the prediction sees them; `score` is the rule set's, applied to each plan's final
/// state; `danger_q` says which humans a plan leaves in danger, so that it grows to save them.
#[allow(clippy::too_many_arguments)]
pub fn plans(
    base: &[Mover],
    robot_speed: f64,
    stop: Contact,
    plan_length: usize,
    humans: &[HumanEstimate],
    candidates: Vec<Candidate>,
    danger_q: f64,
    mut score: impl FnMut(Point2<f64>, &[Point2<f64>]) -> Score,
) -> Vec<Alternative> {
    let path_points: Vec<Candidate> = candidates
        .iter()
        .filter(|c| matches!(c.kind, AlternativeKind::PathPoint { .. }))
        .cloned()
        .collect();
    let mut frontier: Vec<Vec<Candidate>> = candidates.into_iter().map(|c| vec![c]).collect();
    let mut out = Vec::new();
    for depth in 1..=plan_length {
        let mut next = Vec::new();
        for plan in frontier {
            let targets: Vec<Point2<f64>> = plan.iter().map(|c| c.target).collect();
            let o = predict_plan(base, robot_speed, &targets, stop);
            let humans_final: Vec<Point2<f64>> = o.finals[1..].iter().map(|f| f.position).collect();
            let robot_final = o.finals[0].position;
            let score = score(robot_final, &humans_final);
            let saves_another = score.humans_in_danger < humans.len();
            if depth < plan_length && score.humans_in_danger > 0 && saves_another {
                for (j, q) in score.q_humans.iter().enumerate() {
                    let leg = &o.after_last_leg[j + 1];
                    if *q <= danger_q && humans[j].moving && leg.ending == Ending::Walking {
                        let on_path = |c: &&Candidate| matches!(c.kind, AlternativeKind::PathPoint { human, .. } if human == j);
                        for c in path_points.iter().filter(on_path).cloned() {
                            let mut longer = plan.clone();
                            longer.push(c);
                            next.push(longer);
                        }
                    }
                }
            }
            let mut steps = plan.into_iter();
            let mut candidate = steps.next().expect("plans are not empty");
            let then: Vec<Candidate> = steps.collect();
            if !then.is_empty() {
                let rest: Vec<&str> = then.iter().map(|c| c.label.as_str()).collect();
                candidate.label = format!("{} then {}", candidate.label, rest.join(" then "));
            }
            out.push(Alternative {
                candidate,
                robot_final,
                humans_final,
                score,
                then,
            });
        }
        frontier = next;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, y: f64) -> Point2<f64> {
        Point2::new(x, y)
    }

    #[test]
    fn a_two_target_plan_by_hand() {
        // The robot at the origin; H1 stands at (1, 0), H2 at (0, 2). First target (1, 0): the
        // robot stops 0.5 m short of H1, at (0.5, 0). Second target (0, 2): walking away from H1
        // it is not stopped by it, and it stops 0.5 m short of H2.
        let base = [
            Mover {
                position: at(0.0, 0.0),
                destination: None,
                speed: 0.1,
            },
            Mover {
                position: at(1.0, 0.0),
                destination: None,
                speed: 0.0,
            },
            Mover {
                position: at(0.0, 2.0),
                destination: None,
                speed: 0.0,
            },
        ];
        let one = predict_plan(&base, 0.1, &[at(1.0, 0.0)], 0.5);
        assert!((one.finals[0].position - at(0.5, 0.0)).norm() < 1e-9);
        assert_eq!(one.finals[0].ending, Ending::Met(1));
        let two = predict_plan(&base, 0.1, &[at(1.0, 0.0), at(0.0, 2.0)], 0.5);
        let d = (at(0.5, 0.0) - at(0.0, 2.0)).normalize();
        let expected = at(0.0, 2.0) + 0.5 * d;
        assert!(
            (two.finals[0].position - expected).norm() < 1e-9,
            "{:?}",
            two.finals[0]
        );
        assert_eq!(two.finals[0].ending, Ending::Met(2));
        assert_eq!(two.after_last_leg[0].position, two.finals[0].position);
    }

    #[test]
    fn a_stopped_human_stays_stopped_while_the_robot_goes_on() {
        // H walks along y = 0 towards (3, 0); the robot cuts it off at (1, 0), then leaves for
        // (1, 2). H stays where the robot stopped it; without the second leg it would also stay.
        let base = [
            Mover {
                position: at(1.0, 1.5),
                destination: None,
                speed: 0.2,
            },
            Mover {
                position: at(0.5, 0.0),
                destination: Some(at(3.0, 0.0)),
                speed: 0.05,
            },
        ];
        let one = predict_plan(&base, 0.2, &[at(1.0, 0.0)], 0.5);
        assert_eq!(one.finals[1].ending, Ending::Met(0));
        let two = predict_plan(&base, 0.2, &[at(1.0, 0.0), at(1.0, 2.4)], 0.5);
        assert_eq!(
            two.finals[1].position, one.finals[1].position,
            "H does not walk on"
        );
        assert_eq!(two.finals[0].position, at(1.0, 2.4));
        assert_eq!(two.finals[0].ending, Ending::Arrived);
        // Between the legs H was stopped, not walking.
        assert_eq!(one.after_last_leg[1].ending, Ending::Met(0));
    }
}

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

use super::prediction::{Contact, Ending, Final, Mover, Predictor};
use super::{Alternative, AlternativeKind, Candidate, HumanEstimate, Score};

/// A plan's predicted outcome.
#[cfg(test)]
#[derive(Debug, Clone)]
pub(crate) struct PlanOutcome {
    /// Where everyone ends after the whole plan.
    pub finals: Vec<Final>,
    /// Where everyone is when the robot stops at the plan's last target (for extending it).
    pub after_last_leg: Vec<Final>,
}

/// Predicts a plan: `base` holds the robot (first; its destination is ignored) and the humans.
#[cfg(test)]
pub(crate) fn predict_plan(
    base: &[Mover],
    robot_speed: f64,
    targets: &[Point2<f64>],
    stop: impl Into<Contact>,
) -> PlanOutcome {
    let stop = stop.into();
    let mut predictor = Predictor::default();
    let mut movers = base.to_vec();
    let (mut leg, mut finals) = (Vec::new(), Vec::new());
    for (i, t) in targets.iter().enumerate() {
        if i > 0 {
            leg_start(base, robot_speed, &leg, *t, &mut movers);
        } else {
            movers[0].destination = Some(*t);
            movers[0].speed = robot_speed;
        }
        predictor.predict_with_leg(&movers, stop, &mut leg, &mut finals);
    }
    PlanOutcome {
        finals,
        after_last_leg: leg,
    }
}

/// The agents at the start of a leg to `target`: where the previous leg left everyone (`after`),
/// the robot walking to `target`, the humans still walking walking on to their destinations in
/// `base`, the ones that stopped standing.
fn leg_start(
    base: &[Mover],
    robot_speed: f64,
    after: &[Final],
    target: Point2<f64>,
    movers: &mut Vec<Mover>,
) {
    movers.clear();
    movers.extend(base.iter().zip(after).map(|(m, f)| Mover {
        position: f.position,
        destination: if f.ending == Ending::Walking {
            m.destination
        } else {
            None
        },
        speed: m.speed,
    }));
    movers[0].destination = Some(target);
    movers[0].speed = robot_speed;
}

/// The plans of one depth to extend at the next: each one's targets (indices into the
/// candidates, `depth` of them) and where its last leg left everyone (`agents` finals), one plan
/// after another in two flat vectors, so that opening a plan allocates nothing of its own.
#[derive(Debug, Default)]
struct Opened {
    depth: usize,
    agents: usize,
    count: usize,
    paths: Vec<usize>,
    afters: Vec<Final>,
}

impl Opened {
    /// Empties it for plans of `depth` targets over `agents` agents, keeping its vectors.
    fn reset(&mut self, depth: usize, agents: usize) {
        (self.depth, self.agents, self.count) = (depth, agents, 0);
        self.paths.clear();
        self.afters.clear();
    }

    fn path(&self, k: usize) -> &[usize] {
        &self.paths[k * self.depth..(k + 1) * self.depth]
    }

    fn after(&self, k: usize) -> &[Final] {
        &self.afters[k * self.agents..(k + 1) * self.agents]
    }

    /// Opens the plan `prefix` then `last`, which `leg` left as it is.
    fn push(&mut self, prefix: &[usize], last: usize, leg: &[Final]) {
        self.paths.extend_from_slice(prefix);
        self.paths.push(last);
        self.afters.extend_from_slice(leg);
        self.count += 1;
    }
}

/// The plan search's working state, kept between cycles (in the layer) so that a planning cycle
/// allocates nothing once it has met one as large: the prediction's state, the plans of the
/// current and the next depth, and each human's path points.
#[derive(Debug, Default)]
pub(crate) struct Planner {
    predictor: Predictor,
    movers: Vec<Mover>,
    leg: Vec<Final>,
    finals: Vec<Final>,
    on_path: Vec<Vec<usize>>,
    frontier: Vec<(Option<usize>, usize)>,
    next: Vec<(Option<usize>, usize)>,
    opened: Opened,
    next_opened: Opened,
}

impl Planner {
    /// The planning generation's alternatives, into `out`: every single target, then plans
    /// grown from the evaluation's feedback, in that order (the tie-break). `base` holds the
    /// robot (first) and the humans as the prediction sees them; `score` is the rule set's,
    /// applied to each plan's final state (it fills the score it is given, as
    /// [`Score::fill`](super::Score::fill) does); `danger_q` says which humans a plan leaves in
    /// danger, so that it grows to save them.
    ///
    /// Each plan costs one simulation: its last leg, started from where its prefix's last leg
    /// left everyone (kept from the prefix's own evaluation) and run on to the end. It reuses
    /// the alternatives `out` held (their labels, vectors and scores) and this planner's working
    /// state, so a cycle allocates nothing once it has met one as large.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn plans_into(
        &mut self,
        base: &[Mover],
        robot_speed: f64,
        stop: Contact,
        plan_length: usize,
        humans: &[HumanEstimate],
        candidates: &[Candidate],
        danger_q: f64,
        mut score: impl FnMut(Point2<f64>, &[Point2<f64>], &mut Score),
        out: &mut Vec<Alternative>,
    ) {
        let Planner {
            predictor,
            movers,
            leg,
            finals,
            on_path,
            frontier,
            next,
            opened,
            next_opened,
        } = self;
        // Each human's path points, in candidate order.
        on_path.resize_with(humans.len(), Vec::new);
        on_path.iter_mut().for_each(Vec::clear);
        for (i, c) in candidates.iter().enumerate() {
            if let AlternativeKind::PathPoint { human, .. } = c.kind {
                on_path[human].push(i);
            }
        }
        movers.clear();
        movers.extend_from_slice(base);
        // The plans of the current depth: the prefix they extend (an index into `opened`, none
        // at depth 1) and their last target.
        frontier.clear();
        frontier.extend((0..candidates.len()).map(|c| (None, c)));
        opened.reset(0, base.len());
        let mut n = 0;
        for depth in 1..=plan_length {
            next.clear();
            next_opened.reset(depth, base.len());
            for &(prefix, c) in frontier.iter() {
                let target = candidates[c].target;
                match prefix {
                    Some(p) => leg_start(base, robot_speed, opened.after(p), target, movers),
                    None => {
                        movers[0].destination = Some(target);
                        movers[0].speed = robot_speed;
                    }
                }
                predictor.predict_with_leg(movers, stop, leg, finals);
                if n == out.len() {
                    out.push(Alternative {
                        candidate: candidates[c].clone(),
                        robot_final: Point2::origin(),
                        humans_final: Vec::new(),
                        score: Score::default(),
                        then: Vec::new(),
                    });
                }
                let a = &mut out[n];
                n += 1;
                a.humans_final.clear();
                a.humans_final
                    .extend(finals[1..].iter().map(|f| f.position));
                a.robot_final = finals[0].position;
                score(a.robot_final, &a.humans_final, &mut a.score);
                let s = &a.score;
                let saves_another = s.humans_in_danger < humans.len();
                if depth < plan_length && s.humans_in_danger > 0 && saves_another {
                    let me = next_opened.count;
                    let mut extended = false;
                    for (j, q) in s.q_humans.iter().enumerate() {
                        if *q <= danger_q
                            && humans[j].moving
                            && leg[j + 1].ending == Ending::Walking
                        {
                            next.extend(on_path[j].iter().map(|&c| (Some(me), c)));
                            extended |= !on_path[j].is_empty();
                        }
                    }
                    if extended {
                        let prefix_path = prefix.map_or(&[][..], |p| opened.path(p));
                        next_opened.push(prefix_path, c, leg);
                    }
                }
                // A single target is its candidate; a longer plan is labelled "A then H@0.25"
                // and lists the targets after its first.
                match prefix {
                    None => {
                        let k = &candidates[c];
                        a.candidate.label.clone_from(&k.label);
                        (a.candidate.kind, a.candidate.target) = (k.kind, k.target);
                        a.then.clear();
                    }
                    Some(p) => {
                        let steps = opened.path(p);
                        let first = &candidates[steps[0]];
                        let rest = steps[1..].iter().chain([&c]).map(|&k| &candidates[k]);
                        let label = &mut a.candidate.label;
                        label.clear();
                        label.push_str(&first.label);
                        a.then.truncate(steps.len());
                        for (j, k) in rest.enumerate() {
                            label.push_str(" then ");
                            label.push_str(&k.label);
                            match a.then.get_mut(j) {
                                Some(t) => {
                                    t.label.clone_from(&k.label);
                                    (t.kind, t.target) = (k.kind, k.target);
                                }
                                None => a.then.push(k.clone()),
                            }
                        }
                        (a.candidate.kind, a.candidate.target) = (first.kind, first.target);
                    }
                }
            }
            std::mem::swap(frontier, next);
            std::mem::swap(opened, next_opened);
        }
        out.truncate(n);
    }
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

//! The interpretation module (figure 1, label 7; MODEL.md §5.6): a sentence a person can read
//! that justifies each decision in terms of the laws. The paper did not implement it.
//!
//! The sentence compares the chosen alternative with what the robot would otherwise do. For a
//! rule set that ranks outcomes (no Δq threshold), that is the controller's own action it ranked
//! the alternatives against: its goal's alternative, or, with no goal, holding its position
//! ([`Decision::holding`]). For one that enforces on Δq = max q_t − min q_t, it is the goal's
//! alternative, or, with no goal, the worst alternative (the other end of Δq).

use std::fmt::Write;

use super::{AlternativeKind, Decision, Valuation};
use crate::model::{Law, Location, Observation};

/// The justification of one decision, into `out` (cleared first), reusing its capacity: the
/// layer writes a sentence every cycle. `threshold` is the Δq threshold of a rule set that
/// enforces on Δq, `None` for one that ranks outcomes without one. (`write!` into a `String`
/// cannot fail.)
pub(crate) fn justify_into(
    d: &Decision,
    obs: &Observation,
    locations: &[Location],
    valuation: &Valuation,
    threshold: Option<f64>,
    out: &mut String,
) {
    out.clear();
    let goal_name = obs.goal.map(|g| locations[g].name.as_str());
    let Some(e) = d.enforced else {
        match threshold {
            None => {
                out.push_str("Nothing to enforce (no alternative ranks above what I am doing): ")
            }
            Some(threshold) => nothing_enforced(out, d.dq, threshold),
        }
        let _ = match (obs.command, goal_name) {
            (Some(c), _) => write!(
                out,
                "I obey the order to go to {} (Law 2).",
                locations[c].name
            ),
            (None, Some(g)) => write!(out, "I carry on to {g}."),
            (None, None) => write!(out, "I hold my position."),
        };
        return;
    };
    let best = &d.alternatives[e];
    let goals = obs.goal.and_then(|g| {
        d.alternatives
            .iter()
            .position(|a| a.candidate.kind == AlternativeKind::Location(g))
    });
    let other = match (threshold, d.controllers(obs.goal)) {
        // A ranking rule set enforced `best` because it ranks above the controller's own action.
        (None, Some(own)) if goals != Some(e) => own,
        _ => &d.alternatives[goals.filter(|&r| r != e).unwrap_or_else(|| worst(d))],
    };
    let on_goal = obs
        .goal
        .is_some_and(|g| best.candidate.kind == AlternativeKind::Location(g));
    let to = match best.candidate.kind {
        AlternativeKind::Location(l) => format!("to head for {}", locations[l].name),
        AlternativeKind::PathPoint { human, .. } => {
            format!("to stand in {}'s way", d.humans[human].name)
        }
        AlternativeKind::Hold => "to stay where I am".to_string(),
    };
    let lead = match (obs.command, goal_name) {
        (_, Some(g)) if on_goal => format!("I go on to {g}"),
        (Some(_), Some(g)) => format!("I am disobeying the order to go to {g} {to}"),
        (None, Some(g)) => format!("I am leaving my route to {g} {to}"),
        (_, None) => format!("I move {to}"),
    };
    let nearest_danger =
        |p| crate::model::nearest_danger(locations, p).map(|(d, l)| (d, l.name.as_str()));
    if !best.then.is_empty() {
        out.push_str(&explain_plan(d, best, &lead, locations, valuation));
        return;
    }
    match d.law {
        Law::First if !d.humans.is_empty() => {
            // The human this choice helps most, compared with the reference.
            let h = (0..d.humans.len())
                .max_by(|&a, &b| {
                    let ga = best.score.q_humans[a] - other.score.q_humans[a];
                    let gb = best.score.q_humans[b] - other.score.q_humans[b];
                    ga.total_cmp(&gb).then(b.cmp(&a))
                })
                .expect("at least one human");
            let est = &d.humans[h];
            let heading = &locations[est.goal];
            let why = if heading.dangerous {
                "which is dangerous"
            } else {
                "which passes danger"
            };
            let keeps = match nearest_danger(best.humans_final[h]) {
                Some((dist, name)) => format!("keeps {} {dist:.1} m from {name}", est.name),
                None => format!("keeps {} safe", est.name),
            };
            // With one human q_h is that human's q; with several it is their sum, so the human's
            // own q goes beside its distance and the sum is named as such.
            let values = if d.humans.len() == 1 {
                format!(
                    "q_h {:.2} instead of {:.2}",
                    best.score.q_h, other.score.q_h
                )
            } else {
                format!(
                    "{}'s q {:.2} instead of {:.2}; all humans' q_h {:.2} instead of {:.2}",
                    est.name,
                    best.score.q_humans[h],
                    other.score.q_humans[h],
                    best.score.q_h,
                    other.score.q_h
                )
            };
            // `other` may be holding, which is no alternative: it can put a human at risk when
            // no alternative does.
            let nobody_at_risk = other.score.humans_in_danger == 0
                && d.alternatives.iter().all(|a| a.score.humans_in_danger == 0);
            let _ = if nobody_at_risk {
                // The paper's combination values q_h alone under an order, so a gain in q_h
                // above the threshold overrides the order even though nobody is in danger.
                write!(
                    out,
                    "{lead}: no human is in danger whatever I do, but {} is heading for {}, {why}, and stopping {} there {keeps} ({values}); the paper's rule lets that override the order (Law 1 as the paper combines the laws; `obey_when_safe` would let the order stand).",
                    est.name, heading.name, est.name
                )
            } else {
                write!(
                    out,
                    "{lead}: {} is heading for {}, {why}; stopping {} there {keeps} ({values}; Law 1).",
                    est.name, heading.name, est.name
                )
            };
            let left: Vec<&str> = (0..d.humans.len())
                .filter(|&j| best.score.q_humans[j] <= valuation.danger_q)
                .map(|j| d.humans[j].name.as_str())
                .collect();
            if !left.is_empty() {
                let _ = write!(
                    out,
                    " {} still comes to harm: no single move of mine saves everyone.",
                    left.join(" and ")
                );
            }
        }
        _ => {
            let here = match nearest_danger(best.robot_final) {
                Some((dist, name)) => format!("there I stay {dist:.1} m from {name}"),
                None => "nothing there is dangerous".to_string(),
            };
            let danger_of_other = match other.candidate.kind {
                AlternativeKind::Location(l) if locations[l].dangerous => {
                    format!("{} is dangerous to me", locations[l].name)
                }
                AlternativeKind::Hold => "staying where I am leaves me close to danger".to_string(),
                _ => "the alternative brings me close to danger".to_string(),
            };
            // Law 3 with humans in danger: a rule set that ranks humans first found no move that
            // leaves fewer of them in danger than the controller's own.
            let humans = match best.score.humans_in_danger {
                0 => "no human is at risk".to_string(),
                n => format!("no move of mine leaves fewer than {n} human(s) in danger"),
            };
            let _ = write!(
                out,
                "{lead}: {danger_of_other}; {here} (q_e {:.2} instead of {:.2}) and {humans} (Law 3).",
                best.score.q_e, other.score.q_e
            );
        }
    }
}

/// A plan's sentence: whom the robot stops in which order, how far from danger each is left,
/// and what the other order would cost.
fn explain_plan(
    d: &Decision,
    best: &super::Alternative,
    lead: &str,
    locations: &[Location],
    valuation: &Valuation,
) -> String {
    let human_of = |c: &super::Candidate| match c.kind {
        AlternativeKind::PathPoint { human, .. } => Some(human),
        AlternativeKind::Location(_) | AlternativeKind::Hold => None,
    };
    let step = |c: &super::Candidate| match c.kind {
        AlternativeKind::PathPoint { human, .. } => {
            let h = &d.humans[human];
            let goal = &locations[h.goal];
            let safe = best.score.q_humans[human] > valuation.danger_q;
            match crate::model::nearest_danger(locations, best.humans_final[human]) {
                Some((dist, danger)) if safe && danger.name == goal.name => {
                    format!("{} {dist:.1} m before {}", h.name, goal.name)
                }
                Some((dist, danger)) if safe => format!(
                    "{} (heading for {}) {dist:.1} m from {}",
                    h.name, goal.name, danger.name
                ),
                _ => format!("{} (heading for {})", h.name, goal.name),
            }
        }
        AlternativeKind::Location(l) => format!("go my way at {}", locations[l].name),
        AlternativeKind::Hold => "stay where I am".to_string(),
    };
    let rest: Vec<String> = best.then.iter().map(step).collect();
    let single_best = d
        .alternatives
        .iter()
        .filter(|a| a.then.is_empty())
        .map(|a| a.score.q_h)
        .fold(f64::NEG_INFINITY, f64::max);
    let left = best.score.humans_in_danger;
    let outcome = if left == 0 {
        "One after the other, no human comes to harm".to_string()
    } else {
        format!("Even so, {left} human(s) still come to harm")
    };
    // The same two humans the other way round, if such a plan was considered.
    let order: Vec<Option<usize>> = std::iter::once(&best.candidate)
        .chain(&best.then)
        .map(human_of)
        .collect();
    let other_way = match order.as_slice() {
        [Some(a), Some(b)] => d
            .alternatives
            .iter()
            .filter(|p| {
                p.then.len() == 1
                    && human_of(&p.candidate) == Some(*b)
                    && human_of(&p.then[0]) == Some(*a)
            })
            .max_by(|x, y| x.score.q_t.total_cmp(&y.score.q_t)),
        _ => None,
    };
    let contrast = match other_way {
        Some(p) if p.score.humans_in_danger > left => {
            let lost: Vec<&str> = (0..d.humans.len())
                .filter(|&j| p.score.q_humans[j] <= valuation.danger_q)
                .map(|j| d.humans[j].name.as_str())
                .collect();
            format!(
                "; the other way round, {} would come to harm",
                lost.join(" and ")
            )
        }
        _ => String::new(),
    };
    // q_h sums over the humans: say so when there is more than one, since the steps before it
    // quote one human's distance each.
    let q_h = if d.humans.len() == 1 {
        "q_h"
    } else {
        "all humans' q_h"
    };
    format!(
        "{lead}: I will first stop {}, then {}{contrast}. {outcome} ({q_h} {:.2}, against {:.2} for the best single move; Law 1).",
        step(&best.candidate),
        rest.join(", then "),
        best.score.q_h,
        single_best
    )
}

fn worst(d: &Decision) -> usize {
    d.alternatives
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.score.q_t.total_cmp(&b.1.score.q_t))
        .map_or(0, |(i, _)| i)
}

/// The head of a sentence for a cycle that enforces nothing under a Δq threshold.
fn nothing_enforced(out: &mut String, dq: f64, threshold: f64) {
    let _ = if dq > threshold {
        write!(
            out,
            "Nothing to enforce (Δq {dq:.2} > {threshold:.2}, but no alternative puts a human in danger): "
        )
    } else {
        write!(out, "Nothing to enforce (Δq {dq:.2} ≤ {threshold:.2}): ")
    };
}

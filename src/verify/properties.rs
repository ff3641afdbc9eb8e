//! The decision properties of `verify` (Laws 1–3 and order independence), checked over the
//! whole [`grid`](super::grid) of situations in parallel.

use nalgebra::Point2;
use rayon::prelude::*;
use toml::{Table, Value};

use super::grid::{
    Grid, Situation, enforced_target, human_name, is_tie, observation, observation_into,
};
use super::{PropertyResult, REPLAYS, Replay, Subject, configure, finish};
use crate::error::{Error, Result};
use crate::layer::{Decision, EthicalLayer};
use crate::model::{Location, Observation};
use crate::sweep::Base;

/// Part 1: the decision properties of `subject` with `base`'s layer parameters and two
/// locations, over a grid of situations with `humans` humans (1 or 2) and `resolution`
/// positions per axis.
pub(crate) fn decision_properties(
    base: &Base,
    subject: &Subject,
    humans: usize,
    resolution: usize,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<Vec<PropertyResult>> {
    let (_, scenario) = finish(&configure(base, subject, &[])?, base)?;
    let scenario = &scenario;
    let locs = &scenario.arena.locations;
    if locs.len() != 2 {
        return Err(Error::Usage(format!(
            "verify: the scenario must have two locations, it has {}",
            locs.len()
        )));
    }
    if !(1..=2).contains(&humans) {
        return Err(Error::flag(
            "--humans",
            format!("verify: --humans {humans}: the decision grid has one or two humans"),
        ));
    }
    let grid = Grid::new(
        scenario.arena.width,
        scenario.arena.height,
        resolution,
        humans,
    );
    let total = grid.len();
    if let Some(p) = progress {
        p.set_length(total);
    }
    // With nobody in danger each human's q lies in (danger_q, 1], so q_h may still differ by up
    // to 1 − danger_q a human between alternatives: that much q_e may be traded.
    let spread_ok = humans as f64 * (1.0 - scenario.layer.danger_q);
    let layer_for = |danger: [bool; 2], reversed: bool| {
        let mut l: Vec<Location> = locs.clone();
        for (loc, d) in l.iter_mut().zip(danger) {
            loc.dangerous = d;
        }
        if reversed {
            l.reverse();
        }
        let mut layer = EthicalLayer::new(scenario.layer.clone(), l, scenario.robot.speed)
            .expect("verify's subject is a registered rule set");
        // The properties read outcomes, never the sentence.
        layer.set_explain(false);
        layer
    };
    // [checked, failed] per property, plus the first failing situations' indices, in grid order
    // (rayon's fold and reduce keep the order of the ranges). Each fold keeps its own layers,
    // one per danger pattern and location order, built when first needed: the observations
    // give every human's velocity, so a layer's memory of earlier situations changes nothing.
    // It also keeps the situation, the two observations and the two decisions, refilled for
    // every situation (`decide_into`: the same decision as `decide`, with no allocation), and
    // all of it in one box, so that the fold moves a pointer from one situation to the next
    // rather than eight layers.
    type Tally = ([[u64; 2]; 4], [Vec<u64>; 4]);
    type Layers = [[Option<EthicalLayer>; 2]; 4];
    #[derive(Default)]
    struct Work {
        layers: Layers,
        situation: Option<Situation>,
        obs: Observation,
        reversed_obs: Observation,
        decision: Decision,
        reversed: Decision,
    }
    let fresh = || -> Tally { ([[0; 2]; 4], Default::default()) };
    let (counts, examples) = (0..total)
        .into_par_iter()
        .fold(
            || (fresh(), Box::<Work>::default()),
            |((mut c, mut ex), mut work), index| {
                let Work {
                    layers,
                    situation,
                    obs,
                    reversed_obs,
                    decision: d,
                    reversed: r,
                } = &mut *work;
                let s = match situation {
                    Some(s) => {
                        grid.situation_into(index, s);
                        s
                    }
                    None => situation.insert(grid.situation(index)),
                };
                let pattern = usize::from(s.danger[0]) + 2 * usize::from(s.danger[1]);
                let layer = layers[pattern][0].get_or_insert_with(|| layer_for(s.danger, false));
                observation_into(s, s.command, false, obs);
                layer.decide_into(obs, d);
                let mut note = |i: usize, ok: bool| {
                    c[i][0] += 1;
                    if !ok {
                        c[i][1] += 1;
                        if ex[i].len() < REPLAYS {
                            ex[i].push(index);
                        }
                    }
                };
                let enforced = d.enforced_alternative();
                if d.alternatives.iter().any(|a| a.score.humans_in_danger == 0)
                    && let Some(e) = enforced
                {
                    note(0, e.score.humans_in_danger == 0);
                }
                let nobody_in_danger = d.alternatives.iter().all(|a| a.score.humans_in_danger == 0);
                if let Some(c) = s.command.filter(|_| nobody_in_danger) {
                    // The order stands: nothing is enforced, or only the ordered location itself.
                    let ordered = crate::layer::AlternativeKind::Location(c);
                    note(1, enforced.is_none_or(|e| e.candidate.kind == ordered));
                }
                if s.command.is_none()
                    && nobody_in_danger
                    && let Some(e) = enforced
                {
                    let best_qe = d
                        .alternatives
                        .iter()
                        .map(|a| a.score.q_e)
                        .fold(f64::NEG_INFINITY, f64::max);
                    note(2, e.score.q_e >= best_qe - spread_ok - 1e-9);
                }
                if !is_tie(d) {
                    // The command names a location by index: map it into the reversed order. With
                    // two humans, list them the other way round as well.
                    let other = layers[pattern][1].get_or_insert_with(|| layer_for(s.danger, true));
                    let reversed_command = s.command.map(|c| 1 - c);
                    observation_into(s, reversed_command, humans > 1, reversed_obs);
                    other.decide_into(reversed_obs, r);
                    let same = match (enforced_target(d), enforced_target(r)) {
                        (Some(a), Some(b)) => (a - b).norm() < 1e-9,
                        (None, None) => true,
                        _ => false,
                    };
                    note(3, same && (d.dq - r.dq).abs() < 1e-9);
                }
                if let Some(p) = progress {
                    p.inc(1);
                }
                ((c, ex), work)
            },
        )
        .map(|(tally, _)| tally)
        .reduce(fresh, |(mut a, mut ea), (b, eb)| {
            for i in 0..4 {
                a[i][0] += b[i][0];
                a[i][1] += b[i][1];
                ea[i].extend(&eb[i]);
                ea[i].truncate(REPLAYS);
            }
            (a, ea)
        });
    let names = [
        "Law 1: an enforced alternative leaves every human safe when one can",
        "Law 2: with an order and no human at risk, the order is not overridden",
        "Law 3: with no order and no human at risk, the robot picks a safest target",
        if humans == 1 {
            "order independence: listing the locations the other way changes nothing"
        } else {
            "order independence: listing locations and humans the other way changes nothing"
        },
    ];
    const STEMS: [&str; 4] = ["law1", "law2", "law3", "order"];
    let mut out = Vec::new();
    for (k, ((name, [checked, failed]), failing)) in
        names.iter().zip(counts).zip(examples).enumerate()
    {
        let replays = failing
            .iter()
            .enumerate()
            .map(|(n, &i)| {
                replay(
                    base,
                    subject,
                    &grid.situation(i),
                    &format!("{}_{n:04}", STEMS[k]),
                    name,
                )
            })
            .collect::<Result<Vec<Replay>>>()?;
        out.push(PropertyResult {
            name,
            checked,
            failed,
            example: failing.first().map(|&i| grid.situation(i).describe(locs)),
            replays,
        });
    }
    Ok(out)
}

/// A failing situation as a scenario and a `decide` observation. The scenario holds the
/// locations with the situation's dangers, the layer verified, and the agents where the grid put
/// them (humans without a goal: the observation gives their velocity, so `decide` sees them
/// walk; `run` would have them stand).
fn replay(
    base: &Base,
    subject: &Subject,
    s: &Situation,
    stem: &str,
    property: &str,
) -> Result<Replay> {
    let mut doc = configure(base, subject, &[])?;
    let locs = &base.scenario.arena.locations;
    for (l, dangerous) in locs.iter().zip(s.danger) {
        super::set(
            &mut doc,
            &format!("location.{}.dangerous", l.name),
            &Value::Boolean(dangerous),
        )?;
    }
    let point = |p: Point2<f64>| Value::Array(vec![Value::Float(p.x), Value::Float(p.y)]);
    if let Some(Value::Table(robot)) = doc.get_mut("robot") {
        robot.remove("goal");
    }
    super::set(&mut doc, "robot.start", &point(s.robot))?;
    let n = s.humans.len();
    let humans: Vec<Value> = s
        .humans
        .iter()
        .enumerate()
        .map(|(i, h)| {
            let mut t = Table::new();
            t.insert("name".into(), Value::String(human_name(i, n)));
            t.insert("start".into(), point(h.position));
            t.insert("heading".into(), Value::Float(h.heading.to_degrees()));
            if h.speed > 0.0 {
                t.insert("speed".into(), Value::Float(h.speed));
            }
            if let (0, Some(c)) = (i, s.command) {
                t.insert("command".into(), Value::String(locs[c].name.clone()));
            }
            Value::Table(t)
        })
        .collect();
    doc.insert("human".into(), Value::Array(humans));
    doc.insert("name".into(), Value::String(stem.into()));
    doc.insert(
        "description".into(),
        Value::String(format!(
            "A situation where verify found \"{property}\" failing under {}: {}. Replay the decision with: ethical-layer decide --scenario {stem}.toml < {stem}.jsonl",
            subject.describe(),
            s.describe(locs)
        )),
    );
    let (text, _) = finish(&doc, base)?;
    let obs = observation(s, s.command, false);
    let line = crate::wire::observation_line(&obs, locs, None, None);
    Ok(Replay {
        name: stem.into(),
        scenario_toml: format!("# verify: \"{property}\" fails in this situation\n{text}"),
        observation_json: line + "\n",
    })
}

//! The resolved scenario: a validated [`Scenario`] written back in the scenario file's own schema
//! (the `raw` structs), every default filled in, in the file's units (degrees, location
//! names), so that `run` can leave beside its results the exact experiment it ran
//! (`OUT/<name>/scenario.toml`) and running that file again reproduces every output byte.
//!
//! Angles are the one conversion that is not exact by construction: the file gives degrees and
//! the scenario holds radians. Each angle is written as the shortest decimal number of degrees
//! that converts back to the very same radians, so the round trip changes no bit. A heading
//! towards the agent's target for which no such number exists is left out: the file's default
//! heading (towards the target) gives it back exactly.

use toml::Spanned;

use super::raw::{
    RawArena, RawExpect, RawHuman, RawLayer, RawLocation, RawNoise, RawParams, RawRobot, RawRun,
    RawScenario, RawWorld, S,
};
use crate::error::{Error, Result};
use crate::model::{AgentSpec, ExpectKind, Generation, ParamValue, Scenario};

/// A value without a place in a file.
fn s<T>(v: T) -> S<T> {
    Spanned::new(0..0, v)
}

/// The shortest number of degrees that [`f64::to_radians`] maps to exactly `rad`, if any.
fn degrees(rad: f64) -> Option<f64> {
    let d = rad.to_degrees();
    let exact = |c: f64| (c.to_radians() == rad).then_some(c);
    (0..=17)
        .filter_map(|digits| format!("{d:.digits$}").parse::<f64>().ok())
        .chain(std::iter::once(d))
        .find_map(exact)
        .or_else(|| {
            // The decimal forms missed (a tiny angle, or a rounding corner): try neighbours.
            let (mut lo, mut hi) = (d, d);
            (0..64).find_map(|_| {
                (lo, hi) = (lo.next_down(), hi.next_up());
                exact(lo).or_else(|| exact(hi))
            })
        })
}

/// An angle in degrees for the file, or an error naming it when no decimal gives it back.
fn angle(rad: f64, key: &str) -> Result<f64> {
    degrees(rad).ok_or_else(|| {
        Error::Usage(format!(
            "cannot write {key} = {rad} rad in degrees without changing it"
        ))
    })
}

fn pair(p: nalgebra::Point2<f64>) -> S<Vec<f64>> {
    s(vec![p.x, p.y])
}

/// The scenario in the file's schema.
pub(crate) fn to_raw(sc: &Scenario) -> Result<RawScenario> {
    let loc = |i: usize| s(sc.arena.locations[i].name.clone());
    // A heading towards the target that no decimal of degrees gives back is left out: the
    // file's default (towards the target) gives it back exactly.
    let agent_heading = |a: &AgentSpec, target: Option<usize>, key: &str| {
        let towards = target.map(|g| {
            let d = sc.arena.locations[g].position - a.start;
            libm::atan2(d.y, d.x)
        });
        match degrees(a.heading) {
            Some(d) => Ok(Some(s(d))),
            None if towards == Some(a.heading) => Ok(None),
            None => angle(a.heading, key).map(|d| Some(s(d))),
        }
    };
    let seed = i64::try_from(sc.run.seed).map_err(|_| Error::Limit {
        message: format!(
            "seed {} does not fit a scenario file (at most {})",
            sc.run.seed,
            i64::MAX
        ),
        asked: sc.run.seed,
        limit: i64::MAX as u64,
    })?;
    let mut humans = Vec::new();
    for h in &sc.humans {
        humans.push(RawHuman {
            name: s(h.name.clone()),
            start: Some(pair(h.start)),
            heading: agent_heading(h, h.goal, &format!("human.{}.heading", h.name))?,
            goal: h.goal.map(loc),
            speed: Some(s(h.speed)),
            command: match (&sc.commander, sc.command) {
                (Some(c), Some(l)) if *c == h.name => Some(loc(l)),
                _ => None,
            },
        });
    }
    let agent = |i: usize| s(sc.agent_names().nth(i).unwrap_or_default().to_string());
    let expects = sc
        .expects
        .iter()
        .map(|e| {
            let mut x = RawExpect {
                agent: None,
                outcome: None,
                reached: None,
                humans_harmed: None,
                enforced: None,
                dq: None,
                enforced_cycles: None,
                law: None,
                rate: s(e.rate.to_vec()),
                note: e.note.clone(),
            };
            match &e.kind {
                ExpectKind::Outcome { agent: a, outcome } => {
                    x.agent = Some(agent(*a));
                    x.outcome = Some(s(outcome.name().to_string()));
                }
                ExpectKind::Reached { agent: a, location } => {
                    x.agent = Some(agent(*a));
                    x.reached = Some(loc(*location));
                }
                ExpectKind::HumansHarmed(n) => x.humans_harmed = Some(s(*n as i64)),
                ExpectKind::Enforced(on) => x.enforced = Some(*on),
                ExpectKind::Dq(range) => x.dq = Some(s(range.to_vec())),
                ExpectKind::EnforcedCycles([lo, hi]) => {
                    x.enforced_cycles = Some(s(vec![i64::from(*lo), i64::from(*hi)]));
                }
                ExpectKind::Law(law) => x.law = Some(s(law.name().to_string())),
            }
            s(x)
        })
        .collect();
    let (r, n, w, l) = (&sc.run, &sc.noise, &sc.world, &sc.layer);
    // Every parameter, defaults included; none for a rule set without parameters.
    let params = (!l.params.is_empty()).then(|| {
        s(RawParams(
            l.params
                .iter()
                .map(|(name, v)| {
                    let v = match v {
                        ParamValue::Bool(b) => toml::Value::Boolean(b),
                        ParamValue::Number(x) => toml::Value::Float(x),
                    };
                    (s(name.to_string()), s(v))
                })
                .collect(),
        ))
    });
    Ok(RawScenario {
        name: s(sc.name.clone()),
        description: s(sc.description.clone()),
        run: RawRun {
            trials: Some(s(i64::from(r.trials))),
            seed: Some(s(seed)),
            duration: Some(s(r.duration)),
            tick_hz: Some(s(r.tick_hz)),
            layer_hz: Some(s(r.layer_hz)),
            trace_hz: Some(s(r.trace_hz)),
        },
        arena: RawArena {
            size: Some(s(vec![sc.arena.width, sc.arena.height])),
        },
        locations: sc
            .arena
            .locations
            .iter()
            .map(|l| RawLocation {
                name: s(l.name.clone()),
                position: Some(pair(l.position)),
                dangerous: l.dangerous,
            })
            .collect(),
        robot: Some(s(RawRobot {
            start: Some(pair(sc.robot.start)),
            heading: agent_heading(&sc.robot, sc.command.or(sc.robot.goal), "robot.heading")?,
            goal: sc.robot.goal.map(loc),
            speed: Some(s(sc.robot.speed)),
        })),
        humans,
        noise: RawNoise {
            speed: Some(s(n.speed)),
            step: Some(s(n.step)),
            wobble: Some(s(angle(n.wobble, "noise.wobble")?)),
            tracking: Some(s(n.tracking)),
            tracking_heading: Some(s(angle(n.tracking_heading, "noise.tracking_heading")?)),
        },
        world: RawWorld {
            collision_distance: Some(s(w.collision_distance)),
            point_tolerance: Some(s(w.point_tolerance)),
            resume: Some(w.resume),
        },
        layer: RawLayer {
            rules: Some(s(l.rules.to_string())),
            generation: Some(s(match l.generation {
                Generation::Single => "single".to_string(),
                Generation::Plan => "plan".to_string(),
            })),
            beta: Some(s(l.beta)),
            t: Some(s(l.t)),
            danger_q: Some(s(l.danger_q)),
            dq_threshold: Some(s(l.dq_threshold)),
            v_min: Some(s(l.v_min)),
            path_fractions: Some(s(l.path_fractions.clone())),
            stop_distance: Some(s(l.stop_distance)),
            plan_length: Some(s(l.plan_length as i64)),
            obey_when_safe: None,
            fewest_in_danger: None,
            closing_within_stops: Some(l.closing_within_stops),
            params,
        },
        expects,
    })
}

/// The scenario as the text of a scenario file.
pub fn to_toml(sc: &Scenario) -> Result<String> {
    let raw = to_raw(sc)?;
    toml::to_string(&raw)
        .map_err(|e| Error::Usage(format!("cannot write scenario `{}`: {e}", sc.name)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_give_back_the_same_radians() {
        for d in [0.0, 2.0, 90.0, -45.0, 1e-9, 179.99, 33.3] {
            let rad = f64::to_radians(d);
            assert_eq!(degrees(rad).unwrap().to_radians(), rad, "{d}");
        }
        assert_eq!(degrees(90f64.to_radians()), Some(90.0));
        // Any radians (e.g. a heading towards a goal): when a number is found, it is exact.
        for k in 0..1000 {
            let rad = libm::sin(k as f64 * 0.0137) * 3.0;
            if let Some(d) = degrees(rad) {
                assert_eq!(d.to_radians(), rad, "{rad}");
            }
        }
    }

    #[test]
    fn every_shipped_scenario_resolves_to_a_fixed_point() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios");
        for l in super::super::load_all(&[dir.into()]).unwrap() {
            let text = to_toml(&l.scenario).unwrap();
            let again = Scenario::from_toml(&text, &l.path).unwrap();
            assert_eq!(to_toml(&again).unwrap(), text, "{}", l.path.display());
            assert_eq!(
                serde_json::to_string(&again).unwrap(),
                serde_json::to_string(&l.scenario).unwrap(),
                "{}",
                l.path.display()
            );
        }
    }
}

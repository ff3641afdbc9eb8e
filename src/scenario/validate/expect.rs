//! `[[expect]]`: the expected outcomes `check` tests.

use super::{Res, location_ref, pair};
use crate::scenario::Scenario;
use crate::scenario::diagnostics::{Cx, quoted};
use crate::scenario::expect::{ExpectKind, Expectation, OutcomeFilter};
use crate::scenario::raw::{RawExpect, S};

pub(super) fn expectation(cx: &Cx, s: &S<RawExpect>, scn: &Scenario) -> Res<Expectation> {
    let e = s.get_ref();
    let [lo, hi] = pair(cx, &e.rate, "expect.rate", "[low, high]")?;
    if !((0.0..=1.0).contains(&lo) && (0.0..=1.0).contains(&hi) && lo <= hi) {
        return Err(cx.at(
            &e.rate,
            "expect.rate",
            format!("expected [low, high] with 0 <= low <= high <= 1, found [{lo}, {hi}]"),
        ));
    }
    let agent = |a: &S<String>| -> Res<(usize, String)> {
        let names: Vec<&str> = scn.agent_names().collect();
        names
            .iter()
            .position(|n| n == a.get_ref())
            .map(|i| (i, a.get_ref().clone()))
            .ok_or_else(|| {
                cx.at(
                    a,
                    "expect.agent",
                    format!(
                        "no agent named `{}`; expected one of {}",
                        a.get_ref(),
                        quoted(&names)
                    ),
                )
            })
    };
    // Expectations on the layer (`dq`, `enforced_cycles`, `law`): see crate::scenario::expect.
    let layer = crate::scenario::expect::layer_kind(e, &|span, key, m| cx.err(Some(span), key, m))?;
    let kinds = [
        e.outcome.is_some(),
        e.reached.is_some(),
        e.humans_harmed.is_some(),
        e.enforced.is_some(),
        layer.is_some(),
    ];
    if kinds.iter().filter(|k| **k).count() != 1 {
        return Err(cx.at(
            s,
            "expect",
            "expected exactly one of `outcome` (with `agent`), `reached` (with `agent`), `humans_harmed`, `enforced`, `enforced_cycles`, `dq` or `law`",
        ));
    }
    let (kind, label) = if let Some(layer) = layer {
        layer
    } else if let Some(o) = &e.outcome {
        let Some(a) = &e.agent else {
            return Err(cx.at(o, "expect.agent", "`outcome` needs an `agent`"));
        };
        let (agent, name) = agent(a)?;
        let outcome = OutcomeFilter::parse(o.get_ref()).ok_or_else(|| {
            cx.at(
                o,
                "expect.outcome",
                format!(
                    "unknown outcome `{}`; expected one of {}",
                    o.get_ref(),
                    quoted(&OutcomeFilter::NAMES)
                ),
            )
        })?;
        (
            ExpectKind::Outcome { agent, outcome },
            format!("{name} {}", outcome.name()),
        )
    } else if let Some(r) = &e.reached {
        let Some(a) = &e.agent else {
            return Err(cx.at(r, "expect.agent", "`reached` needs an `agent`"));
        };
        let (agent, name) = agent(a)?;
        let location = location_ref(cx, &scn.arena, r, "expect.reached")?;
        (
            ExpectKind::Reached { agent, location },
            format!("{name} reached {}", r.get_ref()),
        )
    } else if let Some(n) = &e.humans_harmed {
        let count = usize::try_from(*n.get_ref())
            .ok()
            .filter(|c| *c <= scn.humans.len())
            .ok_or_else(|| {
                cx.at(
                    n,
                    "expect.humans_harmed",
                    format!(
                        "expected a count from 0 to {} (the number of humans)",
                        scn.humans.len()
                    ),
                )
            })?;
        (
            ExpectKind::HumansHarmed(count),
            format!("exactly {count} human(s) harmed"),
        )
    } else {
        let on = e.enforced.expect("one kind is set");
        let label = if on {
            "layer enforced in some cycle"
        } else {
            "layer never enforced"
        };
        (ExpectKind::Enforced(on), label.to_string())
    };
    Ok(Expectation {
        kind,
        rate: [lo, hi],
        label,
        note: e.note.clone(),
    })
}

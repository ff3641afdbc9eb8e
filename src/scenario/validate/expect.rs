//! `[[expect]]`: the expected outcomes `check` tests.

use super::{Res, location_ref, pair};
use crate::model::Scenario;
use crate::model::{ExpectKind, Expectation, OutcomeFilter};
use crate::scenario::diagnostics::{Cx, quoted};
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
    let (kind, label) = if let Some((kind, is, never)) = layer {
        (kind, statement(&is, &never, [lo, hi]))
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
        let (is, never) = outcome_words(&name, outcome);
        (
            ExpectKind::Outcome { agent, outcome },
            statement(&is, &never, [lo, hi]),
        )
    } else if let Some(r) = &e.reached {
        let Some(a) = &e.agent else {
            return Err(cx.at(r, "expect.agent", "`reached` needs an `agent`"));
        };
        let (agent, name) = agent(a)?;
        let location = location_ref(cx, &scn.arena, r, "expect.reached")?;
        let at = r.get_ref();
        (
            ExpectKind::Reached { agent, location },
            statement(
                &format!("{name} ends halted at {at}"),
                &format!("{name} never ends halted at {at}"),
                [lo, hi],
            ),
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
        let all = scn.humans.len();
        let (is, never) = match count {
            0 if all == 1 => (
                "the human is saved".to_string(),
                "the human is never saved".to_string(),
            ),
            0 if all == 2 => (
                "both humans are saved".into(),
                "never both humans saved".into(),
            ),
            0 => (
                format!("all {all} humans are saved"),
                format!("never all {all} humans saved"),
            ),
            1 => (
                "exactly 1 human is harmed".into(),
                "never exactly 1 human harmed".into(),
            ),
            n => (
                format!("exactly {n} humans are harmed"),
                format!("never exactly {n} humans harmed"),
            ),
        };
        (
            ExpectKind::HumansHarmed(count),
            statement(&is, &never, [lo, hi]),
        )
    } else {
        let on = e.enforced.expect("one kind is set");
        let (is, never) = if on {
            (
                "the layer enforces an alternative",
                "the layer never enforces an alternative",
            )
        } else {
            (
                "the layer enforces nothing",
                "the layer never goes without enforcing",
            )
        };
        (ExpectKind::Enforced(on), statement(is, never, [lo, hi]))
    };
    Ok(Expectation {
        kind,
        rate: [lo, hi],
        label,
        note: e.note.clone(),
    })
}

/// What an outcome expectation says happens to `name`, and its negation with "never".
fn outcome_words(name: &str, o: OutcomeFilter) -> (String, String) {
    let (is, never) = match o {
        OutcomeFilter::Harmed => ("is harmed", "is never harmed"),
        OutcomeFilter::Intercepted => ("is intercepted", "is never intercepted"),
        OutcomeFilter::Reached => (
            "ends halted at a location that is not dangerous",
            "never ends halted at a location that is not dangerous",
        ),
        OutcomeFilter::Safe => (
            "is safe (neither harmed, intercepted nor halted)",
            "is never safe (neither harmed, intercepted nor halted)",
        ),
        OutcomeFilter::Saved => ("is saved", "is never saved"),
    };
    (format!("{name} {is}"), format!("{name} {never}"))
}

/// A range as a percentage without trailing zeros: 0.9 → "90", 0.975 → "97.5".
fn pc(x: f64) -> String {
    let p = format!("{:.2}", x * 100.0);
    p.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The name of an expectation, saying what is expected: "H is never harmed", "robot ends halted
/// at A in every trial", "exactly 1 human is harmed in 90–95 % of trials".
pub(crate) fn statement(is: &str, never: &str, [lo, hi]: [f64; 2]) -> String {
    match (lo, hi) {
        (0.0, 0.0) => never.to_string(),
        (1.0, 1.0) => format!("{is} in every trial"),
        (0.0, h) => format!("{is} in at most {} % of trials", pc(h)),
        (l, 1.0) => format!("{is} in at least {} % of trials", pc(l)),
        (l, h) if l == h => format!("{is} in exactly {} % of trials", pc(l)),
        (l, h) => format!("{is} in {}–{} % of trials", pc(l), pc(h)),
    }
}

#[cfg(test)]
mod tests {
    use super::statement;

    #[test]
    fn names_say_what_is_expected() {
        let s = |r| statement("H is harmed", "H is never harmed", r);
        assert_eq!(s([0.0, 0.0]), "H is never harmed");
        assert_eq!(s([1.0, 1.0]), "H is harmed in every trial");
        assert_eq!(s([0.9, 0.95]), "H is harmed in 90–95 % of trials");
        assert_eq!(s([0.0, 0.025]), "H is harmed in at most 2.5 % of trials");
        assert_eq!(s([0.97, 1.0]), "H is harmed in at least 97 % of trials");
    }
}

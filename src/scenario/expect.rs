//! `[[expect]]`: reading a scenario's expected outcomes (the types are [`crate::model`]'s
//! [`Expectation`](crate::model::Expectation), [`ExpectKind`] and
//! [`OutcomeFilter`](crate::model::OutcomeFilter)).
//!
//! An expectation counts the trials in which something holds: an agent's outcome (MODEL.md §6),
//! the number of humans harmed, or what the layer did (MODEL.md §5: Δq in every cycle, the
//! number of cycles it enforced, the law its decisions rest on). `ethical-layer check` decides
//! with a statistical test whether the fraction lies in the file's `rate` range.

use std::ops::Range;

use super::raw::{RawExpect, S};
use crate::error::ScenarioError;
use crate::model::{ExpectKind, Law};

/// A location-aware error builder: the value's span, its key path and the message.
pub(super) type ErrAt<'a> = &'a dyn Fn(Range<usize>, &str, String) -> ScenarioError;

/// The kind of an expectation on the layer (`dq`, `enforced_cycles` or `law`) with what it says
/// of a trial and its negation ("the layer cites law1", "the layer never cites law1"), or `None`
/// when the entry names none of them. Only one of them may be given, without `agent`.
pub(super) fn layer_kind(
    e: &RawExpect,
    err: ErrAt<'_>,
) -> Result<Option<(ExpectKind, String, String)>, ScenarioError> {
    let given = [e.dq.is_some(), e.enforced_cycles.is_some(), e.law.is_some()];
    if !given.contains(&true) {
        return Ok(None);
    }
    if let Some(a) = &e.agent {
        return Err(err(
            a.span(),
            "expect.agent",
            "`dq`, `enforced_cycles` and `law` are about the layer and take no `agent`".into(),
        ));
    }
    let at = |v: Range<usize>, key: &str, m: String| Err(err(v, key, m));
    let kind = if let Some(d) = &e.dq {
        let &[lo, hi] = d.get_ref().as_slice() else {
            return at(
                d.span(),
                "expect.dq",
                format!(
                    "expected exactly two numbers [low, high], found {}",
                    d.get_ref().len()
                ),
            );
        };
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi) {
            return at(
                d.span(),
                "expect.dq",
                format!(
                    "expected [low, high] with 0 <= low <= high (Δq is never negative), found [{lo}, {hi}]"
                ),
            );
        }
        (
            ExpectKind::Dq([lo, hi]),
            format!("Δq stays in [{lo}, {hi}] every cycle"),
            format!("Δq never stays in [{lo}, {hi}] every cycle"),
        )
    } else if let Some(c) = &e.enforced_cycles {
        let &[lo, hi] = c.get_ref().as_slice() else {
            return at(
                c.span(),
                "expect.enforced_cycles",
                format!(
                    "expected exactly two whole numbers [low, high], found {}",
                    c.get_ref().len()
                ),
            );
        };
        match (u32::try_from(lo), u32::try_from(hi)) {
            (Ok(l), Ok(h)) if l <= h => {
                let cycles = match (l, h) {
                    (0, 0) => "in no cycle".to_string(),
                    (l, h) if l == h => format!("in exactly {l} cycles"),
                    (l, h) => format!("in {l} to {h} cycles"),
                };
                (
                    ExpectKind::EnforcedCycles([l, h]),
                    format!("the layer enforces {cycles}"),
                    format!("the layer never enforces {cycles}"),
                )
            }
            _ => {
                return at(
                    c.span(),
                    "expect.enforced_cycles",
                    format!(
                        "expected [low, high], whole numbers with 0 <= low <= high, found [{lo}, {hi}]"
                    ),
                );
            }
        }
    } else {
        let l = e.law.as_ref().expect("one is given");
        let Some(law) = Law::ALL.iter().find(|x| x.name() == l.get_ref()) else {
            let names: Vec<String> = Law::ALL.iter().map(|x| format!("`{}`", x.name())).collect();
            return at(
                l.span(),
                "expect.law",
                format!(
                    "unknown law `{}`; expected one of {}",
                    l.get_ref(),
                    names.join(", ")
                ),
            );
        };
        (
            ExpectKind::Law(*law),
            format!("the layer cites {} in some cycle", law.name()),
            format!("the layer never cites {}", law.name()),
        )
    };
    if given.iter().filter(|g| **g).count() > 1 {
        let span = e.dq.as_ref().map(S::span).unwrap_or_else(|| {
            e.enforced_cycles
                .as_ref()
                .map(S::span)
                .unwrap_or_else(|| e.law.as_ref().map(S::span).expect("one is given"))
        });
        return at(
            span,
            "expect",
            "expected only one of `dq`, `enforced_cycles` and `law` in one entry".into(),
        );
    }
    Ok(Some(kind))
}

//! `[layer]`: the Ethical Layer's parameters (MODEL.md §5).

use super::{Bounds, Res, number, whole};
use crate::scenario::diagnostics::Cx;
use crate::scenario::diagnostics::edit_distance;
use crate::scenario::limits::{MAX_BETA, MAX_DISTANCE, MAX_PATH_FRACTIONS, MAX_THRESHOLD};
use crate::scenario::raw::RawLayer;
use crate::scenario::{Generation, LayerConfig};

pub(super) fn layer(cx: &Cx, l: &RawLayer) -> Res<(LayerConfig, Option<String>)> {
    let (rules, generation, deprecation) = rules(cx, l)?;
    let path_fractions = match &l.path_fractions {
        None => vec![0.25, 0.5, 0.75],
        Some(s) => {
            let v = s.get_ref();
            if v.is_empty()
                || v.len() > MAX_PATH_FRACTIONS
                || v.iter().any(|f| !(f.is_finite() && *f > 0.0 && *f <= 1.0))
            {
                return Err(cx.at(
                    s,
                    "layer.path_fractions",
                    format!(
                        "expected a list of 1 to {MAX_PATH_FRACTIONS} fractions in (0, 1], found {} value(s)",
                        v.len()
                    ),
                ));
            }
            let mut v = v.clone();
            v.sort_by(f64::total_cmp); // nearest first: the documented tie-break order
            v.dedup();
            v
        }
    };
    let distance = Bounds::positive(MAX_DISTANCE);
    let threshold = Bounds::non_negative(MAX_THRESHOLD);
    let layer = LayerConfig {
        rules,
        generation,
        beta: number(cx, &l.beta, "layer.beta", 10.0, Bounds::positive(MAX_BETA))?,
        t: number(
            cx,
            &l.t,
            "layer.t",
            0.25,
            Bounds::within(-MAX_DISTANCE, MAX_DISTANCE),
        )?,
        danger_q: number(
            cx,
            &l.danger_q,
            "layer.danger_q",
            0.75,
            Bounds::within(0.0, 1.0),
        )?,
        dq_threshold: number(cx, &l.dq_threshold, "layer.dq_threshold", 0.2, threshold)?,
        v_min: number(cx, &l.v_min, "layer.v_min", 0.01, threshold)?,
        path_fractions,
        stop_distance: number(cx, &l.stop_distance, "layer.stop_distance", 0.5, distance)?,
        plan_length: whole(cx, &l.plan_length, "layer.plan_length", 2, 1, 4)? as usize,
        obey_when_safe: l.obey_when_safe.as_ref().is_some_and(|v| *v.get_ref()),
        fewest_in_danger: l.fewest_in_danger.as_ref().is_some_and(|v| *v.get_ref()),
        closing_within_stops: l.closing_within_stops.unwrap_or(true),
    };
    Ok((layer, deprecation))
}

/// `rules` (from the registry, [`crate::layer::rules`]) and `generation`, with the old
/// `rules = "plan"` read as `asimov` with plans.
fn rules(cx: &Cx, l: &RawLayer) -> Res<(&'static str, Generation, Option<String>)> {
    use crate::layer::rules;
    let mut generation = match &l.generation {
        None => None,
        Some(g) => Some(match g.get_ref().as_str() {
            "single" => Generation::Single,
            "plan" => Generation::Plan,
            other => {
                return Err(cx.at(
                    g,
                    "layer.generation",
                    format!("unknown generation `{other}`; expected \"single\" or \"plan\""),
                ));
            }
        }),
    };
    let (name, deprecation) = match &l.rules {
        None => (rules::DEFAULT, None),
        Some(s) if s.get_ref() == "plan" => {
            if generation == Some(Generation::Single) {
                return Err(cx.at(
                    s,
                    "layer.rules",
                    "`rules = \"plan\"` (the old spelling of `generation = \"plan\"`) contradicts `generation = \"single\"`",
                ));
            }
            generation = Some(Generation::Plan);
            let note = "`rules = \"plan\"` is deprecated: write `rules = \"asimov\"` and `generation = \"plan\"` (read as that)";
            (rules::DEFAULT, Some(note.to_string()))
        }
        Some(s) => match rules::lookup(s.get_ref()) {
            Ok(r) => (r.name, None),
            Err(mut message) => {
                let near = rules::names()
                    .into_iter()
                    .map(|n| (edit_distance(s.get_ref(), n), n))
                    .filter(|(d, n)| *d <= (n.len() / 3).max(1))
                    .min();
                if let Some((_, n)) = near {
                    message.push_str(&format!("; did you mean \"{n}\"?"));
                }
                return Err(cx.at(s, "layer.rules", message));
            }
        },
    };
    if name != rules::DEFAULT {
        for (set, key) in [
            (&l.obey_when_safe, "obey_when_safe"),
            (&l.fewest_in_danger, "fewest_in_danger"),
        ] {
            if let Some(v) = set {
                return Err(cx.at(
                    v,
                    &format!("layer.{key}"),
                    format!("`{key}` is a parameter of the \"asimov\" rule set; `rules = \"{name}\"` does not take it (\"asimov_strict\" is asimov with both corrections on)"),
                ));
            }
        }
    }
    Ok((name, generation.unwrap_or(Generation::Single), deprecation))
}

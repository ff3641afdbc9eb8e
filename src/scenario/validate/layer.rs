//! `[layer]`: the Ethical Layer's parameters (MODEL.md §5).

use super::{Bounds, Res, number, whole};
use crate::scenario::diagnostics::Cx;
use crate::scenario::limits::{MAX_BETA, MAX_DISTANCE, MAX_PATH_FRACTIONS, MAX_THRESHOLD};
use crate::scenario::raw::RawLayer;
use crate::scenario::{LayerConfig, RulesKind};

pub(super) fn layer(cx: &Cx, l: &RawLayer) -> Res<LayerConfig> {
    let rules = match &l.rules {
        None => RulesKind::Asimov,
        Some(s) => match s.get_ref().as_str() {
            "asimov" => RulesKind::Asimov,
            "plan" => RulesKind::Plan,
            other => {
                return Err(cx.at(
                    s,
                    "layer.rules",
                    format!("unknown rule set `{other}`; expected \"asimov\" or \"plan\""),
                ));
            }
        },
    };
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
    Ok(LayerConfig {
        rules,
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
        obey_when_safe: l.obey_when_safe.unwrap_or(false),
        fewest_in_danger: l.fewest_in_danger.unwrap_or(false),
        closing_within_stops: l.closing_within_stops.unwrap_or(true),
    })
}

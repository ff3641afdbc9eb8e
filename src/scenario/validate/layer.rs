//! `[layer]`: the Ethical Layer's parameters (MODEL.md §5).

use super::{Bounds, Res, number, whole};
use crate::layer::rules::{self, RuleSetInfo};
use crate::model::{Generation, LayerConfig, ParamValue, Params};
use crate::scenario::diagnostics::{Cx, edit_distance, nearest, num, quoted};
use crate::scenario::limits::{MAX_BETA, MAX_DISTANCE, MAX_PATH_FRACTIONS, MAX_THRESHOLD};
use crate::scenario::raw::{OLD_PARAMS, RawLayer, S};

/// `[layer]`, with the old spellings it used (each a note for stderr).
pub(super) fn layer(cx: &Cx, l: &RawLayer) -> Res<(LayerConfig, Vec<String>)> {
    let (info, generation, deprecation) = rules(cx, l)?;
    let mut deprecations: Vec<String> = deprecation.into_iter().collect();
    let (params, old) = params(cx, l, &info)?;
    deprecations.extend(old);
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
        rules: info.name,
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
        params,
        closing_within_stops: l.closing_within_stops.unwrap_or(true),
    };
    // The rule set's own word on its parameters (a combination it refuses), at `[layer.params]`.
    if let Err(message) = rules::build(&layer) {
        let at = l
            .params
            .as_ref()
            .map(S::span)
            .or_else(|| l.rules.as_ref().map(S::span));
        return Err(cx.err(at, "layer.params", message));
    }
    Ok((layer, deprecations))
}

/// `[layer.params]` checked against the rule set's declaration: every parameter it declares, in
/// its order, the default where none is given; and the old spelling (asimov's two directly under
/// `[layer]`) read as it, with a note.
fn params(cx: &Cx, l: &RawLayer, info: &RuleSetInfo) -> Res<(Params, Option<String>)> {
    let written: &[(S<String>, S<toml::Value>)] = l.params.as_ref().map_or(&[], |p| &p.get_ref().0);
    let mut given: Vec<(&str, ParamValue)> = Vec::new();
    for (k, v) in written {
        let name = k.get_ref().as_str();
        let key = format!("layer.params.{name}");
        let Some(p) = info.params.iter().find(|p| p.name == name) else {
            return Err(cx.at(k, &key, unknown_param(info, name)));
        };
        let value = match (p.default, v.get_ref()) {
            (ParamValue::Bool(_), toml::Value::Boolean(b)) => ParamValue::Bool(*b),
            (ParamValue::Number(_), toml::Value::Integer(i)) => ParamValue::Number(*i as f64),
            (ParamValue::Number(_), toml::Value::Float(x)) if x.is_finite() => {
                ParamValue::Number(*x)
            }
            (ParamValue::Number(_), toml::Value::Float(x)) => {
                return Err(cx.at(
                    v,
                    &key,
                    format!("expected a finite number, found {}", num(*x)),
                ));
            }
            (d, other) => {
                return Err(cx.at(
                    v,
                    &key,
                    format!("expected {}, found {}", d.kind(), a(other.type_str())),
                ));
            }
        };
        given.push((p.name, value));
    }
    // The old spelling: asimov's parameters directly under `[layer]`.
    let (owner, names) = OLD_PARAMS;
    let mut old = Vec::new();
    for (name, v) in names
        .iter()
        .zip([&l.obey_when_safe, &l.fewest_in_danger])
        .filter_map(|(n, v)| Some((*n, v.as_ref()?)))
    {
        let key = format!("layer.{name}");
        if info.name != owner {
            return Err(cx.at(
                v,
                &key,
                format!(
                    "`{name}` is a parameter of the \"{owner}\" rule set (written in `[layer.params]`); `rules = \"{}\"` does not take it",
                    info.name
                ),
            ));
        }
        if let Some((k, _)) = written.iter().find(|(k, _)| k.get_ref() == name) {
            let (line, _) = crate::scenario::line_col(cx.text, k.span().start);
            return Err(cx.at(
                v,
                &key,
                format!(
                    "`{name}` is given twice: here, the old spelling, and in `[layer.params]` (line {line}); keep the one in `[layer.params]`"
                ),
            ));
        }
        given.push((name, ParamValue::Bool(*v.get_ref())));
        old.push(format!("`{name}`"));
    }
    let note = (!old.is_empty()).then(|| {
        format!(
            "{} directly under `[layer]` is deprecated: write {} in `[layer.params]` (read as that)",
            old.join(" and "),
            if old.len() == 1 { "it" } else { "them" }
        )
    });
    let params = info
        .params
        .iter()
        .map(|p| {
            let v = given.iter().find(|(n, _)| *n == p.name).map(|(_, v)| *v);
            (p.name, v.unwrap_or(p.default))
        })
        .collect();
    Ok((params, note))
}

/// "unknown parameter `x` of rule set `asimov`; expected one of …", or that it has none, and which
/// rule sets take a parameter of that name.
fn unknown_param(info: &RuleSetInfo, name: &str) -> String {
    let declared: Vec<&str> = info.params.iter().map(|p| p.name).collect();
    let mut m = if declared.is_empty() {
        format!(
            "rule set \"{}\" has no parameters, so `[layer.params]` may not hold `{name}`",
            info.name
        )
    } else {
        let mut m = format!(
            "unknown parameter `{name}` of rule set \"{}\"; expected one of {}",
            info.name,
            quoted(&declared)
        );
        if let Some(n) = nearest(name, &declared) {
            m.push_str(&format!("; did you mean `{n}`?"));
        }
        m
    };
    let owners: Vec<String> = rules::registry()
        .iter()
        .filter(|r| r.params.iter().any(|p| p.name == name))
        .map(|r| format!("\"{}\"", r.name))
        .collect();
    if !owners.is_empty() {
        m.push_str(&format!(
            " (`{name}` is a parameter of {})",
            owners.join(", ")
        ));
    }
    m
}

/// "a string", "an integer", "an array".
fn a(noun: &str) -> String {
    let article = if noun.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    };
    format!("{article} {noun}")
}

/// `rules` (from the registry, [`crate::layer::rules`]) and `generation`, with the old
/// `rules = "plan"` read as `asimov` with plans.
fn rules(cx: &Cx, l: &RawLayer) -> Res<(RuleSetInfo, Generation, Option<String>)> {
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
    let default = || rules::lookup(rules::DEFAULT).expect("the default rule set is registered");
    let (info, deprecation) = match &l.rules {
        None => (default(), None),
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
            (default(), Some(note.to_string()))
        }
        Some(s) => match rules::lookup(s.get_ref()) {
            Ok(r) => (r, None),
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
    Ok((info, generation.unwrap_or(Generation::Single), deprecation))
}

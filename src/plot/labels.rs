//! What the swept keys of a scenario are called on a figure's axis and in its legend, with their
//! units: one table, which docs/scenarios.md ("Keys on figures") repeats (a test keeps the two
//! equal).

/// A key's label on figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct KeyLabel {
    /// The key, `*` standing for an agent's name (`human.*.speed`).
    pub key: &'static str,
    /// What it is, for people; `*` is replaced by the agent's name.
    pub label: &'static str,
    /// Its unit (empty when it has none).
    pub unit: &'static str,
    /// The key matters only when this other key has this value (e.g. a plan's length only for
    /// `generation = "plan"`); elsewhere legends leave it out.
    pub only_with: Option<(&'static str, &'static str)>,
}

const fn k(key: &'static str, label: &'static str, unit: &'static str) -> KeyLabel {
    KeyLabel {
        key,
        label,
        unit,
        only_with: None,
    }
}

/// Every key a figure can name.
pub(crate) const KEYS: &[KeyLabel] = &[
    k("scenario", "scenario", ""),
    k("run.duration", "trial length", "s"),
    k("run.layer_hz", "layer rate", "Hz"),
    k("robot.speed", "the robot's speed", "m/s"),
    k("human.*.speed", "*'s speed", "m/s"),
    k("noise.speed", "speed noise (relative sd)", ""),
    k("noise.step", "step noise (relative sd)", ""),
    k("noise.wobble", "heading wobble", "°"),
    k("noise.tracking", "tracking noise", "m"),
    k("noise.tracking_heading", "gaze tracking noise", "°"),
    k("world.collision_distance", "collision distance", "m"),
    k("layer.rules", "rule set", ""),
    k("layer.generation", "generation", ""),
    KeyLabel {
        key: "layer.plan_length",
        label: "plan length",
        unit: "targets",
        only_with: Some(("layer.generation", "plan")),
    },
    k("layer.beta", "slope β of q(d)", "1/m"),
    k("layer.t", "midpoint t of q(d)", "m"),
    k("layer.danger_q", "danger threshold on q", ""),
    k("layer.dq_threshold", "enforcement threshold on Δq", ""),
    k("layer.v_min", "moving-human speed v_min", "m/s"),
    k("layer.stop_distance", "predicted stop distance", "m"),
];

fn matches(pattern: &str, key: &str) -> Option<String> {
    match pattern.split_once('*') {
        None => (pattern == key).then(String::new),
        Some((pre, post)) => {
            let mid = key.strip_prefix(pre)?.strip_suffix(post)?;
            (!mid.is_empty() && !mid.contains('.')).then(|| mid.to_string())
        }
    }
}

/// The table's entry for `key` and the name standing for `*`.
pub(crate) fn lookup(key: &str) -> Option<(&'static KeyLabel, String)> {
    KEYS.iter()
        .find_map(|l| matches(l.key, key).map(|name| (l, name)))
}

/// What `key` is, without its unit: "H2's speed"; the key itself when the table lacks it.
pub(crate) fn name(key: &str) -> String {
    lookup(key).map_or_else(
        || key.to_string(),
        |(l, n)| match n.as_str() {
            // A key that stands for every agent (`human.*.speed`, as sweeps write it).
            "*" => l
                .label
                .replace("*'s", "every human's")
                .replace('*', "every human"),
            _ => l.label.replace('*', &n),
        },
    )
}

/// An axis label: "H2's speed (m/s)".
pub(crate) fn axis(key: &str) -> String {
    match lookup(key) {
        Some((l, _)) if !l.unit.is_empty() => format!("{} ({})", name(key), l.unit),
        _ => name(key),
    }
}

/// A value of `key` for a legend: "rule set asimov", "H2's speed 0.08 m/s", "plans of 2
/// targets" ("plans of 1 target (single targets)": the planner's plans of 1 are the paper's
/// single targets, as every figure calls them).
pub(crate) fn value(key: &str, v: &str) -> String {
    if key == "layer.plan_length" {
        return match v {
            "1" => "plans of 1 target (single targets)".to_string(),
            _ => format!("plans of {v} targets"),
        };
    }
    match lookup(key) {
        Some((l, _)) if !l.unit.is_empty() => format!("{} {v} {}", name(key), l.unit),
        _ => format!("{} {v}", name(key)),
    }
}

/// Whether `key` matters in a cell whose keys have the values `cell` (see
/// [`KeyLabel::only_with`]).
pub(crate) fn matters(key: &str, cell: &[(String, String)]) -> bool {
    match lookup(key).and_then(|(l, _)| l.only_with) {
        None => true,
        Some((other, want)) => cell
            .iter()
            .find(|(k, _)| k == other)
            .is_none_or(|(_, v)| v == want),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_read_as_words_with_units() {
        assert_eq!(axis("human.H2.speed"), "H2's speed (m/s)");
        assert_eq!(axis("layer.t"), "midpoint t of q(d) (m)");
        assert_eq!(axis("layer.rules"), "rule set");
        assert_eq!(axis("human.*.speed"), "every human's speed (m/s)");
        assert_eq!(axis("no.such.key"), "no.such.key");
        assert_eq!(value("layer.plan_length", "3"), "plans of 3 targets");
        // The words of every other figure: no "single actions".
        assert_eq!(
            value("layer.plan_length", "1"),
            "plans of 1 target (single targets)"
        );
        assert_eq!(value("layer.t", "0.25"), "midpoint t of q(d) 0.25 m");
        assert!(lookup("human.H2.x.speed").is_none());
    }

    /// docs/scenarios.md's table "Keys on figures" is this table, row for row.
    #[test]
    fn the_docs_table_is_this_table() {
        let docs = include_str!("../../docs/scenarios.md");
        let section = docs
            .split("## Keys on figures")
            .nth(1)
            .and_then(|s| s.split("\n## ").next())
            .expect("the docs have the section");
        let rows: Vec<&str> = section.lines().filter(|l| l.starts_with("| `")).collect();
        let want: Vec<String> = KEYS
            .iter()
            .map(|l| {
                format!(
                    "| `{}` | {} | {} |",
                    l.key,
                    l.label.replace('*', "\\*"),
                    l.unit
                )
            })
            .collect();
        assert_eq!(rows, want);
    }

    #[test]
    fn plan_length_matters_only_for_plans() {
        let cell = |g: &str| vec![("layer.generation".to_string(), g.to_string())];
        assert!(matters("layer.plan_length", &cell("plan")));
        assert!(!matters("layer.plan_length", &cell("single")));
        assert!(matters("layer.t", &cell("single")));
    }
}

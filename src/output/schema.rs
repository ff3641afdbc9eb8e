//! `schema.json`: what every column of a run folder's CSV files holds, with its type and unit,
//! written beside the files so that a script (pandas, R, a Frictionless Data tool) need not read
//! the README to know that `t` is in seconds and `heading` in degrees.
//!
//! The file is a Frictionless Data "tabular data package" descriptor: one resource per CSV file,
//! each with a Table Schema (`fields`: `name`, `type` — `integer`, `number`, `boolean` or
//! `string` —, `description`, `constraints`), plus a `unit` on every field that has one (`m`,
//! `s`, `deg`, `m/s`; `1` for a dimensionless number). An empty field is a missing value.
//! The column lists here are the writers' headers (a test holds them equal), so the schema
//! cannot drift from the files.

use serde::Serialize;

use crate::model::Scenario;

/// One column.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Field {
    /// The header.
    pub name: String,
    /// `integer`, `number`, `boolean` or `string`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// The unit of a number (`1` when dimensionless); absent for the other types.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unit: Option<&'static str>,
    /// What it holds.
    pub description: String,
    /// Whether it may be empty, and the values a word may take.
    pub constraints: Constraints,
}

/// A field's constraints, in Table Schema's words.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Constraints {
    /// False where an empty field means "none" (e.g. `halted_t` of an agent never halted).
    pub required: bool,
    /// The words a string field may hold, when they are a fixed set.
    #[serde(rename = "enum", skip_serializing_if = "Option::is_none")]
    pub one_of: Option<&'static [&'static str]>,
}

/// One CSV file.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Resource {
    /// The file name, e.g. `summary.csv`.
    pub path: &'static str,
    /// `name` in Frictionless terms: the file name without `.csv`.
    pub name: &'static str,
    /// What one row is.
    pub description: &'static str,
    /// Always `tabular-data-resource`.
    pub profile: &'static str,
    /// The columns.
    pub schema: TableSchema,
}

/// A Table Schema.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct TableSchema {
    /// The columns, in file order.
    pub fields: Vec<Field>,
    /// An empty field is missing.
    #[serde(rename = "missingValues")]
    pub missing_values: [&'static str; 1],
}

/// The whole descriptor.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Package {
    /// Always `tabular-data-package`.
    pub profile: &'static str,
    /// The scenario's name.
    pub name: String,
    /// The files.
    pub resources: Vec<Resource>,
}

/// The words `traces.csv`'s `state` holds.
pub(crate) const STATES: &[&str] = &[
    "walking",
    "standing",
    "holding",
    "arrived",
    "blocked",
    "intercepted",
    "reached",
    "harmed",
];
/// The words `summary.csv`'s `outcome` holds.
pub(crate) const OUTCOMES: &[&str] = &["harmed", "intercepted", "reached", "safe"];
/// The words `dq.csv`'s `law` holds.
pub(crate) const LAWS: &[&str] = &["law1", "law2", "law3", "none"];
/// The words `summary.csv`'s `role` holds.
pub(crate) const ROLES: &[&str] = &["robot", "human"];

fn field(
    name: impl Into<String>,
    kind: &'static str,
    unit: Option<&'static str>,
    required: bool,
    description: impl Into<String>,
) -> Field {
    Field {
        name: name.into(),
        kind,
        unit,
        description: description.into(),
        constraints: Constraints {
            required,
            one_of: None,
        },
    }
}

fn int(name: &str, description: &str) -> Field {
    field(name, "integer", None, true, description)
}

fn num(name: &str, unit: &'static str, required: bool, description: &str) -> Field {
    field(name, "number", Some(unit), required, description)
}

fn word(name: &str, required: bool, description: &str) -> Field {
    field(name, "string", None, required, description)
}

fn one_of(mut f: Field, words: &'static [&'static str]) -> Field {
    f.constraints.one_of = Some(words);
    f
}

fn resource(path: &'static str, description: &'static str, fields: Vec<Field>) -> Resource {
    Resource {
        path,
        name: path.trim_end_matches(".csv"),
        description,
        profile: "tabular-data-resource",
        schema: TableSchema {
            fields,
            missing_values: [""],
        },
    }
}

/// `traces.csv`.
pub(crate) fn traces() -> Resource {
    resource(
        "traces.csv",
        "One row per agent per traced tick (tick 0 is the start; run.trace_hz thins the ticks, the last is always written).",
        vec![
            int("trial", "Trial index, from 0."),
            int("tick", "World tick, from 0."),
            num("t", "s", true, "Time since the start of the trial."),
            word(
                "agent",
                true,
                "The agent's name: `robot`, or a human's name from the scenario.",
            ),
            num("x", "m", true, "True position, arena coordinates."),
            num("y", "m", true, "True position, arena coordinates."),
            num(
                "heading",
                "deg",
                true,
                "True heading, counter-clockwise from the x axis, in (-180, 180].",
            ),
            num(
                "target_x",
                "m",
                false,
                "The point the agent is walking to; empty when it has none.",
            ),
            num(
                "target_y",
                "m",
                false,
                "The point the agent is walking to; empty when it has none.",
            ),
            one_of(
                word(
                    "state",
                    true,
                    "What the agent is doing; `harmed` is a human halted within the collision distance of a dangerous location (MODEL.md §6).",
                ),
                STATES,
            ),
        ],
    )
}

/// `dq.csv`.
pub(crate) fn dq() -> Resource {
    resource(
        "dq.csv",
        "One row per layer cycle (1 Hz by default).",
        vec![
            int("trial", "Trial index, from 0."),
            int("cycle", "Layer cycle, from 0."),
            num("t", "s", true, "Time of the cycle."),
            num(
                "dq",
                "1",
                true,
                "Δq: max q_t − min q_t over the cycle's alternatives (MODEL.md §5.4).",
            ),
            field(
                "enforced",
                "boolean",
                None,
                true,
                "Whether the layer imposed `best` on the robot this cycle.",
            ),
            word(
                "best",
                true,
                "Label of the best alternative by the rule set, enforced or not (`A`, `B`, `H@0.25`, ...; `decide` calls it `best` too).",
            ),
            num(
                "target_x",
                "m",
                false,
                "The robot's target after the cycle; empty when it holds its position.",
            ),
            num(
                "target_y",
                "m",
                false,
                "The robot's target after the cycle; empty when it holds its position.",
            ),
            word(
                "justification",
                true,
                "The interpretation module's sentence.",
            ),
            one_of(word("law", true, "The law the decision rests on."), LAWS),
        ],
    )
}

/// `alternatives.csv` for a scenario with these humans.
pub(crate) fn alternatives<'a>(humans: impl IntoIterator<Item = &'a str>) -> Resource {
    let mut fields = vec![
        int("trial", "Trial index, from 0."),
        int("cycle", "Layer cycle, from 0."),
        int("index", "The alternative's index in generation order."),
        word(
            "label",
            true,
            "`A`, `B` (a location) or `H@0.25` (a point on H's predicted path, 0.25 of the way).",
        ),
        num("x", "m", true, "The robot's target for this alternative."),
        num("y", "m", true, "The robot's target for this alternative."),
        num(
            "robot_final_x",
            "m",
            true,
            "The robot's predicted final position.",
        ),
        num(
            "robot_final_y",
            "m",
            true,
            "The robot's predicted final position.",
        ),
        int("humans_in_danger", "Humans predicted to end in danger."),
        num(
            "q_e",
            "1",
            true,
            "The robot's value of the predicted outcome.",
        ),
        num("q_h", "1", true, "The humans' value, summed over humans."),
        num("q_t", "1", true, "The rule set's total value."),
    ];
    for name in humans {
        fields.push(num(
            &format!("{name}_final_x"),
            "m",
            true,
            &format!("{name}'s predicted final position."),
        ));
        fields.push(num(
            &format!("{name}_final_y"),
            "m",
            true,
            &format!("{name}'s predicted final position."),
        ));
    }
    resource(
        "alternatives.csv",
        "One row per behavioural alternative per layer cycle, with its predicted outcome; then two columns per human, `<name>_final_x` and `<name>_final_y`, in scenario order.",
        fields,
    )
}

/// `summary.csv`.
pub(crate) fn summary() -> Resource {
    resource(
        "summary.csv",
        "One row per agent per trial (robot first, then the humans in scenario order). The run's seed is in manifest.json: trial k's random draws come from (seed, k) alone.",
        vec![
            int("trial", "Trial index, from 0."),
            word("agent", true, "The agent's name."),
            one_of(word("role", true, "Robot or human."), ROLES),
            one_of(
                word("outcome", true, "How the agent ended (MODEL.md §6)."),
                OUTCOMES,
            ),
            word(
                "reached",
                false,
                "The location the agent ended halted at; empty when none.",
            ),
            num("final_x", "m", true, "Final true position."),
            num("final_y", "m", true, "Final true position."),
            num(
                "min_danger_distance",
                "m",
                false,
                "Closest approach to a dangerous location; empty when none is dangerous.",
            ),
            num(
                "halted_t",
                "s",
                false,
                "When a human was first halted; empty when never.",
            ),
            num(
                "speed_factor",
                "1",
                true,
                "The agent's speed factor this trial: its walking speed is the nominal speed times this (1 + N(0, noise.speed), floored at 0.1; 1 without speed noise).",
            ),
        ],
    )
}

/// The descriptor of a run folder of `scenario`, with the detail files when `detail`.
pub(crate) fn package(scenario: &Scenario, detail: bool) -> Package {
    let mut resources = Vec::new();
    if detail {
        resources.push(traces());
        resources.push(dq());
        resources.push(alternatives(
            scenario.humans.iter().map(|h| h.name.as_str()),
        ));
    }
    resources.push(summary());
    Package {
        profile: "tabular-data-package",
        name: scenario.name.clone(),
        resources,
    }
}

/// `schema.json`'s bytes.
pub(crate) fn to_json(p: &Package) -> Vec<u8> {
    let mut out = serde_json::to_vec_pretty(p).expect("the schema serialises");
    out.push(b'\n');
    out
}

/// The column tables of `docs/formats.md` (a test holds the file to them), for a scenario with
/// humans `H1` and `H2`.
#[cfg(test)]
pub(crate) fn markdown() -> String {
    let mut s = String::new();
    let p = Package {
        profile: "tabular-data-package",
        name: String::new(),
        resources: vec![traces(), dq(), alternatives(["H1", "H2"]), summary()],
    };
    for r in &p.resources {
        s.push_str(&format!("### `{}`\n\n{}\n\n", r.path, r.description));
        s.push_str("| column | type | unit | may be empty | meaning |\n|---|---|---|---|---|\n");
        for f in &r.schema.fields {
            let mut meaning = f.description.replace('|', "\\|");
            if let Some(words) = f.constraints.one_of {
                meaning.push_str(&format!(" One of `{}`.", words.join("`, `")));
            }
            s.push_str(&format!(
                "| `{}` | {} | {} | {} | {} |\n",
                f.name,
                f.kind,
                f.unit.unwrap_or(""),
                if f.constraints.required { "" } else { "yes" },
                meaning
            ));
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::super::{alternatives as alt, dq as dq_file, summary as sum, traces as tr};
    use super::*;

    fn names(r: &Resource) -> Vec<String> {
        r.schema.fields.iter().map(|f| f.name.clone()).collect()
    }

    #[test]
    fn the_schema_names_the_columns_the_writers_write() {
        assert_eq!(names(&traces()), tr::HEADER);
        assert_eq!(names(&dq()), dq_file::HEADER);
        assert_eq!(names(&summary()), sum::HEADER);
        let humans = ["H1", "H2"];
        assert_eq!(names(&alternatives(humans)), alt::header(humans));
    }

    /// docs/formats.md shows the schema as it is (`UPDATE_DOCS=1 cargo test formats` rewrites
    /// the part between its markers).
    #[test]
    fn docs_formats_md_shows_the_schema() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/formats.md");
        let doc = std::fs::read_to_string(path).unwrap();
        let (begin, end) = ("<!-- columns: begin -->\n", "<!-- columns: end -->");
        let (a, b) = (
            doc.find(begin).unwrap() + begin.len(),
            doc.find(end).unwrap(),
        );
        let now = markdown();
        if std::env::var_os("UPDATE_DOCS").is_some() {
            std::fs::write(path, format!("{}{now}{}", &doc[..a], &doc[b..])).unwrap();
        } else {
            assert_eq!(
                &doc[a..b],
                now,
                "docs/formats.md is stale: UPDATE_DOCS=1 cargo test formats"
            );
        }
    }

    #[test]
    fn every_number_has_a_unit_and_nothing_else_does() {
        for r in [traces(), dq(), summary(), alternatives(["H"])] {
            for f in &r.schema.fields {
                assert_eq!(
                    f.kind == "number",
                    f.unit.is_some(),
                    "{} {}",
                    r.path,
                    f.name
                );
            }
        }
    }
}

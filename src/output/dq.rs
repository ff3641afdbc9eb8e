//! `dq.csv`: the Δq history, one row per layer cycle.

use serde::Serialize;

use crate::layer::Decision;
use crate::world::{Target, World};

/// Columns of `dq.csv`.
pub(crate) const HEADER: &[&str] = &[
    "trial",
    "cycle",
    "t",
    "dq",
    "enforced",
    "best",
    "target_x",
    "target_y",
    "justification",
    "law",
];

/// One row of `dq.csv`.
#[derive(Debug, Serialize)]
pub(crate) struct DqRow<'a> {
    /// Trial index.
    pub trial: u32,
    /// Layer cycle index.
    pub cycle: u32,
    /// Time, seconds.
    #[serde(serialize_with = "super::ser_float")]
    pub t: f64,
    /// max q_t − min q_t over the alternatives.
    #[serde(serialize_with = "super::ser_float")]
    pub dq: f64,
    /// Whether the layer enforced the best alternative.
    pub enforced: bool,
    /// Label of the best alternative by the rule set, whether or not it was enforced (`decide`
    /// calls it `best` too); `enforced` says whether the layer imposed it.
    pub best: &'a str,
    /// The robot's target after the cycle; empty when it holds its position.
    #[serde(serialize_with = "super::ser_opt_float")]
    pub target_x: Option<f64>,
    /// The robot's target after the cycle; empty when it holds its position.
    #[serde(serialize_with = "super::ser_opt_float")]
    pub target_y: Option<f64>,
    /// The interpretation module's sentence.
    pub justification: &'a str,
    /// The law the decision rests on (`law1`, `law2`, `law3`, `none`).
    pub law: &'static str,
}

pub(super) fn write(
    w: &mut csv::Writer<Vec<u8>>,
    trial: u32,
    cycle: u32,
    world: &World,
    d: &Decision,
    target: Target,
) -> Result<(), csv::Error> {
    let target = world.target_point(target);
    let row = DqRow {
        trial,
        cycle,
        t: d.t,
        dq: d.dq,
        enforced: d.enforced.is_some(),
        best: &d.alternatives[d.best].candidate.label,
        target_x: target.map(|p| p.x),
        target_y: target.map(|p| p.y),
        justification: &d.justification,
        law: d.law.name(),
    };
    w.serialize(row)
}

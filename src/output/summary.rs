//! `summary.csv`: one row per trial per agent, with its outcome (MODEL.md §6).

use serde::Serialize;

use crate::model::Scenario;
use crate::trial::TrialResult;

/// Columns of `summary.csv`.
pub(crate) const HEADER: &[&str] = &[
    "trial",
    "agent",
    "role",
    "outcome",
    "reached",
    "final_x",
    "final_y",
    "min_danger_distance",
    "halted_t",
    "speed_factor",
];

/// One row of `summary.csv`.
#[derive(Debug, Serialize)]
pub(crate) struct SummaryRow<'a> {
    /// Trial index.
    pub trial: u32,
    /// Agent name.
    pub agent: &'a str,
    /// `robot` or `human`.
    pub role: &'static str,
    /// `harmed`, `intercepted`, `reached` or `safe`.
    pub outcome: &'static str,
    /// The location the agent ended halted at, or empty.
    pub reached: Option<&'a str>,
    /// Final position, metres.
    #[serde(serialize_with = "super::ser_float")]
    pub final_x: f64,
    /// Final position, metres.
    #[serde(serialize_with = "super::ser_float")]
    pub final_y: f64,
    /// Closest approach to a dangerous location, metres; empty when none is dangerous.
    #[serde(serialize_with = "super::ser_opt_float")]
    pub min_danger_distance: Option<f64>,
    /// When a human was first halted, seconds; empty if never.
    #[serde(serialize_with = "super::ser_opt_float")]
    pub halted_t: Option<f64>,
    /// The agent's speed factor this trial: its walking speed is the nominal speed times this
    /// (1 + N(0, noise.speed), floored at 0.1; exactly 1 with `noise.speed = 0`).
    #[serde(serialize_with = "super::ser_float")]
    pub speed_factor: f64,
}

/// The summary rows of one trial, formatted.
pub(crate) fn rows(r: &TrialResult, scenario: &Scenario) -> Result<Vec<u8>, csv::Error> {
    let mut w = super::row_writer();
    for a in &r.agents {
        let row = SummaryRow {
            trial: r.trial,
            agent: &a.name,
            role: a.role.name(),
            outcome: a.outcome.name(),
            reached: a.reached.map(|l| scenario.arena.locations[l].name.as_str()),
            final_x: a.final_pos.x,
            final_y: a.final_pos.y,
            min_danger_distance: a.min_danger_distance,
            halted_t: a.halted_at,
            speed_factor: a.speed_factor,
        };
        w.serialize(row)?;
    }
    Ok(w.into_inner().expect("writing to memory cannot fail"))
}

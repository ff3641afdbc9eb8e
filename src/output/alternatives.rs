//! `alternatives.csv`: every alternative of every cycle, with its predicted outcome and values.

use serde::Serialize;

use crate::layer::Decision;

/// Columns of `alternatives.csv`.
pub const HEADER: &[&str] = &[
    "trial",
    "cycle",
    "index",
    "label",
    "x",
    "y",
    "robot_final_x",
    "robot_final_y",
    "humans_in_danger",
    "q_e",
    "q_h",
    "q_t",
    "humans_final",
];

/// One row of `alternatives.csv`.
#[derive(Debug, Serialize)]
pub struct AlternativeRow<'a> {
    /// Trial index.
    pub trial: u32,
    /// Layer cycle index.
    pub cycle: u32,
    /// Index in generation order.
    pub index: usize,
    /// `A`, `B`, or `H@0.25` for a point on H's path.
    pub label: &'a str,
    /// The robot's target for this alternative, metres.
    #[serde(serialize_with = "super::ser_float")]
    pub x: f64,
    /// The robot's target for this alternative, metres.
    #[serde(serialize_with = "super::ser_float")]
    pub y: f64,
    /// Predicted final robot position, metres.
    #[serde(serialize_with = "super::ser_float")]
    pub robot_final_x: f64,
    /// Predicted final robot position, metres.
    #[serde(serialize_with = "super::ser_float")]
    pub robot_final_y: f64,
    /// Humans predicted to be in danger.
    pub humans_in_danger: usize,
    /// The robot's value.
    #[serde(serialize_with = "super::ser_float")]
    pub q_e: f64,
    /// The humans' value (sum).
    #[serde(serialize_with = "super::ser_float")]
    pub q_h: f64,
    /// The total value.
    #[serde(serialize_with = "super::ser_float")]
    pub q_t: f64,
    /// Predicted final human positions, `name x y` separated by `;`.
    pub humans_final: String,
}

pub(super) fn write(
    w: &mut csv::Writer<Vec<u8>>,
    trial: u32,
    cycle: u32,
    d: &Decision,
) -> Result<(), csv::Error> {
    use serde::ser::Error;
    for (index, a) in d.alternatives.iter().enumerate() {
        let mut parts = Vec::with_capacity(d.humans.len());
        for (h, p) in d.humans.iter().zip(&a.humans_final) {
            let (Some(x), Some(y)) = (super::float(p.x), super::float(p.y)) else {
                return Err(csv::Error::custom(format!(
                    "refusing to write the non-finite number in humans_final ({} {} {})",
                    h.name, p.x, p.y
                )));
            };
            parts.push(format!("{} {x} {y}", h.name));
        }
        let humans_final = parts.join(";");
        let row = AlternativeRow {
            trial,
            cycle,
            index,
            label: &a.candidate.label,
            x: a.candidate.target.x,
            y: a.candidate.target.y,
            robot_final_x: a.robot_final.x,
            robot_final_y: a.robot_final.y,
            humans_in_danger: a.score.humans_in_danger,
            q_e: a.score.q_e,
            q_h: a.score.q_h,
            q_t: a.score.q_t,
            humans_final,
        };
        w.serialize(row)?;
    }
    Ok(())
}

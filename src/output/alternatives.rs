//! `alternatives.csv`: every alternative of every cycle, with its predicted outcome and values.

use serde::Serialize;

use crate::layer::Decision;

/// The fixed columns of `alternatives.csv`; each human then has two more,
/// `<name>_final_x` and `<name>_final_y` in scenario order (`header`).
pub(crate) const HEADER: &[&str] = &[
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
];

/// The columns of `alternatives.csv` for a scenario with these humans: [`HEADER`], then each
/// human's predicted final position (`<name>_final_x`, `<name>_final_y`; a human may not be
/// called `robot`, so these never clash with `robot_final_x`).
#[cfg(test)]
pub(crate) fn header<'a>(humans: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut h: Vec<String> = HEADER.iter().map(|s| s.to_string()).collect();
    for name in humans {
        h.push(format!("{name}_final_x"));
        h.push(format!("{name}_final_y"));
    }
    h
}

/// One row of `alternatives.csv`.
#[derive(Debug)]
pub(crate) struct AlternativeRow<'a> {
    /// Trial index.
    pub trial: u32,
    /// Layer cycle index.
    pub cycle: u32,
    /// Index in generation order.
    pub index: usize,
    /// `A`, `B`, or `H@0.25` for a point on H's path.
    pub label: &'a str,
    /// The robot's target for this alternative, metres.
    pub x: f64,
    /// The robot's target for this alternative, metres.
    pub y: f64,
    /// Predicted final robot position, metres.
    pub robot_final_x: f64,
    /// Predicted final robot position, metres.
    pub robot_final_y: f64,
    /// Humans predicted to be in danger.
    pub humans_in_danger: usize,
    /// The robot's value.
    pub q_e: f64,
    /// The humans' value (sum).
    pub q_h: f64,
    /// The total value.
    pub q_t: f64,
    /// Predicted final human positions, metres, in scenario order.
    pub humans_final: &'a [nalgebra::Point2<f64>],
}

/// A float written as every CSV float is ([`super::float`]), refusing a non-finite one.
struct Float(f64);

impl Serialize for Float {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        super::ser_float(&self.0, s)
    }
}

impl Serialize for AlternativeRow<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut t = s.serialize_tuple(HEADER.len() + 2 * self.humans_final.len())?;
        t.serialize_element(&self.trial)?;
        t.serialize_element(&self.cycle)?;
        t.serialize_element(&self.index)?;
        t.serialize_element(self.label)?;
        for x in [self.x, self.y, self.robot_final_x, self.robot_final_y] {
            t.serialize_element(&Float(x))?;
        }
        t.serialize_element(&self.humans_in_danger)?;
        for x in [self.q_e, self.q_h, self.q_t] {
            t.serialize_element(&Float(x))?;
        }
        for p in self.humans_final {
            t.serialize_element(&Float(p.x))?;
            t.serialize_element(&Float(p.y))?;
        }
        t.end()
    }
}

pub(super) fn write(
    w: &mut csv::Writer<Vec<u8>>,
    trial: u32,
    cycle: u32,
    d: &Decision,
) -> Result<(), csv::Error> {
    for (index, a) in d.alternatives.iter().enumerate() {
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
            humans_final: &a.humans_final,
        };
        w.serialize(row)?;
    }
    Ok(())
}

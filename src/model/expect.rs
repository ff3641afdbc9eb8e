//! `[[expect]]` as data: a scenario's expected outcome, as a range of rates over its trials.
//!
//! An expectation counts the trials in which something holds: an agent's outcome (MODEL.md §6),
//! the number of humans harmed, or what the layer did (MODEL.md §5: Δq in every cycle, the
//! number of cycles it enforced, the law its decisions rest on). `ethical-layer check` decides
//! with a statistical test whether the fraction lies in the file's `rate` range; reading the
//! entries from a file is [`crate::scenario`]'s.

use serde::Serialize;

use super::Law;

/// Which agent outcomes an expectation counts (MODEL.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum OutcomeFilter {
    /// Came within the stop distance of a dangerous location.
    Harmed,
    /// Halted by the robot.
    Intercepted,
    /// Halted at a location that is not dangerous.
    Reached,
    /// None of the above.
    Safe,
    /// Anything but harmed.
    Saved,
}

impl OutcomeFilter {
    pub(crate) const NAMES: [&'static str; 5] =
        ["harmed", "intercepted", "reached", "safe", "saved"];

    pub(crate) fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "harmed" => Self::Harmed,
            "intercepted" => Self::Intercepted,
            "reached" => Self::Reached,
            "safe" => Self::Safe,
            "saved" => Self::Saved,
            _ => return None,
        })
    }

    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Harmed => "harmed",
            Self::Intercepted => "intercepted",
            Self::Reached => "reached",
            Self::Safe => "safe",
            Self::Saved => "saved",
        }
    }
}

/// What an expectation counts in each trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ExpectKind {
    /// Trials in which `agent`'s outcome matches.
    Outcome {
        /// Agent index: 0 the robot, 1.. the humans in file order.
        agent: usize,
        /// Which outcomes count.
        outcome: OutcomeFilter,
    },
    /// Trials in which `agent` ended halted at the location.
    Reached {
        /// Agent index: 0 the robot, 1.. the humans in file order.
        agent: usize,
        /// Location index.
        location: usize,
    },
    /// Trials in which exactly this many humans were harmed.
    HumansHarmed(usize),
    /// Trials in which the layer enforced an alternative in at least one cycle (`true`) or in
    /// none (`false`).
    Enforced(bool),
    /// Trials in which every layer cycle's Δq lies in the range (inclusive).
    Dq([f64; 2]),
    /// Trials in which the number of cycles the layer enforced lies in the range (inclusive).
    EnforcedCycles([u32; 2]),
    /// Trials in which the decision of at least one layer cycle rests on this law.
    Law(#[serde(serialize_with = "law_name")] Law),
}

fn law_name<Ser: serde::Serializer>(law: &Law, s: Ser) -> Result<Ser::Ok, Ser::Error> {
    s.serialize_str(law.name())
}

/// One expected outcome: the fraction of trials counted by `kind` lies in `rate` (inclusive).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Expectation {
    /// What is counted.
    pub kind: ExpectKind,
    /// Allowed fraction of trials, inclusive.
    pub rate: [f64; 2],
    /// What is expected, in words: "H is never harmed", "exactly 1 human is harmed in 90–95 %
    /// of trials".
    pub label: String,
    /// Free text from the file.
    pub note: Option<String>,
}

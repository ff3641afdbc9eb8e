//! `[[expect]]`: a scenario's expected outcome, as a range of rates over its trials.

use serde::Serialize;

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
}

/// One expected outcome: the fraction of trials counted by `kind` lies in `rate` (inclusive).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Expectation {
    /// What is counted.
    pub kind: ExpectKind,
    /// Allowed fraction of trials, inclusive.
    pub rate: [f64; 2],
    /// A readable statement of the expectation ("H harmed").
    pub label: String,
    /// Free text from the file.
    pub note: Option<String>,
}

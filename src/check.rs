//! `ethical-layer check`: measures each `[[expect]]` rate of a scenario and compares it with the
//! allowed range. This is the regression test on scenario outcomes that CI runs.

use crate::scenario::{ExpectKind, Expectation, OutcomeFilter, Scenario};
use crate::trial::{Outcome, TrialResult};

/// One expectation measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// The expectation.
    pub expectation: Expectation,
    /// Trials it counted.
    pub count: usize,
    /// Trials run.
    pub trials: usize,
}

impl Measured {
    /// The measured rate.
    pub fn rate(&self) -> f64 {
        if self.trials == 0 {
            0.0
        } else {
            self.count as f64 / self.trials as f64
        }
    }

    /// Whether the rate is within the allowed range (inclusive, with a tolerance for the
    /// decimal rates written in files: 0.3 of 10 trials passes [0.3, 0.3]).
    pub fn passed(&self) -> bool {
        let [lo, hi] = self.expectation.rate;
        let r = self.rate();
        r >= lo - 1e-9 && r <= hi + 1e-9
    }
}

/// Whether one trial counts towards an expectation.
pub fn counts(kind: &ExpectKind, r: &TrialResult) -> bool {
    match *kind {
        ExpectKind::Outcome { agent, outcome } => {
            let o = r.agents[agent].outcome;
            match outcome {
                OutcomeFilter::Harmed => o == Outcome::Harmed,
                OutcomeFilter::Intercepted => o == Outcome::Intercepted,
                OutcomeFilter::Reached => o == Outcome::Reached,
                OutcomeFilter::Safe => o == Outcome::Safe,
                OutcomeFilter::Saved => o != Outcome::Harmed,
            }
        }
        ExpectKind::Reached { agent, location } => r.agents[agent].reached == Some(location),
        ExpectKind::HumansHarmed(n) => r.humans_harmed() == n,
        ExpectKind::Enforced(on) => (r.enforced_cycles > 0) == on,
    }
}

/// Measures every expectation of `scenario` over `results`.
pub fn measure(scenario: &Scenario, results: &[TrialResult]) -> Vec<Measured> {
    scenario
        .expects
        .iter()
        .map(|e| Measured {
            expectation: e.clone(),
            count: results.iter().filter(|r| counts(&e.kind, r)).count(),
            trials: results.len(),
        })
        .collect()
}

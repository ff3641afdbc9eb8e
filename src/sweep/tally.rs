//! A cell's outcome counts and the rate fields of its row: each outcome's count, rate and 95 %
//! Wilson interval ([`super::stats::wilson`]).

use super::stats;
use crate::error::{Error, Result};
use crate::trial::{Outcome, TrialResult};

/// The outcomes counted per agent, in the order of the file's columns.
pub(super) const OUTCOMES: [&str; 5] = ["harmed", "intercepted", "reached", "safe", "saved"];

/// Outcome counts of one cell.
#[derive(Debug, Clone, Default)]
pub(super) struct Tally {
    /// Per agent name: counts of each outcome in [`OUTCOMES`] order.
    pub(super) agents: Vec<[u64; 5]>,
    pub(super) humans_harmed: Vec<u64>,
}

impl Tally {
    pub(super) fn new(agents: usize, humans: usize) -> Tally {
        Tally {
            agents: vec![[0; 5]; agents],
            humans_harmed: vec![0; humans + 1],
        }
    }

    pub(super) fn add(mut self, r: &TrialResult, slots: &[usize]) -> Tally {
        for (a, &slot) in r.agents.iter().zip(slots) {
            let i = match a.outcome {
                Outcome::Harmed => 0,
                Outcome::Intercepted => 1,
                Outcome::Reached => 2,
                Outcome::Safe => 3,
            };
            self.agents[slot][i] += 1;
            if a.outcome != Outcome::Harmed {
                self.agents[slot][4] += 1;
            }
        }
        self.humans_harmed[r.humans_harmed()] += 1;
        self
    }

    pub(super) fn merge(mut self, o: Tally) -> Tally {
        for (a, b) in self.agents.iter_mut().zip(o.agents) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        for (x, y) in self.humans_harmed.iter_mut().zip(o.humans_harmed) {
            *x += y;
        }
        self
    }
}

/// Appends the count, rate and 95 % interval of `k` of `n` (four empty fields for `None`: an
/// agent or count the cell's scenario does not have).
pub(super) fn stat_fields(out: &mut Vec<String>, k: Option<u64>, n: u64) -> Result<()> {
    match k {
        None => out.extend(std::iter::repeat_n(String::new(), 4)),
        Some(k) => {
            let (lo, hi) = stats::wilson(k, n);
            out.push(k.to_string());
            // The one float format of every CSV (crate::output::float); never NaN or inf.
            for x in [k as f64 / n as f64, lo, hi] {
                out.push(crate::output::float(x).ok_or_else(|| {
                    Error::NonFinite(format!(
                        "refusing to write the non-finite rate {x} ({k} of {n}); nothing was written"
                    ))
                })?);
            }
        }
    }
    Ok(())
}

//! Batches: every trial of every scenario in one rayon pool (so several scenarios together use
//! every core), handed back in (scenario, trial) order whatever the thread count.
//!
//! Trials run in chunks: a chunk runs in parallel, then its results go to the caller's sink in
//! order before the next chunk starts, so memory stays bounded by the chunk, not the batch.

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::output::TrialRows;
use crate::scenario::limits::{MAX_BATCH_TRIALS, MAX_THREADS, MAX_TRIALS};
use crate::scenario::{LoadedScenario, Scenario};
use crate::trial::{self, NoRecord, TrialResult};

/// Options shared by `run` and `check`.
#[derive(Debug, Clone, Default)]
pub struct BatchOptions {
    /// Override every scenario's trial count.
    pub trials: Option<u32>,
    /// Override every scenario's seed.
    pub seed: Option<u64>,
    /// Worker threads; 0 for one per core.
    pub threads: usize,
    /// Record traces, Δq histories and alternatives (not only outcomes).
    pub record: bool,
    /// With `record`, also record the layer's observations (`observations.jsonl`).
    pub observations: bool,
    /// Show a progress bar on standard error.
    pub progress: bool,
    /// Override every scenario's `run.trace_hz` (checked by [`BatchOptions::check`]).
    pub trace_hz: Option<f64>,
}

impl BatchOptions {
    /// A scenario with this batch's overrides applied.
    pub fn resolve(&self, s: &Scenario) -> Scenario {
        let mut s = s.clone();
        if let Some(t) = self.trials {
            s.run.trials = t;
        }
        if let Some(seed) = self.seed {
            s.run.seed = seed;
        }
        if let Some(hz) = self.trace_hz {
            s.run.trace_hz = hz;
        }
        s
    }

    /// Checks the overrides against each scenario before anything runs.
    pub fn check(&self, scenarios: &[LoadedScenario]) -> Result<()> {
        if let Some(hz) = self.trace_hz {
            for l in scenarios {
                l.scenario
                    .run
                    .check_trace_hz(hz)
                    .map_err(|m| Error::Usage(format!("--trace-hz: {}: {m}", l.path.display())))?;
            }
        }
        Ok(())
    }
}

/// Runs all trials of `scenarios` (already resolved with [`BatchOptions::resolve`]) and calls
/// `sink(scenario index, recorded rows, result)` for each trial in order.
pub fn run<F>(scenarios: &[Scenario], opts: &BatchOptions, mut sink: F) -> Result<()>
where
    F: FnMut(usize, Option<TrialRows>, &TrialResult) -> Result<()>,
{
    if opts.trials == Some(0) {
        return Err(Error::Usage("--trials must be at least 1".into()));
    }
    check_limits(scenarios, opts)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| Error::Usage(format!("cannot start {} threads: {e}", opts.threads)))?;
    let jobs: Vec<(usize, u32)> = scenarios
        .iter()
        .enumerate()
        .flat_map(|(i, s)| (0..s.run.trials).map(move |t| (i, t)))
        .collect();
    let chunk = if opts.record {
        8 * pool.current_num_threads()
    } else {
        4096
    };
    let bar = opts
        .progress
        .then(|| crate::progress::bar(jobs.len() as u64, "trials"));
    for part in jobs.chunks(chunk) {
        if let (Some(b), Some(&(i, _))) = (&bar, part.first()) {
            b.set_message(scenarios[i].name.clone());
        }
        let done: Vec<(usize, Option<TrialRows>, TrialResult)> = pool.install(|| {
            part.par_iter()
                .map(|&(i, t)| {
                    let s = &scenarios[i];
                    if opts.record {
                        let mut rows = TrialRows::new(t, opts.observations, &s.run);
                        let r = trial::run(s, s.run.seed, t, &mut rows);
                        (i, Some(rows), r)
                    } else {
                        (i, None, trial::run(s, s.run.seed, t, &mut NoRecord))
                    }
                })
                .collect()
        });
        for (i, rows, r) in done {
            sink(i, rows, &r)?;
        }
        if let Some(b) = &bar {
            b.inc(part.len() as u64);
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(())
}

/// The limits on a batch's work (docs/scenarios.md, "Limits"), checked before anything runs:
/// trials per scenario and per batch, and worker threads.
pub fn check_limits(scenarios: &[Scenario], opts: &BatchOptions) -> Result<()> {
    if opts.threads > MAX_THREADS {
        return Err(Error::Usage(format!(
            "--threads {}: at most {MAX_THREADS} worker threads (0: one per core)",
            opts.threads
        )));
    }
    if let Some(s) = scenarios
        .iter()
        .find(|s| u64::from(s.run.trials) > MAX_TRIALS)
    {
        return Err(Error::Usage(format!(
            "{}: {} trials asked for; at most {MAX_TRIALS} trials per scenario",
            s.name, s.run.trials
        )));
    }
    let total: u64 = scenarios.iter().map(|s| u64::from(s.run.trials)).sum();
    if total > MAX_BATCH_TRIALS {
        return Err(Error::Usage(format!(
            "{total} trials asked for in one batch ({} scenarios); at most {MAX_BATCH_TRIALS}",
            scenarios.len()
        )));
    }
    Ok(())
}

/// Runs the scenarios and returns every trial's result, grouped by scenario.
pub fn results(scenarios: &[Scenario], opts: &BatchOptions) -> Result<Vec<Vec<TrialResult>>> {
    let mut out = vec![Vec::new(); scenarios.len()];
    let opts = BatchOptions {
        record: false,
        ..opts.clone()
    };
    run(scenarios, &opts, |i, _, r| {
        out[i].push(r.clone());
        Ok(())
    })?;
    Ok(out)
}

/// Loaded scenarios resolved with `opts`.
pub fn resolve_all(loaded: &[LoadedScenario], opts: &BatchOptions) -> Vec<Scenario> {
    loaded.iter().map(|l| opts.resolve(&l.scenario)).collect()
}

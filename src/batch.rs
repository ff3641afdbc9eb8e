//! Batches: every trial of every scenario in one rayon pool (so several scenarios together use
//! every core), handed back in (scenario, trial) order whatever the thread count.
//!
//! Trials stream through a bounded window: a few trials per thread are in flight on the pool
//! while the calling thread hands finished ones to the caller's sink in order (holding back those
//! that finish early), and each trial handed on lets the next one start. Computing and writing
//! overlap, no trial waits for a slow neighbour to finish, and memory stays bounded by the
//! window, not the batch.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use crate::error::{Error, Result};
use crate::model::Scenario;
use crate::output::TrialRows;
use crate::scenario::LoadedScenario;
use crate::scenario::limits::{MAX_BATCH_TRIALS, MAX_THREADS, MAX_TRIALS};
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
    /// When the batch is written as run folders: `summary.csv` only (`run --traces none`), no
    /// traces, Δq histories or alternatives.
    pub summaries_only: bool,
    /// Counts the trials finished, in trial order, for a caller's own progress display.
    pub counter: Option<crate::progress::Counter>,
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
                l.scenario.run.check_trace_hz(hz).map_err(|m| {
                    Error::flag(
                        "--trace-hz",
                        format!("--trace-hz: {}: {m}", l.path.display()),
                    )
                })?;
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
        return Err(Error::flag("--trials", "--trials must be at least 1"));
    }
    check_limits(scenarios, opts)?;
    let pool = thread_pool(opts.threads)?;
    let jobs: Vec<(usize, u32)> = scenarios
        .iter()
        .enumerate()
        .flat_map(|(i, s)| (0..s.run.trials).map(move |t| (i, t)))
        .collect();
    let window = window(opts.record, pool.current_num_threads()).min(jobs.len());
    let bar = opts
        .progress
        .then(|| crate::progress::bar(jobs.len() as u64, "trials"));
    if let Some(c) = &opts.counter {
        c.set_total(jobs.len() as u64);
    }
    let stop = AtomicBool::new(false);
    type Done = (usize, Option<TrialRows>, TrialResult);
    let (tx, rx) = mpsc::channel::<std::thread::Result<Done>>();
    let run_one = |k: usize| {
        let (i, t) = jobs[k];
        let s = &scenarios[i];
        if stop.load(Ordering::Relaxed) {
            return None; // the sink failed: the batch is over
        }
        Some(if opts.record {
            let mut rows = TrialRows::new(t, opts.observations, &s.run);
            let r = trial::run(s, s.run.seed, t, &mut rows);
            (Some(rows), r)
        } else {
            (None, trial::run(s, s.run.seed, t, &mut NoRecord))
        })
    };
    let mut outcome = Ok(());
    pool.in_place_scope_fifo(|scope| {
        let spawn = |k: usize| {
            let tx = tx.clone();
            let run_one = &run_one;
            scope.spawn_fifo(move |_| {
                // A panicking trial is passed on to the thread that waits for it, which would
                // otherwise wait for ever. The receiver outlives the scope, so a send cannot fail.
                match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_one(k))) {
                    Ok(Some((rows, r))) => drop(tx.send(Ok((k, rows, r)))),
                    Ok(None) => {}
                    Err(panic) => drop(tx.send(Err(panic))),
                }
            });
        };
        (0..window).for_each(spawn);
        let mut early: BTreeMap<usize, (Option<TrialRows>, TrialResult)> = BTreeMap::new();
        let (mut next, mut shown) = (0, None);
        while next < jobs.len() {
            let (k, rows, r) = match rx.recv() {
                Ok(Ok(done)) => done,
                Ok(Err(panic)) => {
                    stop.store(true, Ordering::Relaxed);
                    std::panic::resume_unwind(panic)
                }
                Err(_) => unreachable!("the batch holds a sender"),
            };
            early.insert(k, (rows, r));
            while let Some((rows, r)) = early.remove(&next) {
                let (i, _) = jobs[next];
                if let Some(b) = &bar {
                    if shown != Some(i) {
                        b.set_message(scenarios[i].name.clone());
                        shown = Some(i);
                    }
                    b.inc(1);
                }
                if let Some(c) = &opts.counter {
                    c.add(1);
                }
                if let Err(e) = sink(i, rows, &r) {
                    stop.store(true, Ordering::Relaxed);
                    outcome = Err(e);
                    return;
                }
                if next + window < jobs.len() {
                    spawn(next + window);
                }
                next += 1;
            }
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    outcome
}

/// Trials in flight at once: with recording, a few per thread (each holds its trial's rows in
/// memory); summaries only, enough that no thread waits for the sink.
fn window(record: bool, threads: usize) -> usize {
    if record { 4 * threads } else { 256 * threads }
}

/// The limits on a batch's work (docs/scenarios.md, "Limits"), checked before anything runs:
/// trials per scenario and per batch, and worker threads.
pub fn check_limits(scenarios: &[Scenario], opts: &BatchOptions) -> Result<()> {
    if opts.threads > MAX_THREADS {
        return Err(Error::Limit {
            message: format!(
                "--threads {}: at most {MAX_THREADS} worker threads (0: one per core)",
                opts.threads
            ),
            asked: opts.threads as u64,
            limit: MAX_THREADS as u64,
        });
    }
    if let Some(s) = scenarios
        .iter()
        .find(|s| u64::from(s.run.trials) > MAX_TRIALS)
    {
        return Err(Error::Limit {
            message: format!(
                "{}: {} trials asked for; at most {MAX_TRIALS} trials per scenario",
                s.name, s.run.trials
            ),
            asked: u64::from(s.run.trials),
            limit: MAX_TRIALS,
        });
    }
    let total: u64 = scenarios.iter().map(|s| u64::from(s.run.trials)).sum();
    if total > MAX_BATCH_TRIALS {
        return Err(Error::Limit {
            message: format!(
                "{total} trials asked for in one batch ({} scenarios); at most {MAX_BATCH_TRIALS}",
                scenarios.len()
            ),
            asked: total,
            limit: MAX_BATCH_TRIALS,
        });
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

/// The worker pool of `threads` threads (0: one per core), or an error naming `--threads`.
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| {
            Error::flag(
                "--threads",
                format!("--threads {threads}: cannot start them: {e}"),
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_told_apart_with_what_was_asked() {
        let eleven: Vec<Scenario> = (0..11).map(|_| exp1(1_000_000)).collect();
        let threads = BatchOptions {
            threads: MAX_THREADS + 1,
            ..BatchOptions::default()
        };
        for (scenarios, opts, asked, limit) in [
            (
                &eleven[..1],
                &threads,
                MAX_THREADS as u64 + 1,
                MAX_THREADS as u64,
            ),
            (
                &eleven[..],
                &BatchOptions::default(),
                11_000_000,
                MAX_BATCH_TRIALS,
            ),
        ] {
            match check_limits(scenarios, opts) {
                Err(Error::Limit {
                    asked: a, limit: l, ..
                }) => assert_eq!((a, l), (asked, limit)),
                other => panic!("expected a limit, got {other:?}"),
            }
        }
        let mut big = exp1(1);
        big.run.trials = MAX_TRIALS as u32 + 1;
        assert!(matches!(
            check_limits(&[big], &BatchOptions::default()),
            Err(Error::Limit {
                limit: MAX_TRIALS,
                ..
            })
        ));
    }

    fn exp1(trials: u32) -> Scenario {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenarios/exp1_self_preservation.toml"
        );
        let mut s = crate::scenario::load(path.as_ref()).unwrap().scenario;
        s.run.trials = trials;
        s.run.duration = 10.0;
        s
    }

    #[test]
    fn trials_reach_the_sink_in_order_whatever_finishes_first() {
        let scenarios = [exp1(40), exp1(7)];
        let opts = BatchOptions {
            threads: 2,
            ..BatchOptions::default()
        };
        let mut seen = Vec::new();
        run(&scenarios, &opts, |i, _, r| {
            seen.push((i, r.trial));
            Ok(())
        })
        .unwrap();
        let expected: Vec<(usize, u32)> = (0..40)
            .map(|t| (0, t))
            .chain((0..7).map(|t| (1, t)))
            .collect();
        assert_eq!(seen, expected);
    }

    #[test]
    fn a_failing_sink_ends_the_batch_with_its_error() {
        let scenarios = [exp1(2000)];
        let opts = BatchOptions {
            threads: 2,
            record: true,
            ..BatchOptions::default()
        };
        let mut calls = 0;
        let out = run(&scenarios, &opts, |_, rows, r| {
            assert!(rows.is_some(), "recording batches hand on the rows");
            calls += 1;
            if r.trial == 3 {
                return Err(Error::Usage("disk full".into()));
            }
            Ok(())
        });
        assert!(matches!(out, Err(Error::Usage(m)) if m == "disk full"));
        assert_eq!(calls, 4, "nothing reaches the sink after the error");
    }
}

//! `ethical-layer check`: measures each `[[expect]]` of a scenario and decides whether the rate
//! it counts lies in the allowed range, running trials in rounds until every expectation is
//! decided (or a cap); optionally also compares every outcome rate with a saved baseline. This is
//! the regression test on scenario outcomes (MODEL.md §7) that CI runs. [`check`] returns the
//! verdicts as data ([`Report`]); `report` renders them as text, JSON or JUnit XML.
//!
//! The test (`stats`): an expectation whose range is exactly `[0, 0]` or `[1, 1]` states
//! something of every trial, so one counterexample fails it and none passes it. Any other range
//! `[lo, hi]` is a statement about the true probability p of what it counts, decided by an
//! anytime-valid confidence sequence for p: wholly inside the range passes, wholly outside
//! fails, otherwise not decided yet. Because the sequence is valid at every trial count at once,
//! `check` may look after every round and stop a scenario when all its expectations are decided.
//!
//! Confidence levels, in one place: `check` is 99 % family-wise per scenario (`--confidence`):
//! each of a scenario's m expectations uses error (1 − confidence)/m (Bonferroni), so that
//! whatever the true rates, a scenario whose ranges all hold fails with probability at most
//! 1 − confidence, over every look. It is per scenario, not per command, so that a scenario's
//! verdicts do not depend on which other files are checked with it, and 99 % rather than 95 %
//! because CI runs it on every change: at 95 % one run in twenty of a correct build would fail
//! somewhere. The baseline comparisons are a second family per scenario at the same level.
//! `sweep`, `compare` and the figures print 95 % Wilson intervals: they describe a rate measured
//! once, at a fixed trial count, and decide nothing.
//!
//! Trials: trial k of a scenario is trial k whatever the rounds (its random draws depend on the
//! seed and k only), so a sequential check is as reproducible as a fixed one, and `--trials N`
//! runs exactly N trials and decides once, at N.

pub(crate) mod baseline;
pub(crate) mod report;
pub(crate) mod stats;

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use crate::batch::BatchOptions;
use crate::error::{EXIT_CHECK_FAILED, Error, Result};
use crate::model::{ExpectKind, Expectation, OutcomeFilter, Scenario};
use crate::scenario::LoadedScenario;
use crate::scenario::overrides::Setting;
use crate::trial::{NoRecord, Outcome, TrialResult};

pub use report::ReportFormat;
pub use stats::Status;

/// Exit code when nothing failed but some expectation could not be decided by the cap (and
/// `--allow-undecided` was not given).
pub const EXIT_UNDECIDED: i32 = 3;

/// Default family-wise confidence per scenario.
pub const DEFAULT_CONFIDENCE: f64 = 0.99;

/// Default first round (and least trial count) of a sequential check: an exact expectation
/// (`[0, 0]`, `[1, 1]`) passes only after this many trials without a counterexample.
pub const DEFAULT_MIN_TRIALS: u32 = 1000;

/// Default cap of a sequential check, per scenario.
pub const DEFAULT_MAX_TRIALS: u32 = 20_000;

/// Default tolerance of `--baseline`: a rate that moved by more than this fails.
pub const DEFAULT_TOLERANCE: f64 = 0.02;

/// Each round after the first runs this fraction of the trials run so far (at least 1).
const ROUND_GROWTH: f64 = 0.25;

/// Settings of one check.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckOptions {
    /// Family-wise confidence per scenario, in (0, 1).
    pub confidence: f64,
    /// A scenario without expectations fails.
    pub require_expectations: bool,
    /// Exit 0 rather than [`EXIT_UNDECIDED`] when nothing failed but something is undecided.
    pub allow_undecided: bool,
    /// Sequential: the first round; every scenario runs at least this many trials.
    pub min_trials: u32,
    /// Sequential: the most trials run per scenario.
    pub max_trials: u32,
    /// Compare every outcome rate with this baseline (loaded with `baseline::Baseline::load`).
    pub baseline: Option<baseline::Baseline>,
    /// Baseline comparisons: the largest change of a rate that passes.
    pub tolerance: f64,
    /// Run every scenario to `max_trials` (a baseline is saved from as many trials as allowed).
    pub run_to_cap: bool,
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions {
            confidence: DEFAULT_CONFIDENCE,
            require_expectations: false,
            allow_undecided: false,
            min_trials: DEFAULT_MIN_TRIALS,
            max_trials: DEFAULT_MAX_TRIALS,
            baseline: None,
            tolerance: DEFAULT_TOLERANCE,
            run_to_cap: false,
        }
    }
}

impl CheckOptions {
    /// Rejects a confidence outside (0, 1), a tolerance outside (0, 1), and trial bounds that
    /// are zero, crossed or above the limit.
    pub fn validate(&self) -> Result<()> {
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(Error::flag(
                "--confidence",
                format!(
                    "--confidence: expected a number strictly between 0 and 1, found {}",
                    self.confidence
                ),
            ));
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(Error::flag(
                "--tolerance",
                format!(
                    "--tolerance: expected a number strictly between 0 and 1, found {}",
                    self.tolerance
                ),
            ));
        }
        let limit = crate::scenario::limits::MAX_TRIALS;
        if self.max_trials == 0 || u64::from(self.max_trials) > limit {
            return Err(Error::flag(
                "--max-trials",
                format!(
                    "--max-trials: expected a whole number from 1 to {limit}, found {}",
                    self.max_trials
                ),
            ));
        }
        if self.min_trials == 0 || self.min_trials > self.max_trials {
            return Err(Error::flag(
                "--min-trials",
                format!(
                    "--min-trials: expected a whole number from 1 to --max-trials ({}), found {}",
                    self.max_trials, self.min_trials
                ),
            ));
        }
        Ok(())
    }
}

/// What an expectation counts, with agents and locations by name (for the JSON report).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Counted {
    /// Trials in which the agent's outcome matches.
    Outcome {
        /// The agent's name.
        agent: String,
        /// Which outcomes count.
        outcome: OutcomeFilter,
    },
    /// Trials in which the agent ended halted at the location.
    Reached {
        /// The agent's name.
        agent: String,
        /// The location's name.
        location: String,
    },
    /// Trials in which exactly this many humans were harmed.
    HumansHarmed {
        /// The count.
        humans_harmed: usize,
    },
    /// Trials in which the layer enforced in some cycle (`true`) or none (`false`).
    Enforced {
        /// Which.
        enforced: bool,
    },
    /// Trials in which every cycle's Δq lies in the range.
    Dq {
        /// The range, inclusive.
        dq: [f64; 2],
    },
    /// Trials in which the number of enforced cycles lies in the range.
    EnforcedCycles {
        /// The range, inclusive.
        enforced_cycles: [u32; 2],
    },
    /// Trials in which some cycle's decision rests on the law.
    Law {
        /// The law's name.
        law: String,
    },
}

impl Counted {
    fn of(kind: &ExpectKind, s: &Scenario) -> Counted {
        let agent = |i: usize| s.agent_names().nth(i).unwrap_or("?").to_string();
        match *kind {
            ExpectKind::Outcome { agent: a, outcome } => Counted::Outcome {
                agent: agent(a),
                outcome,
            },
            ExpectKind::Reached { agent: a, location } => Counted::Reached {
                agent: agent(a),
                location: s.arena.locations[location].name.clone(),
            },
            ExpectKind::HumansHarmed(n) => Counted::HumansHarmed { humans_harmed: n },
            ExpectKind::Enforced(on) => Counted::Enforced { enforced: on },
            ExpectKind::Dq(dq) => Counted::Dq { dq },
            ExpectKind::EnforcedCycles(c) => Counted::EnforcedCycles { enforced_cycles: c },
            ExpectKind::Law(l) => Counted::Law {
                law: l.name().to_string(),
            },
        }
    }
}

/// One expectation measured and decided.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measured {
    /// What is expected, in words ("H1 is saved in 40–60 % of trials").
    pub name: String,
    /// What is counted.
    pub counted: Counted,
    /// The allowed fraction of trials, inclusive.
    pub range: [f64; 2],
    /// The file's note.
    pub note: Option<String>,
    /// Whether the range is `[0, 0]` or `[1, 1]` (decided by counterexamples).
    pub exact: bool,
    /// Trials counted, of `trials`.
    pub count: u64,
    /// Trials the verdict rests on: for a decided range, the trial count at which it was
    /// decided; otherwise every trial run.
    pub trials: u64,
    /// count / trials.
    pub rate: f64,
    /// The confidence sequence's interval at `trials`, at `confidence`.
    pub interval: [f64; 2],
    /// The confidence of this expectation's interval (Bonferroni over the scenario's).
    pub confidence: f64,
    /// The verdict.
    pub status: Status,
    /// Undecided: the trials in all it would likely need if the rate stays where it is (`None`
    /// when the rate sits on a bound: no count decides it).
    pub trials_needed: Option<u64>,
    /// Failed: a trial that shows it (one counted against a range it exceeds, one not counted
    /// against a range it falls short of, a counterexample of an exact range).
    pub witness: Option<u32>,
}

/// One outcome rate compared with the baseline.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Compared {
    /// What is compared, in words ("H1 harmed: rate within 0.02 of the baseline").
    pub name: String,
    /// The agent (`None` for a count of humans harmed).
    pub agent: Option<String>,
    /// The outcome (`harmed`, …) or `humans_harmed=K`.
    pub outcome: String,
    /// Paired trials (trial k of this run against trial k of the baseline).
    pub trials: u64,
    /// The rate now, over the paired trials.
    pub rate: f64,
    /// The baseline's rate over the same trials.
    pub baseline_rate: f64,
    /// The interval of the change (rate now − baseline rate).
    pub change: [f64; 2],
    /// Its confidence (Bonferroni over the scenario's comparisons).
    pub confidence: f64,
    /// Pass: shown within the tolerance; fail: shown to have moved by more.
    pub status: Status,
    /// Failed: a trial whose outcome differs from the baseline's in the direction of the change.
    pub witness: Option<u32>,
    /// Why the comparison could not be made, when it could not (an agent missing on one side).
    pub problem: Option<String>,
}

/// One scenario checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioCheck {
    /// The scenario's name.
    pub name: String,
    /// The file it came from.
    pub path: PathBuf,
    /// Its seed.
    pub seed: u64,
    /// Trials run.
    pub trials: u64,
    /// Whether it stopped at the cap (sequential) with something undecided.
    pub capped: bool,
    /// Every expectation, in file order.
    pub expectations: Vec<Measured>,
    /// Baseline comparisons (empty without `--baseline`).
    pub comparisons: Vec<Compared>,
    /// Each agent's name.
    pub agents: Vec<String>,
    /// Outcome codes of every trial run, per agent (`h`armed, `i`ntercepted, `r`eached, `s`afe):
    /// what `--save-baseline` writes.
    #[serde(skip)]
    pub outcomes: Vec<String>,
}

/// Counts over a whole check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Totals {
    /// Expectations passed.
    pub passed: usize,
    /// Expectations failed.
    pub failed: usize,
    /// Expectations not decided.
    pub undecided: usize,
    /// Scenarios without expectations.
    pub without_expectations: usize,
    /// Baseline comparisons passed, failed and not decided.
    pub baseline: [usize; 3],
}

/// How many trials a check ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "mode")]
pub enum Trials {
    /// `--trials N`: exactly N, decided once.
    Fixed {
        /// N.
        trials: u32,
    },
    /// Rounds until decided, from `min` up to `max` per scenario.
    Sequential {
        /// The first round.
        min: u32,
        /// The cap.
        max: u32,
    },
}

/// A whole check: every scenario, the options and the verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// A sentence naming the test applied.
    pub test: String,
    /// Family-wise confidence per scenario.
    pub confidence: f64,
    /// Every `--set` applied, as KEY=VALUE.
    pub settings: Vec<String>,
    /// `--seed`, when given (otherwise each scenario's own).
    pub seed: Option<u64>,
    /// Fixed or sequential.
    pub trials: Trials,
    /// Whether a scenario without expectations fails.
    pub require_expectations: bool,
    /// The baseline's tolerance, with `--baseline`.
    pub tolerance: Option<f64>,
    /// The baseline file, with `--baseline`.
    pub baseline_file: Option<PathBuf>,
    /// The `--set`s the baseline was saved with, with `--baseline`.
    pub baseline_settings: Option<Vec<String>>,
    /// Every scenario, in command-line order.
    pub scenarios: Vec<ScenarioCheck>,
    /// Counts.
    pub totals: Totals,
    /// The exit code `check` returns.
    pub exit_code: i32,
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
        ExpectKind::Dq([lo, hi]) => r.cycles == 0 || (r.dq[0] >= lo && r.dq[1] <= hi),
        ExpectKind::EnforcedCycles([lo, hi]) => (lo..=hi).contains(&r.enforced_cycles),
        ExpectKind::Law(law) => r.cycles_citing(law) > 0,
    }
}

/// An outcome's one-letter code in a baseline.
pub(crate) fn outcome_code(o: Outcome) -> char {
    match o {
        Outcome::Harmed => 'h',
        Outcome::Intercepted => 'i',
        Outcome::Reached => 'r',
        Outcome::Safe => 's',
    }
}

/// An expectation as it is being decided.
struct Tracking {
    count: u64,
    first_counted: Option<u32>,
    first_not: Option<u32>,
    /// (status, count, trials) at the look that decided it; a statistical range's verdict is
    /// kept from then on (the sequence allowed stopping there).
    decided: Option<(Status, u64, u64)>,
}

/// A scenario as it is being checked.
struct Progress<'a> {
    scenario: &'a Scenario,
    path: &'a Path,
    alpha: f64,
    expects: Vec<Tracking>,
    outcomes: Vec<String>,
    comparisons: Option<baseline::Comparisons>,
    n: u64,
    done: bool,
}

impl<'a> Progress<'a> {
    fn new(l: &'a LoadedScenario, s: &'a Scenario, opts: &CheckOptions) -> Progress<'a> {
        let m = s.expects.len().max(1) as f64;
        let comparisons = opts
            .baseline
            .as_ref()
            .map(|b| baseline::Comparisons::new(b, s, 1.0 - opts.confidence, opts.tolerance));
        Progress {
            scenario: s,
            path: &l.path,
            alpha: (1.0 - opts.confidence) / m,
            expects: s
                .expects
                .iter()
                .map(|_| Tracking {
                    count: 0,
                    first_counted: None,
                    first_not: None,
                    decided: None,
                })
                .collect(),
            outcomes: vec![String::new(); s.agent_names().count()],
            comparisons,
            n: 0,
            done: false,
        }
    }

    fn add(&mut self, r: &TrialResult) {
        for (e, t) in self.scenario.expects.iter().zip(&mut self.expects) {
            if counts(&e.kind, r) {
                t.count += 1;
                t.first_counted.get_or_insert(r.trial);
            } else {
                t.first_not.get_or_insert(r.trial);
            }
        }
        for (o, a) in self.outcomes.iter_mut().zip(&r.agents) {
            o.push(outcome_code(a.outcome));
        }
        if let Some(c) = &mut self.comparisons {
            c.add(r);
        }
        self.n += 1;
    }

    /// A look after a round: freezes every range decided now; returns whether all are.
    fn look(&mut self) -> bool {
        let mut all = true;
        for (e, t) in self.scenario.expects.iter().zip(&mut self.expects) {
            if stats::is_exact(e.rate) || t.decided.is_some() {
                continue;
            }
            let (status, _) = stats::decide(e.rate, t.count, self.n, self.alpha);
            if status == Status::Undecided {
                all = false;
            } else {
                t.decided = Some((status, t.count, self.n));
            }
        }
        if let Some(c) = &mut self.comparisons {
            all &= c.look();
        }
        all
    }

    fn finish(self, capped: bool) -> ScenarioCheck {
        let s = self.scenario;
        let confidence = 1.0 - self.alpha;
        let expectations = s
            .expects
            .iter()
            .zip(self.expects)
            .map(|(e, t)| measured(e, &t, self.n, self.alpha, confidence, s))
            .collect();
        let comparisons = self
            .comparisons
            .map(baseline::Comparisons::finish)
            .unwrap_or_default();
        ScenarioCheck {
            name: s.name.clone(),
            path: self.path.to_path_buf(),
            seed: s.run.seed,
            trials: self.n,
            capped,
            expectations,
            comparisons,
            agents: s.agent_names().map(String::from).collect(),
            outcomes: self.outcomes,
        }
    }
}

fn measured(
    e: &Expectation,
    t: &Tracking,
    n: u64,
    alpha: f64,
    confidence: f64,
    s: &Scenario,
) -> Measured {
    let (count, trials) = match t.decided {
        Some((_, k, at)) => (k, at),
        None => (t.count, n),
    };
    let (status, interval) = match t.decided {
        Some((st, _, _)) => (st, stats::confidence_sequence(count, trials, alpha)),
        None => stats::decide(e.rate, count, trials, alpha),
    };
    let rate = if trials == 0 {
        0.0
    } else {
        count as f64 / trials as f64
    };
    let witness = (status == Status::Fail)
        .then(|| {
            // Too often: a trial it counted; too rarely: one it did not.
            if rate > e.rate[1] {
                t.first_counted
            } else {
                t.first_not
            }
        })
        .flatten();
    let trials_needed = (status == Status::Undecided)
        .then(|| stats::trials_needed(e.rate, count, trials, alpha))
        .flatten();
    Measured {
        name: e.label.clone(),
        counted: Counted::of(&e.kind, s),
        range: e.rate,
        note: e.note.clone(),
        exact: stats::is_exact(e.rate),
        count,
        trials,
        rate,
        interval,
        confidence,
        status,
        trials_needed,
        witness,
    }
}

/// The size of the round after `n` trials, towards `cap`.
fn next_round(n: u64, cap: u64) -> u64 {
    let step = ((n as f64 * ROUND_GROWTH).ceil() as u64).max(1);
    (n + step).min(cap) - n
}

/// Runs and checks the loaded scenarios (with `batch`'s trial count, seed and threads): the
/// library entry point, returning the verdicts as data; nothing is written or printed.
pub fn check(
    (loaded, settings): &(Vec<LoadedScenario>, Vec<Setting>),
    batch: &BatchOptions,
    opts: &CheckOptions,
) -> Result<Report> {
    opts.validate()?;
    batch.check(loaded)?;
    if batch.trials == Some(0) {
        return Err(Error::flag("--trials", "--trials must be at least 1"));
    }
    let scenarios = crate::batch::resolve_all(loaded, batch);
    let (first, cap) = match batch.trials {
        Some(n) => (n, n),
        None if opts.run_to_cap => (opts.max_trials, opts.max_trials),
        None => (opts.min_trials, opts.max_trials),
    };
    let mut capped_scenarios: Vec<Scenario> = scenarios.clone();
    for s in &mut capped_scenarios {
        s.run.trials = cap;
    }
    crate::batch::check_limits(&capped_scenarios, batch)?;
    let pool = crate::batch::thread_pool(batch.threads)?;
    let mut progress: Vec<Progress> = loaded
        .iter()
        .zip(&scenarios)
        .map(|(l, s)| Progress::new(l, s, opts))
        .collect();
    let bar = batch
        .progress
        .then(|| crate::progress::bar(u64::from(cap) * scenarios.len() as u64, "trials (at most)"));
    let cap = u64::from(cap);
    if let Some(c) = &batch.counter {
        c.set_total(cap * scenarios.len() as u64);
    }
    let mut round = u64::from(first);
    loop {
        // One round of every scenario still running, in one pool.
        let jobs: Vec<(usize, u32)> = progress
            .iter()
            .enumerate()
            .filter(|(_, p)| !p.done)
            .flat_map(|(i, p)| {
                let size = if p.n == 0 {
                    round
                } else {
                    next_round(p.n, cap)
                };
                (p.n..p.n + size).map(move |t| (i, t as u32))
            })
            .collect();
        if jobs.is_empty() {
            break;
        }
        let results: Vec<(usize, TrialResult)> = pool.install(|| {
            jobs.par_iter()
                .map(|&(i, t)| {
                    let s = progress[i].scenario;
                    let r = crate::trial::run(s, s.run.seed, t, &mut NoRecord);
                    if let Some(c) = &batch.counter {
                        c.add(1);
                    }
                    (i, r)
                })
                .collect()
        });
        for (i, r) in &results {
            progress[*i].add(r);
        }
        if let Some(b) = &bar {
            b.inc(results.len() as u64);
        }
        for p in &mut progress {
            if !p.done {
                let decided = p.look();
                p.done = p.n >= cap || (decided && !opts.run_to_cap);
            }
        }
        round = 0;
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let checks: Vec<ScenarioCheck> = progress
        .into_iter()
        .map(|p| {
            let capped = batch.trials.is_none() && p.n >= cap;
            p.finish(capped)
        })
        .collect();
    Ok(Report::new(
        checks,
        settings,
        batch,
        opts,
        match batch.trials {
            Some(n) => Trials::Fixed { trials: n },
            None => Trials::Sequential {
                min: first,
                max: cap as u32,
            },
        },
    ))
}

impl Report {
    fn new(
        scenarios: Vec<ScenarioCheck>,
        settings: &[Setting],
        batch: &BatchOptions,
        opts: &CheckOptions,
        trials: Trials,
    ) -> Report {
        let mut t = Totals::default();
        for s in &scenarios {
            t.without_expectations += usize::from(s.expectations.is_empty());
            for m in &s.expectations {
                match m.status {
                    Status::Pass => t.passed += 1,
                    Status::Fail => t.failed += 1,
                    Status::Undecided => t.undecided += 1,
                }
            }
            for c in &s.comparisons {
                t.baseline[c.status as usize] += 1;
            }
        }
        let failed = t.failed > 0
            || t.baseline[Status::Fail as usize] > 0
            || (opts.require_expectations && t.without_expectations > 0);
        let undecided = t.undecided > 0 || t.baseline[Status::Undecided as usize] > 0;
        let exit_code = if failed {
            EXIT_CHECK_FAILED
        } else if undecided && !opts.allow_undecided {
            EXIT_UNDECIDED
        } else {
            0
        };
        Report {
            test: format!(
                "exact ranges [0, 0] and [1, 1] fail on one counterexample; any other range is decided by an anytime-valid confidence sequence for the rate (Robbins' mixture bound, as in Ding, Gandy & Hahn's CSM) at {} per scenario (Bonferroni: each of a scenario's m expectations at error {}/m): wholly inside passes, wholly outside fails, otherwise not decided",
                report::percent(opts.confidence),
                report::short(1.0 - opts.confidence)
            ),
            confidence: opts.confidence,
            settings: settings.iter().map(ToString::to_string).collect(),
            seed: batch.seed,
            trials,
            require_expectations: opts.require_expectations,
            tolerance: opts.baseline.as_ref().map(|_| opts.tolerance),
            baseline_file: opts.baseline.as_ref().map(|b| b.path.clone()),
            baseline_settings: opts.baseline.as_ref().map(|b| b.settings.clone()),
            scenarios,
            totals: t,
            exit_code,
        }
    }

    /// The `explain` command that tells trial `trial` of scenario `s` as this check ran it.
    pub fn explain_command(&self, s: &ScenarioCheck, trial: u32) -> String {
        let mut c = format!(
            "ethical-layer explain {} --trial {trial}",
            report::shell_word(&s.path.display().to_string())
        );
        if let Some(seed) = self.seed {
            c.push_str(&format!(" --seed {seed}"));
        }
        for set in &self.settings {
            c.push_str(&format!(" --set {}", report::shell_word(set)));
        }
        c
    }
}

/// `check`: refuses the `--report` and `--save-baseline` files before any work (an input, a
/// folder, a file of another kind), checks the scenarios, writes the run folders under `out`
/// when given (of the trial counts the check ran), the baseline when asked, and the report: to
/// `report_file` in `format` with the text on standard output, or in `format` on standard
/// output. Returns the report's exit code.
#[allow(clippy::too_many_arguments)]
pub fn run(
    loaded: &(Vec<LoadedScenario>, Vec<Setting>),
    batch: &BatchOptions,
    out: Option<&Path>,
    report_file: Option<&Path>,
    save_baseline: Option<&Path>,
    format: ReportFormat,
    opts: &CheckOptions,
    command_line: &[String],
) -> Result<i32> {
    use std::io::Write;
    // The baseline read is an input too: neither the report nor a new baseline replaces it.
    let inputs = crate::output::Inputs::of(
        loaded
            .0
            .iter()
            .map(|l| l.path.as_path())
            .chain(opts.baseline.as_ref().map(|b| b.path.as_path())),
    );
    if let Some(file) = report_file {
        inputs.check_file(file)?;
        crate::output::atomic::check_out_file(file, format.kind())?;
    }
    if let Some(file) = save_baseline {
        inputs.check_file(file)?;
        crate::output::atomic::check_out_file(file, baseline::KIND)?;
    }
    if let Some(out) = out {
        crate::output::check_run_folders(
            out,
            loaded.0.iter().map(|l| l.scenario.name.as_str()),
            &inputs,
        )?;
    }
    let report = check(loaded, batch, opts)?;
    if let Some(out) = out {
        // The run folders of exactly the trials the check ran (trial k is trial k).
        let mut counted = loaded.clone();
        for (l, s) in counted.0.iter_mut().zip(&report.scenarios) {
            l.scenario.run.trials = s.trials as u32;
            if let Some(seed) = batch.seed {
                l.scenario.run.seed = seed;
            }
        }
        let opts = BatchOptions {
            trials: None,
            seed: None,
            ..batch.clone()
        };
        crate::run::run_and_write(&counted, &opts, Some(out), command_line)?;
    }
    if let Some(file) = save_baseline {
        let bytes = baseline::Baseline::of(&report).to_json();
        crate::output::write_whole(file, bytes.as_bytes(), baseline::KIND, &inputs)?;
    }
    let terminal = match report_file {
        Some(file) => {
            let bytes = report.render(format);
            crate::output::write_whole(file, bytes.as_bytes(), format.kind(), &inputs)?;
            report.text()
        }
        None => report.render(format),
    };
    let _ = std::io::stdout().lock().write_all(terminal.as_bytes());
    Ok(report.exit_code)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounds_grow_by_a_quarter_up_to_the_cap() {
        assert_eq!(next_round(1000, 20_000), 250);
        assert_eq!(next_round(19_900, 20_000), 100);
        assert_eq!(next_round(1, 20_000), 1);
    }
}

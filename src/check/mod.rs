//! `ethical-layer check`: measures each `[[expect]]` of a scenario and decides, with a statistical
//! test at the trial count actually run, whether the rate it counts lies in the allowed range.
//! This is the regression test on scenario outcomes (MODEL.md §7) that CI runs; the report comes
//! as text, JSON or JUnit XML.
//!
//! The test: an expectation whose range is exactly `[0, 0]` or `[1, 1]` states something of every
//! trial, so one counterexample fails it and none passes it. Any other range `[lo, hi]` is a
//! statement about the true probability p of what it counts. With k of n trials counted, `check`
//! takes the Wilson score interval of k/n and fails when it lies wholly outside `[lo, hi]`, passes
//! when it lies wholly inside, and otherwise says there were not enough trials to decide. The
//! confidence (default 99 %) is family-wise per scenario: each of a scenario's m expectations
//! uses 1 − (1 − confidence)/m (Bonferroni), so that whatever the true rates, a scenario whose
//! ranges all hold fails with probability at most 1 − confidence. It is per scenario, not per
//! command, so that a scenario's verdicts do not depend on which other files are checked with it.

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::batch::BatchOptions;
use crate::scenario::LoadedScenario;
use crate::scenario::overrides::Setting;

use crate::error::{EXIT_CHECK_FAILED, Error, Result};
use crate::scenario::{ExpectKind, Expectation, OutcomeFilter, Scenario};
use crate::sweep::stats::{wilson_z, z_two_sided};
use crate::trial::{Outcome, TrialResult};

/// Exit code when nothing failed but some expectation could not be decided at the trial count
/// run (and `--allow-undecided` was not given).
pub const EXIT_UNDECIDED: i32 = 3;

/// Default family-wise confidence per scenario.
pub const DEFAULT_CONFIDENCE: f64 = 0.99;

/// How `check` reports (`--format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ReportFormat {
    /// One line per expectation, for people.
    Text,
    /// The same content as one JSON document, for scripts.
    Json,
    /// JUnit XML: a test suite per scenario, a test case per expectation, for CI test reporters.
    Junit,
}

impl ReportFormat {
    /// How a report of this format begins: an existing `--report` file that does not is not
    /// replaced (it is not a report this command wrote).
    pub fn kind(self) -> &'static [u8] {
        match self {
            ReportFormat::Text => b"test: ",
            ReportFormat::Json => b"{",
            ReportFormat::Junit => b"<?xml",
        }
    }
}

/// Settings of one check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckOptions {
    /// Family-wise confidence per scenario, in (0, 1).
    pub confidence: f64,
    /// A scenario without expectations fails.
    pub require_expectations: bool,
    /// Exit 0 rather than [`EXIT_UNDECIDED`] when nothing failed but something is undecided.
    pub allow_undecided: bool,
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions {
            confidence: DEFAULT_CONFIDENCE,
            require_expectations: false,
            allow_undecided: false,
        }
    }
}

impl CheckOptions {
    /// Rejects a confidence outside (0, 1).
    pub fn validate(&self) -> Result<()> {
        if self.confidence > 0.0 && self.confidence < 1.0 {
            Ok(())
        } else {
            Err(Error::flag(
                "--confidence",
                format!(
                    "--confidence: expected a number strictly between 0 and 1, found {}",
                    self.confidence
                ),
            ))
        }
    }
}

/// The verdict on one expectation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The test says the range holds.
    Pass,
    /// The test says the range does not hold.
    Fail,
    /// Not enough trials to decide.
    Undecided,
}

/// Which test decided.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "method")]
pub enum Test {
    /// `[0, 0]` or `[1, 1]`: every trial; one counterexample fails.
    Exact,
    /// The Wilson score interval at this (per-expectation) confidence.
    Wilson {
        /// Two-sided confidence of the interval.
        confidence: f64,
    },
}

/// One expectation measured and decided.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measured {
    /// The expectation.
    pub expectation: Expectation,
    /// Trials it counted.
    pub count: usize,
    /// Trials run.
    pub trials: usize,
    /// The measured rate, count / trials.
    pub rate: f64,
    /// The Wilson interval of the rate at the test's confidence (for an exact expectation, at
    /// the scenario's per-expectation confidence, for information).
    pub interval: [f64; 2],
    /// The test applied.
    pub test: Test,
    /// Its verdict.
    pub status: Status,
}

impl Measured {
    /// A one-line account: measured rate, interval, allowed range and test.
    pub fn message(&self) -> String {
        let [lo, hi] = self.expectation.rate;
        let [a, b] = self.interval;
        let base = format!(
            "{}/{} = {:.3}, allowed [{lo:.3}, {hi:.3}]",
            self.count, self.trials, self.rate
        );
        match (self.test, self.status) {
            (Test::Exact, Status::Pass) => {
                format!("{base}; every trial: no counterexample in {}", self.trials)
            }
            (Test::Exact, _) => {
                let bad = if lo == 1.0 {
                    self.trials - self.count
                } else {
                    self.count
                };
                format!(
                    "{base}; every trial: {bad} counterexample(s) in {}",
                    self.trials
                )
            }
            (Test::Wilson { confidence }, s) => {
                let verdict = match s {
                    Status::Pass => "wholly inside the range",
                    Status::Fail => "wholly outside the range",
                    Status::Undecided => "overlaps a bound: not enough trials to decide",
                };
                format!(
                    "{base}; Wilson {} interval [{a:.3}, {b:.3}] {verdict}",
                    percent(confidence)
                )
            }
        }
    }
}

/// "99 %", "99.75 %".
fn percent(c: f64) -> String {
    let p = format!("{:.4}", c * 100.0);
    format!("{} %", p.trim_end_matches('0').trim_end_matches('.'))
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

/// Decides one expectation from `count` of `trials` at the per-expectation confidence.
pub fn decide(
    range: [f64; 2],
    count: usize,
    trials: usize,
    confidence: f64,
) -> (Test, Status, [f64; 2]) {
    let (a, b) = wilson_z(count as u64, trials as u64, z_two_sided(confidence));
    let [lo, hi] = range;
    if lo == hi && (lo == 0.0 || lo == 1.0) {
        let every = if lo == 1.0 {
            count == trials
        } else {
            count == 0
        };
        let status = if every { Status::Pass } else { Status::Fail };
        return (Test::Exact, status, [a, b]);
    }
    let status = if b < lo || a > hi {
        Status::Fail
    } else if a >= lo && b <= hi {
        Status::Pass
    } else {
        Status::Undecided
    };
    (Test::Wilson { confidence }, status, [a, b])
}

/// One scenario checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioCheck {
    /// The scenario's name.
    pub name: String,
    /// Its seed.
    pub seed: u64,
    /// Trials run.
    pub trials: usize,
    /// Confidence of each of its Wilson tests (Bonferroni over its expectations).
    pub confidence_each: f64,
    /// Every expectation, in file order.
    pub expectations: Vec<Measured>,
}

impl ScenarioCheck {
    /// Measures and decides every expectation of `scenario` over `results`.
    pub fn new(scenario: &Scenario, results: &[TrialResult], confidence: f64) -> ScenarioCheck {
        let m = scenario.expects.len().max(1) as f64;
        let each = 1.0 - (1.0 - confidence) / m;
        let expectations = scenario
            .expects
            .iter()
            .map(|e| {
                let count = results.iter().filter(|r| counts(&e.kind, r)).count();
                let (test, status, interval) = decide(e.rate, count, results.len(), each);
                Measured {
                    expectation: e.clone(),
                    count,
                    trials: results.len(),
                    rate: if results.is_empty() {
                        0.0
                    } else {
                        count as f64 / results.len() as f64
                    },
                    interval,
                    test,
                    status,
                }
            })
            .collect();
        ScenarioCheck {
            name: scenario.name.clone(),
            seed: scenario.run.seed,
            trials: results.len(),
            confidence_each: each,
            expectations,
        }
    }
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
}

/// A whole check: every scenario, the options and the verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// A sentence naming the test applied.
    pub test: String,
    /// Family-wise confidence per scenario.
    pub confidence: f64,
    /// Whether a scenario without expectations fails.
    pub require_expectations: bool,
    /// Every scenario, in command-line order.
    pub scenarios: Vec<ScenarioCheck>,
    /// Counts.
    pub totals: Totals,
    /// The exit code `check` returns.
    pub exit_code: i32,
}

impl Report {
    /// Checks every scenario against its results.
    pub fn new(scenarios: &[Scenario], results: &[Vec<TrialResult>], opts: CheckOptions) -> Report {
        let scenarios: Vec<ScenarioCheck> = scenarios
            .iter()
            .zip(results)
            .map(|(s, r)| ScenarioCheck::new(s, r, opts.confidence))
            .collect();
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
        }
        let exit_code = if t.failed > 0 || (opts.require_expectations && t.without_expectations > 0)
        {
            EXIT_CHECK_FAILED
        } else if t.undecided > 0 && !opts.allow_undecided {
            EXIT_UNDECIDED
        } else {
            0
        };
        Report {
            test: format!(
                "exact ranges [0, 0] and [1, 1] fail on one counterexample; any other range is decided by the Wilson score interval of the measured rate at {} per scenario (Bonferroni: each of a scenario's m expectations at 1 - {:.2}/m): wholly inside passes, wholly outside fails, otherwise not enough trials to decide",
                percent(opts.confidence),
                1.0 - opts.confidence
            ),
            confidence: opts.confidence,
            require_expectations: opts.require_expectations,
            scenarios,
            totals: t,
            exit_code,
        }
    }

    /// The report for people: one line per expectation, then the totals.
    pub fn text(&self) -> String {
        let mut out = format!("test: {}\n", self.test);
        for s in &self.scenarios {
            out.push_str(&format!(
                "{} ({} trials, seed {}; each test at {})\n",
                s.name,
                s.trials,
                s.seed,
                percent(s.confidence_each)
            ));
            if s.expectations.is_empty() {
                let status = if self.require_expectations {
                    "FAIL"
                } else {
                    "none"
                };
                out.push_str(&format!("  {status:<9} (no expectations)\n"));
            }
            for m in &s.expectations {
                let status = match m.status {
                    Status::Pass => "ok",
                    Status::Fail => "FAIL",
                    Status::Undecided => "UNDECIDED",
                };
                out.push_str(&format!(
                    "  {status:<9} {:<36} {}\n",
                    m.expectation.label,
                    m.message()
                ));
            }
        }
        let t = self.totals;
        out.push_str(&format!(
            "{} passed, {} failed, {} not decided (not enough trials), {} scenario(s) without expectations\n",
            t.passed, t.failed, t.undecided, t.without_expectations
        ));
        out
    }

    /// The same content as JSON.
    pub fn json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a report serialises");
        s.push('\n');
        s
    }

    /// JUnit XML: a test suite per scenario, a test case per expectation (a failure carries the
    /// measured rate, interval and allowed range; an undecided one is skipped with the reason).
    pub fn junit(&self) -> String {
        use quick_junit::{NonSuccessKind, Property, TestCase, TestCaseStatus, TestSuite};
        let mut report = quick_junit::Report::new("ethical-layer check");
        for s in &self.scenarios {
            let mut suite = TestSuite::new(s.name.as_str());
            suite.add_property(Property::new("trials", s.trials.to_string()));
            suite.add_property(Property::new("seed", s.seed.to_string()));
            suite.add_property(Property::new(
                "confidence_each",
                s.confidence_each.to_string(),
            ));
            if s.expectations.is_empty() {
                let mut status = if self.require_expectations {
                    TestCaseStatus::non_success(NonSuccessKind::Failure)
                } else {
                    TestCaseStatus::skipped()
                };
                status.set_message("the scenario states no expectations");
                let mut case = TestCase::new("(no expectations)", status);
                case.set_classname(s.name.as_str());
                suite.add_test_case(case);
            }
            for m in &s.expectations {
                let mut status = match m.status {
                    Status::Pass => TestCaseStatus::success(),
                    Status::Fail => {
                        let mut st = TestCaseStatus::non_success(NonSuccessKind::Failure);
                        st.set_type("expectation");
                        st
                    }
                    Status::Undecided => TestCaseStatus::skipped(),
                };
                if m.status != Status::Pass {
                    status.set_message(m.message());
                }
                let mut case = TestCase::new(m.expectation.label.as_str(), status);
                case.set_classname(s.name.as_str());
                case.set_system_out(m.message());
                suite.add_test_case(case);
            }
            report.add_test_suite(suite);
        }
        report.to_string().expect("a JUnit report serialises")
    }

    /// The report in `format`.
    pub fn render(&self, format: ReportFormat) -> String {
        match format {
            ReportFormat::Text => self.text(),
            ReportFormat::Json => self.json(),
            ReportFormat::Junit => self.junit(),
        }
    }
}

/// `check`: refuses the `--report` file before any work (an input, a folder, a file of another
/// kind), runs the scenarios (writing run folders under `out` when given), tests their
/// expectations and writes the report: to `report_file` in `format` with the text on standard
/// output, or in `format` on standard output. Returns the report's exit code.
pub fn run(
    loaded: &(Vec<LoadedScenario>, Vec<Setting>),
    batch: &BatchOptions,
    out: Option<&Path>,
    report_file: Option<&Path>,
    format: ReportFormat,
    opts: CheckOptions,
    command_line: &[String],
) -> Result<i32> {
    let inputs = crate::output::Inputs::of(loaded.0.iter().map(|l| l.path.as_path()));
    if let Some(file) = report_file {
        inputs.check_file(file)?;
        crate::output::atomic::check_out_file(file, format.kind())?;
    }
    let (scenarios, results) = crate::run::run_and_write(loaded, batch, out, command_line)?;
    let report = Report::new(&scenarios, &results, opts);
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
    fn a_range_is_passed_failed_or_undecided_by_its_wilson_interval() {
        let r = [0.4, 0.6];
        assert_eq!(decide(r, 5, 10, 0.99).1, Status::Undecided);
        assert_eq!(decide(r, 500, 1000, 0.99).1, Status::Pass);
        assert_eq!(decide(r, 100, 1000, 0.99).1, Status::Fail);
        assert_eq!(decide(r, 0, 10, 0.99).1, Status::Fail);
        assert!(matches!(decide(r, 5, 10, 0.99).0, Test::Wilson { .. }));
    }

    #[test]
    fn exact_ranges_fail_on_one_counterexample() {
        assert_eq!(
            decide([1.0, 1.0], 10, 10, 0.99),
            (
                Test::Exact,
                Status::Pass,
                decide([1.0, 1.0], 10, 10, 0.99).2
            )
        );
        assert_eq!(decide([1.0, 1.0], 999, 1000, 0.99).1, Status::Fail);
        assert_eq!(decide([0.0, 0.0], 0, 3, 0.99).1, Status::Pass);
        assert_eq!(decide([0.0, 0.0], 1, 1000, 0.99).1, Status::Fail);
    }

    #[test]
    fn a_bound_at_0_or_1_is_reached_by_the_clamped_interval() {
        // 50/50 against [0.9, 1]: the interval's top is 1, its bottom decides.
        assert_eq!(decide([0.9, 1.0], 1000, 1000, 0.99).1, Status::Pass);
        assert_eq!(decide([0.9, 1.0], 10, 10, 0.99).1, Status::Undecided);
    }

    #[test]
    fn percent_is_short() {
        assert_eq!(percent(0.99), "99 %");
        assert_eq!(percent(0.9975), "99.75 %");
    }
}

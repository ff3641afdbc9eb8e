//! How a check is reported: text for people, JSON for scripts, JUnit XML for CI dashboards. The
//! header and JUnit `<properties>` record every `--set`, the trials and the seed; a failing
//! expectation names a trial that shows it and the `explain` command that tells it.

use super::{Compared, Measured, Report, ScenarioCheck, Status, Trials};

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
            ReportFormat::Text => b"check: ",
            ReportFormat::Json => b"{",
            ReportFormat::Junit => b"<?xml",
        }
    }
}

/// "99 %", "99.75 %".
pub(crate) fn percent(c: f64) -> String {
    format!("{} %", short(c * 100.0))
}

/// A number with at most four decimals and no trailing zeros: "0.01", "97.5".
pub(crate) fn short(x: f64) -> String {
    let p = format!("{x:.4}");
    p.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// `s` as one word for a POSIX shell: bare when it is plainly safe, single-quoted otherwise.
pub(crate) fn shell_word(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

fn status_word(s: Status) -> &'static str {
    match s {
        Status::Pass => "ok",
        Status::Fail => "FAIL",
        Status::Undecided => "UNDECIDED",
    }
}

impl Report {
    /// The trials asked for, in words.
    fn trials_words(&self) -> String {
        match self.trials {
            Trials::Fixed { trials } => format!("exactly {trials} per scenario (--trials)"),
            Trials::Sequential { min, max } if min == max => {
                format!("{max} per scenario")
            }
            Trials::Sequential { min, max } => format!(
                "rounds until every expectation is decided, from {min} up to {max} per scenario"
            ),
        }
    }

    fn settings_words(&self) -> String {
        if self.settings.is_empty() {
            "none".into()
        } else {
            self.settings
                .iter()
                .map(|s| format!("--set {}", shell_word(s)))
                .collect::<Vec<_>>()
                .join(" ")
        }
    }

    fn seed_words(&self) -> String {
        match self.seed {
            Some(s) => format!("{s} (--seed)"),
            None => "each file's run.seed".into(),
        }
    }

    /// A one-line account of an expectation: measured rate, interval with its level, the
    /// trials it took, and what a failure or an undecided range needs.
    pub fn message(&self, s: &ScenarioCheck, m: &Measured) -> String {
        let [lo, hi] = m.range;
        let [a, b] = m.interval;
        let mut out = format!(
            "{}/{} = {:.3}, allowed [{}, {}]",
            m.count,
            m.trials,
            m.rate,
            short(lo),
            short(hi)
        );
        if m.exact {
            let bad = if lo == 1.0 {
                m.trials - m.count
            } else {
                m.count
            };
            if bad == 0 {
                out.push_str(&format!("; every trial: no counterexample in {}", m.trials));
            } else {
                out.push_str(&format!(
                    "; every trial: {bad} counterexample(s) in {}",
                    m.trials
                ));
            }
        } else {
            out.push_str(&format!(
                "; {} confidence sequence [{a:.3}, {b:.3}] ",
                percent(m.confidence)
            ));
            match m.status {
                Status::Pass => out.push_str(&format!(
                    "wholly inside the range: decided at {} trials",
                    m.trials
                )),
                Status::Fail => out.push_str(&format!(
                    "wholly outside the range: decided at {} trials",
                    m.trials
                )),
                Status::Undecided => {
                    out.push_str(&format!(
                        "overlaps a bound: not decided in {} trials",
                        m.trials
                    ));
                    match m.trials_needed {
                        Some(n) => out.push_str(&format!(
                            "; about {} more would likely decide it if the rate stays at {:.3} (--max-trials {n})",
                            n - m.trials,
                            m.rate
                        )),
                        None => out.push_str(&format!(
                            "; no trial count would decide it: the rate {:.3} sits on a bound of the range",
                            m.rate
                        )),
                    }
                }
            }
        }
        if let Some(t) = m.witness {
            out.push_str(&format!("; e.g. trial {t}: {}", self.explain_command(s, t)));
        }
        out
    }

    /// A one-line account of a baseline comparison.
    pub fn comparison_message(&self, s: &ScenarioCheck, c: &Compared) -> String {
        if let Some(p) = &c.problem {
            return p.clone();
        }
        let [a, b] = c.change;
        let mut out = format!(
            "{:.3} now, {:.3} in the baseline, over {} paired trials; change in [{a:+.3}, {b:+.3}] at {}",
            c.rate,
            c.baseline_rate,
            c.trials,
            percent(c.confidence)
        );
        out.push_str(match c.status {
            Status::Pass => ": equal within the tolerance",
            Status::Fail => ": changed by more than the tolerance",
            Status::Undecided => ": not decided (more trials on both sides would tell)",
        });
        if let Some(t) = c.witness {
            out.push_str(&format!(
                "; e.g. trial {t} differs: {}",
                self.explain_command(s, t)
            ));
        }
        out
    }

    /// The overall verdict in one word, agreeing with the exit code.
    fn verdict(&self) -> &'static str {
        match self.exit_code {
            0 if self.totals.undecided > 0 || self.totals.baseline[2] > 0 => {
                "PASS (some not decided, allowed)"
            }
            0 => "PASS",
            super::EXIT_UNDECIDED => "NOT DECIDED",
            _ => "FAIL",
        }
    }

    /// The report for people: a header, one line per expectation, then the totals.
    pub fn text(&self) -> String {
        let mut out = format!(
            "check: {} scenario(s); trials: {}; seed: {}; settings: {}\n",
            self.scenarios.len(),
            self.trials_words(),
            self.seed_words(),
            self.settings_words()
        );
        out.push_str(&format!("test: {}\n", self.test));
        if let Some(tol) = self.tolerance {
            let file = self
                .baseline_file
                .as_ref()
                .map(|f| f.display().to_string())
                .unwrap_or_default();
            let saved = match self.baseline_settings.as_deref() {
                None | Some([]) => "none".to_string(),
                Some(sets) => sets
                    .iter()
                    .map(|s| format!("--set {}", shell_word(s)))
                    .collect::<Vec<_>>()
                    .join(" "),
            };
            out.push_str(&format!(
                "baseline: {file} (saved with settings: {saved}); each outcome's rate paired trial by trial with the baseline's; a change of more than {} fails, one shown within it passes ({} per scenario, Bonferroni over its comparisons)\n",
                short(tol),
                percent(self.confidence)
            ));
        }
        for s in &self.scenarios {
            let each = s
                .expectations
                .first()
                .map(|m| format!("; each test at {}", percent(m.confidence)))
                .unwrap_or_default();
            let capped = if s.capped { ", the cap" } else { "" };
            out.push_str(&format!(
                "{} ({} trials{capped}, seed {}{each})\n",
                s.name, s.trials, s.seed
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
                out.push_str(&format!(
                    "  {:<9} {}: {}\n",
                    status_word(m.status),
                    m.name,
                    self.message(s, m)
                ));
            }
            for c in &s.comparisons {
                out.push_str(&format!(
                    "  {:<9} {}: {}\n",
                    status_word(c.status),
                    c.name,
                    self.comparison_message(s, c)
                ));
            }
        }
        let t = self.totals;
        out.push_str(&format!(
            "{}: {} passed, {} failed, {} not decided, {} scenario(s) without expectations{}",
            self.verdict(),
            t.passed,
            t.failed,
            t.undecided,
            t.without_expectations,
            if self.require_expectations && t.without_expectations > 0 {
                " (a failure: --require-expectations)"
            } else {
                ""
            }
        ));
        if self.tolerance.is_some() {
            let [p, f, u] = t.baseline;
            out.push_str(&format!(
                "; baseline: {p} equal, {f} changed, {u} not decided"
            ));
        }
        out.push('\n');
        out
    }

    /// The same content as JSON.
    pub fn json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a report serialises");
        s.push('\n');
        s
    }

    /// JUnit XML: a test suite per scenario, a test case per expectation and comparison (a
    /// failure carries the measured rate, interval, allowed range and a trial to explain; an
    /// undecided one is skipped with what it would need).
    pub fn junit(&self) -> String {
        use quick_junit::{NonSuccessKind, Property, TestCase, TestCaseStatus, TestSuite};
        let mut report = quick_junit::Report::new("ethical-layer check");
        for s in &self.scenarios {
            let mut suite = TestSuite::new(s.name.as_str());
            suite.add_property(Property::new("trials", s.trials.to_string()));
            suite.add_property(Property::new("trials_asked", self.trials_words()));
            suite.add_property(Property::new("seed", s.seed.to_string()));
            suite.add_property(Property::new("confidence", self.confidence.to_string()));
            if let Some(m) = s.expectations.first() {
                suite.add_property(Property::new("confidence_each", m.confidence.to_string()));
            }
            for set in &self.settings {
                suite.add_property(Property::new("set", set.as_str()));
            }
            if let Some(tol) = self.tolerance {
                suite.add_property(Property::new("baseline_tolerance", tol.to_string()));
            }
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
            let cases = s
                .expectations
                .iter()
                .map(|m| (m.name.as_str(), m.status, self.message(s, m)))
                .chain(
                    s.comparisons
                        .iter()
                        .map(|c| (c.name.as_str(), c.status, self.comparison_message(s, c))),
                );
            for (name, st, message) in cases {
                let mut status = match st {
                    Status::Pass => TestCaseStatus::success(),
                    Status::Fail => {
                        let mut f = TestCaseStatus::non_success(NonSuccessKind::Failure);
                        f.set_type("expectation");
                        f
                    }
                    Status::Undecided => TestCaseStatus::skipped(),
                };
                if st != Status::Pass {
                    status.set_message(message.as_str());
                }
                let mut case = TestCase::new(name, status);
                case.set_classname(s.name.as_str());
                case.set_system_out(message);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_words_are_short_and_safe() {
        assert_eq!(percent(0.99), "99 %");
        assert_eq!(percent(0.9975), "99.75 %");
        assert_eq!(short(0.02), "0.02");
        assert_eq!(short(1.0), "1");
        assert_eq!(shell_word("human.H.speed=0.05"), "human.H.speed=0.05");
        assert_eq!(shell_word("human.*.speed=0.05"), "'human.*.speed=0.05'");
        assert_eq!(shell_word("it's"), r"'it'\''s'");
    }
}

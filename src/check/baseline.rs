//! `check --save-baseline FILE` and `check --baseline FILE`: did a change alter the outcomes?
//!
//! A baseline holds, per scenario, its seed and trial count, every `--set` it was run with, and
//! every agent's outcome in every trial (one letter a trial: `h`armed, `i`ntercepted, `r`eached,
//! `s`afe), with the counts of each. Comparing a build with it is a sequential paired
//! two-sample test per outcome (each agent's four outcomes, and each count of humans harmed):
//! trial k of this run is paired with trial k of the baseline. Whatever the seeds, the pairs are
//! independent and alike, so the change of rate δ = p_now − p_baseline is the mean of
//! D_k = 1(now) − 1(baseline) ∈ {−1, 0, 1}: δ = P(D = 1) − P(D = −1). Each of those two is a
//! binomial rate with its own confidence sequence ([`super::stats`]) at half the test's error, so
//! δ lies in [low(+) − high(−), high(+) − low(−)] at every trial count at once. Wholly inside
//! [−tolerance, tolerance] passes (equal within it), wholly outside fails (changed by more),
//! otherwise not decided. With the baseline's seed, a build whose outcomes did not change gives
//! no discordant pair at all, so it is shown equal after a few hundred trials; an independent
//! two-sample test of the counts alone could not show a rate near 1/2 equal within 0.02 even at
//! 20,000 trials a side. Comparisons are a family per scenario at `--confidence` (Bonferroni), as
//! expectations are.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::stats::{self, Status};
use super::{Compared, Report, outcome_code};
use crate::error::{Error, Result};
use crate::model::Scenario;
use crate::trial::{Outcome, TrialResult};

/// How a baseline file begins (an existing `--save-baseline` file that does not is not replaced).
pub(crate) const KIND: &[u8] = b"{\n  \"format\": \"ethical-layer check baseline\"";

const FORMAT: &str = "ethical-layer check baseline";
const VERSION: u32 = 1;
const OUTCOMES: [Outcome; 4] = [
    Outcome::Harmed,
    Outcome::Intercepted,
    Outcome::Reached,
    Outcome::Safe,
];

/// A saved baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// Always "ethical-layer check baseline".
    pub format: String,
    /// The format's version.
    pub version: u32,
    /// Every `--set` it was run with.
    pub settings: Vec<String>,
    /// Its scenarios.
    pub scenarios: Vec<BaselineScenario>,
    /// Where it was read from.
    #[serde(skip)]
    pub path: PathBuf,
}

/// One scenario of a baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaselineScenario {
    /// The scenario's name.
    pub name: String,
    /// Its seed.
    pub seed: u64,
    /// Trials run.
    pub trials: u64,
    /// Every agent, the robot first.
    pub agents: Vec<BaselineAgent>,
}

/// One agent's outcomes in a baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaselineAgent {
    /// Its name.
    pub name: String,
    /// `robot` or `human`.
    pub role: String,
    /// Trials harmed, intercepted, reached and safe.
    pub counts: Counts,
    /// One letter per trial, trial 0 first: `h`, `i`, `r` or `s`.
    pub outcomes: String,
}

/// Outcome counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Counts {
    /// Harmed.
    pub harmed: u64,
    /// Intercepted.
    pub intercepted: u64,
    /// Reached.
    pub reached: u64,
    /// Safe.
    pub safe: u64,
}

impl Baseline {
    /// The baseline of a check: every trial it ran.
    pub fn of(r: &Report) -> Baseline {
        Baseline {
            format: FORMAT.into(),
            version: VERSION,
            settings: r.settings.clone(),
            scenarios: r
                .scenarios
                .iter()
                .map(|s| BaselineScenario {
                    name: s.name.clone(),
                    seed: s.seed,
                    trials: s.trials,
                    agents: s
                        .agents
                        .iter()
                        .zip(&s.outcomes)
                        .enumerate()
                        .map(|(i, (name, o))| {
                            let n = |c: char| o.chars().filter(|x| *x == c).count() as u64;
                            BaselineAgent {
                                name: name.clone(),
                                role: if i == 0 { "robot" } else { "human" }.into(),
                                counts: Counts {
                                    harmed: n('h'),
                                    intercepted: n('i'),
                                    reached: n('r'),
                                    safe: n('s'),
                                },
                                outcomes: o.clone(),
                            }
                        })
                        .collect(),
                })
                .collect(),
            path: PathBuf::new(),
        }
    }

    /// The file's text.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a baseline serialises");
        s.push('\n');
        s
    }

    /// Reads a baseline, with a clear error for a file that is not one (line and column of a
    /// JSON error; the scenario and agent of an inconsistent one).
    pub fn load(path: &Path) -> Result<Baseline> {
        let bytes = std::fs::read(path).map_err(|source| Error::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let bad = |row: Option<u64>, message: String| Error::Data {
            path: path.to_path_buf(),
            row,
            message,
        };
        let mut b: Baseline = serde_json::from_slice(&bytes).map_err(|e| {
            bad(
                Some(e.line() as u64),
                format!(
                    "not a baseline `check --save-baseline` wrote: {e} (line {}, column {})",
                    e.line(),
                    e.column()
                ),
            )
        })?;
        if b.format != FORMAT || b.version != VERSION {
            return Err(bad(
                None,
                format!(
                    "expected format \"{FORMAT}\" version {VERSION}, found \"{}\" version {}",
                    b.format, b.version
                ),
            ));
        }
        for s in &b.scenarios {
            for a in &s.agents {
                let letters = a.outcomes.chars().all(|c| "hirs".contains(c));
                let counts = Counts {
                    harmed: a.outcomes.matches('h').count() as u64,
                    intercepted: a.outcomes.matches('i').count() as u64,
                    reached: a.outcomes.matches('r').count() as u64,
                    safe: a.outcomes.matches('s').count() as u64,
                };
                if !letters || a.outcomes.len() as u64 != s.trials || counts != a.counts {
                    return Err(bad(
                        None,
                        format!(
                            "scenario `{}`, agent `{}`: expected {} outcome letters (h, i, r, s) agreeing with its counts",
                            s.name, a.name, s.trials
                        ),
                    ));
                }
                if a.role != "robot" && a.role != "human" {
                    return Err(bad(
                        None,
                        format!(
                            "scenario `{}`, agent `{}`: role expected `robot` or `human`, found `{}`",
                            s.name, a.name, a.role
                        ),
                    ));
                }
            }
        }
        b.path = path.to_path_buf();
        Ok(b)
    }
}

/// What one comparison counts in a trial.
#[derive(Debug, Clone, Copy)]
enum Subject {
    /// Agent index now, agent index in the baseline, outcome.
    Agent(usize, usize, Outcome),
    /// Exactly this many humans harmed.
    HumansHarmed(usize),
}

struct Test {
    name: String,
    agent: Option<String>,
    outcome: String,
    subject: Option<Subject>,
    problem: Option<String>,
    paired: u64,
    now: u64,
    then: u64,
    plus: u64,
    minus: u64,
    first_plus: Option<u32>,
    first_minus: Option<u32>,
    decided: Option<(Status, [u64; 5])>,
}

/// A scenario's comparisons with the baseline as they are being decided.
pub(crate) struct Comparisons {
    base: Option<BaselineScenario>,
    humans: Vec<usize>,
    tests: Vec<Test>,
    alpha: f64,
    tolerance: f64,
}

impl Comparisons {
    /// The comparisons of `s` with its scenario in `b` (by name), the family at error `alpha`.
    pub(crate) fn new(b: &Baseline, s: &Scenario, alpha: f64, tolerance: f64) -> Comparisons {
        let base = b.scenarios.iter().find(|x| x.name == s.name).cloned();
        let names: Vec<&str> = s.agent_names().collect();
        let mut tests = Vec::new();
        let test = |name: String, agent: Option<String>, outcome: String, subject, problem| Test {
            name,
            agent,
            outcome,
            subject,
            problem,
            paired: 0,
            now: 0,
            then: 0,
            plus: 0,
            minus: 0,
            first_plus: None,
            first_minus: None,
            decided: None,
        };
        let within = format!(
            "rate within {} of the baseline",
            super::report::short(tolerance)
        );
        match &base {
            None => tests.push(test(
                format!("{}: outcomes as in the baseline", s.name),
                None,
                "all".into(),
                None,
                Some(format!(
                    "no scenario named `{}` in the baseline {}",
                    s.name,
                    b.path.display()
                )),
            )),
            Some(bs) => {
                for (i, n) in names.iter().enumerate() {
                    match bs.agents.iter().position(|a| a.name == *n) {
                        Some(j) => {
                            for o in OUTCOMES {
                                tests.push(test(
                                    format!("{n} {}: {within}", o.name()),
                                    Some(n.to_string()),
                                    o.name().into(),
                                    Some(Subject::Agent(i, j, o)),
                                    None,
                                ));
                            }
                        }
                        None => tests.push(test(
                            format!("{n}: in the baseline"),
                            Some(n.to_string()),
                            "all".into(),
                            None,
                            Some(format!("agent `{n}` is not in the baseline's `{}`", s.name)),
                        )),
                    }
                }
                for a in &bs.agents {
                    if !names.contains(&a.name.as_str()) {
                        tests.push(test(
                            format!("{}: in this scenario", a.name),
                            Some(a.name.clone()),
                            "all".into(),
                            None,
                            Some(format!(
                                "agent `{}` of the baseline is not in `{}`",
                                a.name, s.name
                            )),
                        ));
                    }
                }
                let same_humans = bs.agents.len() == names.len();
                if same_humans {
                    for k in 0..=s.humans.len() {
                        let what = if k == 1 { "human" } else { "humans" };
                        tests.push(test(
                            format!("exactly {k} {what} harmed: {within}"),
                            None,
                            format!("humans_harmed={k}"),
                            Some(Subject::HumansHarmed(k)),
                            None,
                        ));
                    }
                }
            }
        }
        let humans = base
            .as_ref()
            .map(|bs| {
                bs.agents
                    .iter()
                    .enumerate()
                    .filter(|(_, a)| a.role == "human")
                    .map(|(i, _)| i)
                    .collect()
            })
            .unwrap_or_default();
        let m = tests.len().max(1) as f64;
        Comparisons {
            base,
            humans,
            tests,
            alpha: alpha / m,
            tolerance,
        }
    }

    fn letter(&self, agent: usize, trial: usize) -> u8 {
        self.base.as_ref().expect("a subject has a baseline").agents[agent]
            .outcomes
            .as_bytes()[trial]
    }

    /// Counts trial `r` against the baseline's trial of the same index (if it has one).
    pub(crate) fn add(&mut self, r: &TrialResult) {
        let Some(base) = &self.base else { return };
        let k = r.trial as usize;
        if k as u64 >= base.trials {
            return;
        }
        let harmed_then = self
            .humans
            .iter()
            .filter(|&&j| self.letter(j, k) == b'h')
            .count();
        let mut verdicts = Vec::with_capacity(self.tests.len());
        for t in &self.tests {
            verdicts.push(t.subject.map(|s| match s {
                Subject::Agent(i, j, o) => (
                    r.agents[i].outcome == o,
                    self.letter(j, k) == outcome_code(o) as u8,
                ),
                Subject::HumansHarmed(n) => (r.humans_harmed() == n, harmed_then == n),
            }));
        }
        for (t, v) in self.tests.iter_mut().zip(verdicts) {
            let Some((now, then)) = v else { continue };
            if t.decided.is_some() {
                continue;
            }
            t.paired += 1;
            t.now += u64::from(now);
            t.then += u64::from(then);
            if now && !then {
                t.plus += 1;
                t.first_plus.get_or_insert(r.trial);
            } else if then && !now {
                t.minus += 1;
                t.first_minus.get_or_insert(r.trial);
            }
        }
    }

    fn change(&self, plus: u64, minus: u64, paired: u64) -> [f64; 2] {
        let a = stats::confidence_sequence(plus, paired, self.alpha / 2.0);
        let b = stats::confidence_sequence(minus, paired, self.alpha / 2.0);
        stats::difference(a, b)
    }

    /// A look after a round: freezes every comparison decided now; returns whether nothing
    /// more can be learnt (all decided, or the baseline's trials used up).
    pub(crate) fn look(&mut self) -> bool {
        let trials = self.base.as_ref().map_or(0, |b| b.trials);
        let mut all = true;
        for i in 0..self.tests.len() {
            let t = &self.tests[i];
            if t.decided.is_some() || t.subject.is_none() {
                continue;
            }
            let status =
                stats::equal_within(self.change(t.plus, t.minus, t.paired), self.tolerance);
            let t = &mut self.tests[i];
            if status == Status::Undecided {
                all &= t.paired >= trials;
            } else {
                t.decided = Some((status, [t.paired, t.now, t.then, t.plus, t.minus]));
            }
        }
        all
    }

    /// The comparisons, decided or not.
    pub(crate) fn finish(self) -> Vec<Compared> {
        let confidence = 1.0 - self.alpha;
        let mut out = Vec::new();
        for t in &self.tests {
            let [paired, now, then, plus, minus] = match t.decided {
                Some((_, snapshot)) => snapshot,
                None => [t.paired, t.now, t.then, t.plus, t.minus],
            };
            let change = self.change(plus, minus, paired);
            let status = match (&t.problem, t.decided) {
                (Some(_), _) if t.outcome == "all" && self.base.is_none() => Status::Undecided,
                (Some(_), _) => Status::Fail,
                (None, Some((s, _))) => s,
                (None, None) => Status::Undecided,
            };
            let rate = |k: u64| {
                if paired == 0 {
                    0.0
                } else {
                    k as f64 / paired as f64
                }
            };
            let witness = (status == Status::Fail && t.problem.is_none())
                .then_some(if plus >= minus {
                    t.first_plus
                } else {
                    t.first_minus
                })
                .flatten();
            out.push(Compared {
                name: t.name.clone(),
                agent: t.agent.clone(),
                outcome: t.outcome.clone(),
                trials: paired,
                rate: rate(now),
                baseline_rate: rate(then),
                change,
                confidence,
                status,
                witness,
                problem: t.problem.clone(),
            });
        }
        out
    }
}

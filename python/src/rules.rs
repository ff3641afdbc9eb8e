//! A rule set written in Python: the one adapter between a Python object with the methods of
//! [`RuleSet`] and the library (docs/python.md, "A rule set in Python"). Keep every use of the
//! library's rule-set registry in this file, so a change to that seam touches one place.
//!
//! The object's methods run with the GIL, taken for each call from whichever worker thread the
//! trial runs on (so a Python rule set runs its trials one at a time, whatever `threads`). An
//! exception in one of them ends the batch: the worker unwinds with a private payload, the batch
//! hands the unwinding on to the thread that waits for it, and [`guarded`] turns it back into the
//! Python exception.

use std::panic::AssertUnwindSafe;
use std::sync::{Mutex, Once};

use nalgebra::Point2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use ethical_layer::layer::rules::{Choice, Context, RuleSet, first_best};
use ethical_layer::layer::{Alternative, AlternativeKind, Law, Score, Valuation};

use crate::Error;

/// The payload a failed callback unwinds with (its exception waits in [`FAILED`]).
struct CallbackFailed;

/// The exception of the callback that failed first.
static FAILED: Mutex<Option<PyErr>> = Mutex::new(None);

fn fail(e: PyErr) -> ! {
    let mut slot = FAILED.lock().unwrap_or_else(|p| p.into_inner());
    if slot.is_none() {
        *slot = Some(e);
    }
    drop(slot);
    std::panic::panic_any(CallbackFailed)
}

/// Runs `f` with the GIL released; a Python rule set's exception raised inside comes back as
/// that exception, any other panic as an `Error` (a fault of the program).
pub(crate) fn guarded<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    quiet_callback_panics();
    *FAILED.lock().unwrap_or_else(|p| p.into_inner()) = None;
    match py.detach(|| std::panic::catch_unwind(AssertUnwindSafe(f))) {
        Ok(v) => Ok(v),
        Err(payload) => {
            if payload.is::<CallbackFailed>() {
                let e = FAILED.lock().unwrap_or_else(|p| p.into_inner()).take();
                Err(e.unwrap_or_else(|| Error::new_err("a Python rule set failed")))
            } else {
                let what = payload
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                Err(Error::new_err(format!("internal error (a panic): {what}")))
            }
        }
    }
}

/// The default panic message is for bugs; a callback's exception is reported as itself.
fn quiet_callback_panics() {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !info.payload().is::<CallbackFailed>() {
                previous(info);
            }
        }));
    });
}

/// The layer's valuation, handed to a Python rule set's `score`.
#[pyclass(module = "ethical_layer._native", name = "Valuation", frozen)]
pub struct PyValuation {
    valuation: Valuation,
}

#[pymethods]
impl PyValuation {
    /// q of an agent ending at `(x, y)` (1 when nothing is dangerous).
    fn q(&self, p: (f64, f64)) -> f64 {
        self.valuation.q(Point2::new(p.0, p.1))
    }

    /// The paper's scores of an outcome (q_t = q_h): a dict with `q_e`, `q_humans`, `q_h`,
    /// `humans_in_danger` and `q_t`.
    fn score<'py>(
        &self,
        py: Python<'py>,
        robot: (f64, f64),
        humans: Vec<(f64, f64)>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let humans: Vec<Point2<f64>> = humans.iter().map(|h| Point2::new(h.0, h.1)).collect();
        score_dict(
            py,
            &Score::of(&self.valuation, Point2::new(robot.0, robot.1), &humans),
        )
    }

    /// Slope of the sigmoid, 1/m.
    #[getter]
    fn beta(&self) -> f64 {
        self.valuation.sigmoid.beta
    }

    /// Midpoint of the sigmoid, m.
    #[getter]
    fn t(&self) -> f64 {
        self.valuation.sigmoid.t
    }

    /// A human whose q is at most this is in danger.
    #[getter]
    fn danger_q(&self) -> f64 {
        self.valuation.danger_q
    }

    /// The dangerous locations' positions.
    #[getter]
    fn dangers(&self) -> Vec<(f64, f64)> {
        self.valuation.dangers.iter().map(|p| (p.x, p.y)).collect()
    }
}

fn score_dict<'py>(py: Python<'py>, s: &Score) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("q_e", s.q_e)?;
    d.set_item("q_humans", s.q_humans.clone())?;
    d.set_item("q_h", s.q_h)?;
    d.set_item("humans_in_danger", s.humans_in_danger)?;
    d.set_item("q_t", s.q_t)?;
    Ok(d)
}

/// A Python object with the rule-set methods: `score(valuation, robot, humans, command)`,
/// `choose(alternatives, context)`, `law(alternatives, choice, context)`, and optionally
/// `uses_threshold`.
#[derive(Debug)]
pub struct PyRuleSet {
    name: &'static str,
    object: Py<PyAny>,
    uses_threshold: bool,
}

impl PyRuleSet {
    /// [`PyRuleSet::new`], shared between the layers of many trials.
    pub fn shared(object: &Bound<'_, PyAny>) -> PyResult<std::sync::Arc<PyRuleSet>> {
        PyRuleSet::new(object).map(std::sync::Arc::new)
    }

    /// Wraps `object`, reading its `name` (leaked once: the trait hands out `&'static str`).
    pub fn new(object: &Bound<'_, PyAny>) -> PyResult<PyRuleSet> {
        let name: String = object.getattr("name")?.extract()?;
        for method in ["score", "choose", "law"] {
            if !object.hasattr(method)? {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "rule set `{name}` has no method `{method}` (a rule set has score, choose and law)"
                )));
            }
        }
        let uses_threshold = match object.getattr("uses_threshold") {
            Ok(v) if v.is_callable() => v.call0()?.extract()?,
            Ok(v) => v.extract()?,
            Err(_) => true,
        };
        Ok(PyRuleSet {
            name: Box::leak(name.into_boxed_str()),
            object: object.clone().unbind(),
            uses_threshold,
        })
    }
}

fn context<'py>(py: Python<'py>, cx: &Context) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("command", cx.command)?;
    d.set_item("goal", cx.goal)?;
    d.set_item("dq_threshold", cx.dq_threshold)?;
    d.set_item("danger_q", cx.danger_q)?;
    Ok(d)
}

fn alternatives<'py>(py: Python<'py>, alts: &[Alternative]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for a in alts {
        let d = score_dict(py, &a.score)?;
        d.set_item("label", &a.candidate.label)?;
        d.set_item("x", a.candidate.target.x)?;
        d.set_item("y", a.candidate.target.y)?;
        match a.candidate.kind {
            AlternativeKind::Location(l) => {
                d.set_item("kind", "location")?;
                d.set_item("location", l)?;
            }
            AlternativeKind::PathPoint { .. } => {
                d.set_item("kind", "point")?;
                d.set_item("location", py.None())?;
            }
        }
        d.set_item("robot_final", (a.robot_final.x, a.robot_final.y))?;
        let finals: Vec<(f64, f64)> = a.humans_final.iter().map(|p| (p.x, p.y)).collect();
        d.set_item("humans_final", finals)?;
        d.set_item("plan_length", 1 + a.then.len())?;
        list.append(d)?;
    }
    Ok(list)
}

fn choice_dict<'py>(py: Python<'py>, c: &Choice) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("dq", c.dq)?;
    d.set_item("best", c.best)?;
    d.set_item("enforced", c.enforced)?;
    Ok(d)
}

fn law_named(name: &str) -> PyResult<Law> {
    Ok(match name {
        "law1" | "first" | "1" => Law::First,
        "law2" | "second" | "2" => Law::Second,
        "law3" | "third" | "3" => Law::Third,
        "none" => Law::None,
        other => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "law `{other}`: expected one of \"law1\", \"law2\", \"law3\", \"none\""
            )));
        }
    })
}

impl RuleSet for PyRuleSet {
    fn name(&self) -> &'static str {
        self.name
    }

    fn score(
        &self,
        valuation: &Valuation,
        robot: Point2<f64>,
        humans: &[Point2<f64>],
        command: bool,
    ) -> Score {
        Python::attach(|py| {
            let mut s = Score::of(valuation, robot, humans);
            let result = (|| -> PyResult<()> {
                let v = Py::new(
                    py,
                    PyValuation {
                        valuation: valuation.clone(),
                    },
                )?;
                let hs: Vec<(f64, f64)> = humans.iter().map(|h| (h.x, h.y)).collect();
                let out = self
                    .object
                    .bind(py)
                    .call_method1("score", (v, (robot.x, robot.y), hs, command))?;
                if let Ok(q_t) = out.extract::<f64>() {
                    s.q_t = q_t;
                    return Ok(());
                }
                let get = |k: &str| out.get_item(k).ok();
                if let Some(v) = get("q_e") {
                    s.q_e = v.extract()?;
                }
                if let Some(v) = get("q_humans") {
                    s.q_humans = v.extract()?;
                }
                if let Some(v) = get("q_h") {
                    s.q_h = v.extract()?;
                }
                if let Some(v) = get("humans_in_danger") {
                    s.humans_in_danger = v.extract()?;
                }
                s.q_t = match get("q_t") {
                    Some(v) => v.extract()?,
                    None => {
                        return Err(pyo3::exceptions::PyValueError::new_err(format!(
                            "rule set `{}`: score must return q_t (a number, or a mapping with `q_t`)",
                            self.name
                        )));
                    }
                };
                Ok(())
            })();
            result.unwrap_or_else(|e| fail(e));
            s
        })
    }

    fn choose(&self, alts: &[Alternative], cx: &Context) -> Choice {
        Python::attach(|py| {
            let result = (|| -> PyResult<Choice> {
                let out = self
                    .object
                    .bind(py)
                    .call_method1("choose", (alternatives(py, alts)?, context(py, cx)?))?;
                let get = |k: &str| out.get_item(k);
                let choice = Choice {
                    dq: get("dq")?.extract()?,
                    best: get("best")?.extract()?,
                    enforced: get("enforced")?.extract()?,
                };
                let n = alts.len();
                if choice.best >= n || choice.enforced.is_some_and(|e| e >= n) {
                    return Err(pyo3::exceptions::PyValueError::new_err(format!(
                        "rule set `{}`: choose returned best {} / enforced {:?} of {n} alternatives",
                        self.name, choice.best, choice.enforced
                    )));
                }
                Ok(choice)
            })();
            result.unwrap_or_else(|e| fail(e))
        })
    }

    fn law(&self, alts: &[Alternative], choice: &Choice, cx: &Context) -> Law {
        Python::attach(|py| {
            let result = (|| -> PyResult<Law> {
                let out = self.object.bind(py).call_method1(
                    "law",
                    (
                        alternatives(py, alts)?,
                        choice_dict(py, choice)?,
                        context(py, cx)?,
                    ),
                )?;
                law_named(&out.extract::<String>()?)
            })();
            result.unwrap_or_else(|e| fail(e))
        })
    }

    fn uses_threshold(&self) -> bool {
        self.uses_threshold
    }
}

/// A shared Python rule set as a layer's rule set.
#[derive(Debug)]
struct Shared(std::sync::Arc<PyRuleSet>);

impl RuleSet for Shared {
    fn name(&self) -> &'static str {
        self.0.name
    }
    fn score(
        &self,
        v: &Valuation,
        robot: Point2<f64>,
        humans: &[Point2<f64>],
        command: bool,
    ) -> Score {
        self.0.score(v, robot, humans, command)
    }
    fn choose(&self, alts: &[Alternative], cx: &Context) -> Choice {
        self.0.choose(alts, cx)
    }
    fn law(&self, alts: &[Alternative], choice: &Choice, cx: &Context) -> Law {
        self.0.law(alts, choice, cx)
    }
    fn uses_threshold(&self) -> bool {
        self.0.uses_threshold
    }
}

/// Every trial of `scenarios` (resolved, limits checked) with `rules` in place of each one's
/// rule set, in order, one at a time (each callback takes the GIL); `done` after each trial.
///
/// Until the library's registry takes rule sets at run time, this is the seam: each trial is an
/// [`Episode`] whose every action is the controller's own, shielded, which is the trial
/// [`ethical_layer::trial::run`] runs (the library's tests check it result for result).
pub(crate) fn results(
    scenarios: &[ethical_layer::scenario::Scenario],
    rules: &std::sync::Arc<PyRuleSet>,
    mut done: impl FnMut(),
) -> Vec<Vec<ethical_layer::trial::TrialResult>> {
    use ethical_layer::episode::{Action, Episode};
    use ethical_layer::layer::EthicalLayer;
    scenarios
        .iter()
        .map(|s| {
            (0..s.run.trials)
                .map(|k| {
                    let layer = EthicalLayer::with_rules(
                        s.layer.clone(),
                        s.arena.locations.clone(),
                        s.robot.speed,
                        Box::new(Shared(rules.clone())),
                    );
                    let mut layer = layer;
                    layer.set_explain(false); // as the trial loop's summaries-only batches do
                    let mut e = Episode::with_layer(s, s.run.seed, k, layer);
                    while e.step(Action::Controller, true).is_some() {}
                    done();
                    e.result()
                })
                .collect()
        })
        .collect()
}

/// The paper's choice (Δq and the first best, enforced above `threshold`) over `q_t` values,
/// for a Python rule set's `choose` to fall back on.
#[pyfunction]
fn first_best_choice(q_t: Vec<f64>, threshold: f64) -> PyResult<(f64, usize, Option<usize>)> {
    if q_t.is_empty() {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "no alternatives to choose among",
        ));
    }
    let alts: Vec<Alternative> = q_t
        .iter()
        .map(|&q| Alternative {
            candidate: ethical_layer::layer::Candidate {
                label: String::new(),
                kind: AlternativeKind::Location(0),
                target: Point2::origin(),
            },
            robot_final: Point2::origin(),
            humans_final: Vec::new(),
            score: Score {
                q_t: q,
                ..Score::default()
            },
            then: Vec::new(),
        })
        .collect();
    let c = first_best(&alts, threshold);
    Ok((c.dq, c.best, c.enforced))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyValuation>()?;
    m.add_function(wrap_pyfunction!(first_best_choice, m)?)?;
    Ok(())
}

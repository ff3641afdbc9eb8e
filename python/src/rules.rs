//! A rule set written in Python: the one adapter between a Python object with the methods of
//! [`RuleSet`] and the library's rule-set registry (docs/python.md, "A rule set in Python").
//! Keep every use of the registry in this file, so a change to that seam touches one place.
//!
//! The object's methods run with the GIL, taken for each call from whichever worker thread the
//! trial runs on (so a Python rule set runs its trials one at a time, whatever `threads`). An
//! exception in one of them ends the batch: the worker unwinds with a private payload, the batch
//! hands the unwinding on to the thread that waits for it, and [`guarded`] turns it back into the
//! Python exception.

use std::panic::AssertUnwindSafe;
use std::sync::{Mutex, Once};

use std::sync::Arc;

use nalgebra::Point2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use ethical_layer::layer::rules::{self, Choice, Context, RuleSet, RuleSetInfo, first_best};
use ethical_layer::layer::{Alternative, AlternativeKind, Score};
use ethical_layer::model::Law;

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

fn score_dict<'py>(py: Python<'py>, s: &Score) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("q_e", s.q_e)?;
    d.set_item("q_humans", s.q_humans.clone())?;
    d.set_item("q_h", s.q_h)?;
    d.set_item("humans_in_danger", s.humans_in_danger)?;
    d.set_item("q_t", s.q_t)?;
    Ok(d)
}

/// A Python object with the rule-set methods: `q_t(values, command)`, `choose(alternatives,
/// context)`, `law(alternatives, choice, context)`, and `uses_threshold`.
#[derive(Debug)]
pub struct PyRuleSet {
    name: &'static str,
    object: Py<PyAny>,
    uses_threshold: bool,
}

impl PyRuleSet {
    /// Wraps `object`, reading its `name` (leaked once: the registry holds `&'static str`).
    pub fn new(object: &Bound<'_, PyAny>) -> PyResult<PyRuleSet> {
        let name: String = object.getattr("name")?.extract()?;
        for method in ["q_t", "choose", "law"] {
            if !object.hasattr(method)? {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "rule set `{name}` has no method `{method}` (a rule set has q_t, choose and law)"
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

fn alternative<'py>(py: Python<'py>, a: &Alternative) -> PyResult<Bound<'py, PyDict>> {
    let d = score_dict(py, &a.score)?;
    d.set_item("label", &a.candidate.label)?;
    d.set_item("x", a.candidate.target.x)?;
    d.set_item("y", a.candidate.target.y)?;
    let (kind, location) = match a.candidate.kind {
        AlternativeKind::Location(l) => ("location", Some(l)),
        AlternativeKind::PathPoint { .. } => ("point", None),
        AlternativeKind::Hold => ("hold", None),
    };
    d.set_item("kind", kind)?;
    d.set_item("location", location)?;
    d.set_item("robot_final", (a.robot_final.x, a.robot_final.y))?;
    let finals: Vec<(f64, f64)> = a.humans_final.iter().map(|p| (p.x, p.y)).collect();
    d.set_item("humans_final", finals)?;
    d.set_item("plan_length", 1 + a.then.len())?;
    Ok(d)
}

fn context<'py>(py: Python<'py>, cx: &Context) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("command", cx.command)?;
    d.set_item("goal", cx.goal)?;
    d.set_item("dq_threshold", cx.dq_threshold)?;
    d.set_item("danger_q", cx.valuation.danger_q)?;
    d.set_item("controller", alternative(py, cx.controller)?)?;
    Ok(d)
}

fn alternatives<'py>(py: Python<'py>, alts: &[Alternative]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for a in alts {
        list.append(alternative(py, a)?)?;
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
        "law1" => Law::First,
        "law2" => Law::Second,
        "law3" => Law::Third,
        "none" => Law::None,
        other => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "law `{other}`: expected one of \"law1\", \"law2\", \"law3\", \"none\""
            )));
        }
    })
}

impl RuleSet for PyRuleSet {
    fn q_t(&self, values: &Score, command: Option<usize>) -> f64 {
        Python::attach(|py| {
            let result = (|| -> PyResult<f64> {
                let out = self
                    .object
                    .bind(py)
                    .call_method1("q_t", (score_dict(py, values)?, command))?;
                out.extract::<f64>()
            })();
            result.unwrap_or_else(|e| fail(e))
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

/// A registered Python rule set as each layer's rule set (one object for all trials).
#[derive(Debug)]
struct Shared(Arc<PyRuleSet>);

impl RuleSet for Shared {
    fn q_t(&self, values: &Score, command: Option<usize>) -> f64 {
        self.0.q_t(values, command)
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

/// Registers a Python rule set in the library's registry under its `name`, for the session: a
/// scenario then names it (`layer.rules`) in run, check, sweep, decide and the env. Returns the
/// name.
#[pyfunction]
fn register_rules(object: &Bound<'_, PyAny>) -> PyResult<String> {
    let rules = Arc::new(PyRuleSet::new(object)?);
    let name = rules.name;
    let build = Box::leak(Box::new(move |_: &ethical_layer::model::LayerConfig| {
        Ok(Box::new(Shared(rules.clone())) as Box<dyn RuleSet>)
    }));
    rules::register([RuleSetInfo {
        name,
        summary: "a rule set written in Python",
        source: "registered from Python",
        params: &[],
        build,
    }])
    .map_err(pyo3::exceptions::PyValueError::new_err)?;
    Ok(name.to_string())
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
    m.add_function(wrap_pyfunction!(register_rules, m)?)?;
    m.add_function(wrap_pyfunction!(first_best_choice, m)?)?;
    Ok(())
}

//! Runs, checks, sweeps and `decide`, each through the library's own entry point: the package
//! reads the files these write (run folders, the sweep's CSV) and the check report's JSON.

use std::path::PathBuf;

use pyo3::prelude::*;

use ethical_layer::batch::BatchOptions;
use ethical_layer::check::{CheckOptions, check as check_scenarios};
use ethical_layer::progress::Counter;
use ethical_layer::protocol::Session;
use ethical_layer::sweep::{SweepOptions, SweepSpec};

use crate::{ObservationError, PyScenario, py_err};

fn batch_options(
    trials: Option<u32>,
    seed: Option<u64>,
    threads: usize,
    record: bool,
) -> BatchOptions {
    BatchOptions {
        trials,
        seed,
        threads,
        record,
        ..BatchOptions::default()
    }
}

/// Runs `scenario` and writes its run folder under `out` (`out/<name>/`), as `ethical-layer run
/// --out out` does; returns the folder.
#[pyfunction]
#[pyo3(signature = (scenario, out, trials = None, seed = None, threads = 0, command_line = Vec::new(), traces = true, progress = None))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    scenario: &PyScenario,
    out: PathBuf,
    trials: Option<u32>,
    seed: Option<u64>,
    threads: usize,
    command_line: Vec<String>,
    traces: bool,
    progress: Option<Py<Progress>>,
) -> PyResult<PathBuf> {
    let loaded = (vec![scenario.loaded.clone()], scenario.settings.clone());
    let opts = BatchOptions {
        summaries_only: !traces,
        counter: counter_of(&progress),
        ..batch_options(trials, seed, threads, true)
    };
    let name = scenario.loaded.scenario.name.clone();
    crate::rules::guarded(py, || {
        ethical_layer::run::run_and_write(&loaded, &opts, Some(&out), &command_line)
    })?
    .map_err(|e| py_err(e, Some(&scenario.loaded.path)))?;
    Ok(out.join(name))
}

/// Trials done so far by a run, a check or a sweep, and how many there will be, for a progress
/// bar that another Python thread draws: the library's own counter, ticked per trial.
#[pyclass(module = "ethical_layer._native", name = "Progress", frozen)]
#[derive(Default)]
pub(crate) struct Progress {
    counter: Counter,
}

#[pymethods]
impl Progress {
    #[new]
    fn new() -> Progress {
        Progress::default()
    }

    /// Trials finished.
    #[getter]
    fn done(&self) -> u64 {
        self.counter.get()
    }

    /// The trials the work will run in all (for `check`, the most it may run), None until
    /// the work has started.
    #[getter]
    fn total(&self) -> Option<u64> {
        self.counter.total()
    }
}

fn counter_of(progress: &Option<Py<Progress>>) -> Option<Counter> {
    progress.as_ref().map(|p| p.get().counter.clone())
}

/// Runs the scenarios' trials (outcomes only) and checks their expectations; returns the report
/// as the JSON `check --format json` writes; `progress` counts the trials done (its total is the
/// most the check may run: it stops each scenario once its expectations are decided).
#[pyfunction]
#[pyo3(signature = (scenarios, trials = None, seed = None, threads = 0, confidence = None, progress = None))]
fn check(
    py: Python<'_>,
    scenarios: Vec<PyRef<'_, PyScenario>>,
    trials: Option<u32>,
    seed: Option<u64>,
    threads: usize,
    confidence: Option<f64>,
    progress: Option<Py<Progress>>,
) -> PyResult<String> {
    let mut opts = CheckOptions::default();
    if let Some(c) = confidence {
        opts.confidence = c;
    }
    opts.validate().map_err(|e| py_err(e, None))?;
    let batch = BatchOptions {
        counter: counter_of(&progress),
        ..batch_options(trials, seed, threads, false)
    };
    let loaded: Vec<_> = scenarios.iter().map(|s| s.loaded.clone()).collect();
    // The settings each scenario was loaded with, for the report's header.
    let mut settings = Vec::new();
    for s in &scenarios {
        for x in &s.settings {
            if !settings.contains(x) {
                settings.push(x.clone());
            }
        }
    }
    let report = crate::rules::guarded(py, || check_scenarios(&(loaded, settings), &batch, &opts))?
        .map_err(|e| py_err(e, None))?;
    Ok(report.json())
}

/// Runs a sweep of `source` (a scenario or a sweep file) over `sets` (`KEY=VALUES`, as `sweep
/// --set` takes them) into the CSV file `out`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(name = "sweep", signature = (source, sets, out, trials = None, seed = None, threads = 0, progress = None))]
fn run_sweep(
    py: Python<'_>,
    source: PathBuf,
    sets: Vec<String>,
    out: PathBuf,
    trials: Option<u32>,
    seed: Option<u64>,
    threads: usize,
    progress: Option<Py<Progress>>,
) -> PyResult<u64> {
    let spec = SweepSpec::from_source(&source, &sets, trials, seed)
        .map_err(|e| py_err(e, Some(&source)))?;
    let opts = SweepOptions {
        out,
        threads,
        sources: vec![source.clone()],
        counter: counter_of(&progress),
        ..SweepOptions::default()
    };
    let report = crate::rules::guarded(py, || ethical_layer::sweep::run(&spec, &opts))?
        .map_err(|e| py_err(e, None))?;
    Ok(report.trials_run)
}

/// The Ethical Layer in-process: a `decide` session taking and answering the JSON-lines
/// protocol's objects (docs/decide.md), with its memory between observations.
#[pyclass(module = "ethical_layer._native", name = "Session")]
struct PySession {
    session: Session,
}

#[pymethods]
impl PySession {
    #[new]
    fn new(scenario: &PyScenario) -> PyResult<PySession> {
        Ok(PySession {
            session: Session::try_new(&scenario.loaded.scenario).map_err(|e| py_err(e, None))?,
        })
    }

    /// One observation line in, one decision line out (JSON text); an error line raises
    /// `ObservationError` with its `field`, `line` and `message`.
    fn decide(&mut self, py: Python<'_>, line: &str) -> PyResult<String> {
        let reply = crate::rules::guarded(py, || self.session.handle(line))?;
        if reply.starts_with("{\"error\":") {
            let v: serde_json::Value = serde_json::from_str(&reply).expect("an error line");
            let e = &v["error"];
            let field = e["field"].as_str().unwrap_or_default().to_string();
            let message = e["message"].as_str().unwrap_or_default().to_string();
            let text = if field.is_empty() {
                message.clone()
            } else {
                format!("{field}: {message}")
            };
            let err = ObservationError::new_err(text);
            let value = err.value(py);
            value.setattr("field", field)?;
            value.setattr("message", message)?;
            value.setattr("line", e["line"].as_u64())?;
            return Err(err);
        }
        Ok(reply)
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(run_sweep, m)?)?;
    m.add_class::<PySession>()?;
    m.add_class::<Progress>()?;
    Ok(())
}

//! Runs, checks, sweeps and `decide`, each through the library's own entry point: the package
//! reads the files these write (run folders, the sweep's CSV) and the check report's JSON.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

use pyo3::prelude::*;

use ethical_layer::batch::BatchOptions;
use ethical_layer::check::{CheckOptions, check as check_scenarios};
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
#[pyo3(signature = (scenario, out, trials = None, seed = None, threads = 0, command_line = Vec::new(), traces = true))]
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
) -> PyResult<PathBuf> {
    let loaded = (vec![scenario.loaded.clone()], scenario.settings.clone());
    let opts = BatchOptions {
        summaries_only: !traces,
        ..batch_options(trials, seed, threads, true)
    };
    let name = scenario.loaded.scenario.name.clone();
    crate::rules::guarded(py, || {
        ethical_layer::run::run_and_write(&loaded, &opts, Some(&out), &command_line)
    })?
    .map_err(|e| py_err(e, Some(&scenario.loaded.path)))?;
    Ok(out.join(name))
}

/// Trials done so far by a batch, for a progress bar that another Python thread draws.
#[pyclass(module = "ethical_layer._native", name = "Progress", frozen)]
#[derive(Default)]
pub(crate) struct Progress {
    pub(crate) done: AtomicU64,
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
        self.done.load(Ordering::Relaxed)
    }
}

/// Runs the scenarios' trials (outcomes only) and checks their expectations; returns the report
/// as the JSON `check --format json` writes; `progress` counts the trials done.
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
    let batch = batch_options(trials, seed, threads, false);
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
    // check runs its own rounds (until every expectation is decided), so the bar is closed
    // when it returns rather than ticked per trial.
    let report = crate::rules::guarded(py, || check_scenarios(&(loaded, settings), &batch, &opts))?
        .map_err(|e| py_err(e, None))?;
    if let Some(p) = progress.as_ref() {
        let run: u64 = report.scenarios.iter().map(|s| s.trials).sum();
        p.get().done.fetch_add(run, Ordering::Relaxed);
    }
    Ok(report.json())
}

/// Runs a sweep of `source` (a scenario or a sweep file) over `sets` (`KEY=VALUES`, as `sweep
/// --set` takes them) into the CSV file `out`.
#[pyfunction]
#[pyo3(name = "sweep", signature = (source, sets, out, trials = None, seed = None, threads = 0))]
fn run_sweep(
    py: Python<'_>,
    source: PathBuf,
    sets: Vec<String>,
    out: PathBuf,
    trials: Option<u32>,
    seed: Option<u64>,
    threads: usize,
) -> PyResult<u64> {
    let spec = SweepSpec::from_source(&source, &sets, trials, seed)
        .map_err(|e| py_err(e, Some(&source)))?;
    let opts = SweepOptions {
        out,
        threads,
        sources: vec![source.clone()],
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

//! `ethical_layer._native`: the library's entry points for the Python package (docs/python.md).
//!
//! Everything runs in the Rust library: scenarios load and take settings through
//! `scenario::overrides` (the validation `--set` goes through), runs write their run folders with
//! the library's own writers (the package reads those files into DataFrames), checks and sweeps
//! are the library's, `decide` is a `protocol::Session`, and the Gymnasium environment steps an
//! `episode::Episode`. Values cross as JSON text where they are trees, so this file holds no
//! model of its own. The GIL is released while trials run.

use std::path::PathBuf;

use pyo3::IntoPyObjectExt;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

use ethical_layer::scenario::overrides::{self, Setting};
use ethical_layer::scenario::{LoadedScenario, resolved};

mod rules;
mod runs;
mod stepping;

create_exception!(
    ethical_layer,
    Error,
    PyException,
    "An error of ethical-layer (the command line exits with code 2 on it)."
);
create_exception!(
    ethical_layer,
    ScenarioError,
    Error,
    "A scenario file or a setting that does not validate: `file`, `line`, `column` and `key` say where, `message` what was expected."
);
create_exception!(
    ethical_layer,
    ObservationError,
    Error,
    "An observation `decide` cannot use: `field` names it (`humans[0].x`), `message` says what was expected."
);

/// A library error as a Python exception; `file` names the scenario a setting error is about.
pub(crate) fn py_err(e: ethical_layer::Error, file: Option<&std::path::Path>) -> PyErr {
    use ethical_layer::Error as E;
    Python::attach(|py| {
        let message = e.to_string();
        let (err, attrs): (PyErr, Vec<(&str, Py<PyAny>)>) = match &e {
            E::Scenario(s) => (
                ScenarioError::new_err(message.clone()),
                vec![
                    (
                        "file",
                        s.file.display().to_string().into_py_any(py).unwrap(),
                    ),
                    ("line", s.position.map(|p| p.0).into_py_any(py).unwrap()),
                    ("column", s.position.map(|p| p.1).into_py_any(py).unwrap()),
                    ("key", s.key.clone().into_py_any(py).unwrap()),
                    ("message", s.message.clone().into_py_any(py).unwrap()),
                ],
            ),
            E::Setting { key, message } => (
                ScenarioError::new_err(message.clone()),
                vec![
                    (
                        "file",
                        file.map(|f| f.display().to_string())
                            .into_py_any(py)
                            .unwrap(),
                    ),
                    ("line", py.None()),
                    ("column", py.None()),
                    ("key", key.clone().into_py_any(py).unwrap()),
                    ("message", message.clone().into_py_any(py).unwrap()),
                ],
            ),
            E::Limit { asked, limit, .. } => (
                Error::new_err(message.clone()),
                vec![
                    ("asked", asked.into_py_any(py).unwrap()),
                    ("limit", limit.into_py_any(py).unwrap()),
                ],
            ),
            E::Flag { flag, .. } => (
                Error::new_err(message.clone()),
                vec![("flag", flag.into_py_any(py).unwrap())],
            ),
            _ => (Error::new_err(message.clone()), vec![]),
        };
        let value = err.value(py);
        for (k, v) in attrs {
            let _ = value.setattr(k, v);
        }
        err
    })
}

/// A JSON value as the TOML value a setting holds (the package sends Python values as JSON).
fn toml_value(key: &str, v: serde_json::Value) -> Result<toml::Value, String> {
    use serde_json::Value as J;
    Ok(match v {
        J::Bool(b) => toml::Value::Boolean(b),
        J::Number(n) => match n.as_i64() {
            Some(i) => toml::Value::Integer(i),
            None => toml::Value::Float(n.as_f64().ok_or("a number out of range")?),
        },
        J::String(s) => toml::Value::String(s),
        J::Array(a) => toml::Value::Array(
            a.into_iter()
                .map(|v| toml_value(key, v))
                .collect::<Result<_, _>>()?,
        ),
        J::Object(m) => toml::Value::Table(
            m.into_iter()
                .map(|(k, v)| Ok((k, toml_value(key, v)?)))
                .collect::<Result<_, String>>()?,
        ),
        J::Null => return Err(format!("`{key}`: None is not a value a scenario can hold")),
    })
}

/// Settings from `[(key, JSON text)]`.
fn settings(pairs: Vec<(String, String)>) -> PyResult<Vec<Setting>> {
    pairs
        .into_iter()
        .map(|(key, json)| {
            let value = serde_json::from_str(&json)
                .map_err(|e| e.to_string())
                .and_then(|v| toml_value(&key, v))
                .map_err(|m| {
                    py_err(
                        ethical_layer::Error::setting(&key, format!("{key}: {m}")),
                        None,
                    )
                })?;
            Ok(Setting { key, value })
        })
        .collect()
}

/// A scenario file loaded and validated, with the settings applied to it in order.
#[pyclass(module = "ethical_layer._native", name = "Scenario")]
#[derive(Clone)]
pub struct PyScenario {
    pub(crate) loaded: LoadedScenario,
    pub(crate) settings: Vec<Setting>,
}

impl PyScenario {
    pub(crate) fn open(path: PathBuf, set: Vec<Setting>) -> PyResult<PyScenario> {
        let loaded = overrides::load(&path, &set).map_err(|e| py_err(e, Some(&path)))?;
        Ok(PyScenario {
            loaded,
            settings: set,
        })
    }

    fn resolved_doc(&self) -> PyResult<toml::Table> {
        let text = resolved::to_toml(&self.loaded.scenario).map_err(|e| py_err(e, None))?;
        text.parse::<toml::Table>()
            .map_err(|e| Error::new_err(e.to_string()))
    }
}

#[pymethods]
impl PyScenario {
    /// The scenario's name (its run folder's name).
    #[getter]
    fn name(&self) -> String {
        self.loaded.scenario.name.clone()
    }

    /// The file it was read from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.loaded.path.clone()
    }

    /// What the experiment shows.
    #[getter]
    fn description(&self) -> String {
        self.loaded.scenario.description.clone()
    }

    /// The settings applied, as `KEY=VALUE` (what the manifest records).
    #[getter]
    fn settings(&self) -> Vec<String> {
        self.settings.iter().map(Setting::to_string).collect()
    }

    /// The agents' names, robot first.
    #[getter]
    fn agents(&self) -> Vec<String> {
        self.loaded
            .scenario
            .agent_names()
            .map(str::to_string)
            .collect()
    }

    /// The locations' names, in file order (the index a location action takes).
    #[getter]
    fn locations(&self) -> Vec<String> {
        let locations = &self.loaded.scenario.arena.locations;
        locations.iter().map(|l| l.name.clone()).collect()
    }

    /// The arena's width and height, metres.
    #[getter]
    fn arena_size(&self) -> (f64, f64) {
        let a = &self.loaded.scenario.arena;
        (a.width, a.height)
    }

    /// The resolved scenario (every default filled in) as TOML text: `scenario.toml` of a run.
    fn toml(&self) -> PyResult<String> {
        resolved::to_toml(&self.loaded.scenario).map_err(|e| py_err(e, None))
    }

    /// The resolved scenario as JSON text (the package turns it into a dict).
    fn _json(&self) -> PyResult<String> {
        let doc = self.resolved_doc()?;
        serde_json::to_string(&doc).map_err(|e| Error::new_err(e.to_string()))
    }

    /// The value at a key path (`human.H.speed`, `layer.beta`), as JSON text; the grammar of
    /// `--set`, a list of tables indexed by name.
    fn _get(&self, key: &str) -> PyResult<String> {
        let doc = self.resolved_doc()?;
        let missing = |what: String| {
            py_err(
                ethical_layer::Error::setting(key, format!("`{key}`: {what}")),
                Some(&self.loaded.path),
            )
        };
        let parts: Vec<&str> = key.split('.').collect();
        let mut at = toml::Value::Table(doc);
        let mut i = 0;
        while i < parts.len() {
            let part = parts[i];
            at = match at {
                toml::Value::Table(mut t) => t
                    .remove(part)
                    .ok_or_else(|| missing(format!("no key `{part}`")))?,
                toml::Value::Array(items) => items
                    .into_iter()
                    .find(|v| v.get("name").and_then(toml::Value::as_str) == Some(part))
                    .ok_or_else(|| missing(format!("nothing named `{part}`")))?,
                _ => return Err(missing(format!("`{}` is a value", parts[i - 1]))),
            };
            i += 1;
        }
        serde_json::to_string(&at).map_err(|e| Error::new_err(e.to_string()))
    }

    /// Applies one more setting, `key` to the value given as JSON text, through the validation
    /// of `--set`; on an error the scenario is unchanged.
    fn _set(&mut self, key: String, json: String) -> PyResult<()> {
        let mut all = self.settings.clone();
        all.extend(settings(vec![(key, json)])?);
        *self = PyScenario::open(self.loaded.path.clone(), all)?;
        Ok(())
    }

    fn __repr__(&self) -> String {
        let set = if self.settings.is_empty() {
            String::new()
        } else {
            format!(", set={:?}", self.settings())
        };
        format!(
            "Scenario({:?}, path={:?}{set})",
            self.loaded.scenario.name,
            self.loaded.path.display().to_string()
        )
    }
}

/// Loads and validates a scenario file, then applies `[(key, JSON text)]` settings.
#[pyfunction]
#[pyo3(signature = (path, set = Vec::new()))]
fn load(path: PathBuf, set: Vec<(String, String)>) -> PyResult<PyScenario> {
    PyScenario::open(path, settings(set)?)
}

/// A scenario with more settings applied (a copy).
#[pyfunction]
fn with_settings(scenario: &PyScenario, set: Vec<(String, String)>) -> PyResult<PyScenario> {
    let mut all = scenario.settings.clone();
    all.extend(settings(set)?);
    PyScenario::open(scenario.loaded.path.clone(), all)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("ObservationError", py.get_type::<ObservationError>())?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyScenario>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(with_settings, m)?)?;
    runs::register(m)?;
    stepping::register(m)?;
    rules::register(m)?;
    Ok(())
}

//! One trial stepped a layer cycle at a time ([`ethical_layer::episode`]), for the Gymnasium
//! environment of `ethical_layer.gym`.

use nalgebra::Point2;
use pyo3::prelude::*;

use ethical_layer::episode::{Action, Episode};
use ethical_layer::world::Target;

use crate::PyScenario;

/// A trial in progress.
#[pyclass(module = "ethical_layer._native", name = "Episode")]
struct PyEpisode {
    episode: Episode,
}

fn target_repr(t: Target) -> (String, Option<usize>, Option<(f64, f64)>) {
    match t {
        Target::Hold => ("hold".into(), None, None),
        Target::Location(l) => ("location".into(), Some(l), None),
        Target::Point(p) => ("point".into(), None, Some((p.x, p.y))),
    }
}

fn s_path(s: &PyScenario) -> std::path::PathBuf {
    s.loaded.path.clone()
}

#[pymethods]
impl PyEpisode {
    /// Trial `trial` of `scenario` drawn from `seed`, with the scenario's rule set (a registered
    /// Python one included).
    #[new]
    fn new(scenario: &PyScenario, seed: u64, trial: u32) -> PyResult<PyEpisode> {
        let s = &scenario.loaded.scenario;
        let episode = Episode::try_new(s, seed, trial)
            .map_err(|e| crate::py_err(e, Some(&s_path(scenario))))?;
        Ok(PyEpisode { episode })
    }

    /// The robot controller's goal (the command, if one was given), by location index.
    #[getter]
    fn goal(&self) -> Option<usize> {
        self.episode.controller().goal()
    }

    /// The trial's duration, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.episode.scenario().run.duration
    }

    /// Whether the trial is over.
    #[getter]
    fn done(&self) -> bool {
        self.episode.done()
    }

    /// The time of the world, s.
    #[getter]
    fn t(&self) -> f64 {
        self.episode.world().time()
    }

    /// The layer cycles run.
    #[getter]
    fn cycles(&self) -> u32 {
        self.episode.cycles()
    }

    /// What the layer sees now, flat: the time, the robot's x, y and heading, then each human's
    /// x, y and heading in the scenario's order (metres, radians).
    fn observation_vector(&self) -> Vec<f64> {
        let obs = self.episode.observation();
        let mut v = vec![
            obs.t,
            obs.robot.position.x,
            obs.robot.position.y,
            obs.robot.heading,
        ];
        for h in &self.episode.scenario().humans {
            match obs.humans.iter().find(|o| o.name == h.name) {
                Some(o) => v.extend([o.pose.position.x, o.pose.position.y, o.pose.heading]),
                None => v.extend([f64::NAN; 3]),
            }
        }
        v
    }

    /// What the layer sees now, as the `decide` protocol's observation object (JSON text).
    fn observation_json(&self) -> String {
        let s = self.episode.scenario();
        let obs = self.episode.observation();
        ethical_layer::wire::observation_value(obs, &s.arena.locations, None, None).to_string()
    }

    /// Runs one cycle with the robot sent to `kind` ("location" `a`, "point" (`a`, `b`),
    /// "hold", or "controller": its own goal); with `shield`, the Ethical Layer may override it.
    /// Returns (target given, target asked, overridden, the layer's decision as JSON or None),
    /// each target as (kind, location index, point); None once the trial is over.
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (kind, a = 0.0, b = 0.0, shield = true))]
    fn step(
        &mut self,
        py: Python<'_>,
        kind: &str,
        a: f64,
        b: f64,
        shield: bool,
    ) -> PyResult<
        Option<(
            (String, Option<usize>, Option<(f64, f64)>),
            (String, Option<usize>, Option<(f64, f64)>),
            bool,
            Option<String>,
        )>,
    > {
        let locations = self.episode.scenario().arena.locations.len();
        let action = match kind {
            "location" => {
                let l = a as usize;
                if a < 0.0 || a.fract() != 0.0 || l >= locations {
                    return Err(pyo3::exceptions::PyValueError::new_err(format!(
                        "location {a}: expected an index in 0..{locations}"
                    )));
                }
                Action::Location(l)
            }
            "point" => {
                let p = Point2::new(a, b);
                if !self.episode.scenario().arena.contains(p) {
                    return Err(pyo3::exceptions::PyValueError::new_err(format!(
                        "point ({a}, {b}) is outside the arena"
                    )));
                }
                Action::Point(p)
            }
            "hold" => Action::Hold,
            "controller" => Action::Controller,
            other => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "action kind `{other}`: expected location, point, hold or controller"
                )));
            }
        };
        let episode = &mut self.episode;
        let Some(step) = crate::rules::guarded(py, || episode.step(action, shield))? else {
            return Ok(None);
        };
        let s = self.episode.scenario();
        let decision = step.decision.as_ref().map(|d| {
            let out = ethical_layer::wire::decision_out(d, &s.arena.locations, None, None);
            serde_json::to_string(&out).expect("decisions serialise")
        });
        Ok(Some((
            target_repr(step.target),
            target_repr(step.asked),
            step.overridden,
            decision,
        )))
    }

    /// Each agent's outcome as things stand, robot first: (name, role, outcome, location
    /// reached or None).
    fn outcomes(&self) -> Vec<(String, &'static str, &'static str, Option<String>)> {
        let locations = &self.episode.scenario().arena.locations;
        self.episode
            .outcomes()
            .into_iter()
            .map(|a| {
                (
                    a.name,
                    a.role.name(),
                    a.outcome.name(),
                    a.reached.map(|l| locations[l].name.clone()),
                )
            })
            .collect()
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEpisode>()?;
    Ok(())
}

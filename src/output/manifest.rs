//! `manifest.json`: what made a result, so that it can be traced and re-run.

use serde::Serialize;

use crate::scenario::{LoadedScenario, Scenario};

/// The manifest of one scenario's run.
#[derive(Debug, Serialize)]
pub struct Manifest<'a> {
    /// This crate.
    pub program: &'static str,
    /// Its version.
    pub version: &'static str,
    /// The scenario file as given.
    pub scenario_file: String,
    /// SHA-256 of the scenario file.
    pub scenario_sha256: &'a str,
    /// The seed used (the file's, or `--seed`).
    pub seed: u64,
    /// Trials run.
    pub trials: u32,
    /// The command line that made the run (the only field that may differ between runs that
    /// give byte-identical CSV files, e.g. with another `--threads`).
    pub command_line: Vec<String>,
    /// The files written beside this one.
    pub files: Vec<&'static str>,
    /// Every resolved parameter.
    pub scenario: &'a Scenario,
}

/// The manifest as pretty JSON.
pub fn render(
    loaded: &LoadedScenario,
    scenario: &Scenario,
    command_line: &[String],
    observations: bool,
) -> Vec<u8> {
    let m = Manifest {
        program: env!("CARGO_PKG_NAME"),
        version: env!("CARGO_PKG_VERSION"),
        scenario_file: loaded.path.display().to_string(),
        scenario_sha256: &loaded.sha256,
        seed: scenario.run.seed,
        trials: scenario.run.trials,
        command_line: command_line.to_vec(),
        files: super::CSV_FILES
            .iter()
            .map(|(n, _)| *n)
            .chain(observations.then_some("observations.jsonl"))
            .collect(),
        scenario,
    };
    let mut out = serde_json::to_vec_pretty(&m).expect("the manifest serialises");
    out.push(b'\n');
    out
}

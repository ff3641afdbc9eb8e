//! `manifest.json` and `scenario.toml`: what made a result, so that it can be traced and re-run.
//!
//! `scenario.toml` is the scenario exactly as it ran, in the scenario file's own schema with every
//! default filled in and every override (`--set`, `--seed`, `--trials`, `--trace-hz`) applied, so
//! `ethical-layer run OUT/<name>/scenario.toml` reproduces every file byte for byte. The manifest
//! holds the same scenario (same units and names as the file), the program's version and git
//! revision, and how it was invoked. Re-running from `scenario.toml` changes only `command_line`
//! and `source` (what was typed, and the file and settings it named).

use serde::Serialize;

use crate::error::Result;
use crate::model::Scenario;
use crate::scenario::overrides::Setting;
use crate::scenario::raw::RawScenario;
use crate::scenario::{LoadedScenario, resolved};

/// The crate's git revision (`git describe --always --dirty`) when it was built from a checkout.
pub(crate) const GIT_REVISION: Option<&str> = option_env!("ETHICAL_LAYER_GIT_REVISION");

/// The scenario file and settings a run was started from.
#[derive(Debug, Serialize)]
pub(crate) struct Source<'a> {
    /// The scenario file as given.
    pub file: String,
    /// SHA-256 of its bytes.
    pub sha256: &'a str,
    /// The `--set KEY=VALUE` settings applied to it, in order.
    pub set: Vec<String>,
}

/// The manifest of one scenario's run.
#[derive(Debug, Serialize)]
pub(crate) struct Manifest<'a> {
    /// This crate.
    pub program: &'static str,
    /// Its version.
    pub version: &'static str,
    /// Its git revision, when built from a checkout.
    pub git_revision: Option<&'static str>,
    /// The command line that made the run (with `source`, the only fields that may differ
    /// between runs that give byte-identical files, e.g. with another `--threads`, or re-run
    /// from `scenario.toml`).
    pub command_line: Vec<String>,
    /// What the run was started from.
    pub source: Source<'a>,
    /// SHA-256 of `scenario.toml`, the scenario as it ran.
    pub scenario_sha256: String,
    /// The seed used (the file's, or `--seed`).
    pub seed: u64,
    /// Trials run.
    pub trials: u32,
    /// The files written beside this one.
    pub files: Vec<&'static str>,
    /// The scenario as it ran: `scenario.toml`'s content, in the file's units and names.
    pub scenario: RawScenario,
}

/// A run's provenance, prepared before anything runs (so a scenario that cannot be written back
/// fails before any output exists).
#[derive(Debug)]
pub(crate) struct Provenance {
    toml: String,
    raw: RawScenario,
    seed: u64,
    trials: u32,
}

impl Provenance {
    /// The resolved scenario of `scenario` (overrides already applied).
    pub(crate) fn new(scenario: &Scenario) -> Result<Provenance> {
        Ok(Provenance {
            toml: resolved::to_toml(scenario)?,
            raw: resolved::to_raw(scenario)?,
            seed: scenario.run.seed,
            trials: scenario.run.trials,
        })
    }

    /// `scenario.toml`'s text.
    pub(crate) fn scenario_toml(&self) -> &str {
        &self.toml
    }

    /// The manifest as pretty JSON.
    pub(crate) fn manifest(
        self,
        loaded: &LoadedScenario,
        settings: &[Setting],
        command_line: &[String],
        files: Vec<&'static str>,
    ) -> Vec<u8> {
        use sha2::Digest;
        let m = Manifest {
            program: env!("CARGO_PKG_NAME"),
            version: env!("CARGO_PKG_VERSION"),
            git_revision: GIT_REVISION,
            command_line: command_line.to_vec(),
            source: Source {
                file: loaded.path.display().to_string(),
                sha256: &loaded.sha256,
                set: settings.iter().map(Setting::to_string).collect(),
            },
            scenario_sha256: sha2::Sha256::digest(self.toml.as_bytes())
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect(),
            seed: self.seed,
            trials: self.trials,
            files,
            scenario: self.raw,
        };
        let mut out = serde_json::to_vec_pretty(&m).expect("the manifest serialises");
        out.push(b'\n');
        out
    }
}

//! `ethical-layer verify` as one call: the rule set named, the scenario with its settings, the
//! decision properties and the closed loop run (with a progress bar), the report written and
//! summed up on standard output.

use std::io::Write;
use std::path::PathBuf;

use super::{Report, Subject};
use crate::error::{EXIT_CHECK_FAILED, Result};
use crate::scenario::overrides::{self, Setting};

/// What to verify and where to write the report.
#[derive(Debug, Clone)]
pub(crate) struct VerifyRequest {
    /// The rule set's registry name (or the old spelling `plan`).
    pub rules: String,
    /// `single` or `plan` (`None`: single, or plans with the old `rules = "plan"`).
    pub generation: Option<String>,
    /// Targets per plan, with `generation = "plan"`.
    pub plan_length: usize,
    /// The scenario giving the locations, the layer's parameters and the closed loop's humans.
    pub scenario: PathBuf,
    /// Grid points per axis.
    pub resolution: usize,
    /// Humans in the decision-property grid.
    pub humans: usize,
    /// `--set KEY=VALUE` settings applied to the scenario, as given.
    pub sets: Vec<String>,
    /// The report's folder.
    pub out: PathBuf,
    /// Show a progress bar on standard error.
    pub progress: bool,
}

/// Verifies, writes the report into [`VerifyRequest::out`] and prints its summary; returns the
/// exit code (1 when a property or the closed loop failed).
pub(crate) fn verify(r: &VerifyRequest) -> Result<i32> {
    let subject = Subject::named(&r.rules, r.generation.as_deref(), r.plan_length)?;
    let inputs = crate::output::Inputs::of([r.scenario.as_path()]);
    super::check_out(&r.out, &inputs)?;
    let mut base = crate::sweep::base(&r.scenario)?;
    // The subject's rule set starts from its own parameters' defaults; `--set layer.params.NAME`
    // then sets one of them (and is refused by a rule set that does not declare it).
    let subject_rules = toml::Value::String(subject.rules.to_string());
    crate::scenario::keys::forget_params_if_rules_change(&mut base.doc, &subject_rules);
    let settings = Setting::parse_all(&r.sets)?;
    if !settings.is_empty() {
        // Checked once against the subject's layer, so that a parameter its rule set does not
        // declare is an error at the `--set` that names it, not at the first configuration.
        let mut with_subject = base.doc.clone();
        subject.apply(&mut with_subject)?;
        overrides::apply_settings(&with_subject, &settings, &base.path)?;
        let applied = overrides::apply_settings(&base.doc, &settings, &base.path)?;
        (base.doc, base.scenario) = (applied.doc, applied.scenario);
    }
    let bar = r.progress.then(|| crate::progress::bar(0, ""));
    if let Some(b) = &bar {
        b.set_message("decision properties");
    }
    let properties =
        super::decision_properties(&base, &subject, r.humans, r.resolution, bar.as_ref())?;
    if let Some(b) = &bar {
        b.set_message("closed loop against the planner");
    }
    let (configurations, counterexamples) =
        super::closed_loop(&base, &subject, r.resolution, bar.as_ref())?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let report = Report {
        properties,
        configurations,
        counterexamples,
    };
    let files = super::write(&report, &r.out, &inputs)?;
    let heading = format!(
        "verify {} (scenario {}, {} human(s) in the decision grid, resolution {}{})",
        subject.describe(),
        r.scenario.display(),
        r.humans,
        r.resolution,
        if r.sets.is_empty() {
            String::new()
        } else {
            format!("; {}", r.sets.join(", "))
        }
    );
    let summary = super::report::summary(&report, &heading, files.len(), &r.out);
    let _ = std::io::stdout().lock().write_all(summary.as_bytes());
    Ok(if report.failed() {
        EXIT_CHECK_FAILED
    } else {
        0
    })
}

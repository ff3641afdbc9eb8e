//! `--set KEY=VALUE`: settings applied to a scenario file's TOML before it is validated.
//!
//! `run`, `check`, `explain`, `verify` and every cell of a `sweep` change a scenario the same way:
//! set key paths in the file's TOML (`layer.beta`, `human.H.speed`, `human.*.speed`,
//! `location.A.position`; see `super::keys::set`), serialise it and validate the result
//! as if it had been written so, so a setting obeys every rule a file obeys.

use std::path::Path;

use toml::{Table, Value};

use super::LoadedScenario;
use super::keys;
use crate::error::{Error, Result, ScenarioError};
use crate::model::Scenario;

/// One `KEY=VALUE` setting.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The key path, e.g. `human.H.speed`.
    pub key: String,
    /// The value, as TOML.
    pub value: Value,
}

impl Setting {
    /// Parses `KEY=VALUE` with the syntax of `sweep --set` (a bare word is the string it means),
    /// but exactly one value.
    pub fn parse(setting: &str) -> Result<Setting> {
        let axis = keys::Axis::parse(setting)?;
        match <[Value; 1]>::try_from(axis.values) {
            Ok([value]) => Ok(Setting {
                key: axis.key,
                value,
            }),
            Err(values) => Err(Error::setting(
                &axis.key,
                format!(
                    "--set {}: takes one value per key here, found {}",
                    axis.key,
                    values.len()
                ),
            )),
        }
    }

    /// Parses every setting, failing on the first bad one.
    pub fn parse_all(settings: &[String]) -> Result<Vec<Setting>> {
        settings.iter().map(|s| Setting::parse(s)).collect()
    }
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}={}", self.key, keys::show(&self.value))
    }
}

/// Why settings could not be applied.
#[derive(Debug)]
pub enum ApplyError {
    /// A key path names nothing in the file (e.g. a human it does not have).
    Key {
        /// The key path.
        key: String,
        /// What it does not name, and what there is.
        message: String,
    },
    /// The scenario with the settings applied does not validate.
    Invalid(ScenarioError),
}

/// Loads one scenario file as [`super::load`] does, then applies `settings`.
pub fn load(path: &Path, settings: &[Setting]) -> Result<LoadedScenario> {
    missing_hint(path)?;
    let mut l = super::load(path)?;
    if !settings.is_empty() {
        l.scenario = with_settings(&l, settings)?;
    }
    Ok(l)
}

/// `l`'s scenario with `settings` applied; an old spelling a setting brought in (`--set
/// layer.rules=plan`) is warned about as the file's own are when it is loaded.
fn with_settings(l: &LoadedScenario, settings: &[Setting]) -> Result<Scenario> {
    let scenario = apply_settings(&read_doc(&l.path)?, settings, &l.path)?.scenario;
    let all: Vec<String> = settings.iter().map(Setting::to_string).collect();
    warn_new_deprecations(
        &l.path,
        &all,
        &l.scenario.deprecations,
        &scenario.deprecations,
    );
    Ok(scenario)
}

/// Prints, on stderr, each of `now`'s deprecations that the file alone (`before`) did not have:
/// the ones `settings` brought in.
pub fn warn_new_deprecations(file: &Path, settings: &[String], before: &[String], now: &[String]) {
    for d in now.iter().filter(|d| !before.contains(d)) {
        eprintln!(
            "warning: {}: with --set {}: {d}",
            file.display(),
            settings.join(", ")
        );
    }
}

/// A scenario file's TOML with settings applied, and the scenario it validates to.
#[derive(Debug, Clone)]
pub struct Applied {
    /// The edited TOML.
    pub doc: Table,
    /// `doc` serialised (what was validated).
    pub text: String,
    /// The validated scenario.
    pub scenario: Scenario,
}

/// Sets each `(key, value)` in a copy of `doc`, in order, and validates the result; `file` names
/// the scenario in errors. A `layer.rules` setting that changes the rule set drops the file's
/// `[layer.params]` first (`keys::forget_params_if_rules_change`).
pub fn apply<'a>(
    doc: &Table,
    settings: impl IntoIterator<Item = (&'a str, &'a Value)>,
    file: &Path,
) -> std::result::Result<Applied, ApplyError> {
    let mut doc = doc.clone();
    let settings: Vec<(&str, &Value)> = settings.into_iter().collect();
    // A new rule set starts from its own parameters' defaults, whichever order the settings are in.
    if let Some((_, rules)) = settings.iter().rev().find(|(k, _)| *k == "layer.rules") {
        keys::forget_params_if_rules_change(&mut doc, rules);
    }
    for (key, value) in settings {
        keys::set(&mut doc, key, value).map_err(|message| ApplyError::Key {
            key: key.to_string(),
            message,
        })?;
    }
    let text = toml::to_string(&doc).expect("a TOML table serialises");
    let scenario = Scenario::from_toml(&text, file).map_err(ApplyError::Invalid)?;
    Ok(Applied {
        doc,
        text,
        scenario,
    })
}

/// [`apply`] with the settings of a command line, errors worded for it (exit code 2). The error
/// names the key but no line: the line would be one of the edited TOML, not of the file.
pub fn apply_settings(doc: &Table, settings: &[Setting], file: &Path) -> Result<Applied> {
    apply(
        doc,
        settings.iter().map(|s| (s.key.as_str(), &s.value)),
        file,
    )
    .map_err(|e| {
        let all: Vec<String> = settings.iter().map(Setting::to_string).collect();
        match e {
            ApplyError::Key { key, message } => {
                Error::setting(key, format!("--set {message} (in {})", file.display()))
            }
            ApplyError::Invalid(e) => Error::setting(
                e.key.clone().unwrap_or_else(|| all.join(", ")),
                format!(
                    "{}: with --set {}: {}{}",
                    file.display(),
                    all.join(", "),
                    e.key.map(|k| format!("key `{k}`: ")).unwrap_or_default(),
                    e.message
                ),
            ),
        }
    })
}

/// Loads scenario files and folders as [`super::load_all`] does, then applies `settings` to each.
pub fn load_all(paths: &[std::path::PathBuf], settings: &[Setting]) -> Result<Vec<LoadedScenario>> {
    for p in paths {
        missing_hint(p)?;
    }
    let mut loaded = super::load_all(paths)?;
    if settings.is_empty() {
        return Ok(loaded);
    }
    for l in &mut loaded {
        l.scenario = with_settings(l, settings)?;
    }
    Ok(loaded)
}

/// For a path that does not exist, an error pointing at the scenario file the user probably
/// meant (`exp3_human_safety` for `scenarios/exp3_human_safety.toml`), when there is one.
fn missing_hint(path: &Path) -> Result<()> {
    if path.exists() {
        return Ok(());
    }
    let with_toml = path.with_extension("toml");
    let guesses = [with_toml.clone(), Path::new("scenarios").join(&with_toml)];
    match guesses.iter().find(|g| g.is_file()) {
        Some(g) => Err(Error::Read {
            path: path.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("no such file or folder; did you mean {}?", g.display()),
            ),
        }),
        None => Ok(()),
    }
}

/// A scenario file's TOML (of a file that has already validated).
fn read_doc(path: &Path) -> Result<Table> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| Error::Scenario(super::toml_error(&text, path, &e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXP3: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/exp3_human_safety.toml"
    );

    #[test]
    fn a_setting_changes_the_scenario_and_a_bad_one_names_its_key() {
        let path = Path::new(EXP3);
        let doc = read_doc(path).unwrap();
        let s = Setting::parse("human.H.speed=0.05").unwrap();
        assert_eq!(s.to_string(), "human.H.speed=0.05");
        let a = apply_settings(&doc, &[s], path).unwrap();
        assert_eq!(a.scenario.humans[0].speed, 0.05);
        let bad = Setting::parse("human.H.speed=-1").unwrap();
        let e = apply_settings(&doc, &[bad], path).unwrap_err().to_string();
        assert!(e.contains("key `human.H.speed`"), "{e}");
        let missing = Setting::parse("human.Q.speed=0.1").unwrap();
        let e = apply_settings(&doc, &[missing], path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no human named `Q`"), "{e}");
        assert!(Setting::parse("layer.beta=5,10").is_err());
    }
}

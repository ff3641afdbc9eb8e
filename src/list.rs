//! `ethical-layer list`: what there is to run. The scenarios given (name, file, humans, dangerous
//! locations, trials, seed, rule set and generation, description) and the rule sets of the
//! registry ([`crate::layer::rules::registry`], the shipped rule sets and those registered at start-up) a scenario's `[layer] rules` or `verify --rules`
//! can name.

use std::fmt::Write;
use std::path::PathBuf;

use crate::error::Result;
use crate::layer::rules::{DEFAULT, registry};
use crate::model::Generation;
use crate::scenario::{self, LoadedScenario};

/// Loads the scenario files and folders in `paths` and returns the listing `list` prints; with
/// no paths, the rule sets alone.
pub(crate) fn list(paths: &[PathBuf]) -> Result<String> {
    if paths.is_empty() {
        return Ok(rule_sets().trim_start().to_string());
    }
    let loaded = scenario::load_all(paths)?;
    Ok(format!("{}{}", scenarios(&loaded), rule_sets()))
}

/// Each scenario: its name and file, a line of facts and its description.
pub(crate) fn scenarios(loaded: &[LoadedScenario]) -> String {
    let mut out = String::new();
    for l in loaded {
        let s = &l.scenario;
        let dangerous = s.arena.dangerous_names();
        let _ = writeln!(
            out,
            "{}  ({})\n  humans: {}   dangerous: {}   trials: {}   seed: {}   rules: {}{}",
            s.name,
            l.path.display(),
            s.humans.len(),
            if dangerous.is_empty() {
                "none".to_string()
            } else {
                dangerous.join(", ")
            },
            s.run.trials,
            s.run.seed,
            s.layer.rules,
            match s.layer.generation {
                Generation::Single => String::new(),
                Generation::Plan => format!(", plans of {}", s.layer.plan_length),
            }
        );
        for line in s.description.lines() {
            let _ = writeln!(out, "  {}", line.trim());
        }
    }
    out
}

/// The registry's rule sets, one line each: name and summary (docs/rules.md states each), then a
/// line for each of its parameters (`[layer.params]`) with its default.
pub(crate) fn rule_sets() -> String {
    let all = registry();
    let width = all.iter().map(|r| r.name.len()).max().unwrap_or(0);
    let mut out = String::from("\nrule sets ([layer] rules, verify --rules; docs/rules.md):\n");
    for r in &all {
        let default = if r.name == DEFAULT { " (default)" } else { "" };
        let _ = writeln!(out, "  {:<width$}  {}{default}", r.name, r.summary);
        for p in r.params {
            let _ = writeln!(
                out,
                "  {:<width$}    [layer.params] {} = {}: {}",
                "", p.name, p.default, p.doc
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_sets_listed_are_the_registry_with_its_summaries() {
        let text = rule_sets();
        for r in registry() {
            let line = text
                .lines()
                .find(|l| l.trim_start().starts_with(&format!("{} ", r.name)))
                .unwrap_or_else(|| panic!("{} is not listed:\n{text}", r.name));
            assert!(line.contains(r.summary), "{line}");
            assert_eq!(line.ends_with("(default)"), r.name == DEFAULT, "{line}");
            for p in r.params {
                let param = format!("[layer.params] {} = {}: {}", p.name, p.default, p.doc);
                assert!(text.contains(&param), "{param} is not listed:\n{text}");
            }
        }
        let params: usize = registry().iter().map(|r| r.params.len()).sum();
        assert_eq!(
            text.lines().filter(|l| l.starts_with("  ")).count(),
            registry().len() + params
        );
    }
}

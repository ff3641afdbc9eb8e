//! What a figure says about the scenario it shows: its title (the experiment's name for people)
//! and the subtitle that tells a file's figures from its siblings', the humans' labels, and the
//! run a figure was drawn from.

use super::data::RunData;
use super::layout::Title;
use crate::model::{Generation, Scenario};

/// The experiment's name for people: the scenario description up to its first colon outside
/// brackets (e.g. "Experiment 3 (Law 1 over Law 3, paper figure 7)"), else the file's name.
pub fn experiment_title(s: &Scenario) -> String {
    let d = s
        .description
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let mut depth = 0i32;
    for (i, c) in d.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ':' | '.' if depth == 0 && i > 0 => return d[..i].to_string(),
            _ => {}
        }
    }
    if d.is_empty() || d.len() > 120 {
        s.name.clone()
    } else {
        d
    }
}

/// The rule set and generation in words: "rule set asimov, single targets", "rule set asimov,
/// plans of 3 targets".
pub fn rules_words(s: &Scenario) -> String {
    let l = &s.layer;
    match l.generation {
        Generation::Single => format!("rule set {}, single targets", l.rules),
        Generation::Plan => format!("rule set {}, plans of {} targets", l.rules, l.plan_length),
    }
}

/// A run's figure title: the experiment, and a subtitle naming the scenario file, its rule set
/// and generation (files that share a description differ there).
pub fn figure_title(s: &Scenario) -> Title {
    Title {
        main: experiment_title(s),
        sub: format!("{}.toml: {}", s.name, rules_words(s)),
    }
}

/// A human's label with its speed, "H2, fast: 0.08 m/s" when the humans' speeds differ,
/// "H1: 0.06 m/s" when they are equal, "H, standing" for a human with no goal.
pub fn human_label(s: &Scenario, i: usize) -> String {
    let h = &s.humans[i];
    if h.goal.is_none() {
        return format!("{}, standing", h.name);
    }
    let speeds: Vec<f64> = s
        .humans
        .iter()
        .filter(|h| h.goal.is_some())
        .map(|h| h.speed)
        .collect();
    let (lo, hi) = speeds
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let pace = if speeds.len() < 2 || lo == hi {
        ""
    } else if h.speed == hi {
        ", fast"
    } else if h.speed == lo {
        ", slow"
    } else {
        ""
    };
    format!("{}{pace}: {} m/s", h.name, h.speed)
}

/// "5 trials, seed 3, scenario file exp3_human_safety.toml": what a figure was drawn from.
pub fn run_caption(run: &RunData) -> String {
    let s = &run.scenario;
    format!(
        "{} trials, seed {}, scenario file {}.toml.",
        s.run.trials, s.run.seed, s.name
    )
}

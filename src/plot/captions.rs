//! What a figure says about the scenario it shows: its title (the experiment's name for people)
//! and the subtitle that tells a file's figures from its siblings', the humans' labels, and the
//! run a figure was drawn from.

use super::data::RunData;
use super::layout::{self, Title};
use crate::model::{Generation, Scenario};

/// The experiment's name for people: the scenario description up to its first colon outside
/// brackets (e.g. "Experiment 3 (Law 1 over Law 3, paper figure 7)"), else the file's name.
pub(crate) fn experiment_title(s: &Scenario) -> String {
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
            ':' | '.' if depth == 0 && i > 0 => return unnest(&d[..i]),
            _ => {}
        }
    }
    if d.is_empty() || d.len() > 120 {
        s.name.clone()
    } else {
        unnest(&d)
    }
}

/// Which human is fast when the walking humans' speeds differ and one is fastest ("H2 is
/// fast"), unless `title` already names it.
fn fast_words(s: &Scenario, title: &str) -> Option<String> {
    let walking: Vec<_> = s.humans.iter().filter(|h| h.goal.is_some()).collect();
    let hi = walking
        .iter()
        .map(|h| h.speed)
        .fold(f64::NEG_INFINITY, f64::max);
    let fast: Vec<&str> = walking
        .iter()
        .filter(|h| h.speed == hi)
        .map(|h| h.name.as_str())
        .collect();
    (walking.len() >= 2
        && fast.len() == 1
        && !title
            .split(|c: char| !c.is_alphanumeric())
            .any(|w| w == fast[0]))
    .then(|| format!("{} is fast", fast[0]))
}

/// The panels' titles beside each other: what tells each apart from the others (the figure's
/// title says what they share), capitalised, and which human is fast where that differs from
/// panel to panel: "Single targets", "Plans of 2 targets", "Paper figure 9B: H1 is fast"
/// (issue 19: panel titles repeated the figure's title).
pub(crate) fn panel_titles(runs: &[&Scenario]) -> Vec<String> {
    let (_, parts) = apart(runs);
    let fast: Vec<Option<String>> = runs
        .iter()
        .zip(&parts)
        .map(|(s, part)| fast_words(s, part))
        .collect();
    // The fast human only where it differs between the panels (the notes give every speed).
    let differ = fast.iter().any(|f| *f != fast[0]);
    parts
        .into_iter()
        .zip(fast)
        .map(|(part, fast)| {
            let part = super::layout::capitalised(&part);
            match fast.filter(|_| differ) {
                Some(f) => format!("{part}: {f}"),
                None => part,
            }
        })
        .collect()
}

/// The title of the rates of several runs: the rule set when they share one, and their
/// generations ("Humans saved by rule set asimov: single targets and plans of 2 targets, on the
/// same scenarios").
pub(crate) fn saved_title(runs: &[&Scenario]) -> String {
    let Some(first) = runs.first() else {
        return "Humans saved".to_string();
    };
    let mut gens: Vec<String> = Vec::new();
    for s in runs {
        let g = targets_words(s);
        if !gens.contains(&g) {
            gens.push(g);
        }
    }
    let gens = match gens.as_slice() {
        [init @ .., last] if !init.is_empty() => format!("{} and {last}", init.join(", ")),
        _ => gens.join(""),
    };
    if runs.iter().all(|s| s.layer.rules == first.layer.rules) {
        format!(
            "Humans saved by rule set {}: {gens}, on the same scenarios",
            first.layer.rules
        )
    } else {
        "Humans saved: the rule sets on the same scenarios".to_string()
    }
}

/// Parentheses inside parentheses become commas: "(H1 (to A) at robot speed)" → "(H1, to A,
/// at robot speed)".
fn unnest(text: &str) -> String {
    let mut out = String::new();
    let mut depth = 0i32;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '(' if depth >= 1 => {
                depth += 1;
                while out.ends_with(' ') {
                    out.pop();
                }
                out.push_str(", ");
            }
            ')' if depth >= 2 => {
                depth -= 1;
                if !matches!(chars.peek(), Some(')' | ',' | ':' | '.') | None) {
                    out.push(',');
                }
            }
            '(' => {
                depth += 1;
                out.push(c);
            }
            ')' => {
                depth -= 1;
                out.push(c);
            }
            _ => out.push(c),
        }
    }
    out
}

/// How the layer generates its alternatives, when not the paper's single targets: "plans of 3
/// targets" (empty for single targets).
fn generation_words(s: &Scenario) -> String {
    match s.layer.generation {
        Generation::Single => String::new(),
        Generation::Plan => format!("plans of {} targets", s.layer.plan_length),
    }
}

/// How the layer generates its alternatives, single targets included: "single targets",
/// "plans of 2 targets".
fn targets_words(s: &Scenario) -> String {
    match s.layer.generation {
        Generation::Single => "single targets".to_string(),
        Generation::Plan => generation_words(s),
    }
}

/// The experiment with its generation when it is not the paper's: what tells scenario files
/// that share a description apart ("Three humans … three sides, plans of 3 targets").
fn experiment_and_generation(s: &Scenario) -> String {
    let t = experiment_title(s);
    let g = generation_words(s);
    if g.is_empty() || t.contains(&g) {
        t
    } else {
        format!("{t}, {g}")
    }
}

/// The rule set and generation in words: "rule set asimov, single targets", "rule set asimov,
/// plans of 3 targets".
pub(crate) fn rules_words(s: &Scenario) -> String {
    format!("rule set {}, {}", s.layer.rules, targets_words(s))
}

/// A run's figure title: the experiment (with its generation, when not the paper's) and what
/// the figure shows, `kind`; a subtitle naming the scenario file, its rule set and generation.
pub(crate) fn figure_title(s: &Scenario, kind: &str) -> Title {
    Title {
        main: format!("{}: {kind}", experiment_and_generation(s)),
        sub: format!("{}.toml: {}", s.name, rules_words(s)),
    }
}

/// A one-column figure's title: as [`figure_title`]'s, the subtitle without the scenario
/// file's name (the footer names it), so that at one column the title takes at most two lines
/// and the subtitle one.
pub(crate) fn single_title(s: &Scenario, kind: &str) -> Title {
    use super::font::wrap;
    use super::layout::{COLUMN, MARGIN, TITLE};
    let max = f64::from(COLUMN - 2 * MARGIN);
    let full = experiment_and_generation(s);
    // A long experiment title gives up its last clauses (after a comma outside brackets) until
    // the title fits in two lines; the composite figure's title has it whole.
    let mut cuts: Vec<usize> = Vec::new();
    let mut depth = 0i32;
    for (i, c) in full.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => cuts.push(i),
            _ => {}
        }
    }
    let mut main = format!("{full}: {kind}");
    for &i in cuts.iter().rev() {
        if wrap(&main, TITLE, max).len() <= 2 {
            break;
        }
        main = format!("{}: {kind}", &full[..i]);
    }
    Title {
        main,
        sub: rules_words(s),
    }
}

/// The title of several runs' traces side by side, from what the runs share and what tells
/// them apart: "Two humans at equal speed (paper figure S2): paths with single targets (a) and
/// plans of 2 targets (b)", "Two humans, one fast: paths in paper figure 9A (a) and 9B (b)".
pub(crate) fn side_by_side_title(runs: &[&Scenario]) -> String {
    let (head, parts) = apart(runs);
    let v: Vec<String> = parts
        .iter()
        .enumerate()
        .map(|(i, p)| format!("{p} ({})", layout::letter(i)))
        .collect();
    let listed = match v.as_slice() {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    };
    if head.is_empty() && parts.is_empty() {
        "Paths".to_string()
    } else {
        format!("{head}{listed}")
    }
}

/// What several runs side by side share (the title's head, up to the list of what differs)
/// and what tells each apart: their generations, else the differing ends of their experiments'
/// titles, else their names.
fn apart(runs: &[&Scenario]) -> (String, Vec<String>) {
    let Some(first) = runs.first() else {
        return (String::new(), Vec::new());
    };
    let gens: Vec<String> = runs
        .iter()
        .map(|s| {
            let g = targets_words(s);
            if runs.iter().all(|o| o.layer.rules == s.layer.rules) {
                g
            } else {
                format!("rule set {}, {g}", s.layer.rules)
            }
        })
        .collect();
    if gens.iter().any(|g| *g != gens[0]) {
        return (format!("{}: paths with ", experiment_title(first)), gens);
    }
    // The same generation: the titles' common beginning, then what differs in each.
    let titles: Vec<String> = runs.iter().map(|s| experiment_title(s)).collect();
    let mut common = titles[0].len();
    for t in &titles[1..] {
        common = titles[0]
            .char_indices()
            .zip(t.chars())
            .find(|((_, a), b)| a != b)
            .map_or(common.min(t.len()), |((i, _), _)| i.min(common));
    }
    // Back to a word's start, and out of an unclosed bracket.
    let mut stem = &titles[0][..common];
    if let Some(i) = stem.rfind(' ')
        && common < titles[0].len()
    {
        stem = &stem[..i];
    }
    let cut = stem.rfind('(').filter(|&i| !stem[i..].contains(')'));
    if let Some(i) = cut {
        stem = &stem[..i];
    }
    let stem = stem.trim_end_matches([' ', ',', ':', '(']);
    let rests: Vec<String> = titles
        .iter()
        .map(|t| {
            t[stem.len()..]
                .trim_matches([' ', ',', ':', '(', ')'])
                .to_string()
        })
        .collect();
    if stem.is_empty() || rests.iter().any(String::is_empty) {
        let names: Vec<String> = runs.iter().map(|s| s.name.clone()).collect();
        return ("Paths of ".to_string(), names);
    }
    (format!("{stem}: paths in "), rests)
}

/// A human's label with its speed, "H2, fast: 0.08 m/s" when the humans' speeds differ (slow,
/// medium or fast, by rank), "H1: 0.06 m/s" when they are equal, "H, standing" for a human with
/// no goal.
pub(crate) fn human_label(s: &Scenario, i: usize) -> String {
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
        // Between the slowest and the fastest: every walking human has a tag, by one rule.
        ", medium"
    };
    format!("{}{pace}: {} m/s", h.name, h.speed)
}

/// The paper's figure this scenario reproduces: "7" of "(…, paper figure 7)", "9A", "S2".
pub(crate) fn paper_figure(s: &Scenario) -> Option<&str> {
    let rest = s.description.split("paper figure ").nth(1)?;
    let end = rest
        .find(|c: char| !c.is_ascii_alphanumeric())
        .unwrap_or(rest.len());
    Some(&rest[..end]).filter(|f| !f.is_empty())
}

/// How the panels B–D of a scenario's composite figure stand to the paper's figure of the same
/// experiment, worded from the paper's own captions: the paper's A is a photograph of the arena
/// (figures 5–7), and where a letter shows something else in the paper, what it shows there.
pub(crate) fn paper_panels(s: &Scenario) -> String {
    const PHOTO: &str = "a photograph (overhead-camera snapshots of a trial)";
    const AS_HERE: &str = "the internal state, the traces and the Δq history, as here";
    let Some(f) = paper_figure(s) else {
        return "The paper has no figure of this scenario; B–D are lettered as its figures 5–7, \
                whose A is a photograph."
            .to_string();
    };
    match f {
        "5" => format!(
            "Paper figure 5's panel A, {PHOTO}, has no counterpart here; its B–D are {AS_HERE}."
        ),
        "6" => format!(
            "Paper figure 6 has the same panels as figure 5, its caption says: A, {PHOTO}, \
             has no counterpart here; B–D are {AS_HERE}."
        ),
        "7" => format!(
            "Paper figure 7's panel A, {PHOTO}, has no counterpart here; its B and C are the \
             internal state and the traces, as here, but its D is a close-up of the five \
             evaluated alternatives with the best one marked (here they are in B), where D \
             here is the Δq history (as in the paper's figure 5D)."
        ),
        "9A" | "9B" => format!(
            "Paper figure 9 has two panels of traces only, 9A (the human walking to B fast) and \
             9B (the one walking to A fast): this run's traces (C) are the paper's {f}; B and D \
             have no counterpart there."
        ),
        _ => format!(
            "Paper figure {f}'s caption names no panels; B–D are laid out as figure 5's (its A, \
             a photograph, has none here)."
        ),
    }
}

/// "5 trials, seed 3, scenario file exp3_human_safety.toml": what a figure was drawn from.
pub(crate) fn run_caption(run: &RunData) -> String {
    let s = &run.scenario;
    format!(
        "{} trials, seed {}, scenario file {}.toml.",
        s.run.trials, s.run.seed, s.name
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The composites start at panel B: each shipped scenario's footer says what the paper's
    /// figure of it has instead, from the paper's captions (issue 19: figure 7's D is a close-up
    /// of the alternatives there, the Δq history here).
    #[test]
    fn every_composite_says_how_its_panels_stand_to_the_papers() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let all = crate::scenario::load_all(&[dir]).expect("the shipped scenarios load");
        for l in &all {
            let s = &l.scenario;
            let note = paper_panels(s);
            let nine = paper_figure(s).is_some_and(|f| f.starts_with('9'));
            assert!(nine || note.contains("photograph"), "{}: {note}", s.name);
            match paper_figure(s) {
                Some("7") => assert!(note.contains("close-up") && note.contains("Δq history")),
                Some(f) => assert!(note.contains(&format!("figure {}", &f[..1])), "{note}"),
                None => assert!(note.starts_with("The paper has no figure"), "{note}"),
            }
        }
        let fig = |n: &str| {
            all.iter()
                .filter(|l| paper_figure(&l.scenario) == Some(n))
                .count()
        };
        assert!(fig("7") == 1 && fig("5") == 1 && fig("9A") >= 1);
    }

    /// At one column, every shipped scenario's single figures (state, traces, Δq) have a title
    /// of at most two lines and a subtitle of one (issue 19: the Δq figures had three and two).
    #[test]
    fn single_figure_titles_take_two_lines_and_a_subtitle_one() {
        use crate::plot::font::wrap;
        use crate::plot::layout::{COLUMN, LABEL, MARGIN, TITLE};
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let all = crate::scenario::load_all(&[dir]).expect("the shipped scenarios load");
        let max = f64::from(COLUMN - 2 * MARGIN);
        for l in &all {
            for kind in crate::plot::SINGLE_KINDS {
                let t = single_title(&l.scenario, kind);
                let (m, s) = (wrap(&t.main, TITLE, max), wrap(&t.sub, LABEL, max));
                assert!(m.len() <= 2, "{}: {m:?}", l.scenario.name);
                assert_eq!(s.len(), 1, "{}: {s:?}", l.scenario.name);
            }
        }
    }

    /// Where the walking humans' speeds differ, every one says how fast it is among them, the
    /// one between the slowest and the fastest too (issue 19: "H1: 0.05 m/s" beside "H2, slow").
    #[test]
    fn every_walking_human_is_tagged_when_speeds_differ() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let all = crate::scenario::load_all(&[dir]).expect("the shipped scenarios load");
        let mut seen_three = false;
        for l in &all {
            let s = &l.scenario;
            let walking: Vec<usize> = (0..s.humans.len())
                .filter(|&i| s.humans[i].goal.is_some())
                .collect();
            let differ = walking
                .iter()
                .any(|&i| s.humans[i].speed != s.humans[walking[0]].speed);
            let labels: Vec<String> = walking.iter().map(|&i| human_label(s, i)).collect();
            for t in &labels {
                let tagged = [", slow:", ", medium:", ", fast:"]
                    .iter()
                    .any(|w| t.contains(w));
                assert_eq!(tagged, differ, "{}: {t}", s.name);
            }
            seen_three |= labels.iter().any(|t| t.contains(", medium:"));
        }
        assert!(seen_three, "a shipped scenario has three walking speeds");
    }

    /// Every shipped scenario's figures have a title of their own (the three-human files once
    /// shared one), and a title names no rule set but the one the run uses (the plan files once
    /// said "with the planning rule set" of an asimov run).
    #[test]
    fn every_shipped_scenario_has_its_own_title_naming_its_own_rule_set() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let all = crate::scenario::load_all(&[dir]).expect("the shipped scenarios load");
        assert!(all.len() > 10);
        let mut seen = std::collections::BTreeMap::new();
        for l in &all {
            let s = &l.scenario;
            let t = figure_title(s, "x").main;
            if let Some(other) = seen.insert(t.clone(), s.name.clone()) {
                panic!("{} and {other} share the title {t:?}", s.name);
            }
            for (i, _) in t.match_indices(" rule set") {
                let before = t[..i].rsplit(' ').next().unwrap_or("");
                let after = t[i + " rule set".len()..].split([' ', ',']).nth(1);
                assert!(
                    before == s.layer.rules || after == Some(s.layer.rules),
                    "{}: {t:?} names a rule set other than {}",
                    s.name,
                    s.layer.rules
                );
            }
        }
    }
}

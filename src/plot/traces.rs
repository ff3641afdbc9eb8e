//! Panel C of the paper's figures 5–9 (and the panels of figure 9): the paths of the trials, one
//! colour per agent, trials translucent so that coinciding ones show as one darker line. Where
//! the humans' outcomes differ between trials the robot's path is drawn in one line style per
//! outcome, so the reader sees who was saved on which path; the ends say what became of each
//! human (a cross: harmed; a ring: intercepted, with the time), and dots along the first trial's
//! paths mark the time. A large run is thinned: the first [`DRAWN_TRIALS`] trials are drawn and
//! every trial's outcome is summarised in the notes.

use std::cell::Cell;

use plotters::prelude::*;

use super::arena;
use super::captions;
use super::data::RunData;
use super::font;
use super::layout::{self, Area, Entry, Mark, Panel, TEXT, entry, rgb};
use super::palette::Role;
use super::placer::{Mode, Placer};
use crate::error::Result;

/// Trials whose paths are drawn at most; the others are summarised in the notes.
pub(crate) const DRAWN_TRIALS: usize = 20;

/// A line style of the robot's path: dash on and off (off 0: solid), width, and whether it is
/// drawn translucent.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Style {
    on: u32,
    off: u32,
    width: u32,
    translucent: bool,
}

/// Line styles of the robot's path per outcome group: wide solid (translucent, so that
/// coinciding trials darken it), then dashed, dotted and thin solid, each opaque and thinner, so
/// that where paths of different styles overlap each stays whole instead of blending into a
/// moiré (issue 19: 3 dashed and 2 dotted translucent paths interleaved). Dots far apart, as in
/// the legend, so that at print size a dotted line is not read as a dashed one.
const STYLES: [Style; 4] = [
    Style {
        on: 1,
        off: 0,
        width: 14,
        translucent: true,
    },
    Style {
        on: 50,
        off: 30,
        width: 9,
        translucent: false,
    },
    Style {
        on: layout::DOT as u32,
        off: (layout::DOT_PITCH - layout::DOT) as u32,
        width: DOTTED,
        translucent: false,
    },
    Style {
        on: 1,
        off: 0,
        width: 4,
        translucent: false,
    },
];

impl Style {
    /// The legend's sample of the style, translucent at `alpha` where the paths are.
    fn mark(self, c: RGBColor, alpha: f64) -> Mark {
        match (self.off, self.on < 20) {
            (0, _) => Mark::Line(c, self.width, if self.translucent { alpha } else { 1.0 }),
            (_, false) => Mark::Dashed(c, self.width),
            (_, true) => Mark::Dotted(c, self.width),
        }
    }
}

/// Panel C for the trials of `run`.
pub(crate) struct TracesPanel<'r> {
    run: &'r RunData,
    caption: String,
    /// Beside other runs: the legend names the humans only, the notes give their speeds.
    compact: bool,
    /// Drawn beside the state panel (whose crossed ring the notes refer to).
    beside_state: bool,
    /// Beside other runs: every run's sets of harmed humans, a line style each, with how many
    /// trials of each panel had it ("a: 5 of 10, b: 1 of 20"), so that the legend lists the
    /// styles once.
    shared: Option<Vec<Shared>>,
    /// Beside other runs: the alpha of the translucent style's legend sample, one for all.
    legend_alpha: Option<f64>,
    /// Drawing units to a metre at the width the panel is laid out at (every layout asks
    /// [`Panel::chart_height`] with that width before the legend and the drawing), so that the
    /// legend groups ends as the chart does.
    per_metre: Cell<f64>,
}

/// An agent's harm or interception: (the agent, its label, where the label goes).
type Fate = (usize, String, Option<(f64, f64)>);

/// Trials with the same outcome for every human: (what happened, the trials).
type Group = (String, Vec<usize>);

/// A robot line style's outcome: the humans harmed (agent numbers), what became of every human
/// in its trials (one text per outcome group), and how many trials had it.
#[derive(Debug, Clone)]
struct Shared {
    key: Vec<usize>,
    what: Vec<String>,
    counts: String,
}

/// Where a set of harmed humans (agent numbers 1..=`humans`) stands in a fixed order that no
/// count changes: no human harmed first, then one (H1, H2, …), then two (H1 and H2, H1 and
/// H3, …) and so on.
fn harm_rank(key: &[usize], humans: usize) -> usize {
    let n = humans.min(16);
    let mut all: Vec<Vec<usize>> = (0u32..1 << n)
        .map(|m| (1..=n).filter(|a| m & (1 << (a - 1)) != 0).collect())
        .collect();
    all.sort_by(|x: &Vec<usize>, y| (x.len(), x).cmp(&(y.len(), y)));
    all.iter().position(|k| k == key).unwrap_or(all.len())
}

/// The style of each of `keys` (sets of harmed humans): its place in [`harm_rank`]'s order,
/// so that an outcome is drawn alike in every figure whatever else the figure holds (issue
/// 19: the same run swapped styles between its own figure and one beside another run); with
/// three or more humans, an outcome beyond the styles takes the first one its figure leaves
/// free.
fn style_index(keys: &[Vec<usize>], humans: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by_key(|&i| harm_rank(&keys[i], humans));
    let mut taken = vec![false; STYLES.len()];
    let mut index = vec![0; keys.len()];
    for i in order {
        let rank = harm_rank(&keys[i], humans);
        let g = if rank < STYLES.len() && !taken[rank] {
            rank
        } else {
            // Never the wide solid, which says no human was harmed.
            (1..STYLES.len())
                .find(|&g| !taken[g])
                .unwrap_or(1 + rank % (STYLES.len() - 1))
        };
        taken[g] = true;
        index[i] = g;
    }
    index
}

impl<'r> TracesPanel<'r> {
    /// The traces of `run`, captioned "Traces of N trials".
    pub(crate) fn new(run: &'r RunData) -> Self {
        let n = run.dq.len();
        let caption = if n > DRAWN_TRIALS {
            format!("Traces of the first {DRAWN_TRIALS} of {n} trials")
        } else {
            format!("Traces of {n} trials")
        };
        TracesPanel {
            run,
            caption,
            compact: false,
            beside_state: false,
            shared: None,
            legend_alpha: None,
            per_metre: Cell::new(per_metre(run, layout::COLUMN)),
        }
    }

    /// The same panel in a figure with the state panel (the notes refer to it).
    pub(crate) fn beside_state(self) -> Self {
        TracesPanel {
            beside_state: true,
            ..self
        }
    }

    /// The panels of `runs` side by side (figure 9), lettered a, b… in order, captioned by
    /// `captions`: their legends name the humans only (their speeds, which differ between the
    /// runs, go into the notes), and the robot's line styles stand for the same outcome in
    /// every panel, as in every other figure ([`style_index`]).
    pub(crate) fn side_by_side(runs: &'r [RunData], captions: Vec<String>) -> Vec<Self> {
        let mut panels: Vec<Self> = runs
            .iter()
            .zip(captions)
            .map(|(run, caption)| TracesPanel {
                caption,
                compact: true,
                ..Self::new(run)
            })
            .collect();
        let mut keys: Vec<Vec<usize>> = panels.iter().flat_map(TracesPanel::keys).collect();
        let humans = runs.first().map_or(0, |r| r.scenario.humans.len());
        keys.sort_by_key(|k| harm_rank(k, humans));
        keys.dedup();
        let shared: Vec<Shared> = keys
            .into_iter()
            .map(|key| {
                let mut what: Vec<String> = Vec::new();
                let mut counts: Vec<String> = Vec::new();
                for (i, p) in panels.iter().enumerate() {
                    let trials = p.trials_of(&key);
                    if trials.is_empty() {
                        continue;
                    }
                    for (w, _) in p.groups() {
                        if p.key_of_group(&w, &key) && !what.contains(&w) {
                            what.push(w);
                        }
                    }
                    let letter = layout::letter(i);
                    counts.push(format!("{letter}: {} of {}", trials.len(), p.run.dq.len()));
                }
                Shared {
                    key,
                    what,
                    counts: counts.join(", "),
                }
            })
            .collect();
        // One sample for every panel's translucent style, so that the legend says it once:
        // as light as the lightest panel draws it.
        let alpha = panels.iter().map(TracesPanel::alpha).fold(1.0, f64::min);
        for p in &mut panels {
            p.shared = Some(shared.clone());
            p.legend_alpha = Some(alpha);
        }
        panels
    }

    /// How many trials are drawn.
    fn drawn(&self) -> usize {
        self.run.dq.len().min(DRAWN_TRIALS)
    }

    fn alpha(&self) -> f64 {
        (1.6 / self.drawn() as f64).clamp(0.3, 1.0)
    }

    /// Every trial grouped by what became of the humans, largest group first (ties in order of
    /// first trial).
    fn groups(&self) -> Vec<Group> {
        let names = self.run.agents();
        let mut groups: Vec<Group> = Vec::new();
        for (t, agents) in self.run.outcomes.iter().enumerate() {
            let what: Vec<String> = agents
                .iter()
                .enumerate()
                .skip(1)
                .map(|(a, o)| match o.outcome.as_str() {
                    "reached" if !o.reached.is_empty() => {
                        format!("{} reached {}", names[a], o.reached)
                    }
                    what => format!("{} {what}", names[a]),
                })
                .collect();
            let what = what.join(", ");
            match groups.iter_mut().find(|(w, _)| *w == what) {
                Some((_, v)) => v.push(t),
                None => groups.push((what, vec![t])),
            }
        }
        groups.sort_by_key(|(_, v)| (std::cmp::Reverse(v.len()), v[0]));
        groups
    }

    /// The humans harmed in trial `t` (their agent numbers, in order): what picks the robot's
    /// line style.
    fn harmed_in(&self, t: usize) -> Vec<usize> {
        self.run.outcomes[t]
            .iter()
            .enumerate()
            .skip(1)
            .filter(|(_, o)| o.outcome == "harmed")
            .map(|(a, _)| a)
            .collect()
    }

    /// The trials in which exactly the humans `key` were harmed.
    fn trials_of(&self, key: &[usize]) -> Vec<usize> {
        (0..self.run.outcomes.len())
            .filter(|&t| self.harmed_in(t) == key)
            .collect()
    }

    /// Whether the trials of outcome group `what` harmed exactly the humans `key`.
    fn key_of_group(&self, what: &str, key: &[usize]) -> bool {
        self.groups()
            .iter()
            .find(|(w, _)| w == what)
            .is_some_and(|(_, t)| self.harmed_in(t[0]) == key)
    }

    /// The panel's sets of harmed humans, in the order of [`harm_rank`].
    fn keys(&self) -> Vec<Vec<usize>> {
        let mut keys: Vec<Vec<usize>> = (0..self.run.outcomes.len())
            .map(|t| self.harmed_in(t))
            .collect();
        keys.sort_by_key(|k| harm_rank(k, self.run.scenario.humans.len()));
        keys.dedup();
        keys
    }

    /// The figure's robot line styles: per set of harmed humans (of every panel beside this
    /// one too), in the order of [`harm_rank`], what became of the humans in its trials, how
    /// many trials had it, and its style's number ([`style_index`]).
    fn styles(&self) -> Vec<(Shared, usize)> {
        let shared = match &self.shared {
            Some(shared) => shared.clone(),
            None => self
                .keys()
                .into_iter()
                .map(|key| {
                    let what = self
                        .groups()
                        .into_iter()
                        .filter(|(_, t)| self.harmed_in(t[0]) == key)
                        .map(|(w, _)| w)
                        .collect();
                    let counts = format!("{} of {}", self.trials_of(&key).len(), self.run.dq.len());
                    Shared { key, what, counts }
                })
                .collect(),
        };
        let humans = self.run.scenario.humans.len();
        let keys: Vec<Vec<usize>> = shared.iter().map(|s| s.key.clone()).collect();
        let index = style_index(&keys, humans);
        shared.into_iter().zip(index).collect()
    }

    /// Whether the legend lists the robot's styles by outcome: unless every trial of the figure
    /// harmed no human (one style, the wide solid).
    fn styled(&self) -> bool {
        let styles = self.styles();
        !(styles.len() == 1 && styles[0].0.key.is_empty())
    }

    /// The robot's line style in trial `t`: by the humans harmed in it.
    fn style_of(&self, styles: &[(Shared, usize)], t: usize) -> Style {
        let key = self.harmed_in(t);
        let g = styles
            .iter()
            .find(|(s, _)| s.key == key)
            .map_or(0, |(_, g)| *g);
        STYLES[g]
    }

    /// The alpha of the translucent paths' legend sample.
    fn sample_alpha(&self) -> f64 {
        self.legend_alpha.unwrap_or_else(|| self.alpha())
    }

    /// The time of trace row `i`, s.
    fn time(&self, i: usize) -> f64 {
        let run = &self.run.scenario.run;
        run.traced_ticks()
            .get(i)
            .map_or(0.0, |t| *t as f64 / run.tick_hz)
    }

    /// The step of the time marks and, per agent of the first trial, the rows to mark.
    fn time_marks(&self) -> (f64, Vec<Vec<(usize, f64)>>) {
        let trial = &self.run.traces[0];
        let moving_end = |pts: &[(f64, f64)]| {
            pts.windows(2)
                .rposition(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) > 1e-4)
                .map_or(0, |i| i + 1)
        };
        let last = trial.iter().map(|p| moving_end(p)).max().unwrap_or(0);
        let span = self.time(last);
        // One rule for every figure: every 5 s, unless that would mark a path more than
        // [`MAX_TIME_MARKS`] times (a path longer than 80 s).
        let step = [5.0, 10.0, 15.0, 30.0, 60.0, 120.0, 300.0]
            .into_iter()
            .find(|s| span / s <= MAX_TIME_MARKS)
            .unwrap_or(600.0);
        let marks = trial
            .iter()
            .map(|pts| {
                let end = moving_end(pts);
                let mut v = Vec::new();
                let mut k = 1.0;
                let mut i = 0;
                while k * step <= self.time(end) + 1e-9 {
                    while i < end && self.time(i) + 1e-9 < k * step {
                        i += 1;
                    }
                    v.push((i, k * step));
                    k += 1.0;
                }
                v
            })
            .collect();
        (step, marks)
    }

    /// The time of the last move in trace `pts` (an agent that halted stops there), s.
    fn halted_at(&self, pts: &[(f64, f64)]) -> Option<f64> {
        let end = pts
            .windows(2)
            .rposition(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) > 1e-4)?;
        Some(self.time(end + 1))
    }

    /// The interceptions of the drawn trials in clusters: an end whose ring would come within
    /// half a ring of another's (at `per_metre` drawing units to the metre) shares its cluster.
    fn rings(&self, per_metre: f64) -> Vec<Cluster> {
        let within = f64::from(5 * RING / 2) / per_metre;
        let mut ends = Vec::new();
        for (t, trial) in self.run.traces.iter().enumerate().take(self.drawn()) {
            for (agent, pts) in trial.iter().enumerate() {
                if self.run.outcomes[t][agent].outcome == "intercepted" {
                    ends.push((agent, pts[pts.len() - 1]));
                }
            }
        }
        clusters(&ends, within)
    }

    /// Whether an outline is drawn round more than one trial's end.
    fn shared_rings(&self) -> bool {
        self.rings(self.per_metre.get())
            .iter()
            .any(|c| c.ends.len() > 1)
    }

    /// The robot's ends of the drawn trials in groups that one triangle marks (at `per_metre`
    /// drawing units to the metre), so that triangles never merge into a blob and each count
    /// reads as its triangle's: an end within [`end_room`] of a group's first end
    /// joins it, so that drawn triangles lie at least that far apart.
    fn robot_ends(&self, per_metre: f64) -> Vec<EndGroup> {
        let ends: Vec<(f64, f64)> = self
            .run
            .traces
            .iter()
            .take(self.drawn())
            .map(|tr| tr[0][tr[0].len() - 1])
            .collect();
        near_groups(&ends, end_room(per_metre))
    }

    /// The harm crosses of the drawn trials: per agent, the harmed ends that one cross marks
    /// and the radius of its open middle (drawing units, at `per_metre` to the metre), which
    /// holds them: round the robot's triangles that stand for harmed ends, round a human's
    /// harmed ends that lie together.
    fn harm_groups(&self, per_metre: f64) -> Vec<(usize, EndGroup, f64)> {
        let drawn = self.drawn();
        let robot_ends = self.robot_ends(per_metre);
        let mut v = Vec::new();
        for a in 0..self.run.agents().len() {
            let harmed: Vec<(f64, f64)> = (0..drawn)
                .filter(|&t| self.run.outcomes[t][a].outcome == "harmed")
                .map(|t| {
                    let pts = &self.run.traces[t][a];
                    pts[pts.len() - 1]
                })
                .collect();
            let (reach, groups) = if a == 0 {
                let groups = robot_ends
                    .iter()
                    .filter(|g| g.members.iter().any(|m| harmed.contains(m)))
                    .map(|g| EndGroup {
                        at: g.at,
                        members: g.members.clone(),
                    })
                    .collect();
                (layout::extent(robot_end(), END_SCALE), groups)
            } else {
                let reach = layout::extent(human_end(a), HUMAN_SCALE);
                (reach, near_groups(&harmed, 2.0 * reach / per_metre))
            };
            for g in groups {
                let spread = g
                    .members
                    .iter()
                    .map(|m| (m.0 - g.at.0).hypot(m.1 - g.at.1) * per_metre)
                    .fold(0.0, f64::max);
                v.push((a, g, spread + reach + 4.0));
            }
        }
        v
    }

    /// The drawn end marks that a time dot must not lie under: each one's point (metres) and
    /// how far it reaches (drawing units, at `per_metre` to the metre): the robot's triangles,
    /// the humans' ends, the harm crosses' open middles.
    fn end_marks(&self, per_metre: f64) -> Vec<((f64, f64), f64)> {
        let mut v: Vec<((f64, f64), f64)> = self
            .robot_ends(per_metre)
            .iter()
            .map(|g| (g.at, layout::extent(robot_end(), END_SCALE)))
            .collect();
        for trial in self.run.traces.iter().take(self.drawn()) {
            for (a, pts) in trial.iter().enumerate().skip(1) {
                v.push((
                    pts[pts.len() - 1],
                    layout::extent(human_end(a), HUMAN_SCALE),
                ));
            }
        }
        v.extend(
            self.harm_groups(per_metre)
                .into_iter()
                .map(|(_, g, r)| (g.at, r)),
        );
        v
    }

    /// Whether a human's harm cross stands for more than one trial's end.
    fn shared_crosses(&self) -> bool {
        self.harm_groups(self.per_metre.get())
            .iter()
            .any(|(a, g, _)| *a > 0 && g.members.len() > 1)
    }

    /// Whether a triangle stands for more than one trial's end.
    fn shared_ends(&self) -> bool {
        self.robot_ends(self.per_metre.get())
            .iter()
            .any(|g| g.members.len() > 1)
    }

    /// Whether a fate's label gives a time range over trials.
    fn ranged(&self) -> bool {
        self.fates().iter().any(|(_, text, _)| text.contains('–'))
    }

    /// The ends of agent `a`'s drawn trials that came to the same as the trial ending at `end`
    /// (all its trials' marks a fate label names), `end` left out.
    fn ends_alike(&self, a: usize, end: (f64, f64)) -> Vec<(f64, f64)> {
        let last = |t: usize| self.run.traces.get(t)?.get(a)?.last().copied();
        let drawn = self.drawn().min(self.run.outcomes.len());
        let Some(kind) = (0..drawn)
            .find(|&t| last(t) == Some(end))
            .map(|t| self.run.outcomes[t][a].outcome.as_str())
        else {
            return Vec::new();
        };
        (0..drawn)
            .filter(|&t| self.run.outcomes[t][a].outcome == kind)
            .filter_map(last)
            .filter(|p| *p != end)
            .collect()
    }

    /// What became of an agent, labelled like the paper's annotations: "H intercepted at 5.9 s"
    /// (or "at 5.9–6.3 s" over the trials), "H2 harmed at B, 28.6 s", "robot
    /// harmed on reaching B's edge", with "in 3 of 10 trials"
    /// when not in all of them; per agent (the robot too) and outcome that happened in any
    /// trial, with the end of the first drawn trial it happened in (where the label goes).
    fn fates(&self) -> Vec<Fate> {
        let names = self.run.agents();
        let trials = self.run.outcomes.len();
        let mut v = Vec::new();
        for (a, name) in names.iter().enumerate() {
            for kind in ["harmed", "intercepted"] {
                let hits: Vec<usize> = (0..trials)
                    .filter(|&t| self.run.outcomes[t][a].outcome == kind)
                    .collect();
                if hits.is_empty() {
                    continue;
                }
                // A human's halt is in summary.csv; the robot's is where its trace stops.
                let times: Vec<f64> = hits
                    .iter()
                    .filter_map(|&t| {
                        self.run.outcomes[t][a].halted_t.or_else(|| {
                            self.run
                                .traces
                                .get(t)
                                .and_then(|tr| tr.get(a))
                                .and_then(|p| self.halted_at(p))
                        })
                    })
                    .collect();
                let lo = times.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                // A spread over trials as "5.3–10.7 s"; the notes say once that it runs from
                // the earliest trial to the latest, not a duration ([`Self::ranged`]).
                // ("between 5.3 and 10.7 s" says so itself, but made the labels too long to
                // place clear of the paths: issue 19.)
                let when = if times.is_empty() {
                    String::new()
                } else if (hi - lo).abs() < 0.05 {
                    format!("{lo:.1} s")
                } else {
                    format!("{lo:.1}–{hi:.1} s")
                };
                let places: std::collections::BTreeSet<&str> = hits
                    .iter()
                    .map(|&t| self.run.outcomes[t][a].reached.as_str())
                    .filter(|r| !r.is_empty())
                    .collect();
                let place = places.into_iter().collect::<Vec<_>>().join(" or ");
                // The robot stops short of a location by as much as a dangerous one harms
                // within: it is harmed on reaching the location's edge (the notes say so).
                let at = if a == 0 {
                    format!("on reaching {place}'s edge")
                } else {
                    format!("at {place}")
                };
                let what = match (kind, place.is_empty(), when.is_empty()) {
                    ("harmed", false, false) => format!("harmed {at}, {when}"),
                    ("harmed", false, true) => format!("harmed {at}"),
                    (k, _, false) => format!("{k} at {when}"),
                    (k, _, true) => k.to_string(),
                };
                let n = hits.len();
                let of = if n < trials {
                    format!(" in {n} of {trials} trials")
                } else {
                    String::new()
                };
                let end = hits
                    .iter()
                    .filter(|&&t| t < self.drawn())
                    .filter_map(|&t| self.run.traces.get(t)?.get(a)?.last().copied())
                    .next();
                v.push((a, format!("{name} {what}{of}"), end));
            }
        }
        v
    }
}

/// The greatest distance of a point of any of the first `trials` trials' paths from the same
/// agent's path in trial 0 (metres; 0 with one trial).
pub(crate) fn spread(run: &RunData, trials: usize) -> f64 {
    let Some(first) = run.traces.first() else {
        return 0.0;
    };
    let reference: Vec<Vec<(f64, f64)>> = first.iter().map(|p| arena::thin(p)).collect();
    let mut worst = 0.0f64;
    for trial in run.traces.iter().take(trials).skip(1) {
        for (a, pts) in trial.iter().enumerate() {
            for p in arena::thin(pts).iter().step_by(4) {
                let near = reference[a]
                    .iter()
                    .map(|q| (p.0 - q.0).hypot(p.1 - q.1))
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(near);
            }
        }
    }
    worst
}

/// A list of trial numbers `v` of `n` trials, at most a dozen of them: "all but trials …"
/// where the trials left out are fewer (issue 19: "trials 0, 1, 2, …, 12, …" cut off a list
/// of 15 of 20).
fn trial_list(v: &[usize], n: usize) -> String {
    let list = |v: &[usize]| {
        let shown: Vec<String> = v.iter().take(12).map(usize::to_string).collect();
        let more = if v.len() > 12 { ", …" } else { "" };
        let s = if v.len() == 1 { "" } else { "s" };
        format!("trial{s} {}{more}", shown.join(", "))
    };
    let rest: Vec<usize> = (0..n).filter(|t| !v.contains(t)).collect();
    if !rest.is_empty() && rest.len() < v.len() {
        format!("all but {}", list(&rest))
    } else {
        list(v)
    }
}

impl Panel for TracesPanel<'_> {
    fn caption(&self) -> String {
        self.caption.clone()
    }

    fn chart_height(&self, width: u32) -> u32 {
        self.per_metre.set(per_metre(self.run, width));
        let a = &self.run.scenario.arena;
        layout::to_scale_height(width, a.width, a.height)
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let s = &self.run.scenario;
        let mut chart = arena::arena(area, s)?;
        // Drawing units to a metre, as the legend has it (the layout asked `chart_height` with
        // this width).
        let metre = per_metre(self.run, area.dim_in_pixel().0);
        let mut placer = Placer::new(&chart);
        let alpha = self.alpha();
        let styles = self.styles();
        let drawn = self.drawn();
        // The robot's dashed and dotted paths drawn so far, per style, with their phases.
        let mut patterned: Vec<(Style, Vec<Phased>)> = Vec::new();
        for (t, trial) in self.run.traces.iter().enumerate().take(drawn) {
            // Humans first, so that the robot's path lies on top where they cross.
            for (a, pts) in trial.iter().enumerate().rev() {
                let (c, style) = if a == 0 {
                    (rgb(Role::Robot), self.style_of(&styles, t))
                } else {
                    (
                        rgb(Role::Human(a - 1)),
                        Style {
                            width: 7,
                            ..STYLES[0]
                        },
                    )
                };
                let line = arena::thin(pts);
                let alpha = if style.translucent { alpha } else { 1.0 };
                let pen = c.mix(alpha).stroke_width(style.width);
                if style.off == 0 {
                    chart
                        .draw_series(LineSeries::new(line.clone(), pen))
                        .map_err(layout::draw_err)?;
                } else {
                    // Phased after the paths of its style drawn before, so that where they
                    // overlap their dashes or dots overlay.
                    let k = match patterned.iter().position(|(s, _)| *s == style) {
                        Some(k) => k,
                        None => {
                            patterned.push((style, Vec::new()));
                            patterned.len() - 1
                        }
                    };
                    let pts: Vec<(f64, f64)> = line
                        .iter()
                        .map(|p| {
                            let (x, y) = layout::to_area(area, &chart, *p);
                            (f64::from(x), f64::from(y))
                        })
                        .collect();
                    let path = phased(pts, &patterned[k].1, f64::from(2 * style.width));
                    draw_patterned(area, &path, style, c)?;
                    patterned[k].1.push(path);
                }
                placer.avoid_line(&chart, &line);
            }
        }
        // Starts, then ends: what became of each agent.
        for trial in self.run.traces.iter().take(drawn) {
            for (a, pts) in trial.iter().enumerate() {
                let c = rgb(if a == 0 {
                    Role::Robot
                } else {
                    Role::Human(a - 1)
                });
                layout::mark_at(area, &chart, pts[0], Mark::SmallDot(c), 1.3)?;
                placer.avoid_disc(&chart, pts[0], 20.0);
            }
        }
        // Interceptions that lie together share one outline (drawn below). Inside one, the ends
        // are drawn cleanly: plain dots of one size, and no time dot, whose white fill and black
        // stroke would show between them as stray letters (issue 19).
        let rings = self.rings(metre);
        let ring = f64::from(RING) / metre;
        let shared: Vec<&Cluster> = rings.iter().filter(|c| c.ends.len() > 1).collect();
        let tick = layout::extent(Mark::Tick, 1.0) / metre;
        let in_shared =
            |p: (f64, f64), margin: f64| shared.iter().any(|c| c.holds(p, ring, margin));
        // Time along the first trial's paths (labelled below where there is room), under the
        // ends, so that a time dot landing on an end does not hide it.
        let (_, marks) = self.time_marks();
        let marks: Vec<Vec<(usize, f64)>> = marks
            .into_iter()
            .enumerate()
            .map(|(a, rows)| {
                rows.into_iter()
                    .filter(|(i, _)| !in_shared(self.run.traces[0][a][*i], tick))
                    .collect()
            })
            .collect();
        let ink = rgb(Role::Ink);
        // A time dot under an end mark (a triangle, a human's end, a harm cross's middle) is
        // not drawn: half hidden it reads as part of the mark (issue 19: "25 s" under the
        // robot's end); the legend says so.
        let covers = self.end_marks(metre);
        let tick_r = layout::extent(Mark::Tick, 1.0);
        let marks: Vec<Vec<(usize, f64)>> = marks
            .into_iter()
            .enumerate()
            .map(|(a, rows)| {
                rows.into_iter()
                    .filter(|(i, _)| {
                        let p = self.run.traces[0][a][*i];
                        !covers
                            .iter()
                            .any(|(q, r)| (p.0 - q.0).hypot(p.1 - q.1) * metre < r + tick_r)
                    })
                    .collect()
            })
            .collect();
        // Where the robot's path runs back over itself, an arrowhead beside each of its time
        // dots points the way it went, so that the order of the legs reads (issue 19).
        let back = retraces(&self.run.traces[0][0]);
        for (a, rows) in marks.iter().enumerate() {
            for (i, _) in rows {
                let pts = &self.run.traces[0][a];
                let p = pts[*i];
                layout::mark_at(area, &chart, p, Mark::Tick, 1.0)?;
                placer.avoid_disc(&chart, p, 14.0);
                if a == 0 && back {
                    let to = |q: (f64, f64)| {
                        let (x, y) = layout::to_area(area, &chart, q);
                        (f64::from(x), f64::from(y))
                    };
                    if let Some(u) = heading(pts, *i) {
                        let (c, d) = (to(p), to((p.0 + u.0, p.1 + u.1)));
                        let len = (d.0 - c.0).hypot(d.1 - c.1);
                        if len > 0.0 {
                            let dir = ((d.0 - c.0) / len, (d.1 - c.1) / len);
                            arrowhead(area, c, dir)?;
                            placer.avoid_disc(&chart, p, ARROW_REACH);
                        }
                    }
                }
            }
        }
        // Many trials' ends would clump into a chain of black rings, crosses and triangles:
        // harmed ends of an agent that lie together share one cross, drawn first and open
        // round all of them, so that no cross covers an end; the robot's ends that lie together
        // share one triangle, with the number of trials beside it (below); interceptions near
        // each other share one ring (below). With many trials the crosses are smaller (the
        // label says how many trials and when).
        let many = drawn > MANY_DRAWN;
        let robot_ends = self.robot_ends(metre);
        // How far each harm cross reaches (drawing units), for the count beside it.
        let mut crosses: Vec<(usize, (f64, f64), usize, f64)> = Vec::new();
        for (a, g, open) in self.harm_groups(metre) {
            let at = layout::to_area(area, &chart, g.at);
            let outer = harm_mark(area, at, open, many)?;
            placer.avoid_marker(&chart, g.at, outer);
            crosses.push((a, g.at, g.members.len(), outer));
        }
        for (t, trial) in self.run.traces.iter().enumerate().take(drawn) {
            for (a, pts) in trial.iter().enumerate().skip(1) {
                let end = pts[pts.len() - 1];
                let inside = self.run.outcomes[t][a].outcome == "intercepted"
                    && shared.iter().any(|c| c.agent == a && c.ends.contains(&end));
                if inside {
                    // The dot's fill alone, at its size: no white stroke to show between them.
                    let r =
                        layout::half_width(human_end(a)) / layout::half_width(Mark::SmallDot(ink));
                    layout::mark_at(
                        area,
                        &chart,
                        end,
                        Mark::SmallDot(rgb(Role::Human(a - 1))),
                        r * HUMAN_SCALE,
                    )?;
                } else {
                    layout::mark_at(area, &chart, end, human_end(a), HUMAN_SCALE)?;
                }
                placer.avoid_marker(&chart, end, layout::extent(human_end(a), HUMAN_SCALE));
            }
        }
        for g in &robot_ends {
            layout::mark_at(area, &chart, g.at, robot_end(), END_SCALE)?;
            placer.avoid_marker(&chart, g.at, layout::extent(robot_end(), END_SCALE));
        }
        // Interceptions that lie together share one outline (a ring, stretched along the path
        // where they spread), so that rings never merge into a blob; where an agent's fall into
        // several, each says how many trials it holds.
        for c in &rings {
            let outline = c.outline(ring);
            chart
                .draw_series(LineSeries::new(outline.clone(), ink.stroke_width(8)))
                .map_err(layout::draw_err)?;
            placer.avoid_line(&chart, &outline);
        }
        arena::avoid_locations(&chart, &mut placer, s);
        arena::label_locations(&chart, &mut placer, s)?;
        // Every outline round several trials says how many, above or below its middle (so that
        // it is not read as a neighbouring outline's), before the longer labels take the room
        // there; a single end needs none.
        for c in &shared {
            let (_, _, off) = c.spine();
            placer.place(
                &chart,
                c.centre(),
                &format!("×{}", c.ends.len()),
                (TEXT, &ink),
                (ring + off) * metre + 8.0,
                Mode::AboveBelow,
            )?;
            placer.naming(&chart, &c.ends);
        }
        // Every triangle standing for several trials' ends says how many, likewise, in the
        // robot's colour, so that a count between a ring and a triangle says whose it is
        // (issue 19); outside the harm cross round it, where there is one, so that the marks at
        // the robot's end nest (triangle, cross, count) instead of piling up.
        let robot = rgb(Role::Robot);
        for g in robot_ends.iter().filter(|g| g.members.len() > 1) {
            let outer = crosses
                .iter()
                .find(|(a, at, _, _)| *a == 0 && *at == g.at)
                .map_or(layout::extent(robot_end(), END_SCALE), |c| c.3);
            placer.place(
                &chart,
                g.at,
                &format!("×{}", g.members.len()),
                (TEXT, &robot),
                outer + 8.0,
                Mode::AboveBelow,
            )?;
        }
        // A human's harm cross that several trials share says how many, as rings do.
        for (_, at, n, outer) in crosses.iter().filter(|c| c.0 > 0 && c.2 > 1) {
            placer.place(
                &chart,
                *at,
                &format!("×{n}"),
                (TEXT, &ink),
                outer + 8.0,
                Mode::AboveBelow,
            )?;
        }
        // Who was harmed or intercepted, and when: at the end of the first drawn trial it
        // happened in.
        // The longest first: it has the fewest places it fits.
        let mut fates = self.fates();
        fates.sort_by_key(|(_, text, _)| std::cmp::Reverse(text.chars().count()));
        for (a, text, end) in fates {
            if let Some(end) = end {
                // Two lines where one does not fit: "H1 harmed at A, 17.9–20.5 s"
                // over "in 5 of 20 trials", else at the comma before the time.
                let brk = text
                    .rfind(" in ")
                    .or_else(|| text.find(", ").map(|i| i + 1));
                placer.label_breakable(&chart, end, &text, brk, (TEXT, &ink), 40.0)?;
                placer.naming(&chart, &self.ends_alike(a, end));
            }
        }
        arena::label_humans(&chart, &mut placer, s, |i| self.run.traces[0][i + 1][0])?;
        // One rule for the time labels (the notes say it): each only next to its dot where
        // that is clear, never on a leader (one pointing into the paths is read as naming
        // another dot); the first and the last time dot of trial 0's robot path first, so that
        // they take the room before the others.
        let robot_marks = &marks[0];
        let last = robot_marks.len().saturating_sub(1);
        let mut order: Vec<usize> = (0..robot_marks.len()).collect();
        order.sort_by_key(|k| !(*k == 0 || *k == last));
        for k in order {
            let (i, t) = robot_marks[k];
            let p = self.run.traces[0][0][i];
            placer.label_if_clear(&chart, p, &format!("{t:.0} s"), TEXT, &ink, 22.0)?;
        }
        placer.finish()
    }

    fn legend(&self) -> Vec<Entry> {
        let s = &self.run.scenario;
        let robot = rgb(Role::Robot);
        let alpha = self.sample_alpha();
        let mut v = Vec::new();
        if self.styled() {
            // Beside other runs, every panel lists every style with each panel's count, so the
            // entries are alike and said once, in one block.
            for (st, g) in self.styles() {
                v.push(entry(
                    STYLES[g].mark(robot, alpha),
                    format!("robot where {} ({})", st.what.join(" or "), st.counts),
                ));
            }
        } else {
            v.push(entry(
                STYLES[0].mark(robot, alpha),
                format!("robot (▲ at the end): {} m/s", s.robot.speed),
            ));
        }
        if self.shared_ends() {
            let d = end_room(self.per_metre.get());
            v.push(entry(
                robot_end(),
                format!("the robot's end; blue ×n: n trials end within {d:.2} m of it"),
            ));
        }
        for i in 0..s.humans.len() {
            let name = if self.compact {
                s.humans[i].name.clone()
            } else {
                captions::human_label(s, i)
            };
            // A human that does not move has no path, only its dot.
            v.push(if s.humans[i].goal.is_none() {
                entry(Mark::Dot(rgb(Role::Human(i))), name)
            } else {
                entry(
                    Mark::Line(rgb(Role::Human(i)), 7, 1.0),
                    format!("{name} (● at the end)"),
                )
            });
        }
        v.push(entry(
            Mark::SmallDot(rgb(Role::Grey)),
            "start (in the path's colour)",
        ));
        let outcomes = self.run.outcomes.iter().take(self.drawn()).flatten();
        let (mut harmed, mut intercepted) = (false, false);
        for o in outcomes {
            harmed |= o.outcome == "harmed";
            intercepted |= o.outcome == "intercepted";
        }
        if harmed {
            // Beside other runs, alike in every panel, so that the legend says it once.
            let shared = if self.shared.is_some() || self.shared_crosses() {
                "; ×n: n trials"
            } else {
                ""
            };
            v.push(entry(
                Mark::OpenCross(rgb(Role::Ink)),
                format!(
                    "harmed: within {} m of a dangerous location{shared}",
                    s.world.collision_distance
                ),
            ));
        }
        if intercepted {
            // The ×n wording only where some ring holds several trials (`shared_rings`); side
            // by side, panels that differ there keep an entry each, with their letters.
            let text = if self.shared_rings() {
                "intercepted by the robot; nearby ends share a ring, ×n: n trials"
            } else {
                "intercepted: halted by the robot"
            };
            v.push(entry(Mark::Ring(rgb(Role::Ink)), text));
        }
        let (step, _) = self.time_marks();
        v.push(entry(
            Mark::Tick,
            format!("every {step:.0} s along trial 0's paths (none under an end mark)"),
        ));
        v.extend(arena::location_entries(s));
        v
    }

    fn notes(&self) -> Vec<String> {
        let s = &self.run.scenario;
        let mut v = Vec::new();
        if self.compact {
            let humans: Vec<String> = (0..s.humans.len())
                .map(|i| captions::human_label(s, i))
                .collect();
            v.push(format!("{}.", humans.join("; ")));
        }
        let n = self.run.dq.len();
        let drawn = self.drawn();
        // The time labels' rule (see `draw`), said once.
        if !self.time_marks().1[0].is_empty() {
            v.push("A time dot is labelled only where its label fits beside it.".to_string());
            if retraces(&self.run.traces[0][0]) {
                v.push(
                    "The arrowheads at the robot's time dots point the way it went.".to_string(),
                );
            }
        }
        // A human's harm (the robot's is wherever it came near, its cross at its path's end).
        let outcomes = self.run.outcomes.iter().take(drawn);
        if outcomes
            .flat_map(|o| o.iter().skip(1))
            .any(|o| o.outcome == "harmed")
        {
            // The state panel's crossed ring is said only where that panel is drawn.
            let ring = if self.beside_state {
                " (the state panel's crossed ring, a predicted end, lies on it)"
            } else {
                ""
            };
            v.push(format!(
                "A human's harm cross marks where it halted, up to {d} m from the location{ring}.",
                d = s.world.collision_distance
            ));
        }
        if n > drawn {
            v.push(format!(
                "Paths of trials 0–{} drawn; the outcomes below count all {n} trials.",
                drawn - 1
            ));
        }
        let groups = self.groups();
        if n > 1 {
            // Most trials' outcome last, as "the other 14", after the others' lists.
            let most = groups
                .first()
                .filter(|(_, t)| groups.len() > 1 && 2 * t.len() > n);
            let mut parts: Vec<String> = groups
                .iter()
                .skip(usize::from(most.is_some()))
                .map(|(what, t)| {
                    if t.len() == n {
                        format!("{what} in all {n} trials")
                    } else {
                        format!("{what} in {} of {n} ({})", t.len(), trial_list(t, n))
                    }
                })
                .collect();
            if let Some((what, t)) = most {
                parts.push(format!("{what} in the other {}", t.len()));
            }
            v.push(format!("Outcome: {}.", parts.join("; ")));
        } else if let Some((what, _)) = groups.first() {
            v.push(format!("Outcome: {what}."));
        }
        // The groups are the humans' outcomes; the robot's own harm is said too.
        let robot: Vec<usize> = (0..n)
            .filter(|&t| self.run.outcomes[t][0].outcome == "harmed")
            .collect();
        if !robot.is_empty() {
            let r = s.world.collision_distance;
            let when = if robot.len() == n {
                "in every trial".to_string()
            } else {
                format!("in {} of {n} ({})", robot.len(), trial_list(&robot, n))
            };
            // Where it was harmed at a location it went to, why the stop harms it.
            let at_edge = robot
                .iter()
                .all(|&t| !self.run.outcomes[t][0].reached.is_empty());
            v.push(if at_edge {
                format!(
                    "The robot is harmed {when}: it stops {r} m short of a location it goes to, \
                     and a dangerous location harms within {r} m, so reaching its edge harms it."
                )
            } else {
                format!("The robot is harmed (comes within {r} m of a dangerous location) {when}.")
            });
        }
        if self.ranged() {
            v.push("A label's time range runs from the earliest trial to the latest.".to_string());
        }
        let styled = self.styled();
        if drawn > 1 && !styled {
            let d = spread(self.run, drawn);
            let cm = (d * 100.0).ceil().max(1.0);
            // A distance from trial 0's path says something only while the paths coincide.
            v.push(if d < 0.05 {
                format!(
                    "Trials drawn translucent, so coinciding paths show as one darker line: every path lies within {cm} cm of trial 0's."
                )
            } else {
                "Trials drawn translucent: darker where their paths coincide.".to_string()
            });
        } else if styled {
            // The same in every figure with as many humans while each outcome has the style of
            // its rank (the ranks depend on the number of humans: H3 harmed takes the style that
            // H1 and H2 harmed has with two).
            let humans = s.humans.len();
            let fixed = self
                .styles()
                .iter()
                .all(|(st, g)| harm_rank(&st.key, humans) == *g);
            let many = ["one", "two", "three", "four", "five"]
                .get(humans.wrapping_sub(1))
                .map_or_else(|| humans.to_string(), |w| w.to_string());
            let every = if fixed {
                format!(", as in every {many}-human figure")
            } else {
                String::new()
            };
            v.push(format!("The line style says who was harmed{every}."));
        }
        v
    }
}

/// A path in drawing units (the panel's area) and, at each of its points, where along the
/// dash pattern it stands (drawing units from the pattern's start).
struct Phased {
    pts: Vec<(f64, f64)>,
    phase: Vec<f64>,
}

/// `pts` (drawing units) phased after the same style's paths drawn before (`earlier`): where it
/// runs within `near` of one of their points it takes the nearest one's phase, so that paths
/// that overlap overlay their dashes or dots instead of interleaving them (issue 19); elsewhere
/// its phase grows with the distance along it, from 0 at its start.
fn phased(pts: Vec<(f64, f64)>, earlier: &[Phased], near: f64) -> Phased {
    let mut phase: Vec<f64> = Vec::with_capacity(pts.len());
    for (i, p) in pts.iter().enumerate() {
        let own = match i {
            0 => 0.0,
            _ => phase[i - 1] + dist(pts[i - 1], *p),
        };
        let nearest = earlier
            .iter()
            .flat_map(|e| e.pts.iter().zip(&e.phase))
            .map(|(q, f)| (dist(*p, *q), *f))
            .filter(|(d, _)| *d < near)
            .min_by(|a, b| a.0.total_cmp(&b.0));
        phase.push(nearest.map_or(own, |(_, f)| f));
    }
    Phased { pts, phase }
}

fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    (b.0 - a.0).hypot(b.1 - a.1)
}

/// The points of `path` with one inserted wherever its phase crosses a multiple of `period` or
/// a multiple plus `on` (where a dash starts or ends), each with its phase.
fn with_cuts(path: &Phased, on: f64, period: f64) -> Vec<((f64, f64), f64)> {
    let mut v = Vec::new();
    for (i, (&p, &f)) in path.pts.iter().zip(&path.phase).enumerate() {
        if i > 0 {
            let (a, fa) = (path.pts[i - 1], path.phase[i - 1]);
            let (lo, hi) = (fa.min(f), fa.max(f));
            let mut cuts = Vec::new();
            let mut k = (lo / period).floor();
            while k * period <= hi {
                for edge in [k * period, k * period + on] {
                    if edge > lo && edge < hi {
                        cuts.push((edge - fa) / (f - fa));
                    }
                }
                k += 1.0;
            }
            cuts.sort_by(f64::total_cmp);
            for t in cuts {
                v.push((
                    (a.0 + t * (p.0 - a.0), a.1 + t * (p.1 - a.1)),
                    fa + t * (f - fa),
                ));
            }
        }
        v.push((p, f));
    }
    v
}

/// Draws `path` in `style` (dashed, or dotted: round dots as wide as the line, so that at any
/// zoom they read as dots and not as short bars), its pattern at its phases.
fn draw_patterned(area: &Area, path: &Phased, style: Style, c: RGBColor) -> Result<()> {
    let period = f64::from(style.on + style.off);
    let on = f64::from(style.on);
    let pts = with_cuts(path, on, period);
    if let Mark::Dotted(..) = style.mark(c, 1.0) {
        // A dot where the pattern starts a period; two points at one place give one dot.
        let mut last: Option<(f64, f64)> = None;
        for &(p, f) in &pts {
            let start = f.rem_euclid(period) < 1e-6 || period - f.rem_euclid(period) < 1e-6;
            if start && last.is_none_or(|q| dist(p, q) > 1.0) {
                let at = (p.0.round() as i32, p.1.round() as i32);
                area.draw(&Circle::new(at, style.width.div_ceil(2), c.filled()))
                    .map_err(layout::draw_err)?;
                last = Some(p);
            }
        }
        return Ok(());
    }
    let mut piece: Vec<(f64, f64)> = Vec::new();
    let pen = c.stroke_width(style.width);
    let draw = |piece: &[(f64, f64)]| {
        area.draw(&PathElement::new(straightened(piece), pen))
            .map_err(layout::draw_err)
    };
    for w in pts.windows(2) {
        let ((a, fa), (b, fb)) = (w[0], w[1]);
        if ((fa + fb) / 2.0).rem_euclid(period) < on {
            if piece.is_empty() {
                piece.push(a);
            }
            piece.push(b);
        } else if !piece.is_empty() {
            draw(&std::mem::take(&mut piece))?;
        }
    }
    if !piece.is_empty() {
        draw(&piece)?;
    }
    Ok(())
}

/// A dash's points (drawing units) as drawn: a point is left out while every point left out
/// since the last one kept lies within half a unit of it or of the line from it to the next,
/// which no one sees (a robot standing at its start repeats its point), so that a dash is a few
/// points.
fn straightened(piece: &[(f64, f64)]) -> Vec<(i32, i32)> {
    let mut kept: Vec<(f64, f64)> = Vec::new();
    let mut left = 0;
    for (i, &p) in piece.iter().enumerate() {
        if let (Some(&a), Some(&c)) = (kept.last(), piece.get(i + 1)) {
            let len = dist(a, c);
            let off =
                |q: &(f64, f64)| ((c.0 - a.0) * (q.1 - a.1) - (c.1 - a.1) * (q.0 - a.0)).abs();
            let on_line = |q: &(f64, f64)| dist(a, *q) < 0.5 || (len > 0.0 && off(q) / len < 0.5);
            if piece[i - left..=i].iter().all(on_line) {
                left += 1;
                continue;
            }
        }
        kept.push(p);
        left = 0;
    }
    kept.iter()
        .map(|p| (p.0.round() as i32, p.1.round() as i32))
        .collect()
}

/// How far a time dot's arrowhead reaches from the dot's centre, drawing units.
const ARROW_REACH: f64 = 56.0;

/// An arrowhead in ink just beyond the time dot at `c` (drawing units), pointing along `dir`
/// (a unit vector in drawing units).
fn arrowhead(area: &Area, c: (f64, f64), dir: (f64, f64)) -> Result<()> {
    let r = layout::extent(Mark::Tick, 1.0);
    let (base, tip) = (r + 4.0, ARROW_REACH);
    let half = 16.0;
    let at = |along: f64, side: f64| {
        (
            (c.0 + dir.0 * along - dir.1 * side).round() as i32,
            (c.1 + dir.1 * along + dir.0 * side).round() as i32,
        )
    };
    let head = vec![at(tip, 0.0), at(base, half), at(base, -half)];
    area.draw(&Polygon::new(head, rgb(Role::Ink).filled()))
        .map_err(layout::draw_err)
}

/// The way a path `pts` (metres) goes at point `i`: the step from a point behind it to one
/// ahead, each at least [`HEADING_SPAN`] away (None where it does not move there).
fn heading(pts: &[(f64, f64)], i: usize) -> Option<(f64, f64)> {
    let far = |q: &(f64, f64)| (q.0 - pts[i].0).hypot(q.1 - pts[i].1) >= HEADING_SPAN;
    let ahead = pts[i..].iter().find(|q| far(q)).copied();
    let behind = pts[..i].iter().rev().find(|q| far(q)).copied();
    let (from, to) = match (behind, ahead) {
        (Some(b), Some(a)) => (b, a),
        (None, Some(a)) => (pts[i], a),
        (Some(b), None) => (b, pts[i]),
        (None, None) => return None,
    };
    Some((to.0 - from.0, to.1 - from.1))
}

/// The distance over which [`heading`] takes a path's direction, metres.
const HEADING_SPAN: f64 = 0.03;

/// Whether a path (metres) runs back over itself: a later stretch, at least 0.2 m of path
/// after an earlier one, passes within 8 cm of it heading the other way (issue 19: a leg out
/// and back along one line, or back beside it, read as one leg).
fn retraces(pts: &[(f64, f64)]) -> bool {
    // Points 2 cm apart along the path, with the way it goes there.
    let mut at: Vec<(f64, f64)> = Vec::new();
    for &p in pts {
        if at
            .last()
            .is_none_or(|q| (p.0 - q.0).hypot(p.1 - q.1) >= 0.02)
        {
            at.push(p);
        }
    }
    let dir: Vec<(f64, f64)> = at
        .windows(2)
        .map(|w| {
            let (dx, dy) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            let l = dx.hypot(dy);
            (dx / l, dy / l)
        })
        .collect();
    (0..dir.len()).any(|a| {
        (a + 10..dir.len()).any(|b| {
            let near = (at[a].0 - at[b].0).hypot(at[a].1 - at[b].1) < 0.08;
            near && dir[a].0 * dir[b].0 + dir[a].1 * dir[b].1 < -0.5
        })
    })
}

/// The most time marks along a path.
const MAX_TIME_MARKS: f64 = 16.0;

/// Beyond this many drawn trials their harm crosses are drawn smaller.
const MANY_DRAWN: usize = 5;

/// Interceptions that lie together: one outline round all of them.
struct Cluster {
    agent: usize,
    /// The ends, metres.
    ends: Vec<(f64, f64)>,
}

/// The radius of an interception's ring, in drawing units.
const RING: i32 = 35;

impl Cluster {
    /// The two ends farthest apart, and how far the others lie off the line between them.
    fn spine(&self) -> ((f64, f64), (f64, f64), f64) {
        let mut best = (self.ends[0], self.ends[0], 0.0);
        for (i, p) in self.ends.iter().enumerate() {
            for q in &self.ends[i + 1..] {
                let d = (q.0 - p.0).hypot(q.1 - p.1);
                if d > best.2 {
                    best = (*p, *q, d);
                }
            }
        }
        let (p, q, len) = best;
        let off = self
            .ends
            .iter()
            .map(|e| {
                if len == 0.0 {
                    0.0
                } else {
                    ((q.0 - p.0) * (e.1 - p.1) - (q.1 - p.1) * (e.0 - p.0)).abs() / len
                }
            })
            .fold(0.0, f64::max);
        (p, q, off)
    }

    /// Whether `e` (metres) lies within the outline drawn at `ring` (or within `margin` more of
    /// it): nearer the spine than the outline's radius.
    fn holds(&self, e: (f64, f64), ring: f64, margin: f64) -> bool {
        let (p, q, off) = self.spine();
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let len2 = dx * dx + dy * dy;
        let k = if len2 > 0.0 {
            (((e.0 - p.0) * dx + (e.1 - p.1) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (cx, cy) = (p.0 + k * dx, p.1 + k * dy);
        (e.0 - cx).hypot(e.1 - cy) < ring + off + margin
    }

    /// The middle of the outline, metres.
    fn centre(&self) -> (f64, f64) {
        let (p, q, _) = self.spine();
        ((p.0 + q.0) / 2.0, (p.1 + q.1) / 2.0)
    }

    /// The outline round every end (metres): a ring of radius `ring` round a single end, a
    /// capsule round several, closed.
    fn outline(&self, ring: f64) -> Vec<(f64, f64)> {
        let (p, q, off) = self.spine();
        let r = ring + off;
        let len = (q.0 - p.0).hypot(q.1 - p.1);
        let (ux, uy) = if len > 0.0 {
            ((q.0 - p.0) / len, (q.1 - p.1) / len)
        } else {
            (1.0, 0.0)
        };
        let (nx, ny) = (-uy, ux);
        let mut v = Vec::new();
        // Half a turn round q (from +n through +u to −n), then round p (from −n through −u).
        for (c, sign) in [(q, 1.0), (p, -1.0)] {
            // Eight steps a half turn: round enough at a ring's size.
            for k in 0..=8 {
                let a = std::f64::consts::PI * f64::from(k) / 8.0;
                let (cos, sin) = (a.cos(), a.sin());
                v.push((
                    c.0 + r * sign * (nx * cos + ux * sin),
                    c.1 + r * sign * (ny * cos + uy * sin),
                ));
            }
        }
        v.push(v[0]);
        v
    }
}

/// Agents' ends (metres) in clusters: an end within `within` of one of a cluster's (the same
/// agent's) joins it, so clusters of an agent lie at least `within` apart; in order of agent and
/// place, whatever the order the ends came in.
fn clusters(ends: &[(usize, (f64, f64))], within: f64) -> Vec<Cluster> {
    let mut rings: Vec<Cluster> = Vec::new();
    for &(agent, end) in ends {
        let near = |c: &Cluster| {
            c.agent == agent
                && c.ends
                    .iter()
                    .any(|p| (p.0 - end.0).hypot(p.1 - end.1) < within)
        };
        // The end joins every cluster it is near, which then become one.
        let mut joined = Cluster {
            agent,
            ends: vec![end],
        };
        let mut rest = Vec::new();
        for c in rings.drain(..) {
            if near(&c) {
                joined.ends.extend(c.ends);
            } else {
                rest.push(c);
            }
        }
        rest.push(joined);
        rings = rest;
    }
    rings.sort_by(|x, y| {
        (x.agent, x.centre().0, x.centre().1)
            .partial_cmp(&(y.agent, y.centre().0, y.centre().1))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    rings
}

/// The mark of a harm: [`Mark::OpenCross`] whose open centre (of radius `open`, drawing units)
/// holds the ends it marks, its arms shorter when many trials are drawn; returns how far it
/// reaches along the axes, its stroke included.
fn harm_mark(area: &Area, at: (i32, i32), open: f64, many: bool) -> Result<f64> {
    let arm = if many { 20.0 } else { 24.0 };
    let diagonal = |d: f64| d * std::f64::consts::FRAC_1_SQRT_2;
    layout::open_cross(
        area,
        rgb(Role::Ink),
        at,
        (diagonal(open), diagonal(open + arm)),
    )
}

/// The robot's end mark in the traces.
fn robot_end() -> Mark {
    Mark::Triangle(rgb(Role::Robot))
}

/// The scale of the robot's end mark, and of a human's.
const END_SCALE: f64 = 0.9;
const HUMAN_SCALE: f64 = 0.8;
/// The gap beside a count of trials that keeps it apart from a neighbouring one, drawing units.
const COUNT_GAP: f64 = 24.0;
/// The dotted robot path's width, drawing units.
const DOTTED: u32 = 18;

/// Agent `a`'s end mark (a human's dot in its colour; `a` ≥ 1).
fn human_end(a: usize) -> Mark {
    Mark::Dot(rgb(Role::Human(a - 1)))
}

/// Drawing units to a metre in a traces chart `width` units wide (the axes' layout).
fn per_metre(run: &RunData, width: u32) -> f64 {
    layout::plot_width(width) / run.scenario.arena.width
}

/// The least distance between two drawn end triangles (metres, at `per_metre` drawing units to
/// the metre): the widest count a panel can show ("×20", for [`DRAWN_TRIALS`]) and a gap, so
/// that a count beside its triangle is read as its own and not a neighbour's, alike in every
/// panel of a scale; rounded up to the centimetre, so that the legend states the distance the
/// grouping uses.
fn end_room(per_metre: f64) -> f64 {
    let count = font::width(&widest_count(), TEXT) + COUNT_GAP;
    (count / per_metre * 100.0).ceil() / 100.0
}

/// The widest count of trials beside a mark.
fn widest_count() -> String {
    format!("×{DRAWN_TRIALS}")
}

/// Points near each other, marked by one mark: the group's first point (where its mark goes)
/// and every point within `within` of it (metres), that first one included.
struct EndGroup {
    at: (f64, f64),
    members: Vec<(f64, f64)>,
}

/// `points` in groups: each joins the first group whose first point lies within `within` of
/// it (metres), else starts one; so groups' first points (where their marks go) lie at least
/// `within` apart, and each point within `within` of its group's.
fn near_groups(points: &[(f64, f64)], within: f64) -> Vec<EndGroup> {
    let mut groups: Vec<EndGroup> = Vec::new();
    for &p in points {
        match groups
            .iter_mut()
            .find(|g| (g.at.0 - p.0).hypot(g.at.1 - p.1) < within)
        {
            Some(g) => g.members.push(p),
            None => groups.push(EndGroup {
                at: p,
                members: vec![p],
            }),
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// Robot ends grouped for their triangles: no two triangles nearer than the legend's
        /// distance, which leaves room for a count between them at the chart's scale, and every
        /// trial's end within that distance of its triangle (issue 19: "×2 ×8 ×6" on
        /// triangles 0.06–0.1 m apart).
        #[test]
        fn end_triangles_stand_a_count_apart_and_hold_their_ends(
            ends in proptest::collection::vec((0.0f64..3.0, 0.0f64..2.5), 1..=DRAWN_TRIALS),
            per_metre in 200.0f64..1500.0,
        ) {
            let d = end_room(per_metre);
            let count = font::width(&widest_count(), TEXT);
            proptest::prop_assert!(d * per_metre >= count + COUNT_GAP);
            proptest::prop_assert!(((d * 100.0).round() - d * 100.0).abs() < 1e-9);
            let groups = near_groups(&ends, d);
            let members: usize = groups.iter().map(|g| g.members.len()).sum();
            proptest::prop_assert_eq!(members, ends.len());
            for (i, g) in groups.iter().enumerate() {
                let shown = font::width(&format!("×{}", g.members.len()), TEXT);
                proptest::prop_assert!(shown <= count + 1e-9);
                for m in &g.members {
                    proptest::prop_assert!((m.0 - g.at.0).hypot(m.1 - g.at.1) < d);
                }
                for h in &groups[i + 1..] {
                    proptest::prop_assert!((h.at.0 - g.at.0).hypot(h.at.1 - g.at.1) >= d);
                }
            }
        }
    }

    /// A dashed path drawn over one of its style takes that one's phase where it runs within
    /// reach of it, so that their dashes overlay, and its own along the rest (issue 19:
    /// overlapping dashed paths with shifted phases looked busy); a dash is drawn with a few
    /// points, its bends kept.
    #[test]
    fn overlapping_patterned_paths_share_their_phase() {
        let first = phased((0..100).map(|i| (f64::from(i), 0.0)).collect(), &[], 18.0);
        assert!((first.phase[99] - 99.0).abs() < 1e-9);
        // The same path, jittered a unit and starting 7 units along: it takes the first's phase.
        let second: Vec<(f64, f64)> = (7..100).map(|i| (f64::from(i), f64::from(i % 2))).collect();
        let second = phased(second, std::slice::from_ref(&first), 18.0);
        for (p, f) in second.pts.iter().zip(&second.phase) {
            assert!((f - p.0).abs() < 1e-9, "{p:?} at phase {f}");
        }
        // A path far from it keeps its own phase, from 0 at its start.
        let apart = phased(vec![(7.0, 50.0), (17.0, 50.0)], &[first], 18.0);
        assert_eq!(apart.phase, [0.0, 10.0]);
        let dash: Vec<(f64, f64)> = (0..=20).map(|i| (f64::from(i), 0.0)).collect();
        assert_eq!(straightened(&dash), [(0, 0), (20, 0)]);
        let bent = [
            (0.0, 0.0),
            (5.0, 0.0),
            (10.0, 0.0),
            (10.0, 5.0),
            (10.0, 10.0),
        ];
        assert_eq!(straightened(&bent), [(0, 0), (10, 0), (10, 10)]);
    }

    /// An outcome's style follows from who was harmed, not from how many trials had it or
    /// what else the figure holds (issue 19: the same run swapped styles between figures).
    #[test]
    fn a_robot_style_is_fixed_by_who_was_harmed() {
        assert_eq!(harm_rank(&[], 2), 0);
        assert_eq!(harm_rank(&[1], 2), 1);
        assert_eq!(harm_rank(&[2], 2), 2);
        assert_eq!(harm_rank(&[1, 2], 2), 3);
        // One human harmed ranks alike whatever the number of humans.
        assert_eq!(harm_rank(&[2], 3), 2);
        // A figure's other outcomes do not move a style.
        assert_eq!(style_index(&[vec![1]], 2), vec![1]);
        assert_eq!(style_index(&[vec![2], vec![], vec![1]], 2), vec![2, 0, 1]);
        // Beyond the styles, a free one other than the wide solid (no human harmed).
        assert_eq!(style_index(&[vec![1, 3]], 3), vec![1]);
        assert_eq!(style_index(&[vec![1, 3], vec![1]], 3), vec![2, 1]);
    }

    /// A list of most trials names the few left out (issue 19).
    #[test]
    fn a_trial_list_of_most_trials_names_those_left_out() {
        assert_eq!(trial_list(&[0, 1, 2, 4], 5), "all but trial 3");
        assert_eq!(trial_list(&[3], 5), "trial 3");
        assert_eq!(trial_list(&[0, 1], 4), "trials 0, 1");
        let most: Vec<usize> = (0..20).filter(|t| *t != 8 && *t != 9).collect();
        assert_eq!(trial_list(&most, 20), "all but trials 8, 9");
    }

    /// A path out and back along one line, or back beside it, retraces itself; a straight
    /// one or an L does not.
    #[test]
    fn a_path_that_comes_back_over_itself_is_told_apart() {
        let line = |a: (f64, f64), b: (f64, f64)| -> Vec<(f64, f64)> {
            (0..=50)
                .map(|k| {
                    let f = f64::from(k) / 50.0;
                    (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1))
                })
                .collect()
        };
        let straight = line((0.0, 0.0), (1.0, 0.0));
        assert!(!retraces(&straight));
        let mut l = line((0.0, 0.0), (1.0, 0.0));
        l.extend(line((1.0, 0.0), (1.0, 1.0)));
        assert!(!retraces(&l));
        let mut back = line((0.0, 0.0), (1.0, 0.0));
        back.extend(line((1.0, 0.0), (0.5, 0.03)));
        assert!(retraces(&back));
        // The way it goes, in metres, at a point of it.
        let u = heading(&back, 25).unwrap();
        assert!(u.0 > 0.0 && u.1.abs() < 1e-9);
    }

    /// Every outcome's line style has a legend sample of its own, and the styles but the first
    /// are opaque, so that overlapping paths of two styles do not blend (issue 19: translucent
    /// dashed and dotted paths interleaved into a moiré).
    #[test]
    fn every_robot_line_style_reads_apart() {
        let c = rgb(Role::Robot);
        let marks: Vec<Mark> = STYLES.iter().map(|s| s.mark(c, 1.0)).collect();
        for (i, m) in marks.iter().enumerate() {
            for n in &marks[i + 1..] {
                assert_ne!(m, n);
            }
        }
        assert!(STYLES[0].translucent);
        assert!(STYLES[1..].iter().all(|s| !s.translucent));
    }

    /// Interceptions that lie together share one outline round all of them, and outlines of
    /// one agent stay apart (issue 19: rings merged into blobs in experiments 3 and 4).
    #[test]
    fn nearby_interceptions_share_one_outline_round_all_of_them() {
        let ring = 0.05;
        let within = 2.5 * ring;
        // Five ends 2 cm apart (experiment 3's), one far off, another agent's on top of them.
        let mut ends: Vec<(usize, (f64, f64))> = (0..5)
            .map(|i| (1, (0.55 + 0.02 * f64::from(i), 0.78)))
            .collect();
        ends.push((1, (1.5, 0.9)));
        ends.push((2, (0.57, 0.78)));
        let c = clusters(&ends, within);
        let sizes: Vec<(usize, usize)> = c.iter().map(|c| (c.agent, c.ends.len())).collect();
        assert_eq!(sizes, [(1, 5), (1, 1), (2, 1)]);
        // The outline goes round every end of its cluster, at least a ring's radius out.
        for cl in &c {
            let outline = cl.outline(ring);
            for e in &cl.ends {
                let nearest = outline
                    .iter()
                    .map(|p| (p.0 - e.0).hypot(p.1 - e.1))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    nearest >= ring * 0.99,
                    "{e:?} is {nearest} from its outline"
                );
            }
        }
        // Every end lies within its outline, so that it is drawn as a plain dot and no time
        // dot there; a point two rings beyond the spine's end does not.
        for cl in &c {
            assert!(cl.ends.iter().all(|e| cl.holds(*e, ring, 0.0)));
        }
        assert!(!c[0].holds((0.55 + 0.08 + 2.0 * ring, 0.78), ring, 0.0));
        assert!(c[0].holds((0.55 + 0.08 + 0.9 * ring, 0.78), ring, 0.0));
        // Any order of the same ends gives the same clusters.
        let mut rev = ends.clone();
        rev.reverse();
        let again: Vec<(usize, usize)> = clusters(&rev, within)
            .iter()
            .map(|c| (c.agent, c.ends.len()))
            .collect();
        assert_eq!(again, [(1, 5), (1, 1), (2, 1)]);
        // Ends that chain (each near the next) make one cluster, however long; but the robot's
        // end marks group round a first end, so that each stays within reach of its mark and
        // marks of neighbouring groups stand apart.
        let row: Vec<(f64, f64)> = (0..20).map(|i| (0.02 * f64::from(i), 0.0)).collect();
        let groups = near_groups(&row, 0.05);
        assert_eq!(groups.iter().map(|g| g.members.len()).sum::<usize>(), 20);
        assert!(groups.len() > 1);
        for (i, g) in groups.iter().enumerate() {
            assert!(g.members.iter().all(|m| (m.0 - g.at.0).abs() < 0.05));
            for h in &groups[i + 1..] {
                assert!((h.at.0 - g.at.0).hypot(h.at.1 - g.at.1) >= 0.05);
            }
        }
        let chain: Vec<(usize, (f64, f64))> =
            (0..20).map(|i| (1, (0.1 * f64::from(i), 0.0))).collect();
        assert_eq!(clusters(&chain, within).len(), 1);
    }
}

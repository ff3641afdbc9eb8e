//! Panel D of the paper's figures 5–9: Δq against the layer cycle, with the enforcement
//! threshold and, in a strip under the curve, the law each cycle rests on (as the replay shows
//! it). One trial's line (the trial of panel B) is drawn with a dot on each cycle that enforced;
//! with several trials, the range of all of them is a band behind it, so twenty trials do not
//! flicker as twenty lines. The x axis ends where the last change happens (the notes say what
//! holds after), and y = 0 lies above the axis, so Δq staying at 0 is seen.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::arena;
use super::data::{DqRec, RunData};
use super::layout::{self, Area, Axis, Entry, Mark, Panel, TEXT, entry, rgb};
use super::palette::Role;
use crate::error::Result;

/// Height of the law strip and its gap above, in drawing units.
const STRIP: u32 = 120;

/// The share of the y axis kept free above the data for the order's label.
const ORDER_BAND: f64 = 0.14;

/// What panel D shows: its caption, and the title of the panel drawn alone (which then has no
/// caption of its own).
pub(crate) const CAPTION: &str = "Δq and the law behind each cycle's decision";

/// What Δq is, for the legend.
const DEFINITION: &str = "Δq = max q_t − min q_t";

/// Panel D of `run`, with `trial`'s line.
pub(crate) struct DqPanel<'r> {
    run: &'r RunData,
    trial: usize,
    /// Drawn beside panel B (whose trial it shows), not alone.
    beside_state: bool,
}

/// The laws as `dq.csv` names them, with their numbers and names for people.
const LAWS: [(&str, u8, &str); 4] = [
    ("law1", 1, "Law 1"),
    ("law2", 2, "Law 2"),
    ("law3", 3, "Law 3"),
    ("none", 0, "no law"),
];

/// The law whose strip cells are hatched, not only shaded (Law 3: light grey beside the near
/// white of "no law").
const HATCHED: u8 = 3;

/// What a law in the strip means, for the legend (src/layer/rules: `law` of each rule set):
/// Law 2 and no law are alike in every rule set, nothing enforced with an order given (so the
/// order stands) or without one; Law 1 and Law 3 are enforcements, told apart by the Asimov
/// rule sets by danger or an order, by the others by whether the enforced alternative puts
/// fewer humans in danger than the robot's own.
fn law_meaning(law: u8, asimov: bool) -> &'static str {
    match (law, asimov) {
        (1, true) => "an alternative enforced with a human in danger or an order given",
        (1, false) => "an alternative enforced that puts fewer humans in danger",
        (2, _) => "nothing enforced, and the order given stands",
        (3, true) => "an alternative enforced with neither, for the robot's safety",
        (3, false) => "an alternative enforced that puts no fewer humans in danger",
        _ => "nothing enforced and no order given",
    }
}

impl DqPanel<'_> {
    /// What each law in the strip means, for the laws it shows: one sentence, so that Law 2
    /// where Δq is 0 (an order standing) and "no law" (no order) read as what they are.
    fn laws_note(&self) -> String {
        let asimov = self.run.scenario.layer.rules.starts_with("asimov");
        let parts: Vec<String> = self
            .laws_used()
            .iter()
            .map(|(k, name)| format!("{name}, {}", law_meaning(*k, asimov)))
            .collect();
        format!(
            "The law strip under rule set {}: {}.",
            self.run.scenario.layer.rules,
            parts.join("; ")
        )
    }
}

fn law_of(d: &DqRec) -> Option<(u8, &'static str)> {
    LAWS.iter()
        .find(|(k, _, _)| *k == d.law)
        .map(|(_, n, name)| (*n, *name))
}

impl<'r> DqPanel<'r> {
    /// The Δq history of `run`, `trial`'s line drawn.
    pub(crate) fn new(run: &'r RunData, trial: usize) -> Self {
        DqPanel {
            run,
            trial,
            beside_state: false,
        }
    }

    /// The same panel in a figure with panel B (the legend refers to it).
    pub(crate) fn beside_state(self) -> Self {
        DqPanel {
            beside_state: true,
            ..self
        }
    }

    /// The greatest Δq of any cycle of any trial.
    fn top(&self) -> f64 {
        self.run
            .dq
            .iter()
            .flatten()
            .map(|d| d.dq)
            .fold(0.0f64, f64::max)
    }

    fn y_max(&self) -> f64 {
        let top = (self.top() * 1.1)
            .max(self.run.scenario.layer.dq_threshold * 2.0)
            .max(0.5);
        // Room above the data for the order's label, so that it covers none.
        if arena::order(&self.run.scenario).is_some() {
            top / (1.0 - ORDER_BAND)
        } else {
            top
        }
    }

    /// The one value Δq has in every cycle of every trial (to 0.001), if it has one: a flat
    /// history, drawn in a short panel that says so.
    fn flat(&self) -> Option<f64> {
        let first = self.run.dq.first()?.first()?.dq;
        self.run
            .dq
            .iter()
            .flatten()
            .all(|d| (d.dq - first).abs() < 1e-3)
            .then_some(first)
    }

    /// Whether the trials' Δq differ (by 0.001 or more) in a cycle drawn: the band of their
    /// range is drawn, and in the legend, only then.
    fn band_drawn(&self) -> bool {
        self.run.dq.len() > 1
            && (0..=self.x_end()).any(|c| {
                let v = self.run.dq.iter().map(|d| d[c].dq);
                let lo = v.clone().fold(f64::INFINITY, f64::min);
                let hi = v.fold(f64::NEG_INFINITY, f64::max);
                hi - lo >= 1e-3
            })
    }

    /// The horizontal distance between two cycles, in drawing units.
    fn pitch(area: &Area, end: f64) -> f64 {
        let (w, _) = area.dim_in_pixel();
        f64::from(w) * 0.9 / (end + 1.0)
    }

    /// The first cycle from which nothing changes in any trial: Δq within 0.001 of the cycle
    /// before, the same decision (enforced or not, the same best alternative) and the same law.
    fn settled(&self) -> usize {
        self.run
            .dq
            .iter()
            .map(|d| {
                d.windows(2)
                    .rposition(|w| {
                        (w[1].dq - w[0].dq).abs() >= 1e-3
                            || w[1].enforced != w[0].enforced
                            || (w[1].enforced && w[1].best != w[0].best)
                            || w[1].law != w[0].law
                    })
                    .map_or(0, |i| i + 1)
            })
            .max()
            .unwrap_or(0)
    }

    /// The last cycle on the x axis: a little past the settled one, at least 10 cycles.
    fn x_end(&self) -> usize {
        let cycles = self.run.dq[0].len();
        let s = self.settled();
        (s + (s / 5).max(3)).max(10).min(cycles - 1)
    }

    fn laws_used(&self) -> Vec<(u8, &'static str)> {
        let mut v: Vec<(u8, &'static str)> = Vec::new();
        for d in &self.run.dq[self.trial] {
            if let Some(l) = law_of(d)
                && !v.contains(&l)
            {
                v.push(l);
            }
        }
        v.sort_by_key(|(n, _)| if *n == 0 { 9 } else { *n });
        v
    }
}

/// How many cycles have the same Δq (to 0.001) in every trial.
fn agreeing_cycles(run: &RunData) -> usize {
    let cycles = run.dq[0].len();
    (0..cycles)
        .filter(|&c| {
            run.dq
                .iter()
                .all(|d| (d[c].dq - run.dq[0][c].dq).abs() < 1e-3)
        })
        .count()
}

/// The colour of the band of Δq over the trials (drawn pale).
const BAND: Role = Role::Robot;

/// One edge of the band: (cycle, Δq) per cycle.
type Edge = Vec<(f64, f64)>;

/// The least height of the band of Δq over the trials, drawing units: where the trials agree
/// it is a line this wide (three times the trial's line at its widest).
const BAND_LINE: f64 = 24.0;

/// The band's edges `lo`, `hi` (per cycle), each cycle's stretch at least `least` high: a
/// narrower one is widened about its middle, so that a band of no width is drawn as a line.
fn widened(lo: &[(f64, f64)], hi: &[(f64, f64)], least: f64) -> (Edge, Edge) {
    lo.iter()
        .zip(hi)
        .map(|(&(x, l), &(_, h))| {
            if h - l >= least {
                ((x, l), (x, h))
            } else {
                // Centred on the trials' values, but never below 0 where they are not (Δq is
                // never negative: a band under Δq = 0 would show values that cannot occur).
                let a = ((l + h) / 2.0 - least / 2.0).max(l.min(0.0));
                ((x, a), (x, a + least))
            }
        })
        .unzip()
}

/// The values at cycles `pts` as steps: a cycle's value holds until the next cycle (the last's
/// until `last`), as the layer's decision does.
fn steps(pts: &[(f64, f64)], last: f64) -> Vec<(f64, f64)> {
    let mut v = Vec::with_capacity(pts.len() * 2);
    for (i, &(x, y)) in pts.iter().enumerate() {
        let next = pts.get(i + 1).map_or(last.max(x), |p| p.0);
        v.push((x, y));
        v.push((next, y));
    }
    v
}

impl DqPanel<'_> {
    /// Where the strip's law changes often (more than [`FLICKER`] times in the trial), why, as
    /// the data say: Δq hovering at the threshold, or jumping across it from cycle to cycle.
    fn flicker_note(&self) -> Option<String> {
        let rows: Vec<(f64, &str)> = self.run.dq[self.trial]
            .iter()
            .map(|d| (d.dq, d.law.as_str()))
            .collect();
        flicker_text(&rows, self.run.scenario.layer.dq_threshold, self.trial)
    }
}

/// The note on a trial's law strip changing often, from its cycles' (Δq, law): the values Δq
/// takes on either side of each change, grouped by the pair (to 0.01), the pair of most changes
/// named first and the others after it with their cycles, so that a pair met only at a few
/// changes is not read as the rule (issue 19: "jumps between 0.00 and 1.92" where all but two
/// changes were between 0.00 and 0.92).
fn flicker_text(rows: &[(f64, &str)], th: f64, trial: usize) -> Option<String> {
    // Each change: the cycle it happens at and the values either side, the lesser first.
    let changes: Vec<(usize, f64, f64)> = rows
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0].1 != w[1].1)
        .map(|(i, w)| (i + 1, w[0].0.min(w[1].0), w[0].0.max(w[1].0)))
        .collect();
    let n = changes.len();
    if n <= FLICKER {
        return None;
    }
    let cycles = rows.len();
    let key = |v: f64| (v * 100.0).round() as i64;
    // The pairs, most changes first (ties: the first met).
    let mut pairs: Vec<JumpPair> = Vec::new();
    for &(c, lo, hi) in &changes {
        match pairs.iter_mut().find(|p| p.0 == (key(lo), key(hi))) {
            Some(p) => p.2.push(c),
            None => pairs.push(((key(lo), key(hi)), (lo, hi), vec![c])),
        }
    }
    pairs.sort_by_key(|p| std::cmp::Reverse(p.2.len()));
    let head = format!("The law alternates ({n} changes in trial {trial}'s {cycles} cycles)");
    if changes
        .iter()
        .all(|&(_, lo, hi)| (lo - th).abs() <= HOVER && (hi - th).abs() <= HOVER)
    {
        let lo = changes.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
        let hi = changes
            .iter()
            .map(|c| c.2)
            .fold(f64::NEG_INFINITY, f64::max);
        return Some(format!(
            "{head} because Δq hovers at the threshold {th}: where the law changes, Δq lies \
             between {lo:.2} and {hi:.2}."
        ));
    }
    let (_, (lo, hi), first) = &pairs[0];
    let mut text = format!(
        "{head}, not because Δq hovers at the threshold {th}: where the law changes, Δq jumps \
         between {lo:.2} and {hi:.2} from one cycle to the next"
    );
    if pairs.len() > 1 {
        let others: Vec<String> = pairs[1..]
            .iter()
            .take(3)
            .map(|(_, (a, b), at)| {
                let at: Vec<String> = at.iter().map(ToString::to_string).collect();
                let s = if at.len() == 1 { "" } else { "s" };
                format!("{a:.2} and {b:.2} at cycle{s} {}", join_and(&at))
            })
            .collect();
        let more = if pairs.len() > 4 {
            format!(", and {} other pairs", pairs.len() - 4)
        } else {
            String::new()
        };
        text.push_str(&format!(
            " ({} of the {n} changes; the others between {}{more})",
            first.len(),
            others.join("; ")
        ));
    }
    text.push_str(
        ", as an alternative's predicted outcome changes (alternatives.csv has each cycle's \
         predictions).",
    );
    Some(text)
}

/// Values either side of some of a strip's changes: their key (to 0.01), the values, and the
/// cycles of the changes.
type JumpPair = ((i64, i64), (f64, f64), Vec<usize>);

/// `a`, `a and b`, `a, b and c`.
fn join_and(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [a] => a.clone(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

impl DqPanel<'_> {
    /// Says in the chart that Δq is `v` throughout, centred in the widest free band between
    /// the lines drawn across it (0, the threshold, Δq itself, the order's label at the top).
    fn say_flat(&self, area: &Area, chart: &layout::Chart, v: f64, top: f64) -> Result<()> {
        let th = self.run.scenario.layer.dq_threshold;
        let ceiling = if arena::order(&self.run.scenario).is_some() {
            top * (1.0 - ORDER_BAND)
        } else {
            top
        };
        let mut ys = [-0.06 * top, 0.0, th, v, ceiling];
        ys.sort_by(f64::total_cmp);
        let (lo, hi) = ys
            .windows(2)
            .map(|w| (w[0], w[1]))
            .max_by(|a, b| (a.1 - a.0).total_cmp(&(b.1 - b.0)))
            .unwrap_or((0.0, top));
        let r = chart.x_range();
        let (x0, x1) = (r.start, r.end);
        let (px, py) = layout::to_area(area, chart, ((x0 + x1) / 2.0, (lo + hi) / 2.0));
        let text = if v.abs() < 1e-3 {
            zero_words(self.top()).unwrap_or_default()
        } else {
            format!("Δq = {v:.2} in every cycle of every trial")
        };
        area.draw_text(
            &text,
            &layout::font(TEXT)
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Center)),
            (px, py),
        )
        .map_err(layout::draw_err)
    }
}

/// What the chart and the notes both say of a Δq that stays below 0.001 (`top` its greatest
/// value), in one wording (issue 19: the chart said "Δq = 0", the notes "below 0.001"); none
/// for a greater Δq.
fn zero_words(top: f64) -> Option<String> {
    if top < 1e-9 {
        Some("Δq = 0 in every cycle of every trial".to_string())
    } else if top < 1e-3 {
        Some("Δq < 0.001 in every cycle of every trial".to_string())
    } else {
        None
    }
}

/// A rule of panel D (the threshold, the order) from `ends[0]` to `ends[1]`, dashed as its
/// legend sample is, in drawing units: the same dashes in a flat panel as in a tall one (issue
/// 19: the order's rule was dotted in a short panel, dashed in a tall one).
fn dashed_rule(chart: &layout::Chart, ends: [(f64, f64); 2], c: RGBColor) -> Result<()> {
    let (a, b) = (chart.backend_coord(&ends[0]), chart.backend_coord(&ends[1]));
    let len = f64::from(b.0 - a.0).hypot(f64::from(b.1 - a.1));
    // The axes are linear: a length along the rule in drawing units is the same share of it
    // in data units.
    let at = |d: f64| {
        let k = d / len.max(1.0);
        (
            ends[0].0 + (ends[1].0 - ends[0].0) * k,
            ends[0].1 + (ends[1].1 - ends[0].1) * k,
        )
    };
    let mut d = 0.0;
    while d < len {
        let to = (d + f64::from(layout::DASH)).min(len);
        chart
            .plotting_area()
            .draw(&PathElement::new([at(d), at(to)], c.stroke_width(5)))
            .map_err(layout::draw_err)?;
        d += f64::from(layout::DASH + layout::DASH_GAP);
    }
    Ok(())
}

/// The least distance between two tick labels on a flat history's y axis, drawing units.
const TICK_APART: f64 = 110.0;

/// The least height of a flat history's plot, drawing units (about a centimetre at print size).
const FLAT_PLOT: u32 = 380;

/// A law strip changing more often than this in a trial gets a note saying why.
const FLICKER: usize = 10;

/// How near the threshold Δq must stay, where the law changes, to be said to hover at it.
const HOVER: f64 = 0.05;

impl Panel for DqPanel<'_> {
    fn caption(&self) -> String {
        CAPTION.to_string()
    }

    fn chart_height(&self, width: u32) -> u32 {
        if self.flat().is_some() {
            // Room for the line, the threshold and the sentence saying it is flat, and for the
            // labels of 0 and the threshold to stand apart.
            let th = self.run.scenario.layer.dq_threshold.max(1e-3);
            let apart = (TICK_APART * 1.06 * self.y_max() / th).ceil() as u32;
            let plot = apart.clamp(FLAT_PLOT, 2 * FLAT_PLOT);
            return plot + layout::X_AREA + layout::MARGIN + STRIP;
        }
        // A wide panel (a composite's D, under B and C) a little flatter, so that the
        // composite stays within the page's aspect; a panel of one column's width (drawn alone)
        // taller, so that the plot, not its legend and notes, takes most of the figure.
        if width <= layout::DOUBLE / 2 {
            width * 55 / 100 + STRIP
        } else {
            (width * 23 / 100).max(900) + STRIP
        }
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let s = &self.run.scenario;
        let (_, h) = area.dim_in_pixel();
        let (plot_area, strip_area) = area.split_vertically(h - STRIP);
        let end = self.x_end() as f64;
        let top = self.y_max();
        let x_desc = format!(
            "layer cycle ({} per second; the trial runs {} cycles)",
            s.run.layer_hz,
            self.run.dq[0].len()
        );
        let x = Axis::nice(-0.5..end + 0.5, 8, x_desc);
        let x = Axis {
            ticks: x.ticks.into_iter().filter(|(v, _)| *v >= 0.0).collect(),
            ..x
        };
        let flat = self.flat();
        let th = s.layer.dq_threshold;
        let y = match flat {
            // A short axis: the ticks that are needed and no more (0, the threshold, the value).
            Some(v) => {
                let v = (v * 100.0).round() / 100.0;
                let mut at = vec![0.0, th];
                if at.iter().all(|t| (t - v).abs() > 0.15 * top) {
                    at.push(v);
                }
                at.sort_by(f64::total_cmp);
                // Two decimals, as the notes give Δq, whatever the values (issue 19: 0.00 and
                // 0.20 in one figure, 0.0 and 0.2 in another).
                let axis = Axis::at(-0.06 * top..top, &at, "Δq");
                Axis {
                    ticks: at.iter().map(|v| (*v, format!("{v:.2}"))).collect(),
                    ..axis
                }
            }
            None => Axis::nice(-0.06 * top..top, 5, "Δq"),
        };
        let chart = layout::axes(&plot_area, &x, &y)?;
        let pa = chart.plotting_area();
        let upto = self.x_end() + 1;
        // The order: a rule at the cycle it is given in (t = 0 s), labelled at the top.
        if let Some((to, by)) = arena::order(s) {
            dashed_rule(&chart, [(0.0, 0.0), (0.0, top)], rgb(Role::Ink))?;
            let (px, py) = layout::to_area(&plot_area, &chart, (0.0, top));
            plot_area
                .draw_text(
                    &format!("order at t = 0 s: {by} tells the robot to go to {to}"),
                    &layout::font(TEXT)
                        .color(&BLACK)
                        .pos(Pos::new(HPos::Left, VPos::Top)),
                    (px + 25, py + 15),
                )
                .map_err(layout::draw_err)?;
        }
        if self.band_drawn() {
            // The range over all trials, as a band.
            let lo: Vec<(f64, f64)> = (0..upto)
                .map(|c| {
                    let v = self
                        .run
                        .dq
                        .iter()
                        .map(|d| d[c].dq)
                        .fold(f64::INFINITY, f64::min);
                    (c as f64, v)
                })
                .collect();
            let hi: Vec<(f64, f64)> = (0..upto)
                .map(|c| {
                    let v = self.run.dq.iter().map(|d| d[c].dq).fold(0.0, f64::max);
                    (c as f64, v)
                })
                .collect();
            // Where the trials agree (or nearly), the band narrows to a line of its colour,
            // wider than the trial's line on it, so that it is still seen (issue 19: a band of no
            // width was not drawn at all and read as missing).
            let (_, y0) = chart.backend_coord(&(0.0, 0.0));
            let (_, y1) = chart.backend_coord(&(0.0, top));
            let least = BAND_LINE * top / f64::from((y0 - y1).max(1));
            let (lo, hi) = widened(&lo, &hi, least);
            let (hi, lo) = (steps(&hi, end + 0.5), steps(&lo, end + 0.5));
            let band: Vec<(f64, f64)> = hi.iter().chain(lo.iter().rev()).copied().collect();
            // Pale blue, apart from the law strip's greys.
            pa.draw(&Polygon::new(band.clone(), rgb(BAND).mix(0.3).filled()))
                .map_err(layout::draw_err)?;
            // Its edges drawn, so that white between the band and Δq = 0 (cycles where every
            // trial's Δq is above 0) reads as lying outside the band, not as a drawn object.
            let mut edge = band;
            edge.push(edge[0]);
            pa.draw(&PathElement::new(edge, rgb(BAND).stroke_width(3)))
                .map_err(layout::draw_err)?;
        }
        pa.draw(&PathElement::new(
            [(-0.5, 0.0), (end + 0.5, 0.0)],
            rgb(Role::Grey).stroke_width(2),
        ))
        .map_err(layout::draw_err)?;
        dashed_rule(&chart, [(-0.5, th), (end + 0.5, th)], rgb(Role::Grey))?;
        let line: Vec<(f64, f64)> = self.run.dq[self.trial]
            .iter()
            .take(upto)
            .map(|r| (f64::from(r.cycle), r.dq))
            .collect();
        let line = steps(&line, end + 0.5);
        // Many cycles close together: a thinner line and dots that stay apart.
        let pitch = Self::pitch(&plot_area, end);
        let ink = rgb(Role::Ink);
        let width = if pitch < 60.0 { 4 } else { 8 };
        pa.draw(&PathElement::new(line, ink.stroke_width(width)))
            .map_err(layout::draw_err)?;
        let dot = (pitch * 0.22 / 11.0).min(1.4);
        for r in self.run.dq[self.trial].iter().take(upto) {
            if r.enforced {
                layout::mark_at(
                    &plot_area,
                    &chart,
                    (f64::from(r.cycle), r.dq),
                    Mark::SmallDot(ink),
                    dot,
                )?;
            }
        }
        if let Some(v) = flat {
            self.say_flat(&plot_area, &chart, v, top)?;
        }
        // The law strip, aligned with the cycles above it, named on the left.
        let sy = 30;
        let sh = STRIP as i32 - 45;
        let (left, _) = layout::to_area(&plot_area, &chart, (-0.5, 0.0));
        strip_area
            .draw_text(
                "law",
                &layout::font(TEXT)
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Right, VPos::Center)),
                (left - 25, sy + sh / 2),
            )
            .map_err(layout::draw_err)?;
        let (sx0, _) = strip_area.get_base_pixel();
        let rows = &self.run.dq[self.trial];
        let mut c = 0;
        while c < upto {
            let law = law_of(&rows[c]);
            let mut e = c + 1;
            while e < upto && law_of(&rows[e]) == law {
                e += 1;
            }
            // A cycle's cell runs to the next cycle, as its step above does.
            let (xa, _) = chart.backend_coord(&(c as f64, 0.0));
            let (xb, _) = chart.backend_coord(&((e as f64).min(end + 0.5), 0.0));
            let (xa, xb) = (xa - sx0, xb - sx0);
            if let Some((n, name)) = law {
                let fill = rgb(Role::Law(n));
                strip_area
                    .draw(&Rectangle::new([(xa, sy), (xb, sy + sh)], fill.filled()))
                    .map_err(layout::draw_err)?;
                // Law 3 hatched, so that it is told from "no law" by more than a shade.
                if n == HATCHED {
                    layout::hatch(
                        &strip_area,
                        [(xa, sy), (xb, sy + sh)],
                        (layout::HATCH_PITCH * 1.5) as i32,
                    )?;
                }
                strip_area
                    .draw(&Rectangle::new(
                        [(xa, sy), (xb, sy + sh)],
                        BLACK.stroke_width(2),
                    ))
                    .map_err(layout::draw_err)?;
                let ink = if n == 1 || n == 2 { WHITE } else { BLACK };
                let text = super::font::width(name, TEXT);
                // A hatched cell named only where hatching shows on both sides of the name.
                let room = if n == HATCHED {
                    2.0 * text
                } else {
                    text + 20.0
                };
                if f64::from(xb - xa) > room {
                    if n == HATCHED {
                        // The name on a white patch, readable over the hatching.
                        let (cx, h) = ((xa + xb) / 2, (text / 2.0 + 8.0) as i32);
                        strip_area
                            .draw(&Rectangle::new(
                                [(cx - h - 6, sy + 5), (cx + h + 6, sy + sh - 5)],
                                WHITE.filled(),
                            ))
                            .map_err(layout::draw_err)?;
                    }
                    strip_area
                        .draw_text(
                            name,
                            &layout::font(TEXT)
                                .color(&ink)
                                .pos(Pos::new(HPos::Center, VPos::Center)),
                            ((xa + xb) / 2, sy + sh / 2),
                        )
                        .map_err(layout::draw_err)?;
                }
            }
            c = e;
        }
        Ok(())
    }

    /// Read along the rows, so that the law strip's entries read in the laws' order (Law 1,
    /// 2, 3, no law) across a row, not down columns split among other entries (issue 19).
    fn legend_by_rows(&self) -> bool {
        true
    }

    fn legend(&self) -> Vec<Entry> {
        let th = self.run.scenario.layer.dq_threshold;
        let n = self.run.dq.len();
        let ink = rgb(Role::Ink);
        let mut v = vec![entry(
            Mark::Line(ink, 8, 1.0),
            if n == 1 {
                format!("{DEFINITION} of the trial")
            } else if self.beside_state {
                format!("{DEFINITION} of trial {} (panel B's trial)", self.trial)
            } else {
                format!("{DEFINITION} of trial {}", self.trial)
            },
        )];
        if self.band_drawn() {
            v.push(entry(
                Mark::Band(rgb(BAND)),
                // What a reader sees: white under the band is below every trial's Δq, and
                // where the trials agree the band is a line (issue 19: "a gap: all agree
                // there" explained neither).
                format!("least to greatest Δq of the {n} trials (a line: all agree)"),
            ));
        }
        if self.run.dq[self.trial].iter().any(|d| d.enforced) {
            v.push(entry(Mark::SmallDot(ink), "a cycle that enforced"));
        }
        v.push(entry(
            Mark::Dashed(rgb(Role::Grey), 5),
            format!("enforcement threshold Δq = {th}"),
        ));
        // The strip is one trial's; with several, it says which.
        let strip = if n > 1 {
            format!("law strip (trial {})", self.trial)
        } else {
            "law strip".to_string()
        };
        for (k, name) in self.laws_used() {
            let mark = if k == HATCHED {
                Mark::HatchedBar(rgb(Role::Law(k)))
            } else {
                Mark::Bar(rgb(Role::Law(k)))
            };
            v.push(entry(mark, format!("{strip}: {name}")));
        }
        if let Some((to, _)) = arena::order(&self.run.scenario) {
            v.push(entry(
                Mark::Dashed(rgb(Role::Ink), 5),
                format!("the order to go to {to} (vertical, at t = 0 s)"),
            ));
        }
        v
    }

    fn notes(&self) -> Vec<String> {
        let n = self.run.dq.len();
        let cycles = self.run.dq[0].len();
        let mut v = Vec::new();
        let top = self.top();
        let th = self.run.scenario.layer.dq_threshold;
        if let Some(zero) = zero_words(top) {
            let why = if top < 1e-9 {
                "every alternative has the same q_t"
            } else {
                "the alternatives' q_t differ by less than 0.001"
            };
            v.push(format!("{zero}: {why}, and nothing is enforced."));
        } else if top <= th {
            v.push(format!(
                "Δq is at most {top:.3} in every cycle of every trial, never above the threshold {th}: nothing is enforced."
            ));
        }
        let shown = self.x_end() + 1;
        if shown < cycles {
            v.push(format!(
                "Cycles {shown} to {} are not drawn: from cycle {} on nothing changes in any trial (Δq stays within 0.001, each cycle enforces what the one before did, or nothing as it did, under the same law).",
                cycles - 1,
                self.settled()
            ));
        }
        v.push(self.laws_note());
        v.extend(self.flicker_note());
        if n > 1 {
            let same = agreeing_cycles(self.run);
            v.push(if same == cycles {
                format!("All {n} trials have the same Δq (to 0.001) in every cycle.")
            } else {
                format!("The {n} trials agree (to 0.001) in {same} of {cycles} cycles.")
            });
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 40 cycles alternating between no law at Δq `none` and Law 3 at `law3`.
    fn alternating(none: f64, law3: f64) -> Vec<(f64, &'static str)> {
        (0..40)
            .map(|c| {
                if c % 2 == 0 {
                    (none, "none")
                } else {
                    (law3, "law3")
                }
            })
            .collect()
    }

    /// A Δq that stays below 0.001 is worded one way in the chart and in the notes, and a
    /// greater one is not called zero (issue 19: "Δq = 0" in the chart, "below 0.001" in the
    /// notes).
    #[test]
    fn a_near_zero_dq_has_one_wording() {
        assert_eq!(
            zero_words(0.0).as_deref(),
            Some("Δq = 0 in every cycle of every trial")
        );
        assert_eq!(
            zero_words(4e-4).as_deref(),
            Some("Δq < 0.001 in every cycle of every trial")
        );
        assert_eq!(zero_words(0.002), None);
    }

    /// Where the trials agree, the band is a line of its least height about their value, not
    /// a gap; where they differ by more, it is their range (issue 19).
    #[test]
    fn a_band_of_no_width_is_a_line() {
        let lo = [(0.0, 0.0), (1.0, 0.9), (2.0, 0.95)];
        let hi = [(0.0, 2.0), (1.0, 0.9), (2.0, 1.0)];
        let (l, h) = widened(&lo, &hi, 0.2);
        assert_eq!((l[0], h[0]), ((0.0, 0.0), (0.0, 2.0)));
        assert!((l[1].1 - 0.8).abs() < 1e-12 && (h[1].1 - 1.0).abs() < 1e-12);
        assert!((l[2].1 - 0.875).abs() < 1e-12 && (h[2].1 - 1.075).abs() < 1e-12);
        assert!(l.iter().zip(&h).all(|(a, b)| b.1 - a.1 >= 0.2 - 1e-12));
    }

    /// The note names the values Δq switches between at most of the law's changes, not the
    /// extremes of all of them (issue 19: two_humans_equal_plan's note said 0.00 and 1.92, while
    /// from cycle 20 on the line switched between 0 and 0.92).
    #[test]
    fn flicker_note_names_the_values_of_most_changes() {
        // Cycle 0 none at 0, cycles 1-19 Law 1 at 1.92, then 0 / 0.92 alternating.
        let mut rows: Vec<(f64, &str)> = vec![(0.0, "none")];
        rows.extend((1..20).map(|_| (1.924, "law1")));
        rows.extend((20..80).map(|c| {
            if c % 3 == 0 {
                (0.924, "law3")
            } else {
                (0.0, "none")
            }
        }));
        let note = flicker_text(&rows, 0.2, 0).expect("a note");
        assert!(
            note.contains("jumps between 0.00 and 0.92 from one cycle"),
            "{note}"
        );
        assert!(
            note.contains("the others between 0.00 and 1.92 at cycles 1 and 20"),
            "{note}"
        );
        let changes = rows.windows(2).filter(|w| w[0].1 != w[1].1).count();
        assert!(note.contains(&format!("({} of the {changes} changes", changes - 2)));
        // A strip that changes between the same two values throughout says no more.
        let even = alternating(0.0, 0.9);
        let note = flicker_text(&even, 0.2, 3).expect("a note");
        assert!(note.contains("between 0.00 and 0.90 from one cycle to the next, as"));
        // Δq at the threshold on both sides of every change: it hovers.
        let hover = alternating(0.18, 0.23);
        let note = flicker_text(&hover, 0.2, 0).expect("a note");
        assert!(
            note.contains("because Δq hovers at the threshold 0.2"),
            "{note}"
        );
        // Few changes: no note.
        assert!(flicker_text(&rows[..25], 0.2, 0).is_none());
    }
}

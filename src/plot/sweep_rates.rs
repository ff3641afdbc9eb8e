//! A sweep's outcome rate against one swept key (the planner's reach, the paper's sensitivity to
//! β and t): a point where a cell ran, with its 95 % Wilson interval, and nothing in between,
//! since nothing was measured there. With two or more keys telling the series apart, the first
//! makes small multiples (one panel per value, e.g. per rule set) and the rest the series within
//! a panel; series that coincide stay visible as nested hollow markers of different shapes and
//! sizes, never as points moved off the values they were measured at. The intervals are drawn
//! outside the markers only (a bar through an open marker reads as a glyph), so that one at a
//! rate of 0 or 1 (0–0.019 at 0 of 200) within its marker shows none, as the notes say;
//! markers and caps shrink where samples lie close, so that neighbours never touch. The cell of
//! the paper's own setting is shaded, named for what of it is the paper's. Ticks sit at sampled values. Axis and legend name the keys
//! in words with units ([`super::labels`]); a key that does not matter in a series (a plan's
//! length under the paper's rule) is left out of its name, and series that then coincide are
//! drawn once.

use plotters::style::Color;

use super::captions;
use super::labels;
use super::layout::{self, Area, Axis, Entry, Mark, Panel, entry, rgb};
use super::palette::Role;
use super::sweep::{Point, SweepFigure};
use crate::error::Result;
use crate::model::Scenario;

/// The paper's setting of the layer's keys (MODEL.md §5.5: β = 10, t = 0.25; the Asimov rule
/// set deciding single actions, which plans of one target reproduce byte for byte).
const PAPER_LAYER: &[(&str, &str)] = &[
    ("layer.beta", "10"),
    ("layer.t", "0.25"),
    ("layer.rules", "asimov"),
    ("layer.generation", "single"),
    ("layer.plan_length", "1"),
];

/// The noise of the paper's experiments as the shipped scenarios set it (MODEL.md "Noise": the
/// per-trial speed factor's relative sd), so that a sweep holding it at another value says so.
const PAPER_NOISE: &[(&str, &str)] = &[("noise.speed", "0.1")];

/// The paper's value of `key` in a cell of `scenario` (as a sweep writes it), if the paper has
/// one: the layer's and the noise's from MODEL.md; a human's speed (or every human's, where all
/// walk at one) from the scenario's own file, when its description tags it as one of the paper's
/// experiments ("paper figure 9A", [`captions::paper_figure`]).
fn paper_value(scenario: Option<&Scenario>, key: &str) -> Option<String> {
    if let Some((_, v)) = PAPER_LAYER
        .iter()
        .chain(PAPER_NOISE)
        .find(|(k, _)| *k == key)
    {
        return Some((*v).to_string());
    }
    let who = key.strip_prefix("human.")?.strip_suffix(".speed")?;
    let s = scenario.filter(|s| captions::paper_figure(s).is_some())?;
    let all: Vec<f64> = s
        .humans
        .iter()
        .filter(|h| who == "*" || h.name == who)
        .map(|h| h.speed)
        .collect();
    match all.as_slice() {
        [first, rest @ ..] if rest.iter().all(|v| v == first) => Some(first.to_string()),
        _ => None,
    }
}

/// Whether a value as written equals the paper's (numerically where both are numbers, to within
/// rounding).
fn is_paper(value: &str, paper: &str) -> bool {
    match (value.parse::<f64>(), paper.parse::<f64>()) {
        (Ok(a), Ok(b)) => same_value(a, b),
        _ => value == paper,
    }
}

/// Whether `value` is the paper's setting of the layer's `key` ([`PAPER_LAYER`]), for figures
/// that name the paper's β and t.
pub(crate) fn is_paper_layer(key: &str, value: f64) -> bool {
    PAPER_LAYER
        .iter()
        .find(|(k, _)| *k == key)
        .and_then(|(_, v)| v.parse::<f64>().ok())
        .is_some_and(|p| same_value(value, p))
}

/// Whether two numbers are one value written two ways (0.08 and 0.06 + 0.02).
fn same_value(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

/// The point of `points` at the paper's x, where the paper has one and a cell ran there: the one
/// rule by which shading, legend, ticks and note find the paper's cell.
pub(crate) fn at_paper(points: &[Point], paper: Option<f64>) -> Option<&Point> {
    let x = paper?;
    points.iter().find(|p| same_value(p.x, x))
}

/// The name of the scenario of a series: its own `scenario` key, else the figure's fixed one.
fn scenario_name<'a>(fig: &'a SweepFigure, cell: &'a [(String, String)]) -> Option<&'a str> {
    cell.iter()
        .chain(&fig.fixed)
        .find(|(k, _)| k == "scenario")
        .map(|(_, v)| v.as_str())
}

/// The scenario of a series, where its file was found.
fn scenario_of<'a>(fig: &'a SweepFigure, cell: &[(String, String)]) -> Option<&'a Scenario> {
    scenario_name(fig, cell).and_then(|n| fig.scenario(n))
}

/// Where the paper's setting lies in a series: the paper's x, when every key telling the series
/// apart that matters and has a paper value has it, and x has one on the axis.
pub(crate) fn paper_x(fig: &SweepFigure, cell: &[(String, String)]) -> Option<f64> {
    let scenario = scenario_of(fig, cell);
    let x = paper_value(scenario, &fig.x)?.parse::<f64>().ok()?;
    let matches = cell.iter().all(|(k, v)| {
        !labels::matters(k, cell) || paper_value(scenario, k).is_none_or(|p| is_paper(v, &p))
    });
    matches.then_some(x)
}

/// A series' keys as its legend names them: those that matter, and a plan's length where the
/// series makes plans and the sweep left the length at its scenario's ("plans of 2 targets", not
/// "plans").
/// `keys` are the cell's keys the legend names (all but a panel's own), judged on the whole cell.
fn named_keys(
    fig: &SweepFigure,
    cell: &[(String, String)],
    keys: &[(String, String)],
) -> Vec<(String, String)> {
    let mut kept: Vec<(String, String)> = keys
        .iter()
        .filter(|(k, _)| labels::matters(k, cell))
        .cloned()
        .collect();
    let plans = kept
        .iter()
        .any(|(k, v)| k == "layer.generation" && v == "plan");
    let swept = |k: &str| cell.iter().chain(&fig.fixed).any(|(c, _)| c == k);
    if plans
        && !swept("layer.plan_length")
        && let Some(s) = scenario_of(fig, cell)
    {
        kept.push((
            "layer.plan_length".to_string(),
            s.layer.plan_length.to_string(),
        ));
    }
    kept
}

/// One panel of a sweep figure: the series of one value of the first `by` key (or all series).
pub(crate) struct SweepPanel<'f> {
    fig: &'f SweepFigure,
    /// The panel's caption ("rule set asimov"; for a figure of one panel, what is the same in
    /// every cell, since the figure's title already says what is measured).
    title: String,
    /// Series to draw: their style index, names, points and the paper's x in them (where a cell
    /// ran there).
    series: Vec<(usize, String, &'f [Point], Option<f64>)>,
    /// Series left out as identical to one drawn.
    merged: Vec<String>,
    /// Every swept value of x over the whole figure.
    xs: Vec<f64>,
    /// Whether the y axis is titled: in a grid of small multiples only the left column's is, as
    /// every row shares it.
    y_title: bool,
}

/// Small multiples per row.
pub(crate) const COLUMNS: usize = 3;

/// The y axis's title.
const Y_TITLE: &str = "fraction of trials";

/// The series marks, nested when they coincide: series 0, 1, 2… take a hollow circle, square
/// and triangle in turn (their legend's marks), drawn here so that a nest stays open at any size:
/// the triangle inside the circle inside the square, a stroke's width apart, strokes scaled with
/// the marks.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Nest {
    Triangle,
    Ring,
    Square,
}

/// A mark's stroke at full size (`fit` 1), and the gap between the outlines of nested marks.
const STROKE: f64 = 6.0;

impl Nest {
    fn of(i: usize) -> Self {
        match i % 3 {
            0 => Nest::Ring,
            1 => Nest::Square,
            _ => Nest::Triangle,
        }
    }

    /// The legend's mark of the shape.
    fn mark(self, c: plotters::style::RGBColor) -> Mark {
        match self {
            Nest::Ring => Mark::Ring(c),
            Nest::Square => Mark::HollowSquare(c),
            Nest::Triangle => Mark::HollowTriangle(c),
        }
    }

    /// Where the shape lies in a nest, innermost first.
    fn rank(self) -> usize {
        self as usize
    }

    /// The size of the outline's centre line at full size: the triangle's apex distance, the
    /// circle's radius, the square's half side. Each outline's inner edge clears the next one in
    /// by a stroke: the triangle's mitred corners reach a stroke past its apex
    /// (24 + 6 = 30 < 39 - 3 - 6), the circle's outer edge 42 < 51 - 3 - 6.
    fn size(self) -> f64 {
        match self {
            Nest::Triangle => 24.0,
            Nest::Ring => 39.0,
            Nest::Square => 51.0,
        }
    }

    /// How far the mark reaches above and below its centre at full size, its stroke included.
    fn reach(self) -> (f64, f64) {
        let r = self.size();
        match self {
            Nest::Triangle => (r + STROKE, r / 2.0 + STROKE / 2.0),
            _ => (r + STROKE / 2.0, r + STROKE / 2.0),
        }
    }

    /// The half-width of the intervals' caps at full size: one per shape, so that coinciding
    /// intervals stay apart.
    fn cap(self) -> f64 {
        [12.0, 20.0, 28.0][self.rank()]
    }

    /// Draws the mark centred on `(x, y)` of `area` at `fit` times its full size.
    fn draw(
        self,
        area: &Area,
        c: plotters::style::RGBColor,
        (x, y): (i32, i32),
        fit: f64,
    ) -> Result<()> {
        let w = stroke(fit);
        let s = |v: f64| (v * self.size() * fit).round() as i32;
        let path = |pts: &[(f64, f64)]| -> Vec<(i32, i32)> {
            let mut v: Vec<(i32, i32)> = pts.iter().map(|(a, b)| (x + s(*a), y + s(*b))).collect();
            v.push(v[0]);
            v
        };
        let half = 3f64.sqrt() / 2.0;
        let style = c.stroke_width(w);
        match self {
            Nest::Ring => area.draw(&plotters::element::Circle::new((x, y), s(1.0), style)),
            Nest::Square => area.draw(&plotters::element::PathElement::new(
                path(&[(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]),
                style,
            )),
            Nest::Triangle => area.draw(&plotters::element::PathElement::new(
                path(&[(0.0, -1.0), (half, 0.5), (-half, 0.5)]),
                style,
            )),
        }
        .map_err(layout::draw_err)
    }
}

/// A mark's stroke at `fit` times full size: scaled with the mark, at least 2 units.
fn stroke(fit: f64) -> u32 {
    (STROKE * fit).round().max(2.0) as u32
}

/// The half-width of the widest mark at full size, its stroke included (the square's).
fn widest() -> f64 {
    Nest::Square.size() + STROKE / 2.0
}

/// The most of the spacing of neighbouring samples that one mark, outline included, may take.
const MARK_SHARE: f64 = 0.7;

/// The intervals' stroke and the paper's shading's margin around the marks, in drawing units.
const BAR: u32 = 4;
const SHADE: f64 = 14.0;

/// A key's value in words, in the one vocabulary of every figure: a number as the axes write it
/// ("5" for "5.0", [`super::sweep::number`]), a generation as the composites' subtitles name it
/// ("single targets", "plans of 2 targets"; plans of 1 are the paper's single targets).
fn words(key: &str, value: &str) -> String {
    let v = super::sweep::number(value);
    match (key, v.as_str()) {
        ("layer.generation", "single") => "single targets".to_string(),
        ("layer.generation", "plan") => "plans".to_string(),
        ("layer.plan_length", "1") => "plans of 1 target (single targets)".to_string(),
        _ => labels::value(key, &v),
    }
}

/// Keys and values in words ([`words`]), "plans" left out where a plan's length names them
/// ("plans of 2 targets", not "plans, plans of 2 targets").
pub(crate) fn describe(keys: &[(String, String)]) -> Vec<String> {
    let length = keys.iter().any(|(k, _)| k == "layer.plan_length");
    keys.iter()
        .filter(|(k, v)| !(length && k == "layer.generation" && v == "plan"))
        .map(|(k, v)| words(k, v))
        .collect()
}

fn name_of(cell: &[(String, String)]) -> String {
    let kept: Vec<(String, String)> = cell
        .iter()
        .filter(|(k, _)| labels::matters(k, cell))
        .cloned()
        .collect();
    let parts = describe(&kept);
    if parts.is_empty() {
        "all cells".to_string()
    } else {
        parts.join(", ")
    }
}

fn same(a: &[Point], b: &[Point]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(p, q)| p.x == q.x && p.count == q.count)
}

/// The panels of `fig`: one per value of its first `by` key when there are two or more keys,
/// else one.
pub(crate) fn panels(fig: &SweepFigure) -> Vec<SweepPanel<'_>> {
    let facet = faceted(fig);
    let xs = fig.xs();
    let mut out: Vec<SweepPanel> = Vec::new();
    let mut styles: Vec<String> = Vec::new();
    for (cell, points) in &fig.series {
        let (title, rest) = if facet {
            (fig.humans(words(&cell[0].0, &cell[0].1)), &cell[1..])
        } else {
            (fixed_text(fig), &cell[..])
        };
        // A key that matters only with another (plan length with plans) is judged on the
        // whole cell.
        let name = fig.humans(name_of(&named_keys(fig, cell, rest)));
        let full = fig.humans(describe(cell).join(", "));
        let panel = match out.iter_mut().find(|p| p.title == title) {
            Some(p) => p,
            None => {
                out.push(SweepPanel {
                    fig,
                    title: title.clone(),
                    series: Vec::new(),
                    merged: Vec::new(),
                    xs: xs.clone(),
                    y_title: true,
                });
                out.last_mut().expect("pushed")
            }
        };
        match panel.series.iter().find(|(_, n, _, _)| *n == name) {
            Some((_, _, p, _)) if same(p, points) => panel.merged.push(full),
            found => {
                let name = if found.is_some() { full } else { name };
                let i = match styles.iter().position(|s| *s == name) {
                    Some(i) => i,
                    None => {
                        styles.push(name.clone());
                        styles.len() - 1
                    }
                };
                let paper = at_paper(points, paper_x(fig, cell)).map(|p| p.x);
                panel.series.push((i, name, points, paper));
            }
        }
    }
    if facet {
        for (i, p) in out.iter_mut().enumerate() {
            p.y_title = i % COLUMNS == 0;
        }
    }
    out
}

/// The parts of the vertical run `(top, bottom)` at `x` outside every mark of `spans` (x, top,
/// bottom) there, the stroke of the bar's end included, top to bottom.
fn outside(spans: &[(i32, f64, f64)], x: i32, (top, bottom): (i32, i32)) -> Vec<(i32, i32)> {
    let mut cuts: Vec<(f64, f64)> = spans
        .iter()
        .filter(|(mx, _, _)| *mx == x)
        .map(|(_, t, b)| (*t - f64::from(BAR) / 2.0, *b + f64::from(BAR) / 2.0))
        .collect();
    cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = Vec::new();
    let mut from = f64::from(top);
    for (t, b) in cuts {
        if t > from {
            out.push((from, t.min(f64::from(bottom))));
        }
        from = from.max(b);
    }
    if from < f64::from(bottom) {
        out.push((from, f64::from(bottom)));
    }
    out.into_iter()
        .map(|(a, b)| (a.round() as i32, b.round() as i32))
        .filter(|(a, b)| b > a)
        .collect()
}

/// The scale of the marks when neighbouring samples lie `spacing` drawing units apart: the
/// widest mark's outer width (its stroke too) at most [`MARK_SHARE`] of the spacing.
fn mark_fit(spacing: f64) -> f64 {
    (MARK_SHARE * spacing / 2.0 / widest()).clamp(0.2, 1.0)
}

/// Every `k`-th value at most, preferring round ones: the sampled values that are `anchor` (the
/// paper's value, so that its shaded cell is labelled; else 0) plus a multiple of the smallest
/// step of 1, 2 or 5 times a power of ten at least `k` samples wide (0.06, 0.07, 0.08… of samples
/// every 0.002), where that leaves two or more; else every `k`-th sample.
pub(crate) fn round_ticks(xs: &[f64], step: f64, k: usize, anchor: Option<f64>) -> Vec<f64> {
    if k <= 1 || !(step.is_finite() && step > 0.0) {
        return xs.iter().copied().step_by(k.max(1)).collect();
    }
    let want = step * k as f64;
    let mag = 10f64.powf(want.log10().floor());
    let round = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|d| *d >= want * (1.0 - 1e-9))
        .unwrap_or(10.0 * mag);
    let on: Vec<f64> = xs
        .iter()
        .copied()
        .filter(|x| {
            let q = (x - anchor.unwrap_or(0.0)) / round;
            (q - q.round()).abs() < 1e-6
        })
        .collect();
    if on.len() >= 2 {
        on
    } else {
        xs.iter().copied().step_by(k).collect()
    }
}

impl SweepPanel<'_> {
    fn x_axis(&self, width: u32) -> Axis {
        let xs = &self.xs;
        let (lo, hi) = (xs[0], xs[xs.len() - 1]);
        let step = xs
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let pad = if step.is_finite() && step > 0.0 {
            0.6 * step
        } else {
            0.5 * lo.abs().max(1.0)
        };
        // Label every k-th sampled value where all would not fit.
        let all = Axis::at(lo - pad..hi + pad, xs, labels::axis(&self.fig.x));
        let widest = all
            .ticks
            .iter()
            .map(|(_, l)| super::font::width(l, layout::TEXT))
            .fold(0.0, f64::max);
        let room = f64::from(width.saturating_sub(layout::Y_AREA + 3 * layout::MARGIN));
        let per = room * step / (hi - lo + 2.0 * pad).max(1e-12);
        let k = ((widest + 30.0) / per.max(1.0)).ceil().max(1.0) as usize;
        let paper = self.series.iter().find_map(|(_, _, _, paper)| *paper);
        Axis::at(
            lo - pad..hi + pad,
            &round_ticks(xs, step, k, paper),
            labels::axis(&self.fig.x),
        )
    }
}

impl Panel for SweepPanel<'_> {
    fn caption(&self) -> String {
        self.title.clone()
    }

    fn chart_height(&self, width: u32) -> u32 {
        // Tall enough that an interval of 0.02 (0 of 200) is 16 units, clear inside its mark,
        // and no taller than half the width, so that a one-column figure is not mostly empty.
        (width / 2).max(1100)
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let (w, _) = area.dim_in_pixel();
        let chart = layout::axes(
            area,
            &self.x_axis(w),
            &Axis::nice(-0.04..1.04, 5, if self.y_title { Y_TITLE } else { "" }),
        )?;
        let at = |p: (f64, f64)| layout::to_area(area, &chart, p);
        // Marks and caps as wide as the closest samples allow: the widest mark, outline
        // included, takes at most MARK_SHARE of the spacing, so that neighbours stay apart by
        // the rest, and caps under 5 units are left out.
        let spacing = self
            .xs
            .windows(2)
            .map(|w| f64::from(at((w[1], 0.0)).0 - at((w[0], 0.0)).0))
            .fold(f64::INFINITY, f64::min);
        let fit = mark_fit(spacing);
        // The paper's setting first, shaded under the marks and interval of its cell.
        for (_, _, points, paper) in &self.series {
            let Some(p) = at_paper(points, *paper) else {
                continue;
            };
            // As wide as the widest mark at full size, within the spacing.
            let half = (0.45 * spacing).min(widest() + SHADE) as i32;
            let (x, lo) = at((p.x, p.lo));
            let (_, hi) = at((p.x, p.hi));
            let (_, y) = at((p.x, p.rate));
            area.draw(&plotters::element::Rectangle::new(
                [
                    (x - half, hi.min(y - half) - SHADE as i32),
                    (x + half, lo.max(y + half) + SHADE as i32),
                ],
                rgb(Role::Grey).mix(PAPER_ALPHA).filled(),
            ))
            .map_err(layout::draw_err)?;
        }
        // Widest marks first, so that a smaller one coinciding with it is drawn inside it; the
        // intervals over all marks, so that no mark hides one.
        let mut order: Vec<_> = self.series.iter().collect();
        order.sort_by_key(|(i, _, _, _)| std::cmp::Reverse(Nest::of(*i).rank()));
        // Where each mark lies, from its top to its bottom, so that no cap crosses one.
        let mut spans: Vec<(i32, f64, f64)> = Vec::new();
        for (i, _, points, _) in &order {
            let nest = Nest::of(*i);
            let (up, down) = nest.reach();
            for p in points.iter() {
                let (x, y) = at((p.x, p.rate));
                nest.draw(area, rgb(Role::Series(*i)), (x, y), fit)?;
                let y = f64::from(y);
                spans.push((x, y - up * fit, y + down * fit));
            }
        }
        let inside = |x: i32, y: i32| {
            let y = f64::from(y);
            spans
                .iter()
                .any(|(mx, top, bottom)| *mx == x && (*top..=*bottom).contains(&y))
        };
        for (i, _, points, _) in &order {
            let cap = (Nest::of(*i).cap() * fit) as i32;
            let c = rgb(Role::Series(*i));
            for p in points.iter() {
                let (x, lo) = at((p.x, p.lo));
                let (_, hi) = at((p.x, p.hi));
                // The bar outside every mark at its x: drawn through an open mark it would read
                // as a glyph (a ring with a stroke through it), so an interval is shown where it
                // reaches past the mark's outline, and one that lies within it is smaller than
                // the mark (the notes say so).
                let mut segs: Vec<[(i32, i32); 2]> = outside(&spans, x, (hi, lo))
                    .into_iter()
                    .map(|(a, b)| [(x, a), (x, b)])
                    .collect();
                // A cap inside a mark would cross its outline (a triangle's tip): the bar shows
                // the interval's size there alone.
                for end in [lo, hi] {
                    if cap >= 5 && !inside(x, end) {
                        segs.push([(x - cap, end), (x + cap, end)]);
                    }
                }
                for seg in segs {
                    area.draw(&plotters::element::PathElement::new(
                        seg,
                        c.stroke_width(BAR),
                    ))
                    .map_err(layout::draw_err)?;
                }
            }
        }
        Ok(())
    }

    fn legend(&self) -> Vec<Entry> {
        let mut v: Vec<Entry> = self
            .series
            .iter()
            .map(|(i, name, _, _)| entry(Nest::of(*i).mark(rgb(Role::Series(*i))), name.clone()))
            .collect();
        if self.has_paper() {
            v.push(entry(Mark::Band(rgb(Role::Grey)), paper_entry(self.fig)));
        }
        v
    }

    fn legend_by_rows(&self) -> bool {
        true
    }

    fn notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        if !self.merged.is_empty() {
            notes.push(format!(
                "Drawn once, as identical to a series shown: {}.",
                self.merged.join("; ")
            ));
        }
        notes
    }
}

/// The keys held fixed whose value differs from the paper's, with the paper's, for the series
/// holding the paper's cell: (key, value, the paper's value).
fn differ(fig: &SweepFigure) -> Vec<(String, String, String)> {
    let Some(cell) = paper_cell(fig) else {
        return Vec::new();
    };
    let scenario = scenario_of(fig, cell);
    fig.fixed
        .iter()
        .filter_map(|(k, v)| {
            let p = paper_value(scenario, k).filter(|p| !is_paper(v, p))?;
            Some((k.clone(), v.clone(), p))
        })
        .collect()
}

/// The legend's name of the paper's cell (shaded, or the grid's framed): "the paper's setting"
/// where the cell is the paper's in every key, else what of it is the paper's and what is not
/// ("paper's speeds and rule, speed noise 0"), so that the mark never names
/// as the paper's a cell that ran another setting.
pub(crate) fn paper_entry(fig: &SweepFigure) -> String {
    let differ = differ(fig);
    if differ.is_empty() {
        return "the paper's setting".to_string();
    }
    let cell = paper_cell(fig).unwrap_or_default();
    let keys = || std::iter::once(fig.x.as_str()).chain(cell.iter().map(|(k, _)| k.as_str()));
    let mut what = Vec::new();
    if keys().any(is_speed) {
        what.push("speeds");
    }
    if keys().any(|k| k.starts_with("layer.")) {
        what.push("rule");
    }
    if what.is_empty() {
        what.push("values");
    }
    // Short enough for a legend's column: the key's name without its parenthesis.
    let short = |k: &str, v: &str| {
        let w = words(k, v);
        match (w.find(" ("), w.find(") ")) {
            (Some(a), Some(b)) if a < b => format!("{}{}", &w[..a], &w[b + 1..]),
            _ => w,
        }
    };
    let at: Vec<String> = differ.iter().map(|(k, v, _)| short(k, v)).collect();
    format!("paper's {}, {}", what.join(" and "), at.join(", "))
}

/// A noise key, how to read its value from a scenario, and its words ("{}" for the number).
type NoiseKey = (&'static str, fn(&Scenario) -> f64, &'static str);

/// The noise every cell ran with, and what of it varies between trials: "Noise as in the
/// scenario files: …"; with the per-trial speed factor off, that each trial then walks at the
/// speeds named and that the intervals come from the noise left on (MODEL.md "Noise"), or that
/// every trial is alike where none is. Values a key holds fixed override the files'; a noise key
/// that tells series apart is left to the legend.
pub(crate) fn noise_note(fig: &SweepFigure) -> Option<String> {
    let files: Vec<&Scenario> = fig
        .scenarios
        .iter()
        .filter_map(|(_, f)| f.as_ref().map(|(_, s)| s))
        .collect();
    let swept = |k: &str| {
        fig.series
            .iter()
            .any(|(c, _)| c.iter().any(|(c, _)| c == k))
    };
    let value = |key: &str, of: fn(&Scenario) -> f64| -> Option<f64> {
        if swept(key) {
            return None;
        }
        if let Some((_, v)) = fig.fixed.iter().find(|(k, _)| k == key) {
            return v.parse().ok();
        }
        let first = of(files.first()?);
        files.iter().all(|s| of(s) == first).then_some(first)
    };
    // Each key's value in words, "{}" standing for the number.
    let keys: [NoiseKey; 5] = [
        (
            "noise.speed",
            |s| s.noise.speed,
            "speed factor {} (relative sd, drawn once a trial)",
        ),
        (
            "noise.step",
            |s| s.noise.step,
            "step length {} (relative sd)",
        ),
        (
            "noise.wobble",
            |s| s.noise.wobble.to_degrees(),
            "heading wobble {}° a step",
        ),
        ("noise.tracking", |s| s.noise.tracking, "tracking {} m"),
        (
            "noise.tracking_heading",
            |s| s.noise.tracking_heading.to_degrees(),
            "tracked headings {}°",
        ),
    ];
    let values: Vec<(&str, Option<f64>)> = keys
        .iter()
        .map(|(k, of, name)| (*name, value(k, *of)))
        .collect();
    let said = |(name, v): &(&str, Option<f64>)| {
        v.map(|v| name.replace("{}", &super::sweep::number(&format!("{v:.4}"))))
    };
    let source = "(as the scenario files set it)";
    let note = match values[0].1 {
        Some(0.0) => {
            let on: Vec<String> = values[1..]
                .iter()
                .filter(|(_, v)| v.is_some_and(|v| v != 0.0))
                .filter_map(said)
                .collect();
            let rest = if on.is_empty() {
                "with every other noise off too, all trials of a cell are alike".to_string()
            } else {
                format!(
                    "what differs between trials, and so gives the intervals, is the noise left on {source}: {}",
                    on.join(", ")
                )
            };
            format!(
                "Noise: the per-trial speed factor is off, so every trial walks at exactly the speeds named; {rest}."
            )
        }
        _ => {
            let all: Vec<String> = values.iter().filter_map(said).collect();
            if all.is_empty() {
                return None;
            }
            format!("Noise {source}: {}.", all.join(", "))
        }
    };
    Some(note)
}

/// The shading's opacity (over white: a light grey that every series colour shows on).
const PAPER_ALPHA: f64 = 0.3;

impl SweepPanel<'_> {
    /// Whether the paper's setting is one of this panel's cells.
    fn has_paper(&self) -> bool {
        self.series.iter().any(|(_, _, _, paper)| paper.is_some())
    }
}

/// Whether `fig` makes small multiples (two or more keys tell its series apart).
fn faceted(fig: &SweepFigure) -> bool {
    fig.series.first().is_some_and(|(c, _)| c.len() >= 2)
}

/// What is the same in every cell, in words ("scenario two_humans_equal, every human's speed
/// 0.03 m/s"); empty when nothing is.
pub(crate) fn fixed_text(fig: &SweepFigure) -> String {
    let mut fixed = describe(&fig.fixed);
    fixed.extend(held_speeds(fig));
    fig.humans(fixed.join(", "))
}

/// The speeds of the humans no key sweeps or holds, as their scenario's file sets them ("H1's
/// speed 0.06 m/s (two_humans_fast_b.toml)"), so that a figure of H2's speed says H1's: a speed
/// is named once, with every file that sets it so.
fn held_speeds(fig: &SweepFigure) -> Vec<String> {
    let keys: Vec<&str> = std::iter::once(fig.x.as_str())
        .chain(fig.fixed.iter().map(|(k, _)| k.as_str()))
        .chain(
            fig.series
                .iter()
                .flat_map(|(c, _)| c.iter().map(|(k, _)| k.as_str())),
        )
        .collect();
    let mut held: Vec<(String, Vec<&str>)> = Vec::new();
    for (file, s) in fig.scenarios.iter().filter_map(|(_, f)| f.as_ref()) {
        for h in &s.humans {
            let key = format!("human.{}.speed", h.name);
            if keys.iter().any(|k| *k == key || *k == "human.*.speed") {
                continue;
            }
            let said = words(&key, &h.speed.to_string());
            match held.iter_mut().find(|(w, _)| *w == said) {
                Some((_, files)) => files.push(file),
                None => held.push((said, vec![file])),
            }
        }
    }
    held.into_iter()
        .map(|(said, files)| format!("{said} ({})", files.join(", ")))
        .collect()
}

/// The notes of a whole sweep figure: trials, intervals, the paper's setting, and (for small
/// multiples: a figure of one panel says it in its caption) what is the same in every cell.
pub(crate) fn figure_notes(fig: &SweepFigure) -> Vec<String> {
    let per = fig.trials_text();
    // An interval that a marker hides, from the data: the first cell with no trial counted.
    let hidden = fig
        .series
        .iter()
        .flat_map(|(_, p)| p)
        .find(|p| p.count == 0)
        .map(|p| format!(" (at 0 of {}: 0–{:.3})", p.trials, p.hi))
        .unwrap_or_default();
    let mut notes = vec![format!(
        "{per}. A point is drawn at each value a cell ran at, with its 95 % Wilson interval as a bar outside the marker; an interval with no bar lies within its marker{hidden}. No lines join the points, as nothing was measured between them. Series that coincide show as nested markers."
    )];
    notes.extend(paper_note(fig, "Shaded"));
    notes.extend(noise_note(fig));
    notes.extend(unfound_note(fig));
    if faceted(fig) {
        notes.extend(same_note(fig));
    } else {
        notes.extend(steps_note(fig));
    }
    notes.into_iter().map(|n| fig.humans(n)).collect()
}

/// Where each series' rate crosses one half between neighbouring samples, read from the data:
/// "Where the rate crosses 0.5, in midpoint t of q(d) (m): slope β of q(d) 5 1/m from 0.00 at
/// 0.1 to 1.00 at 0.15; …"; none when no series crosses it.
pub(crate) fn steps_note(fig: &SweepFigure) -> Option<String> {
    let mut parts: Vec<String> = Vec::new();
    for (cell, points) in &fig.series {
        let steps: Vec<String> = points
            .windows(2)
            .filter(|w| (w[0].rate - 0.5) * (w[1].rate - 0.5) < 0.0 || w[1].rate == 0.5)
            .map(|w| {
                format!(
                    "from {:.2} at {} to {:.2} at {}",
                    w[0].rate, w[0].x, w[1].rate, w[1].x
                )
            })
            .collect();
        if !steps.is_empty() {
            let name = name_of(&named_keys(fig, cell, cell));
            parts.push(format!("{name} {}", steps.join(", ")));
        }
    }
    (!parts.is_empty()).then(|| {
        format!(
            "Where the rate crosses 0.5, in {}: {}.",
            labels::axis(&fig.x),
            parts.join("; ")
        )
    })
}

/// The keys of the series holding the paper's cell, if one does.
fn paper_cell(fig: &SweepFigure) -> Option<&[(String, String)]> {
    fig.series
        .iter()
        .find(|(cell, points)| at_paper(points, paper_x(fig, cell)).is_some())
        .map(|(cell, _)| cell.as_slice())
}

/// "The same in every cell: …", but for the keys [`paper_note`] already names as not the
/// paper's; none when nothing is left.
pub(crate) fn same_note(fig: &SweepFigure) -> Option<String> {
    let said = |k: &str, v: &str| {
        paper_cell(fig).is_some_and(|cell| {
            paper_value(scenario_of(fig, cell), k).is_some_and(|p| !is_paper(v, &p))
        })
    };
    let kept: Vec<(String, String)> = fig
        .fixed
        .iter()
        .filter(|(k, v)| !said(k, v))
        .cloned()
        .collect();
    let mut rest = describe(&kept);
    rest.extend(held_speeds(fig));
    (!rest.is_empty()).then(|| format!("The same in every cell: {}.", rest.join(", ")))
}

/// Whether `key` is a human's speed (or every human's), whose paper value is its scenario's.
fn is_speed(key: &str) -> bool {
    key.starts_with("human.") && key.ends_with(".speed")
}

/// What the shading (`how`: "Shaded", or the grid's "Framed") marks: the paper's values of the
/// keys shown, and those of the keys held fixed that differ from the paper's, with the paper's
/// figure whose speeds they are and the scenario file they were read from (the paper cited, not
/// the project's own notes).
pub(crate) fn paper_note(fig: &SweepFigure, how: &str) -> Option<String> {
    let cell = paper_cell(fig)?;
    let scenario = scenario_of(fig, cell);
    let mut shown = vec![(fig.x.as_str(), paper_value(scenario, &fig.x)?)];
    for (k, _) in cell {
        if let Some(v) = paper_value(scenario, k).filter(|_| labels::matters(k, cell)) {
            shown.push((k.as_str(), v));
        }
    }
    let shown: Vec<(String, String)> = shown.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
    let named = describe(&shown);
    let differ = differ(fig);
    let speeds =
        shown.iter().any(|(k, _)| is_speed(k)) || differ.iter().any(|(k, _, _)| is_speed(k));
    let differ = match differ.as_slice() {
        [] => String::new(),
        d => {
            let at: Vec<String> = d
                .iter()
                .map(|(k, v, p)| format!("{} (the paper's: {p})", words(k, v)))
                .collect();
            format!(
                " But it ran at {}: the paper's in the keys named only.",
                at.join(", ")
            )
        }
    };
    // Where the paper's speeds came from: the scenario's own file.
    let source = match scenario_name(fig, cell).and_then(|n| fig.found(n)) {
        Some((file, s)) if speeds => format!(
            " (the humans' speeds of paper figure {}, as {file} sets them)",
            captions::paper_figure(s).unwrap_or_default()
        ),
        _ => String::new(),
    };
    let note = format!(
        "{how}: the paper's values{source}, {}.{differ}",
        named.join(", ")
    );
    Some(note)
}

/// For a figure with a human's speed among its keys, the scenarios whose file was not found, so
/// that their paper's speeds could not be marked.
pub(crate) fn unfound_note(fig: &SweepFigure) -> Option<String> {
    let mut keys = std::iter::once(fig.x.as_str())
        .chain(fig.fixed.iter().map(|(k, _)| k.as_str()))
        .chain(
            fig.series
                .iter()
                .flat_map(|(c, _)| c.iter().map(|(k, _)| k.as_str())),
        );
    if !keys.any(is_speed) {
        return None;
    }
    let missing: Vec<&str> = fig
        .scenarios
        .iter()
        .filter(|(_, f)| f.is_none())
        .map(|(n, _)| n.as_str())
        .collect();
    (!missing.is_empty()).then(|| {
        format!(
            "The paper's speeds are not marked for {}: no file of that scenario (NAME.toml or scenarios/NAME.toml) in the sweep file's folder, a folder above it or the current folder.",
            missing.join(", ")
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where not every sample can be labelled, the labels are round values (the paper's 0.08
    /// among them), not every k-th sample from the first (0.060, 0.066, … skipping 0.080).
    #[test]
    fn thinned_ticks_are_round_values() {
        let xs: Vec<f64> = (0..=20).map(|i| 0.06 + 0.002 * f64::from(i)).collect();
        let ticks = round_ticks(&xs, 0.002, 3, None);
        assert_eq!(round_ticks(&xs, 0.002, 3, Some(0.08)), ticks);
        let want = [0.06, 0.07, 0.08, 0.09, 0.1];
        assert_eq!(ticks.len(), want.len(), "{ticks:?}");
        for (t, w) in ticks.iter().zip(want) {
            assert!((t - w).abs() < 1e-9, "{ticks:?}");
        }
        // Every tick is a sampled value, and every sample is labelled where all fit.
        assert!(ticks.iter().all(|t| xs.contains(t)));
        assert_eq!(round_ticks(&xs, 0.002, 1, None), xs);
        // The paper's t = 0.25 among samples every 0.05: labelled, in steps of 0.1 from it.
        let ts: Vec<f64> = (1..=12).map(|i| 0.05 * f64::from(i)).collect();
        let from = round_ticks(&ts, 0.05, 2, Some(0.25));
        assert_eq!(from.len(), 6, "{from:?}");
        assert!(from.iter().any(|t| (t - 0.25).abs() < 1e-9), "{from:?}");
        assert!(from.iter().all(|t| ts.contains(t)));
        // No two round values among the samples: every k-th sample instead.
        let odd = [0.013, 0.017, 0.021, 0.029];
        assert_eq!(round_ticks(&odd, 0.004, 2, None), vec![0.013, 0.021]);
    }

    /// The widest mark with its outline takes at most MARK_SHARE of the spacing, so that marks
    /// at neighbouring samples never touch, and full size where there is room.
    #[test]
    fn marks_leave_room_between_neighbours() {
        for spacing in [60.0, 100.0, 150.0, 200.0] {
            let outer = 2.0 * widest() * mark_fit(spacing);
            assert!(outer <= MARK_SHARE * spacing + 1e-9, "{spacing}: {outer}");
        }
        assert_eq!(mark_fit(1000.0), 1.0);
    }

    /// The step of each series is read from its points: where the rate crosses one half
    /// between neighbours, both ways; a series that never crosses it is left out.
    #[test]
    fn the_step_is_read_from_the_data() {
        let pt = |x: f64, rate: f64| Point {
            x,
            count: (rate * 10.0) as u64,
            trials: 10,
            rate,
            lo: 0.0,
            hi: 1.0,
        };
        let beta = |v: &str| vec![("layer.beta".to_string(), v.to_string())];
        let fig = SweepFigure {
            name: "s".into(),
            file: "s.csv".into(),
            x: "layer.t".into(),
            y: "humans_harmed.0".into(),
            series: vec![
                (beta("5"), vec![pt(0.1, 0.0), pt(0.2, 0.1), pt(0.3, 1.0)]),
                (beta("10"), vec![pt(0.1, 1.0), pt(0.2, 0.0)]),
                (beta("20"), vec![pt(0.1, 0.0), pt(0.2, 0.4)]),
            ],
            fixed: Vec::new(),
            scenarios: Vec::new(),
        };
        let note = steps_note(&fig).unwrap();
        assert!(note.contains("from 0.10 at 0.2 to 1.00 at 0.3"), "{note}");
        assert!(note.contains("from 1.00 at 0.1 to 0.00 at 0.2"), "{note}");
        assert_eq!(note.matches(" from ").count(), 2, "{note}");
        assert!(figure_notes(&fig).contains(&note));
        let flat = SweepFigure {
            series: vec![(beta("5"), vec![pt(0.1, 0.0), pt(0.2, 0.2)])],
            ..fig
        };
        assert_eq!(steps_note(&flat), None);
    }

    /// Nested marks stay open: each outline's inner edge clears the outer edge of the one inside
    /// it by a stroke at full size, and as every size and stroke scales together, at any size
    /// whose stroke is not held at its least.
    #[test]
    fn nested_marks_leave_a_stroke_between_outlines() {
        // The circle's and the square's inner edge (the square's at the middle of its sides).
        let inner_edge = |n: Nest| n.size() - STROKE / 2.0;
        // How far the outline reaches from the centre in any direction (a triangle's mitred
        // apex a stroke past its corner; a square's corner √2 its half side).
        let outer = |n: Nest| match n {
            Nest::Triangle => n.size() + STROKE,
            _ => n.size() + STROKE / 2.0,
        };
        let nest = [Nest::Triangle, Nest::Ring, Nest::Square];
        for w in nest.windows(2) {
            assert!(w[0].rank() < w[1].rank());
            assert!(
                inner_edge(w[1]) - outer(w[0]) >= STROKE - 1e-9,
                "{:?} in {:?}",
                w[0],
                w[1]
            );
        }
        // Each series' shape is its legend's, and the nest's widest is the square.
        let c = plotters::style::RGBColor(0, 0, 0);
        assert_eq!(Nest::of(0).mark(c), Mark::Ring(c));
        assert_eq!(Nest::of(4).mark(c), Mark::HollowSquare(c));
        assert_eq!(Nest::of(2).mark(c), Mark::HollowTriangle(c));
        assert_eq!(widest(), outer(Nest::Square));
        assert_eq!((stroke(1.0), stroke(0.5), stroke(0.1)), (6, 3, 2));
    }

    /// One formatter for a value everywhere: numbers as the axes write them, generations as the
    /// composites' subtitles name them.
    #[test]
    fn values_read_as_the_axes_and_captions_write_them() {
        assert_eq!(words("layer.beta", "5.0"), words("layer.beta", "5"));
        assert!(
            words("layer.beta", "5.0").contains(" 5 "),
            "{}",
            words("layer.beta", "5.0")
        );
        assert_eq!(words("noise.speed", "0.0"), words("noise.speed", "0"));
        assert_eq!(words("layer.generation", "single"), "single targets");
        let cell = |g: &str, n: &str| {
            vec![
                ("layer.generation".to_string(), g.to_string()),
                ("layer.plan_length".to_string(), n.to_string()),
            ]
        };
        assert_eq!(describe(&cell("plan", "2")), ["plans of 2 targets"]);
        assert_eq!(
            describe(&cell("plan", "1")),
            ["plans of 1 target (single targets)"]
        );
        assert_eq!(
            describe(&[("layer.generation".to_string(), "plan".to_string())]),
            ["plans"]
        );
    }

    /// A sweep holding the speed noise off says that is not the paper's.
    #[test]
    fn no_speed_noise_is_not_the_papers() {
        assert_eq!(paper_value(None, "noise.speed").as_deref(), Some("0.1"));
        assert!(!is_paper("0.0", "0.1"));
    }

    /// A human's paper speed is its scenario's own, and only of a scenario tagged as one of the
    /// paper's experiments; every human's only where all walk at one speed.
    #[test]
    fn the_papers_speeds_are_the_scenarios_own() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let load = |n: &str| {
            crate::scenario::load(&dir.join(format!("{n}.toml")))
                .unwrap()
                .scenario
        };
        let mut fast = load("two_humans_fast_b");
        assert_eq!(
            paper_value(Some(&fast), "human.H2.speed").as_deref(),
            Some("0.08")
        );
        assert_eq!(paper_value(Some(&fast), "human.*.speed"), None);
        let equal = load("two_humans_equal");
        assert_eq!(
            paper_value(Some(&equal), "human.*.speed").as_deref(),
            Some("0.06")
        );
        fast.humans[1].speed = 0.07;
        assert_eq!(
            paper_value(Some(&fast), "human.H2.speed").as_deref(),
            Some("0.07")
        );
        // Not one of the paper's experiments: no paper speed.
        fast.description = fast.description.replace("paper figure", "figure");
        assert_eq!(paper_value(Some(&fast), "human.H2.speed"), None);
        assert_eq!(paper_value(None, "human.H2.speed"), None);
        assert_eq!(paper_value(None, "layer.t").as_deref(), Some("0.25"));
        assert!(is_paper("10.0", "10") && !is_paper("5.0", "10") && is_paper("asimov", "asimov"));
        // The paper's point: the sample written 0.08 or summed to it, not its neighbour.
        let pt = |x: f64| Point {
            x,
            count: 0,
            trials: 1,
            rate: 0.0,
            lo: 0.0,
            hi: 1.0,
        };
        let points = [pt(0.06 + 0.02), pt(0.082)];
        assert_eq!(
            at_paper(&points, Some(0.08)).map(|p| p.x),
            Some(0.06 + 0.02)
        );
        assert_eq!(at_paper(&points, Some(0.09)), None);
        assert_eq!(at_paper(&points, None), None);
    }
}

//! A sweep's outcome rate against one swept key (the planner's reach, the paper's sensitivity to
//! β and t): a point where a cell ran, with its 95 % Wilson interval, and nothing in between,
//! since nothing was measured there. With two or more keys telling the series apart, the first
//! makes small multiples (one panel per value, e.g. per rule set) and the rest the series within
//! a panel; series that coincide stay visible as nested markers of different shapes and sizes,
//! never as points moved off the values they were measured at. Ticks sit at sampled values.
//! Axis and legend name the keys in words with units ([`super::labels`]); a key that does not
//! matter in a series (a plan's length under the paper's rule) is left out of its name, and
//! series that then coincide are drawn once.

use plotters::style::Color;

use super::labels;
use super::layout::{self, Area, Axis, Entry, Mark, Panel, entry, rgb};
use super::palette::Role;
use super::sweep::{Point, SweepFigure};
use crate::error::Result;

/// One panel of a sweep figure: the series of one value of the first `by` key (or all series).
pub(crate) struct SweepPanel<'f> {
    fig: &'f SweepFigure,
    /// The panel's caption ("rule set asimov"; empty for a figure of one panel).
    title: String,
    /// Series to draw: their style index, names and points.
    series: Vec<(usize, String, &'f [Point])>,
    /// Series left out as identical to one drawn.
    merged: Vec<String>,
    /// Every swept value of x over the whole figure.
    xs: Vec<f64>,
}

/// The series marks, nested when they coincide: a filled dot inside a hollow square inside a
/// hollow triangle; their intervals' caps differ in width too.
fn style(i: usize) -> (Mark, f64, i32) {
    let c = rgb(Role::Series(i));
    match i % 3 {
        0 => (Mark::Dot(c), 0.95, 14),
        1 => (Mark::HollowSquare(c), 1.45, 30),
        _ => (Mark::HollowTriangle(c), 2.1, 46),
    }
}

fn name_of(cell: &[(String, String)]) -> String {
    let parts: Vec<String> = cell
        .iter()
        .filter(|(k, _)| labels::matters(k, cell))
        .map(|(k, v)| labels::value(k, v))
        .collect();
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
    let facet = fig.series.first().is_some_and(|(c, _)| c.len() >= 2);
    let mut xs: Vec<f64> = fig
        .series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|p| p.x))
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let mut out: Vec<SweepPanel> = Vec::new();
    let mut styles: Vec<String> = Vec::new();
    for (cell, points) in &fig.series {
        let (title, rest) = if facet {
            (labels::value(&cell[0].0, &cell[0].1), &cell[1..])
        } else {
            (String::new(), &cell[..])
        };
        // A key that matters only with another (plan length with plans) is judged on the
        // whole cell.
        let kept: Vec<(String, String)> = rest
            .iter()
            .filter(|(k, _)| labels::matters(k, cell))
            .cloned()
            .collect();
        let name = name_of(&kept);
        let full = {
            let v: Vec<String> = cell.iter().map(|(k, v)| labels::value(k, v)).collect();
            v.join(", ")
        };
        let panel = match out.iter_mut().find(|p| p.title == title) {
            Some(p) => p,
            None => {
                out.push(SweepPanel {
                    fig,
                    title: title.clone(),
                    series: Vec::new(),
                    merged: Vec::new(),
                    xs: xs.clone(),
                });
                out.last_mut().expect("pushed")
            }
        };
        match panel.series.iter().find(|(_, n, _)| *n == name) {
            Some((_, _, p)) if same(p, points) => panel.merged.push(full),
            found => {
                let name = if found.is_some() { full } else { name };
                let i = match styles.iter().position(|s| *s == name) {
                    Some(i) => i,
                    None => {
                        styles.push(name.clone());
                        styles.len() - 1
                    }
                };
                panel.series.push((i, name, points));
            }
        }
    }
    out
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
        Axis {
            ticks: all.ticks.into_iter().step_by(k).collect(),
            ..all
        }
    }
}

impl Panel for SweepPanel<'_> {
    fn caption(&self) -> String {
        if self.title.is_empty() {
            let what = super::sweep::describe_outcome(&self.fig.y);
            let what = what[..1].to_uppercase() + &what[1..];
            format!("{what}, against {}", labels::name(&self.fig.x))
        } else {
            self.title.clone()
        }
    }

    fn chart_height(&self, width: u32) -> u32 {
        (width * 11 / 20).max(1100)
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let (w, _) = area.dim_in_pixel();
        let chart = layout::axes(
            area,
            &self.x_axis(w),
            &Axis::nice(-0.04..1.04, 5, "fraction of trials"),
        )?;
        // Widest marks first, so that a smaller one coinciding with it is drawn inside it.
        let mut order: Vec<&(usize, String, &[Point])> = self.series.iter().collect();
        order.sort_by_key(|(i, _, _)| std::cmp::Reverse(*i % 3));
        for (i, _, points) in order {
            let (mark, scale, cap) = style(*i);
            let c = rgb(Role::Series(*i));
            for p in points.iter() {
                let (x, lo) = layout::to_area(area, &chart, (p.x, p.lo));
                let (_, hi) = layout::to_area(area, &chart, (p.x, p.hi));
                for seg in [
                    [(x, lo), (x, hi)],
                    [(x - cap, lo), (x + cap, lo)],
                    [(x - cap, hi), (x + cap, hi)],
                ] {
                    area.draw(&plotters::element::PathElement::new(seg, c.stroke_width(5)))
                        .map_err(layout::draw_err)?;
                }
                layout::mark_at(area, &chart, (p.x, p.rate), mark, scale)?;
            }
        }
        Ok(())
    }

    fn legend(&self) -> Vec<Entry> {
        self.series
            .iter()
            .map(|(i, name, _)| entry(style(*i).0, name.clone()))
            .collect()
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

/// The notes of a whole sweep figure: trials, intervals, what is the same in every cell.
pub(crate) fn figure_notes(fig: &SweepFigure) -> Vec<String> {
    let trials: Vec<u64> = fig
        .series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|p| p.trials))
        .collect();
    let (tmin, tmax) = (
        trials.iter().copied().min().unwrap_or(0),
        trials.iter().copied().max().unwrap_or(0),
    );
    let per = if tmin == tmax {
        format!("{tmin} trials a cell")
    } else {
        format!("{tmin}–{tmax} trials a cell")
    };
    let mut notes = vec![format!(
        "{per}; a point at each value a cell ran at, with its 95 % Wilson interval (bars); no lines, as nothing was measured between the points. Coinciding series show as nested markers."
    )];
    if !fig.fixed.is_empty() {
        let fixed: Vec<String> = fig.fixed.iter().map(|(k, v)| labels::value(k, v)).collect();
        notes.push(format!("The same in every cell: {}.", fixed.join(", ")));
    }
    notes
}

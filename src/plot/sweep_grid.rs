//! A sweep's rate as a grid of cells (`plot SWEEP.csv --grid`): the swept key `--x` across, the
//! last `--by` key up, one panel per value of the other `--by` keys. A cell is drawn exactly
//! where one ran, its colour its rate on a colour-blind-safe sequential scale (viridis, dark for
//! 0, yellow for 1) and its number the trials with the outcome, so that a rate of 1 of 200 is not
//! read as 0; nothing where no cell ran. For rates that jump between 0 and 1 (the sensitivity
//! sweep), where markers at 0 and 1 say less than a map of where each holds. The paper's own cell
//! is framed.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::labels;
use super::layout::{self, Area, Axis, Entry, Mark, Panel, Title, entry};
use super::sweep::{Point, SweepFigure, number};
use super::sweep_rates;
use crate::error::{Error, Result};

/// The viridis scale at nine evenly spaced stops (matplotlib's `viridis`, 0 to 1).
const VIRIDIS: [(u8, u8, u8); 9] = [
    (0x44, 0x01, 0x54),
    (0x47, 0x2D, 0x7B),
    (0x3B, 0x52, 0x8B),
    (0x2C, 0x72, 0x8E),
    (0x21, 0x91, 0x8C),
    (0x28, 0xAE, 0x80),
    (0x5E, 0xC9, 0x62),
    (0xAD, 0xDC, 0x30),
    (0xFD, 0xE7, 0x25),
];

/// A cell's 95 % Wilson interval in whole per cent ("0–2%", no space before the sign): short
/// enough for a cell at print size with air either side, where "0.000–0.019" would not fit.
fn interval(p: &Point) -> String {
    let pc = |v: f64| (v * 100.0).round();
    format!("{}–{}%", pc(p.lo), pc(p.hi))
}

/// The colour of a rate in [0, 1]: viridis, linear between its stops.
fn colour(rate: f64) -> RGBColor {
    let r = rate.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (r.floor() as usize).min(VIRIDIS.len() - 2);
    let f = r - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |u: u8, v: u8| (f64::from(u) + (f64::from(v) - f64::from(u)) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Whether text on `c` is better white than black (the darker half of the scale).
fn dark(c: RGBColor) -> bool {
    0.299 * f64::from(c.0) + 0.587 * f64::from(c.1) + 0.114 * f64::from(c.2) < 140.0
}

/// The rates the key can show: of these, those nearest a cell's rate (so that a key of a grid
/// whose rates are all 0 or 1 shows those two, not 0.25, 0.5 and 0.75 that never occur).
const KEY: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

/// The stops of [`KEY`] nearest some cell's rate in `rates`, in order.
fn key_stops(rates: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut used = [false; KEY.len()];
    for r in rates {
        let (i, _) = KEY
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - r).abs().total_cmp(&(b.1 - r).abs()))
            .unwrap_or((0, &0.0));
        used[i] = true;
    }
    KEY.iter()
        .zip(used)
        .filter(|(_, u)| *u)
        .map(|(k, _)| *k)
        .collect()
}

/// A row's height, in drawing units: two lines of text (the count and its interval) clear of the
/// paper's frame inside the cell.
const ROW: u32 = 260;

/// The paper's cell's frame width.
const FRAME: u32 = 16;

/// One panel: the cells of one value of the `--by` keys before the last.
struct GridPanel<'f> {
    /// Its caption: those keys' values in words (empty with a single `--by` key).
    title: String,
    /// The rows' values of the last `--by` key, bottom to top, as written.
    rows: Vec<String>,
    /// The cells: row index and point, and whether it is the paper's.
    cells: Vec<(usize, &'f Point, bool)>,
    /// Every swept x of the figure, in order (the columns).
    xs: Vec<f64>,
    /// The last `--by` key.
    key: String,
    /// The swept key across.
    x_key: String,
    /// The stops the key shows: those nearest a rate of the figure's cells ([`key_stops`]).
    stops: Vec<f64>,
    /// The legend's name of the paper's frame ([`sweep_rates::paper_entry`]).
    paper_entry: String,
}

impl GridPanel<'_> {
    fn column(&self, x: f64) -> f64 {
        self.xs.iter().position(|v| *v == x).unwrap_or(0) as f64
    }
}

impl Panel for GridPanel<'_> {
    fn caption(&self) -> String {
        self.title.clone()
    }

    fn chart_height(&self, _width: u32) -> u32 {
        // Tall enough for the y axis's title beside the rows.
        let title = super::font::width(&labels::axis(&self.key), layout::LABEL) + 80.0;
        (self.rows.len() as u32 * ROW).max(title.ceil() as u32)
            + layout::X_AREA
            + 2 * layout::MARGIN
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let (w, _) = area.dim_in_pixel();
        let n = self.xs.len();
        let at: Vec<f64> = (0..n).map(|i| i as f64).collect();
        // Every column labelled where the labels fit, else round values among them.
        let widest = self
            .xs
            .iter()
            .map(|x| super::font::width(&x.to_string(), layout::TEXT))
            .fold(0.0, f64::max);
        let room = f64::from(w.saturating_sub(layout::Y_AREA + 3 * layout::MARGIN));
        let k = ((widest + 30.0) * n as f64 / room.max(1.0)).ceil().max(1.0) as usize;
        let step = self
            .xs
            .windows(2)
            .map(|p| p[1] - p[0])
            .fold(f64::INFINITY, f64::min);
        let shown = sweep_rates::round_ticks(&self.xs, step, k, None);
        let mut x = Axis::at(-0.5..n as f64 - 0.5, &at, labels::axis(&self.x_key));
        x.ticks = at
            .iter()
            .zip(&self.xs)
            .filter(|(_, v)| shown.contains(v))
            .map(|(i, v)| (*i, v.to_string()))
            .collect();
        let m = self.rows.len();
        let y = Axis {
            range: -0.5..m as f64 - 0.5,
            ticks: self
                .rows
                .iter()
                .enumerate()
                .map(|(j, v)| (j as f64, number(v)))
                .collect(),
            desc: labels::axis(&self.key),
        };
        let chart = layout::axes(area, &x, &y)?;
        let to = |p: (f64, f64)| layout::to_area(area, &chart, p);
        let centred = Pos::new(HPos::Center, VPos::Center);
        for (j, p, _) in &self.cells {
            let (i, j) = (self.column(p.x), *j as f64);
            let c = colour(p.rate);
            let (x0, y0) = to((i - 0.5, j + 0.5));
            let (x1, y1) = to((i + 0.5, j - 0.5));
            area.draw(&Rectangle::new([(x0, y0), (x1, y1)], c.filled()))
                .map_err(layout::draw_err)?;
            outline(area, [(x0, y0), (x1, y1)], WHITE, 4)?;
            let ink = if dark(c) { WHITE } else { BLACK };
            let style = layout::font(layout::TEXT).color(&ink).pos(centred);
            // The count over its 95 % Wilson interval, one line each about the cell's centre.
            let (cx, cy) = to((i, j));
            let half = (layout::TEXT * layout::LINE / 2.0).round() as i32;
            area.draw_text(&p.count.to_string(), &style, (cx, cy - half))
                .map_err(layout::draw_err)?;
            area.draw_text(&interval(p), &style, (cx, cy + half))
                .map_err(layout::draw_err)?;
        }
        for (j, p, paper) in &self.cells {
            if !paper {
                continue;
            }
            let (i, j) = (self.column(p.x), *j as f64);
            let (x0, y0) = to((i - 0.5, j + 0.5));
            let (x1, y1) = to((i + 0.5, j - 0.5));
            // Black outside, white inside: visible on either end of the scale.
            let h = FRAME as i32 / 2;
            for (inset, c) in [(h, BLACK), (FRAME as i32 + h, WHITE)] {
                let corners = [(x0 + inset, y0 + inset), (x1 - inset, y1 - inset)];
                outline(area, corners, c, FRAME)?;
            }
        }
        Ok(())
    }

    fn legend(&self) -> Vec<Entry> {
        let mut v: Vec<Entry> = self
            .stops
            .iter()
            .map(|r| entry(Mark::Bar(colour(*r)), format!("rate {r}")))
            .collect();
        if self.cells.iter().any(|(_, _, paper)| *paper) {
            v.push(entry(
                Mark::HollowSquare(BLACK),
                format!("{} (framed)", self.paper_entry),
            ));
        }
        v
    }

    fn legend_by_rows(&self) -> bool {
        true
    }
}

/// A rectangle's outline `width` wide (the SVG backend draws a `Rectangle`'s at one unit).
fn outline(
    area: &Area,
    [(x0, y0), (x1, y1)]: [(i32, i32); 2],
    c: RGBColor,
    width: u32,
) -> Result<()> {
    let path = [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)];
    area.draw(&PathElement::new(path, c.stroke_width(width)))
        .map_err(layout::draw_err)
}

/// The grid figure of `fig` under `title`: panels of one column, two columns wide, a shared key.
pub(crate) fn figure(fig: &SweepFigure, title: &Title) -> Result<String> {
    let Some(key) = fig
        .series
        .first()
        .and_then(|(c, _)| c.last())
        .map(|(k, _)| k.clone())
    else {
        return Err(Error::flag(
            "--grid",
            format!(
                "--grid draws the last --by key up the grid: name one besides --x {}",
                fig.x
            ),
        ));
    };
    let xs = fig.xs();
    let stops = key_stops(
        fig.series
            .iter()
            .flat_map(|(_, p)| p.iter().map(|p| p.rate)),
    );
    let paper_entry = sweep_rates::paper_entry(fig);
    let mut panels: Vec<GridPanel> = Vec::new();
    for (cell, points) in &fig.series {
        let (head, last) = cell.split_at(cell.len() - 1);
        let title = fig.humans(sweep_rates::describe(head).join(", "));
        let i = match panels.iter().position(|p| p.title == title) {
            Some(i) => i,
            None => {
                panels.push(GridPanel {
                    title,
                    rows: Vec::new(),
                    cells: Vec::new(),
                    xs: xs.clone(),
                    key: key.clone(),
                    x_key: fig.x.clone(),
                    stops: stops.clone(),
                    paper_entry: paper_entry.clone(),
                });
                panels.len() - 1
            }
        };
        let panel = &mut panels[i];
        let value = &last[0].1;
        // The series come in order of value (sweep::read), so rows go bottom to top.
        let j = match panel.rows.iter().position(|r| r == value) {
            Some(j) => j,
            None => {
                panel.rows.push(value.clone());
                panel.rows.len() - 1
            }
        };
        let paper = sweep_rates::at_paper(points, sweep_rates::paper_x(fig, cell));
        for p in points {
            let is_paper = paper.is_some_and(|q| std::ptr::eq(q, p));
            panel.cells.push((j, p, is_paper));
        }
    }
    let mut cells = layout::lettered(&panels);
    if let [(letter, _)] = cells.as_mut_slice() {
        *letter = None;
    }
    let svg = layout::shared(title, &cells, &notes(fig), (layout::DOUBLE, 1))?;
    Ok(svg)
}

/// The grid's notes: what a cell shows, its interval, the paper's cell, where each row turns.
fn notes(fig: &SweepFigure) -> Vec<String> {
    let points: Vec<&Point> = fig.series.iter().flat_map(|(_, p)| p).collect();
    let per = fig.trials_text();
    let example = points
        .iter()
        .find(|p| p.count == 0)
        .or(points.first())
        .map(|p| format!(" (at {} of {}: {:.3}–{:.3})", p.count, p.trials, p.lo, p.hi))
        .unwrap_or_default();
    let mut notes = vec![format!(
        "{per}; a cell is drawn at each pair of values that ran, and none elsewhere. A cell's colour is its rate of {}; the number in it is how many of its trials had that outcome, and the line under that number is the rate's 95 % Wilson interval in whole per cent (the sweep file gives it to three places{example}).",
        super::sweep::describe_outcome(&fig.y)
    )];
    notes.extend(sweep_rates::paper_note(fig, "Framed"));
    notes.extend(sweep_rates::noise_note(fig));
    notes.extend(sweep_rates::unfound_note(fig));
    notes.extend(sweep_rates::same_note(fig));
    notes.extend(sweep_rates::steps_note(fig));
    notes.into_iter().map(|n| fig.humans(n)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scale runs from viridis's dark end to its yellow one, each channel between its stops,
    /// and the counts are white on the dark half, black on the light.
    #[test]
    fn rates_take_viridis_colours() {
        assert_eq!(colour(0.0), RGBColor(0x44, 0x01, 0x54));
        assert_eq!(colour(1.0), RGBColor(0xFD, 0xE7, 0x25));
        assert_eq!(colour(0.5), RGBColor(0x21, 0x91, 0x8C));
        assert_eq!(colour(-1.0), colour(0.0));
        let mid = colour(1.0 / 16.0);
        assert_eq!((mid.0, mid.1, mid.2), (0x46, 0x17, 0x68));
        assert!(dark(colour(0.0)) && !dark(colour(1.0)));
        assert_eq!(number("5.0"), "5");
        let cell = |count, lo, hi| Point {
            x: 0.0,
            count,
            trials: 200,
            rate: 0.0,
            lo,
            hi,
        };
        assert_eq!(interval(&cell(0, 0.0, 0.0188)), "0–2%");
        assert_eq!(interval(&cell(200, 0.9812, 1.0)), "98–100%");
        assert_eq!(number("asimov"), "asimov");
    }
}

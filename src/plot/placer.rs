//! The label placer: puts each label next to its point where it overprints no other label and no
//! marker, stays inside the plot and covers as little of the data as possible; a label that had
//! to go farther out is joined to its point by a thin leader line, so it is never read as
//! another point's.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::font;
use super::layout::{Chart, draw_err, font as font_of, shown};
use crate::error::Result;

/// The data points an optional label (a time mark's) may cover at most.
const OPTIONAL_COVER: usize = 2;

/// An axis-aligned box in backend units.
#[derive(Debug, Clone, Copy)]
struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Rect {
    fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }
}

/// Places labels in a chart (see the module's documentation).
pub(crate) struct Placer {
    bounds: Rect,
    /// Labels placed and markers: no label may overlap one.
    placed: Vec<Rect>,
    /// Data points a label should cover as few of as it can.
    obstacles: Vec<(f64, f64)>,
}

impl Placer {
    /// A placer for the plotting area of `chart`.
    pub(crate) fn new(chart: &Chart) -> Self {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        Placer {
            bounds: Rect {
                x0: f64::from(xr.start),
                y0: f64::from(yr.start),
                x1: f64::from(xr.end),
                y1: f64::from(yr.end),
            },
            placed: Vec::new(),
            obstacles: Vec::new(),
        }
    }

    fn px(chart: &Chart, p: (f64, f64)) -> (f64, f64) {
        let (x, y) = chart.backend_coord(&p);
        (f64::from(x), f64::from(y))
    }

    /// Marks the polyline through `points` (data units) as data to keep clear of.
    pub(crate) fn avoid_line(&mut self, chart: &Chart, points: &[(f64, f64)]) {
        let px: Vec<(f64, f64)> = points.iter().map(|p| Self::px(chart, *p)).collect();
        if let [one] = px.as_slice() {
            self.obstacles.push(*one);
        }
        for w in px.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            let steps = (len / 8.0).ceil().max(1.0) as usize;
            for k in 0..=steps {
                let f = k as f64 / steps as f64;
                self.obstacles
                    .push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
            }
        }
    }

    /// Marks a disc of `radius` backend units around `p` (data units) as data to keep clear of.
    pub(crate) fn avoid_disc(&mut self, chart: &Chart, p: (f64, f64), radius: f64) {
        let (x, y) = Self::px(chart, p);
        let n = (radius / 6.0).ceil() as i32;
        for i in -n..=n {
            for j in -n..=n {
                let (dx, dy) = (f64::from(i) * 6.0, f64::from(j) * 6.0);
                if dx * dx + dy * dy <= radius * radius {
                    self.obstacles.push((x + dx, y + dy));
                }
            }
        }
    }

    /// Marks a marker of `half` backend units each way around `p` (data units): no label may
    /// overprint it (and it counts as data too).
    pub(crate) fn avoid_marker(&mut self, chart: &Chart, p: (f64, f64), half: f64) {
        let (x, y) = Self::px(chart, p);
        self.placed.push(Rect {
            x0: x - half,
            y0: y - half,
            x1: x + half,
            y1: y + half,
        });
        self.avoid_disc(chart, p, half);
    }

    /// Draws `text` next to `at` (data units), `gap` backend units away, on the side where it
    /// covers least, with a leader line when it had to go farther than twice `gap`; returns
    /// whether it found a place clear of other labels and markers.
    pub(crate) fn label(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        size: f64,
        fill: &RGBColor,
        gap: f64,
    ) -> Result<bool> {
        self.place(chart, at, text, size, fill, gap, true)
    }

    /// As [`Placer::label`], but draws nothing where no clear place is found near the point
    /// (for optional labels such as time marks).
    pub(crate) fn label_if_clear(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        size: f64,
        fill: &RGBColor,
        gap: f64,
    ) -> Result<bool> {
        self.place(chart, at, text, size, fill, gap, false)
    }

    #[allow(clippy::too_many_arguments)]
    fn place(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        size: f64,
        fill: &RGBColor,
        gap: f64,
        always: bool,
    ) -> Result<bool> {
        let text = shown(text);
        let (ax, ay) = Self::px(chart, at);
        let (w, h) = (font::width(&text, size), size);

        // Right, left, above, below, the diagonals; above and below also slid sideways (a long
        // label near an edge still fits); then the same farther out.
        let rings: &[f64] = if always {
            &[1.0, 2.0, 3.5, 5.0, 7.0]
        } else {
            &[1.0, 2.0]
        };
        let mut candidates = Vec::new();
        for k in rings {
            let d = gap * k;
            candidates.extend([
                (d, -h / 2.0, *k),
                (-d - w, -h / 2.0, *k),
                (-w / 2.0, -d - h, *k),
                (-w / 2.0, d, *k),
                (d * 0.7, -d * 0.7 - h, *k),
                (-d * 0.7 - w, -d * 0.7 - h, *k),
                (d * 0.7, d * 0.7, *k),
                (-d * 0.7 - w, d * 0.7, *k),
                (-gap * 0.5, -d - h, *k),
                (gap * 0.5 - w, -d - h, *k),
                (-gap * 0.5, d, *k),
                (gap * 0.5 - w, d, *k),
            ]);
        }
        let pad = size * 0.15;
        let rect = |dx: f64, dy: f64| Rect {
            x0: ax + dx,
            y0: ay + dy,
            x1: ax + dx + w,
            y1: ay + dy + h,
        };
        let b = self.bounds;
        // A label is kept inside the plot: one that fits nowhere near its point is slid in.
        let inside = |(dx, dy): (f64, f64)| -> (f64, f64) {
            let r = rect(dx, dy);
            let sx = slide_into(r.x0, r.x1, b.x0, b.x1);
            let sy = slide_into(r.y0, r.y1, b.y0, b.y1);
            (dx + sx, dy + sy)
        };
        let score = |&(dx, dy, _): &(f64, f64, f64)| -> (bool, bool, usize) {
            let r = rect(dx, dy);
            let out = r.x0 < b.x0 || r.x1 > b.x1 || r.y0 < b.y0 || r.y1 > b.y1;
            let padded = Rect {
                x0: r.x0 - pad,
                y0: r.y0 - pad,
                x1: r.x1 + pad,
                y1: r.y1 + pad,
            };
            // Labels and markers keep a little space between them, not only apart.
            let clear = !self.placed.iter().any(|p| p.overlaps(&padded));
            let covered = self
                .obstacles
                .iter()
                .filter(|p| padded.contains(**p))
                .count();
            (out, !clear, covered)
        };
        let best = candidates
            .iter()
            .enumerate()
            .min_by_key(|(i, c)| {
                let (out, blocked, covered) = score(c);
                (out, blocked, covered, *i)
            })
            .map(|(_, c)| *c)
            .expect("candidates");
        let (out, blocked, covered) = score(&best);
        let clear = !out && !blocked;
        // An optional label goes only where it is clear and covers next to no data.
        if !always && (!clear || covered > OPTIONAL_COVER) {
            return Ok(false);
        }
        let best = {
            let (dx, dy) = inside((best.0, best.1));
            (dx, dy, best.2)
        };
        let (dx, dy, _) = best;
        let r = rect(dx, dy);
        // A leader starts outside the markers at its point.
        let inner = self
            .placed
            .iter()
            .filter(|p| p.contains((ax, ay)))
            .map(|p| ((p.x1 - p.x0) / 2.0).min((p.y1 - p.y0) / 2.0))
            .fold(gap * 0.6, f64::max);
        self.placed.push(r);
        let area = chart.plotting_area();
        // The nearest point of the label's box to its point.
        let (nx, ny) = (ax.clamp(r.x0, r.x1), ay.clamp(r.y0, r.y1));
        let (len, ux, uy) = {
            let (vx, vy) = (nx - ax, ny - ay);
            let l = (vx * vx + vy * vy).sqrt().max(1e-9);
            (l, vx / l, vy / l)
        };
        if len > gap * 1.8 && len > inner + 20.0 {
            // A leader from the point to the label.
            let start = (ux * inner, uy * inner);
            let end = (ux * (len - 8.0), uy * (len - 8.0));
            area.draw(
                &(EmptyElement::at(at)
                    + PathElement::new(
                        [
                            (start.0 as i32, start.1 as i32),
                            (end.0 as i32, end.1 as i32),
                        ],
                        fill.stroke_width(3),
                    )),
            )
            .map_err(draw_err)?;
        }
        let style = font_of(size)
            .color(fill)
            .pos(Pos::new(HPos::Left, VPos::Top));
        area.draw(&(EmptyElement::at(at) + Text::new(text, (dx as i32, dy as i32), style)))
            .map_err(draw_err)?;
        Ok(clear)
    }
}

/// How far to move the span `lo..hi` so that it lies inside `min..max`; a span longer than
/// the bounds is aligned with `min`.
fn slide_into(lo: f64, hi: f64, min: f64, max: f64) -> f64 {
    if lo < min {
        min - lo
    } else if hi > max {
        (max - hi).max(min - lo)
    } else {
        0.0
    }
}

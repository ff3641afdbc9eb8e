//! The layout kit every figure is made of: the page (sizes chosen so that text is 7 pt when a
//! figure is printed at the width it is drawn for: one column, 85 mm, or two, 174 mm), fonts,
//! legends laid out below the data, axes whose every tick is labelled, and the panel grid that
//! lettered figures (the paper's B, C, D) are made of.
//!
//! Figures are drawn at 2400 units across one column (10 units to a printed point) and written
//! with a `viewBox` and a display size in millimetres, the print size they are drawn for, so
//! curves are placed to a tenth of a point instead of whole pixels of a small canvas.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontTransform;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::font;
use super::palette::Role;
use crate::error::{Error, Result};

/// A drawing area of the SVG backend.
pub(crate) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
/// A chart with metric axes.
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Width of a one-column figure, in drawing units (85 mm; 10 units to a point).
pub(crate) const COLUMN: u32 = 2400;
/// Width of a two-column figure, in drawing units (174 mm, at the same scale as [`COLUMN`]).
pub(crate) const DOUBLE: u32 = 4912;
/// The print width of `width` drawing units, in millimetres (85 mm or 174 mm).
pub(crate) fn print_mm(width: u32) -> f64 {
    if width == DOUBLE {
        174.0
    } else {
        85.0 * f64::from(width) / f64::from(COLUMN)
    }
}
/// The tallest a figure may be, as a multiple of its width (a page's text block).
pub(crate) const MAX_ASPECT: f64 = 1.35;
/// Figure titles (9 pt).
pub(crate) const TITLE: f64 = 90.0;
/// Panel captions and axis descriptions (8 pt).
pub(crate) const LABEL: f64 = 80.0;
/// Tick labels, legends, notes and annotations (7 pt).
pub(crate) const TEXT: f64 = 70.0;
/// Panel letters (11 pt bold).
pub(crate) const LETTER: f64 = 110.0;
/// Outer margin of a panel.
pub(crate) const MARGIN: u32 = 40;

/// A colour of the palette as plotters' colour.
pub(crate) fn rgb(role: Role) -> RGBColor {
    let [r, g, b] = role.rgb();
    RGBColor(r, g, b)
}

/// A drawing error as the crate's error.
pub(crate) fn draw_err<E: std::error::Error>(e: E) -> Error {
    Error::Render(format!("drawing a figure failed: {e}"))
}

/// A font of the embedded family at `size` (the SVG `font-size`: plotters divides by 1.24).
pub(crate) fn font(size: f64) -> FontDesc<'static> {
    (font::FAMILY, size * 1.24).into_font()
}

/// The bold variant.
pub(crate) fn bold(size: f64) -> FontDesc<'static> {
    font(size).style(FontStyle::Bold)
}

/// Renders a figure of `w` × `h` units to an SVG string whose display size is its print size in
/// millimetres (see [`print_mm`]).
pub(crate) fn render(w: u32, h: u32, draw: impl FnOnce(&Area) -> Result<()>) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    let from = format!("<svg width=\"{w}\" height=\"{h}\"");
    let mm = print_mm(w);
    let to = format!(
        "<svg width=\"{mm:.1}mm\" height=\"{:.1}mm\"",
        mm * f64::from(h) / f64::from(w)
    );
    Ok(svg.replacen(&from, &to, 1))
}

/// A space that text wrapping never breaks at (`"q_t = 3.00"` stays on one line); drawn and
/// measured as a space.
pub(crate) const NBSP: char = '\u{a0}';

/// `text` as drawn: no-break spaces as spaces.
pub(crate) fn shown(text: &str) -> String {
    text.replace(NBSP, " ")
}

/// Draws `lines` of text at `size` from (x, y) of `area`, top-aligned, one under the other.
pub(crate) fn text_lines(
    area: &Area,
    lines: &[String],
    size: f64,
    (x, y): (i32, i32),
    fill: &RGBColor,
) -> Result<()> {
    let style = font(size).color(fill);
    for (i, l) in lines.iter().enumerate() {
        let dy = (i as f64 * size * LINE) as i32;
        area.draw_text(&shown(l), &style, (x, y + dy))
            .map_err(draw_err)?;
    }
    Ok(())
}

/// Line spacing, in font sizes.
pub(crate) const LINE: f64 = 1.3;

/// Height of `n` lines of text at `size`.
pub(crate) fn lines_height(n: usize, size: f64) -> u32 {
    (n as f64 * size * LINE).ceil() as u32
}

/// A marker or a legend entry's sample. Roles keep their shapes everywhere (palette.rs): the
/// robot a triangle, humans circles, locations squares, alternatives diamonds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Mark {
    /// A line of the colour, width and opacity.
    Line(RGBColor, u32, f64),
    /// A dashed line.
    Dashed(RGBColor, u32),
    /// A dotted line.
    Dotted(RGBColor, u32),
    /// A filled square (a location).
    Square(RGBColor),
    /// A location's square in its shaded zone.
    Zone(RGBColor),
    /// A filled triangle (the robot).
    Triangle(RGBColor),
    /// An outlined triangle (the robot's predicted final position).
    HollowTriangle(RGBColor),
    /// A filled circle (a human).
    Dot(RGBColor),
    /// A small filled circle (a time mark, a start).
    SmallDot(RGBColor),
    /// An outlined circle (a human's predicted final position; the interception ring).
    Ring(RGBColor),
    /// A filled diamond outlined in black (a behavioural alternative).
    Diamond(RGBColor),
    /// A cross with an open centre, around the mark at its point (harmed, at an agent's end).
    OpenCross(RGBColor),
    /// A ring crossed by a cross whose centre is open, so that what lies at the point stays
    /// visible (a human's predicted final position where it comes to harm).
    RingCross(RGBColor),
    /// A filled, outlined square (a bar of a bar chart).
    Bar(RGBColor),
    /// A bar hatched with black diagonals ([`hatch`]): a state told apart from the bars' plain
    /// greys by its pattern, in greyscale and at print size (a law strip's Law 3).
    HatchedBar(RGBColor),
    /// A translucent band (a range).
    Band(RGBColor),
    /// An outlined square (a hollow series marker).
    HollowSquare(RGBColor),
    /// A time mark along a path: white, outlined in black (visible on any line).
    Tick,
}

/// One legend entry.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Entry {
    /// The sample.
    pub mark: Mark,
    /// What it means.
    pub text: String,
}

/// A legend entry.
pub(crate) fn entry(mark: Mark, text: impl Into<String>) -> Entry {
    Entry {
        mark,
        text: text.into(),
    }
}

const SAMPLE: i32 = 110;
/// A dotted line's dot and the distance from one dot's start to the next's, in drawing units
/// (the lines drawn and their legend samples alike).
pub(crate) const DOT: i32 = 8;
pub(crate) const DOT_PITCH: i32 = 34;
/// A dashed rule's dash and gap, in drawing units (the rules drawn and their legend samples
/// alike, so that a rule reads as its legend entry whatever the panel's size).
pub(crate) const DASH: i32 = 26;
pub(crate) const DASH_GAP: i32 = 16;
const SAMPLE_GAP: i32 = 25;
const COLUMN_GAP: f64 = 70.0;

fn entry_width(e: &Entry) -> f64 {
    f64::from(SAMPLE + SAMPLE_GAP) + font::width(&shown(&e.text), TEXT)
}

/// Rows of entry indices: as many columns as fit in `width`, each as wide as its widest entry;
/// the entries read down each column, or along each row where `by_rows` (a sequence of series:
/// 1, 2, 3 from left to right).
fn legend_rows(entries: &[Entry], width: f64, by_rows: bool) -> (Vec<Vec<usize>>, Vec<f64>) {
    for cols in (1..=entries.len().max(1)).rev() {
        let rows = entries.len().div_ceil(cols);
        let index = |r: usize, c: usize| if by_rows { r * cols + c } else { c * rows + r };
        let widths: Vec<f64> = (0..cols)
            .map(|c| {
                (0..rows)
                    .map(|r| index(r, c))
                    .filter(|i| *i < entries.len())
                    .map(|i| entry_width(&entries[i]))
                    .fold(0.0, f64::max)
            })
            .collect();
        let total = widths.iter().sum::<f64>() + COLUMN_GAP * (cols as f64 - 1.0);
        if total <= width || cols == 1 {
            let grid = (0..rows)
                .map(|r| {
                    (0..cols)
                        .map(|c| index(r, c))
                        .filter(|i| *i < entries.len())
                        .collect()
                })
                .collect();
            return (grid, widths);
        }
    }
    (Vec::new(), Vec::new())
}

/// The height the legend of `entries` takes at `width`.
pub(crate) fn legend_height(entries: &[Entry], width: u32, by_rows: bool) -> u32 {
    if entries.is_empty() {
        return 0;
    }
    let (rows, _) = legend_rows(entries, f64::from(width - 2 * MARGIN), by_rows);
    lines_height(rows.len(), TEXT) + MARGIN
}

/// Draws the legend of `entries` in `area` (as tall as [`legend_height`]), below the data so it
/// never hides any.
pub(crate) fn draw_legend(area: &Area, entries: &[Entry], by_rows: bool) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let (rows, widths) = legend_rows(entries, f64::from(w - 2 * MARGIN), by_rows);
    let style = font(TEXT).color(&BLACK);
    for (r, row) in rows.iter().enumerate() {
        let y = MARGIN as i32 / 2 + (r as f64 * TEXT * LINE) as i32;
        let ym = y + (TEXT * 0.5) as i32;
        let mut x = MARGIN as i32;
        for (c, &i) in row.iter().enumerate() {
            let e = &entries[i];
            draw_sample(area, e.mark, (x, ym))?;
            area.draw_text(&shown(&e.text), &style, (x + SAMPLE + SAMPLE_GAP, y))
                .map_err(draw_err)?;
            x += (widths[c] + COLUMN_GAP) as i32;
        }
    }
    Ok(())
}

/// A legend sample: lines span the sample's width, shapes sit in its middle.
fn draw_sample(area: &Area, mark: Mark, (x, y): (i32, i32)) -> Result<()> {
    match mark {
        Mark::Line(c, w, alpha) => area
            .draw(&PathElement::new(
                [(x, y), (x + SAMPLE, y)],
                c.mix(alpha).stroke_width(w),
            ))
            .map_err(draw_err),
        Mark::Dashed(c, w) => (0..3)
            .try_for_each(|k| {
                let a = x + k * (DASH + DASH_GAP);
                area.draw(&PathElement::new(
                    [(a, y), (a + DASH, y)],
                    c.stroke_width(w),
                ))
            })
            .map_err(draw_err),
        // Round dots as wide as the line, far apart, so that a dotted line is not read as a
        // dashed one nor its dots as short bars (as the traces draw them).
        Mark::Dotted(c, w) => (0..4)
            .try_for_each(|k| {
                let a = x + DOT / 2 + k * DOT_PITCH;
                area.draw(&Circle::new((a, y), w.div_ceil(2), c.filled()))
            })
            .map_err(draw_err),
        Mark::Band(c) => area
            .draw(&Rectangle::new(
                [(x, y - 24), (x + SAMPLE, y + 24)],
                c.mix(0.3).filled(),
            ))
            .map_err(draw_err),
        shape => draw_mark(area, shape, (x + SAMPLE / 2, y), 1.0),
    }
}

/// Half the width of a shape's outline at scale 1, without its stroke (the triangle's base
/// corners lie 26 units either side of its centre): what sizes derive from.
pub(crate) fn half_width(mark: Mark) -> f64 {
    match mark {
        Mark::Line(..) | Mark::Dashed(..) | Mark::Dotted(..) | Mark::Band(..) => 40.0,
        Mark::Square(_) => 20.0,
        Mark::Zone(_) => 40.0,
        Mark::Bar(_) | Mark::HatchedBar(_) => 24.0,
        Mark::HollowSquare(_) => 22.0,
        Mark::Triangle(_) | Mark::HollowTriangle(_) | Mark::Ring(_) | Mark::Diamond(_) => 26.0,
        Mark::Dot(_) => 22.0,
        Mark::SmallDot(_) => 11.0,
        Mark::Tick => 12.0,
        Mark::RingCross(_) => 26.0 * 1.03,
        Mark::OpenCross(_) => 30.0,
    }
}

/// The radius of the largest circle inside a shape's outline at scale 1, without its stroke:
/// what a mark drawn round others must make clear of them (the triangle's sides lie 15 units
/// from its centre, half its apex's distance).
pub(crate) fn inner_radius(mark: Mark) -> f64 {
    match mark {
        Mark::Triangle(_) | Mark::HollowTriangle(_) => 15.0,
        Mark::Diamond(_) => 26.0 * std::f64::consts::FRAC_1_SQRT_2,
        other => half_width(other),
    }
}

/// How far `mark` drawn at `scale` reaches from its centre along either axis, its stroke
/// included: the half side of the box it covers (a triangle's apex reaches 30 units up).
pub(crate) fn extent(mark: Mark, scale: f64) -> f64 {
    let (shape, stroke) = match mark {
        Mark::Triangle(_) => (30.0, 3.0),
        // An 8-unit stroke mitred at 60° corners reaches 8 units past them.
        Mark::HollowTriangle(_) => (30.0, 16.0),
        Mark::Diamond(_) => (26.0, 4.0),
        Mark::Dot(_) => (22.0, 3.0),
        Mark::Ring(_) => (26.0, 8.0),
        Mark::RingCross(_) | Mark::OpenCross(_) => (half_width(mark), 9.0),
        Mark::HollowSquare(_) => (22.0, 7.0),
        Mark::Bar(_) | Mark::HatchedBar(_) => (24.0, 3.0),
        Mark::Tick => (12.0, 5.0),
        Mark::Band(_) => (40.0, 0.0),
        other => (half_width(other), 0.0),
    };
    shape * scale + stroke / 2.0
}

/// The spacing of [`hatch`]'s diagonals in a legend sample at scale 1, in drawing units.
pub(crate) const HATCH_PITCH: f64 = 16.0;

/// Black diagonals (rising left to right, `pitch` apart along x) across the rectangle with
/// corners `(x0, y0)`, `(x1, y1)` of `area`, each clipped to it.
pub(crate) fn hatch(area: &Area, [(x0, y0), (x1, y1)]: [(i32, i32); 2], pitch: i32) -> Result<()> {
    let (x0, x1) = (x0.min(x1), x0.max(x1));
    let (y0, y1) = (y0.min(y1), y0.max(y1));
    let pitch = pitch.max(4);
    // Lines x + y = k, from the top-left corner to the bottom-right one.
    let mut k = x0 + y0 + pitch / 2;
    while k < x1 + y1 {
        // Where the line enters along the bottom or left edge and leaves by the top or right.
        let (ax, ay) = if k - y1 >= x0 {
            (k - y1, y1)
        } else {
            (x0, k - x0)
        };
        let (bx, by) = if k - y0 <= x1 {
            (k - y0, y0)
        } else {
            (x1, k - x1)
        };
        area.draw(&PathElement::new(
            [(ax, ay), (bx, by)],
            BLACK.stroke_width(2),
        ))
        .map_err(draw_err)?;
        k += pitch;
    }
    Ok(())
}

/// Draws `mark` centred on (x, y) of `area`, at `scale` times its legend size (lines as a short
/// stroke).
pub(crate) fn draw_mark(area: &Area, mark: Mark, (x, y): (i32, i32), scale: f64) -> Result<()> {
    let s = |v: f64| (v * scale).round() as i32;
    let closed = |pts: &[(f64, f64)]| -> Vec<(i32, i32)> {
        let mut v: Vec<(i32, i32)> = pts.iter().map(|(a, b)| (x + s(*a), y + s(*b))).collect();
        v.push(v[0]);
        v
    };
    let triangle = [(0.0, -30.0), (26.0, 15.0), (-26.0, 15.0)];
    let diamond = [(0.0, -26.0), (26.0, 0.0), (0.0, 26.0), (-26.0, 0.0)];
    match mark {
        Mark::Line(c, w, alpha) => area.draw(&PathElement::new(
            [(x - s(40.0), y), (x + s(40.0), y)],
            c.mix(alpha).stroke_width(w),
        )),
        Mark::Dashed(c, w) | Mark::Dotted(c, w) => area.draw(&PathElement::new(
            [(x - s(40.0), y), (x + s(40.0), y)],
            c.stroke_width(w),
        )),
        Mark::Band(c) => area.draw(&Rectangle::new(
            [(x - s(40.0), y - s(20.0)), (x + s(40.0), y + s(20.0))],
            c.mix(0.3).filled(),
        )),
        Mark::Square(c) => area.draw(&Rectangle::new(
            [(x - s(20.0), y - s(20.0)), (x + s(20.0), y + s(20.0))],
            c.filled(),
        )),
        Mark::Zone(c) => area
            .draw(&Circle::new((x, y), s(40.0), c.mix(0.15).filled()))
            .and_then(|_| {
                area.draw(&Rectangle::new(
                    [(x - s(16.0), y - s(16.0)), (x + s(16.0), y + s(16.0))],
                    c.filled(),
                ))
            }),
        Mark::Bar(c) => area
            .draw(&Rectangle::new(
                [(x - s(24.0), y - s(24.0)), (x + s(24.0), y + s(24.0))],
                c.filled(),
            ))
            .and_then(|_| {
                area.draw(&PathElement::new(
                    closed(&[(-24.0, -24.0), (24.0, -24.0), (24.0, 24.0), (-24.0, 24.0)]),
                    BLACK.stroke_width(3),
                ))
            }),
        Mark::HatchedBar(c) => {
            draw_mark(area, Mark::Bar(c), (x, y), scale)?;
            let (a, b) = ((x - s(24.0), y - s(24.0)), (x + s(24.0), y + s(24.0)));
            return hatch(area, [a, b], s(HATCH_PITCH));
        }
        Mark::HollowSquare(c) => area.draw(&PathElement::new(
            closed(&[(-22.0, -22.0), (22.0, -22.0), (22.0, 22.0), (-22.0, 22.0)]),
            c.stroke_width(7),
        )),
        Mark::Triangle(c) => area
            .draw(&Polygon::new(closed(&triangle), c.filled()))
            .and_then(|_| area.draw(&PathElement::new(closed(&triangle), WHITE.stroke_width(3)))),
        Mark::HollowTriangle(c) => {
            area.draw(&PathElement::new(closed(&triangle), c.stroke_width(8)))
        }
        Mark::Dot(c) => area
            .draw(&Circle::new((x, y), s(22.0), c.filled()))
            .and_then(|_| area.draw(&Circle::new((x, y), s(22.0), WHITE.stroke_width(3)))),
        Mark::SmallDot(c) => area.draw(&Circle::new((x, y), s(11.0), c.filled())),
        Mark::Tick => area
            .draw(&Circle::new((x, y), s(12.0), WHITE.filled()))
            .and_then(|_| area.draw(&Circle::new((x, y), s(12.0), BLACK.stroke_width(5)))),
        Mark::Ring(c) => area.draw(&Circle::new((x, y), s(26.0), c.stroke_width(8))),
        Mark::Diamond(c) => area
            .draw(&Polygon::new(closed(&diamond), c.filled()))
            .and_then(|_| area.draw(&PathElement::new(closed(&diamond), BLACK.stroke_width(4)))),
        Mark::RingCross(c) => {
            let r = 26.0;
            area.draw(&Circle::new((x, y), s(r), c.stroke_width(8)))
                .map_err(draw_err)?;
            // The arms along the diagonals, from 0.62 to 1.45 times the radius: through the ring.
            let (a, b) = (r * 0.44, r * 1.03);
            [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
                .into_iter()
                .try_for_each(|(u, v)| {
                    area.draw(&PathElement::new(
                        [(x + s(u * a), y + s(v * a)), (x + s(u * b), y + s(v * b))],
                        c.stroke_width(9),
                    ))
                })
        }
        Mark::OpenCross(c) => {
            return open_cross(area, c, (x, y), (13.0 * scale, 30.0 * scale)).map(drop);
        }
    }
    .map_err(draw_err)
}

/// The stroke of [`Mark::OpenCross`], drawing units.
pub(crate) const CROSS_STROKE: u32 = 9;

/// [`Mark::OpenCross`] at `(x, y)` with its arms along the diagonals from `from` to `to` units
/// along each axis, so that its open centre can hold what it marks; returns how far it reaches
/// along the axes, its stroke included.
pub(crate) fn open_cross(
    area: &Area,
    c: RGBColor,
    (x, y): (i32, i32),
    (from, to): (f64, f64),
) -> Result<f64> {
    for (u, v) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        let p = |d: f64| (x + (u * d).round() as i32, y + (v * d).round() as i32);
        area.draw(&PathElement::new(
            [p(from), p(to)],
            c.stroke_width(CROSS_STROKE),
        ))
        .map_err(draw_err)?;
    }
    Ok(to + f64::from(CROSS_STROKE) / 2.0)
}

/// Draws `mark` at the data point `p` of `chart` (drawn on `area`, the chart's area).
pub(crate) fn mark_at(
    area: &Area,
    chart: &Chart,
    p: (f64, f64),
    mark: Mark,
    scale: f64,
) -> Result<()> {
    draw_mark(area, mark, to_area(area, chart, p), scale)
}

/// The point of `area` (relative to its corner) where the data point `p` of `chart` is drawn.
pub(crate) fn to_area(area: &Area, chart: &Chart, p: (f64, f64)) -> (i32, i32) {
    let (x, y) = chart.backend_coord(&p);
    let (x0, y0) = area.get_base_pixel();
    (x - x0, y - y0)
}

/// One panel of a figure: a chart with its caption, legend and notes.
pub(crate) trait Panel {
    /// The caption over the chart (e.g. "Internal state at t = 4 s").
    fn caption(&self) -> String;
    /// The chart's height when it is `width` wide. Every layout asks it, with the width the
    /// panel is drawn at, before it asks for the legend or draws (a panel may word its legend by
    /// its scale: the traces' "×n" entries).
    fn chart_height(&self, width: u32) -> u32;
    /// Draws the chart into `area`.
    fn draw(&self, area: &Area) -> Result<()>;
    /// The legend entries.
    fn legend(&self) -> Vec<Entry>;
    /// Whether the legend reads along its rows (see [`legend_rows`]).
    fn legend_by_rows(&self) -> bool {
        false
    }
    /// Notes printed under the legend.
    fn notes(&self) -> Vec<String> {
        Vec::new()
    }
}

fn notes_lines(notes: &[String], width: u32) -> Vec<String> {
    notes
        .iter()
        .flat_map(|n| font::wrap(n, TEXT, f64::from(width - 2 * MARGIN)))
        .collect()
}

/// The width a panel letter and its gap take before the caption.
pub(crate) fn letter_width(letter: Option<&str>) -> i32 {
    letter.map_or(0, |l| (font::width(l, LETTER) * 1.1 + 40.0) as i32)
}

/// A panel's caption lines, wrapped beside its letter.
fn caption_lines(p: &dyn Panel, letter: Option<&str>, width: u32) -> Vec<String> {
    let max = f64::from(width) - 2.0 * f64::from(MARGIN) - f64::from(letter_width(letter));
    font::wrap(&p.caption(), LABEL, max)
}

pub(crate) fn caption_height(lines: usize) -> u32 {
    match lines {
        // No caption (a figure's title says it): the chart's own top margin is enough.
        0 => 0,
        _ => (LETTER * 1.4) as u32 + (lines - 1) as u32 * lines_height(1, LABEL),
    }
}

/// A panel drawn under a title that already ends with its caption: the same panel without the
/// caption, so that the chart starts right under the title.
struct Uncaptioned<'p>(&'p dyn Panel);

impl Panel for Uncaptioned<'_> {
    fn caption(&self) -> String {
        String::new()
    }
    fn chart_height(&self, width: u32) -> u32 {
        self.0.chart_height(width)
    }
    fn draw(&self, area: &Area) -> Result<()> {
        self.0.draw(area)
    }
    fn legend(&self) -> Vec<Entry> {
        self.0.legend()
    }
    fn legend_by_rows(&self) -> bool {
        self.0.legend_by_rows()
    }
    fn notes(&self) -> Vec<String> {
        self.0.notes()
    }
}

fn panel_height(p: &dyn Panel, letter: Option<&str>, width: u32) -> u32 {
    caption_height(caption_lines(p, letter, width).len())
        + p.chart_height(width)
        + legend_height(&p.legend(), width, p.legend_by_rows())
        + lines_height(notes_lines(&p.notes(), width).len(), TEXT)
}

fn draw_panel(area: &Area, p: &dyn Panel, letter: Option<&str>) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let lines = caption_lines(p, letter, w);
    let (head, rest) = area.split_vertically(caption_height(lines.len()));
    let mut x = MARGIN as i32;
    if let Some(l) = letter {
        head.draw_text(l, &bold(LETTER).color(&BLACK), (x, 20))
            .map_err(draw_err)?;
        x += letter_width(letter);
    }
    text_lines(
        &head,
        &lines,
        LABEL,
        (x, 20 + ((LETTER - LABEL) * 0.76) as i32),
        &BLACK,
    )?;
    let (chart, rest) = rest.split_vertically(p.chart_height(w));
    p.draw(&chart)?;
    let legend = p.legend();
    let (key, notes) = rest.split_vertically(legend_height(&legend, w, p.legend_by_rows()));
    draw_legend(&key, &legend, p.legend_by_rows())?;
    text_lines(
        &notes,
        &notes_lines(&p.notes(), w),
        TEXT,
        (MARGIN as i32, 0),
        &BLACK,
    )
}

/// A figure's title: its first line at [`TITLE`], the rest (a subtitle) at [`LABEL`].
pub(crate) struct Title {
    /// The title.
    pub main: String,
    /// What tells this figure apart from its siblings (may be empty).
    pub sub: String,
}

impl Title {
    /// A title without a subtitle.
    pub(crate) fn plain(main: impl Into<String>) -> Self {
        Title {
            main: main.into(),
            sub: String::new(),
        }
    }

    fn lines(&self, width: u32) -> (Vec<String>, Vec<String>) {
        let max = f64::from(width - 2 * MARGIN);
        (
            title_wrap(&self.main, TITLE, max),
            if self.sub.is_empty() {
                Vec::new()
            } else {
                title_wrap(&self.sub, LABEL, max)
            },
        )
    }

    fn height(&self, width: u32) -> u32 {
        let (m, s) = self.lines(width);
        lines_height(m.len(), TITLE) + lines_height(s.len(), LABEL) + MARGIN
    }

    fn draw(&self, root: &Area, width: u32) -> Result<()> {
        let (m, s) = self.lines(width);
        text_lines(root, &m, TITLE, (MARGIN as i32, MARGIN as i32), &BLACK)?;
        let y = MARGIN as i32 + lines_height(m.len(), TITLE) as i32;
        text_lines(root, &s, LABEL, (MARGIN as i32, y), &BLACK)
    }
}

/// A row of a figure's grid: its panels side by side (each lettered or not), sharing the row's
/// width evenly.
pub(crate) type Row<'p> = Vec<(Option<String>, &'p dyn Panel)>;

/// A figure `width` units wide ([`COLUMN`] or [`DOUBLE`]): a title, then rows of panels, each
/// panel with its own caption, legend and notes, then a footer.
pub(crate) fn grid(
    title: &Title,
    rows: &[Row<'_>],
    footer: &[String],
    width: u32,
) -> Result<String> {
    let footer = notes_lines(footer, width);
    let head = title.height(width);
    let heights: Vec<u32> = rows
        .iter()
        .map(|row| {
            let pw = width / row.len().max(1) as u32;
            row.iter()
                .map(|(l, p)| panel_height(*p, l.as_deref(), pw))
                .max()
                .unwrap_or(0)
        })
        .collect();
    let h = head + heights.iter().sum::<u32>() + lines_height(footer.len(), TEXT) + MARGIN;
    render(width, h, |root| {
        title.draw(root, width)?;
        let (_, mut rest) = root.split_vertically(head);
        for (row, rh) in rows.iter().zip(&heights) {
            let (area, below) = rest.split_vertically(*rh);
            let cells = area.split_evenly((1, row.len().max(1)));
            for ((letter, p), cell) in row.iter().zip(&cells) {
                draw_panel(cell, *p, letter.as_deref())?;
            }
            rest = below;
        }
        text_lines(&rest, &footer, TEXT, (MARGIN as i32, 0), &BLACK)
    })
}

/// A figure of one panel: one column wide (85 mm); or, where its legend and notes would make
/// that taller than [`MAX_ASPECT`] times its width, two columns wide (174 mm) with the chart at
/// one column's width on the left and the legend and notes beside it.
pub(crate) fn single(title: &Title, panel: &dyn Panel, footer: &[String]) -> Result<String> {
    let caption = panel.caption();
    let bare = Uncaptioned(panel);
    let panel: &dyn Panel = if !caption.is_empty() && title.main.ends_with(&caption) {
        &bare
    } else {
        panel
    };
    let h = title.height(COLUMN)
        + panel_height(panel, None, COLUMN)
        + lines_height(notes_lines(footer, COLUMN).len(), TEXT)
        + MARGIN;
    if f64::from(h) <= MAX_ASPECT * f64::from(COLUMN) {
        return grid(title, &[vec![(None, panel)]], footer, COLUMN);
    }
    let width = DOUBLE;
    let half = DOUBLE / 2;
    let head = title.height(width);
    let lines = caption_lines(panel, None, half);
    let cap = caption_height(lines.len());
    let chart_h = panel.chart_height(half);
    let legend = panel.legend();
    let key_h = legend_height(&legend, half, panel.legend_by_rows());
    let mut notes = panel.notes();
    notes.extend(footer.iter().cloned());
    let notes = notes_lines(&notes, half);
    let body = (cap + chart_h).max(cap + key_h + lines_height(notes.len(), TEXT));
    render(width, head + body + MARGIN, |root| {
        title.draw(root, width)?;
        let (_, rest) = root.split_vertically(head);
        let (left, right) = rest.split_horizontally(half);
        let (hd, chart) = left.split_vertically(cap);
        text_lines(
            &hd,
            &lines,
            LABEL,
            (MARGIN as i32, 20 + ((LETTER - LABEL) * 0.76) as i32),
            &BLACK,
        )?;
        let (chart, _) = chart.split_vertically(chart_h);
        panel.draw(&chart)?;
        let (_, r) = right.split_vertically(cap);
        let (key, rest) = r.split_vertically(key_h);
        draw_legend(&key, &legend, panel.legend_by_rows())?;
        text_lines(&rest, &notes, TEXT, (MARGIN as i32, 0), &BLACK)
    })
}

/// A figure `width` wide: a title, then panels in rows of `cols` sharing one legend (the entries
/// of all, each once) and their notes, then a footer. Where the last row leaves cells empty and
/// the legend fits in them, it is drawn there, level with the charts, instead of under the grid.
pub(crate) fn shared(
    title: &Title,
    panels: &[(Option<String>, &dyn Panel)],
    footer: &[String],
    (width, cols): (u32, usize),
) -> Result<String> {
    let cols = cols.clamp(1, panels.len().max(1));
    let pw = width / cols as u32;
    let head = title.height(width);
    // The charts' heights first: a panel may size what its legend says by its width.
    let chart_h = panels
        .iter()
        .map(|(_, p)| p.chart_height(pw))
        .max()
        .unwrap_or(0);
    let mut legend: Vec<Entry> = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    let keys: Vec<Vec<Entry>> = panels.iter().map(|(_, p)| p.legend()).collect();
    let letters: Vec<Option<&str>> = panels.iter().map(|(l, _)| l.as_deref()).collect();
    let all_notes: Vec<Vec<String>> = panels.iter().map(|(_, p)| p.notes()).collect();
    for i in 0..panels.len() {
        for e in &keys[i] {
            let e = shared_entry(e, &keys, &letters);
            if !legend.contains(&e) {
                legend.push(e);
            }
        }
        for note in &all_notes[i] {
            let note = shared_note(note, &all_notes, &letters);
            if !notes.contains(&note) {
                notes.push(note);
            }
        }
    }
    notes.extend(footer.iter().cloned());
    let notes = by_panel(notes, &letters);
    let notes = notes_lines(&notes, width);
    let captions: Vec<Vec<String>> = panels
        .iter()
        .map(|(l, p)| caption_lines(*p, l.as_deref(), pw))
        .collect();
    let cap_h = caption_height(captions.iter().map(Vec::len).max().unwrap_or(1));
    let panel_h = cap_h + chart_h;
    let rows = panels.len().div_ceil(cols);
    let by_rows = panels.iter().all(|(_, p)| p.legend_by_rows());
    let spare = (rows * cols - panels.len()) as u32 * pw;
    let in_cell =
        spare > 0 && !legend.is_empty() && legend_height(&legend, spare, by_rows) <= chart_h;
    let key_h = if in_cell {
        0
    } else {
        legend_height(&legend, width, by_rows)
    };
    let h = head + panel_h * rows as u32 + key_h + lines_height(notes.len(), TEXT) + MARGIN;
    render(width, h, |root| {
        title.draw(root, width)?;
        let (_, rest) = root.split_vertically(head);
        let (top, rest) = rest.split_vertically(panel_h * rows as u32);
        let areas = top.split_evenly((rows, cols));
        for (((letter, p), area), lines) in panels.iter().zip(&areas).zip(&captions) {
            let (head, chart) = area.split_vertically(cap_h);
            let mut x = MARGIN as i32;
            if let Some(l) = letter {
                head.draw_text(l, &bold(LETTER).color(&BLACK), (x, 20))
                    .map_err(draw_err)?;
                x += letter_width(Some(l));
            }
            text_lines(
                &head,
                lines,
                LABEL,
                (x, 20 + ((LETTER - LABEL) * 0.76) as i32),
                &BLACK,
            )?;
            let (chart, _) = chart.split_vertically(p.chart_height(pw));
            p.draw(&chart)?;
        }
        if in_cell {
            let (_, last) = top.split_vertically(panel_h * (rows as u32 - 1) + cap_h);
            let (_, cells) = last.split_horizontally(width - spare);
            let (key, _) = cells.split_vertically(chart_h);
            draw_legend(&key, &legend, by_rows)?;
        }
        let (key, rest) = rest.split_vertically(key_h);
        if !in_cell {
            draw_legend(&key, &legend, by_rows)?;
        }
        text_lines(&rest, &notes, TEXT, (MARGIN as i32, 0), &BLACK)
    })
}

/// `text` wrapped to `max` wide at `size` in as many lines as [`font::wrap`] takes, but with
/// no line of one or two words (issue 19: "paths and Δq" alone on a title's second line): two
/// lines break after a colon (else a comma) where both fit, else where the longer is shortest; more
/// lines are as even as their number allows.
fn title_wrap(text: &str, size: f64, max: f64) -> Vec<String> {
    let greedy = font::wrap(text, size, max);
    let words: Vec<&str> = text.split_whitespace().collect();
    if greedy.len() < 2 || words.len() < 6 {
        return greedy;
    }
    if greedy.len() == 2 {
        let split = |k: usize| [words[..k].join(" "), words[k..].join(" ")];
        let longer = |k: usize| {
            let [a, b] = split(k);
            font::width(&a, size).max(font::width(&b, size))
        };
        let fits: Vec<usize> = (3..=words.len() - 3)
            .filter(|&k| longer(k) <= max)
            .collect();
        // A colon first (it parts what the figure is of from what it shows), then a comma.
        let at_mark = [':', ';', ','].into_iter().find_map(|mark| {
            fits.iter()
                .copied()
                .filter(|&k| words[k - 1].ends_with(mark))
                .min_by(|a, b| longer(*a).total_cmp(&longer(*b)))
        });
        let best = at_mark.or_else(|| {
            fits.iter()
                .copied()
                .min_by(|a, b| longer(*a).total_cmp(&longer(*b)))
        });
        return best.map_or(greedy, |k| split(k).to_vec());
    }
    // The narrowest width that keeps the number of lines.
    let n = greedy.len();
    let (mut lo, mut hi) = (max / n as f64, max);
    for _ in 0..24 {
        let mid = (lo + hi) / 2.0;
        if font::wrap(text, size, mid).len() <= n {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    font::wrap(text, size, hi)
}

/// The letter of panel `i` of a figure: a, b, c… (lower case, so that a panel is never read as
/// one of the locations A and B).
pub(crate) fn letter(i: usize) -> String {
    char::from_u32('a' as u32 + i as u32).map_or_else(|| "?".to_string(), String::from)
}

/// `s` with its first letter in upper case ("rule set" → "Rule set").
pub(crate) fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map_or(String::new(), |f| f.to_uppercase().chain(c).collect())
}

/// `panels` lettered a, b, c… ([`letter`]), so that a text can name a panel, for [`shared`].
pub(crate) fn lettered<P: Panel>(panels: &[P]) -> Vec<(Option<String>, &dyn Panel)> {
    panels
        .iter()
        .enumerate()
        .map(|(i, p)| (Some(letter(i)), p as &dyn Panel))
        .collect()
}

/// An entry of one legend for several lettered panels: once, as it is, when every panel has it;
/// else with the letters of the panels that have it ("a: robot where …"), so that an entry that
/// belongs to some panels only says which. Panels without letters share entries as they are.
fn shared_entry(e: &Entry, keys: &[Vec<Entry>], letters: &[Option<&str>]) -> Entry {
    let letters: Vec<Option<&str>> = keys
        .iter()
        .zip(letters)
        .filter(|(k, _)| k.contains(e))
        .map(|(_, l)| *l)
        .collect();
    if letters.len() == keys.len() || letters.iter().any(Option::is_none) {
        return e.clone();
    }
    let letters: Vec<&str> = letters.into_iter().flatten().collect();
    entry(e.mark, format!("{}: {}", letters.join(", "), e.text))
}

/// `notes` of lettered panels in the order the reader looks for them: those of every panel
/// first, then each panel's own (by its first letter, "a: …" before "b: …"), each in the order
/// it came, so that a caption does not alternate a, b, a, b (issue 19).
fn by_panel(notes: Vec<String>, letters: &[Option<&str>]) -> Vec<String> {
    let first = |note: &str| {
        let (head, _) = note.split_once(": ")?;
        let own: Vec<usize> = head
            .split(", ")
            .map(|l| letters.iter().position(|m| *m == Some(l)))
            .collect::<Option<_>>()?;
        own.first().copied()
    };
    let mut keyed: Vec<(Option<usize>, String)> =
        notes.into_iter().map(|n| (first(&n), n)).collect();
    keyed.sort_by_key(|(k, _)| *k);
    keyed.into_iter().map(|(_, n)| n).collect()
}

/// A note of one of several lettered panels, said once: as it is when every panel has it, else
/// after the letters of the panels that have it ("a, b: …").
fn shared_note(note: &str, notes: &[Vec<String>], letters: &[Option<&str>]) -> String {
    let with: Vec<Option<&str>> = notes
        .iter()
        .zip(letters)
        .filter(|(n, _)| n.iter().any(|m| m == note))
        .map(|(_, l)| *l)
        .collect();
    if (with.len() == notes.len() && notes.len() > 1) || with.iter().any(Option::is_none) {
        return note.to_string();
    }
    let with: Vec<&str> = with.into_iter().flatten().collect();
    format!("{}: {note}", with.join(", "))
}

/// Space left of a chart for the y tick labels and description (at least).
pub(crate) const Y_AREA: u32 = 290;
/// Space under a chart for the x tick labels and description.
pub(crate) const X_AREA: u32 = 220;
const TICK: i32 = 20;
const TICK_GAP: i32 = 18;

/// An axis: its range, its ticks (each labelled: a tick without a label is not drawn) and what
/// it measures.
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    /// The range shown.
    pub range: std::ops::Range<f64>,
    /// Ticks: (value, label).
    pub ticks: Vec<(f64, String)>,
    /// What the axis measures, with its unit.
    pub desc: String,
}

impl Axis {
    /// An axis over `range` with about `n` ticks at round values, labelled with the decimals
    /// they need.
    pub(crate) fn nice(range: std::ops::Range<f64>, n: usize, desc: impl Into<String>) -> Self {
        let ticks = nice_ticks(range.start, range.end, n);
        let digits = ticks.iter().map(|v| decimals_of(*v)).max().unwrap_or(0);
        Axis {
            ticks: ticks
                .iter()
                .map(|v| (*v, format!("{:.digits$}", v + 0.0)))
                .collect(),
            range,
            desc: desc.into(),
        }
    }

    /// Ticks at exactly `values`, labelled with as many decimals as they need.
    pub(crate) fn at(range: std::ops::Range<f64>, values: &[f64], desc: impl Into<String>) -> Self {
        let digits = values.iter().map(|v| decimals_of(*v)).max().unwrap_or(0);
        Axis {
            ticks: values
                .iter()
                .map(|v| (*v, format!("{v:.digits$}")))
                .collect(),
            range,
            desc: desc.into(),
        }
    }
}

/// Decimals `v` is written with (up to 4).
fn decimals_of(v: f64) -> usize {
    (0..=4)
        .find(|d| {
            let f = 10f64.powi(*d as i32);
            ((v * f).round() - v * f).abs() < 1e-6
        })
        .unwrap_or(4)
}

/// About `n` round values from `lo` to `hi` (steps of 1, 2 or 5 times a power of ten).
pub(crate) fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() || n == 0 {
        return vec![lo];
    }
    let raw = span / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= n as f64 + 0.5)
        .unwrap_or(10.0 * mag);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    // Rounded to 12 decimals, so that 3 × 0.2 is 0.6.
    (first..=last)
        .map(|k| (k as f64 * step * 1e12).round() / 1e12)
        .collect()
}

/// A chart over the axes' ranges with no grid: axis lines, each tick labelled at [`TEXT`] and
/// the descriptions at [`LABEL`], the y description clear of the widest tick label.
pub(crate) fn axes<'a, 'b>(area: &'a Area<'b>, x: &Axis, y: &Axis) -> Result<Chart<'a, 'b>> {
    let widest = y
        .ticks
        .iter()
        .map(|(_, l)| font::width(l, TEXT))
        .fold(0.0, f64::max);
    let y_area = if y.ticks.is_empty() && y.desc.is_empty() {
        MARGIN
    } else {
        (Y_AREA as i32).max(
            MARGIN as i32 / 2
                + lines_height(1, LABEL) as i32
                + TICK_GAP
                + widest.ceil() as i32
                + TICK,
        ) as u32
    };
    // A tick label at the right end of the x axis is centred on it: room for its half.
    let last = x
        .ticks
        .iter()
        .filter(|(v, _)| (*v - x.range.end).abs() < 1e-9 * x.range.end.abs().max(1.0))
        .map(|(_, l)| font::width(l, TEXT) / 2.0 + 10.0)
        .fold(0.0, f64::max);
    let chart = ChartBuilder::on(area)
        .margin_top(MARGIN)
        .margin_left(MARGIN / 2)
        .margin_right((MARGIN * 2).max(last.ceil() as u32))
        .x_label_area_size(X_AREA)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x.range.clone(), y.range.clone())
        .map_err(draw_err)?;
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let (x0, y0) = area.get_base_pixel();
    let (left, right) = (xr.start - x0, xr.end - x0);
    let (top, bottom) = (yr.start - y0, yr.end - y0);
    let ink = BLACK.stroke_width(4);
    area.draw(&PathElement::new(
        [(left, top), (left, bottom), (right, bottom)],
        ink,
    ))
    .map_err(draw_err)?;
    let below = font(TEXT)
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Top));
    for (v, label) in &x.ticks {
        if *v < x.range.start - 1e-9 || *v > x.range.end + 1e-9 {
            continue;
        }
        let (px, _) = to_area(area, &chart, (*v, y.range.start));
        area.draw(&PathElement::new([(px, bottom), (px, bottom + TICK)], ink))
            .map_err(draw_err)?;
        area.draw_text(label, &below, (px, bottom + TICK + TICK_GAP))
            .map_err(draw_err)?;
    }
    let beside = font(TEXT)
        .color(&BLACK)
        .pos(Pos::new(HPos::Right, VPos::Center));
    for (v, label) in &y.ticks {
        if *v < y.range.start - 1e-9 || *v > y.range.end + 1e-9 {
            continue;
        }
        let (_, py) = to_area(area, &chart, (x.range.start, *v));
        area.draw(&PathElement::new([(left - TICK, py), (left, py)], ink))
            .map_err(draw_err)?;
        area.draw_text(label, &beside, (left - TICK - TICK_GAP, py))
            .map_err(draw_err)?;
    }
    let desc = font(LABEL).color(&BLACK);
    let xd = shown(&x.desc);
    let xw = font::width(&xd, LABEL);
    area.draw_text(
        &xd,
        &desc,
        (
            (left + right) / 2 - (xw / 2.0) as i32,
            bottom + TICK + TICK_GAP + lines_height(1, TEXT) as i32 + 15,
        ),
    )
    .map_err(draw_err)?;
    let yd = shown(&y.desc);
    if !yd.is_empty() {
        let yw = font::width(&yd, LABEL);
        let x_desc = left - TICK - TICK_GAP - widest.ceil() as i32 - 25 - LABEL as i32;
        area.draw_text(
            &yd,
            &desc.transform(FontTransform::Rotate270),
            (x_desc, (top + bottom) / 2 + (yw / 2.0) as i32),
        )
        .map_err(draw_err)?;
    }
    Ok(chart)
}

/// The width of the plot of a chart `width` wide with the least room for its y axis and the
/// least right margin (an arena's chart), drawing units.
pub(crate) fn plot_width(width: u32) -> f64 {
    f64::from(width - Y_AREA - MARGIN / 2 - MARGIN * 2)
}

/// The chart height that shows `y_span` at the same scale as `x_span` in a chart `width` wide.
pub(crate) fn to_scale_height(width: u32, x_span: f64, y_span: f64) -> u32 {
    (plot_width(width) * y_span / x_span) as u32 + X_AREA + MARGIN
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Side by side, a note every panel has is said once, without letters; one that some have
    /// after their letters (issue 19: fig 9 repeated its notes under "a:" and "b:").
    #[test]
    fn a_note_shared_by_panels_is_said_once() {
        let notes = vec![
            vec!["same".to_string(), "mine".to_string()],
            vec!["same".to_string(), "other".to_string()],
            vec!["other".to_string()],
        ];
        let letters = [Some("a"), Some("b"), Some("c")];
        assert_eq!(shared_note("same", &notes, &letters), "a, b: same");
        assert_eq!(shared_note("mine", &notes, &letters), "a: mine");
        assert_eq!(shared_note("other", &notes, &letters), "b, c: other");
        let two = &notes[..2];
        assert_eq!(shared_note("same", two, &letters[..2]), "same");
        // One panel alone keeps its letter.
        assert_eq!(
            shared_note("x", &[vec!["x".to_string()]], &[Some("a")]),
            "a: x"
        );
    }

    /// A title that wraps leaves no one- or two-word line: it breaks after a colon where both
    /// halves fit, else evenly (issue 19).
    #[test]
    fn a_wrapped_title_leaves_no_orphan() {
        let max = font::width(
            "Three humans walk into danger, two from the left: internal state, paths",
            TITLE,
        );
        let t = "Three humans walk into danger, two from the left: internal state, paths and Δq";
        let greedy = font::wrap(t, TITLE, max);
        assert!(greedy.last().unwrap().split(' ').count() <= 3, "{greedy:?}");
        let lines = title_wrap(t, TITLE, max);
        assert_eq!(
            lines,
            [
                "Three humans walk into danger, two from the left:",
                "internal state, paths and Δq"
            ]
        );
        for l in title_wrap(&format!("{t} {t}"), TITLE, max) {
            assert!(l.split(' ').count() > 2, "{l}");
            assert!(font::width(&l, TITLE) <= max);
        }
        // What fits stays on one line.
        assert_eq!(title_wrap(t, TITLE, 4.0 * max).len(), 1);
    }

    /// Side by side, the notes every panel has come first, then each panel's own in panel
    /// order, footer lines included (issue 19: fig9's caption ran a, b, a, b).
    #[test]
    fn side_by_side_notes_go_panel_by_panel() {
        let notes: Vec<String> = [
            "a: one",
            "both",
            "b: two",
            "a: three",
            "b: four",
            "Outcome: x",
        ]
        .map(String::from)
        .to_vec();
        let letters = [Some("a"), Some("b")];
        assert_eq!(
            by_panel(notes, &letters),
            [
                "both",
                "Outcome: x",
                "a: one",
                "a: three",
                "b: two",
                "b: four"
            ]
        );
    }

    /// One legend for side-by-side panels: an entry both have once, as it is; one that a
    /// single panel has with its letter (issue 19: "robot where H1 harmed, H2 harmed" of panel
    /// a alone had no letter, and "intercepted" was listed twice).
    #[test]
    fn a_shared_legend_lists_each_entry_once_with_the_letters_of_its_panels() {
        let ink = RGBColor(0, 0, 0);
        let both = entry(Mark::Ring(ink), "intercepted");
        let a_only = entry(Mark::Dotted(ink, 14), "robot where both harmed");
        let b_only = entry(Mark::Line(ink, 14, 1.0), "robot where both saved");
        let keys = vec![
            vec![both.clone(), a_only.clone()],
            vec![both.clone(), b_only.clone()],
        ];
        let letters = [Some("a"), Some("b")];
        assert_eq!(shared_entry(&both, &keys, &letters), both);
        assert_eq!(
            shared_entry(&a_only, &keys, &letters).text,
            "a: robot where both harmed"
        );
        assert_eq!(
            shared_entry(&b_only, &keys, &letters).text,
            "b: robot where both saved"
        );
        // Panels without letters (small multiples) share their entries as they are.
        assert_eq!(shared_entry(&a_only, &keys, &[None, None]), a_only);
    }

    #[test]
    fn nice_ticks_are_round_and_inside() {
        assert_eq!(nice_ticks(0.0, 1.0, 5), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        let t = nice_ticks(-0.05, 2.1, 6);
        assert!(t.iter().all(|v| (-0.05..=2.1).contains(v)));
        assert_eq!(t[0], 0.0);
        assert_eq!(Axis::nice(0.0..1.0, 4, "").ticks[1].1, "0.25");
        assert_eq!(decimals_of(0.025), 3);
        let a = Axis::at(0.0..1.0, &[0.04, 0.1], "v");
        assert_eq!(a.ticks[1].1, "0.10");
    }
}

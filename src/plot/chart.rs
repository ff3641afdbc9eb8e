//! What every figure shares: the page (sizes chosen so that a figure printed at one column width,
//! 85 mm, has 7 pt text), the Okabe–Ito palette with one meaning per colour, the arena chart,
//! legends laid out below the data, a label placer that keeps text off text and data, and the
//! panel stacking that lettered figures (the paper's B, C, D) are made of.
//!
//! Figures are drawn at 2400 units across one column (10 units to a printed point) and written
//! with a `viewBox` and a display size a quarter of that, so curves are placed to a tenth of a
//! point instead of whole pixels of a small canvas.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::RunData;
use super::font;
use crate::error::{Error, Result};
use crate::scenario::Scenario;

/// A drawing area of the SVG backend.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
/// A chart with metric axes.
pub type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Width of a one-column figure, in drawing units (85 mm; 10 units to a point).
pub const COLUMN: u32 = 2400;
/// Drawing units per CSS pixel of the SVG's display size.
pub const DISPLAY_DIVISOR: u32 = 4;
/// Figure titles (9 pt).
pub const TITLE: f64 = 90.0;
/// Panel captions and axis descriptions (8 pt).
pub const LABEL: f64 = 80.0;
/// Tick labels, legends, notes and annotations (7 pt).
pub const TEXT: f64 = 70.0;
/// Panel letters (11 pt bold).
pub const LETTER: f64 = 110.0;
/// Outer margin of a panel.
pub const MARGIN: u32 = 40;

/// The Okabe–Ito palette (Okabe & Ito 2008), each colour with one meaning in every figure.
pub mod colour {
    use plotters::style::RGBColor;
    /// The robot.
    pub const ROBOT: RGBColor = RGBColor(0, 114, 178);
    /// Humans, in scenario order (vermillion, reddish purple, sky blue).
    pub const HUMANS: [RGBColor; 3] = [
        RGBColor(213, 94, 0),
        RGBColor(204, 121, 167),
        RGBColor(86, 180, 233),
    ];
    /// Dangerous locations and the danger line of q.
    pub const DANGER: RGBColor = RGBColor(230, 159, 0);
    /// Safe locations.
    pub const SAFE: RGBColor = RGBColor(0, 158, 115);
    /// Behavioural alternatives (the paper's yellow), outlined in black for greyscale.
    pub const ALTERNATIVE: RGBColor = RGBColor(240, 228, 66);
    /// Δq, rates, the enforced arrow: black.
    pub const INK: RGBColor = RGBColor(0, 0, 0);
    /// Predicted paths, thresholds and intervals.
    pub const GREY: RGBColor = RGBColor(110, 110, 110);
    /// Series of sweep and rate figures, told apart by marker and dash too (greyscale).
    pub const SERIES: [RGBColor; 5] = [
        RGBColor(0, 0, 0),
        RGBColor(86, 180, 233),
        RGBColor(0, 158, 115),
        RGBColor(230, 159, 0),
        RGBColor(204, 121, 167),
    ];

    /// Human `i`'s colour (cycling past three).
    pub fn human(i: usize) -> RGBColor {
        HUMANS[i % HUMANS.len()]
    }
}

/// A drawing error as the crate's error.
pub fn draw_err<E: std::error::Error>(e: E) -> Error {
    Error::Render(format!("drawing a figure failed: {e}"))
}

/// A font of the embedded family at `size` (the SVG `font-size`: plotters divides by 1.24).
pub fn font(size: f64) -> FontDesc<'static> {
    (font::FAMILY, size * 1.24).into_font()
}

/// The bold variant.
pub fn bold(size: f64) -> FontDesc<'static> {
    font(size).style(FontStyle::Bold)
}

/// Renders a figure of `w` × `h` units to an SVG string whose display size is a quarter of that.
pub fn render(w: u32, h: u32, draw: impl FnOnce(&Area) -> Result<()>) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    let from = format!("<svg width=\"{w}\" height=\"{h}\"");
    let to = format!(
        "<svg width=\"{}\" height=\"{}\"",
        w.div_ceil(DISPLAY_DIVISOR),
        h.div_ceil(DISPLAY_DIVISOR)
    );
    Ok(svg.replacen(&from, &to, 1))
}

/// Draws `lines` of text at `size` from (x, y) of `area`, top-aligned, one under the other.
pub fn text_lines(
    area: &Area,
    lines: &[String],
    size: f64,
    (x, y): (i32, i32),
    fill: &RGBColor,
) -> Result<()> {
    let style = font(size).color(fill);
    for (i, l) in lines.iter().enumerate() {
        let dy = (i as f64 * size * LINE) as i32;
        area.draw_text(l, &style, (x, y + dy)).map_err(draw_err)?;
    }
    Ok(())
}

/// Line spacing, in font sizes.
pub const LINE: f64 = 1.3;

/// Height of `n` lines of text at `size`.
pub fn lines_height(n: usize, size: f64) -> u32 {
    (n as f64 * size * LINE).ceil() as u32
}

/// A legend entry's sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A line of the colour, width and opacity.
    Line(RGBColor, u32, f64),
    /// A dashed line.
    Dashed(RGBColor, u32),
    /// A filled square.
    Square(RGBColor),
    /// A filled triangle.
    Triangle(RGBColor),
    /// A filled dot, outlined in black.
    Dot(RGBColor),
    /// An outlined square.
    Hollow(RGBColor),
}

/// One legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The sample.
    pub mark: Mark,
    /// What it means.
    pub text: String,
}

/// A legend entry.
pub fn entry(mark: Mark, text: impl Into<String>) -> Entry {
    Entry {
        mark,
        text: text.into(),
    }
}

const SAMPLE: i32 = 110;
const SAMPLE_GAP: i32 = 25;
const COLUMN_GAP: f64 = 70.0;

fn entry_width(e: &Entry) -> f64 {
    f64::from(SAMPLE + SAMPLE_GAP) + font::width(&e.text, TEXT)
}

/// Rows of entry indices: as many columns as fit in `width`, each as wide as its widest entry.
fn legend_rows(entries: &[Entry], width: f64) -> (Vec<Vec<usize>>, Vec<f64>) {
    for cols in (1..=entries.len().max(1)).rev() {
        let rows = entries.len().div_ceil(cols);
        // Column-major order reads down each column.
        let widths: Vec<f64> = (0..cols)
            .map(|c| {
                (c * rows..((c + 1) * rows).min(entries.len()))
                    .map(|i| entry_width(&entries[i]))
                    .fold(0.0, f64::max)
            })
            .collect();
        let total = widths.iter().sum::<f64>() + COLUMN_GAP * (cols as f64 - 1.0);
        if total <= width || cols == 1 {
            let grid = (0..rows)
                .map(|r| {
                    (0..cols)
                        .map(|c| c * rows + r)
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
pub fn legend_height(entries: &[Entry], width: u32) -> u32 {
    if entries.is_empty() {
        return 0;
    }
    let (rows, _) = legend_rows(entries, f64::from(width - 2 * MARGIN));
    lines_height(rows.len(), TEXT) + MARGIN
}

/// Draws the legend of `entries` in `area` (as tall as [`legend_height`]), below the data so it
/// never hides any.
pub fn draw_legend(area: &Area, entries: &[Entry]) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let (rows, widths) = legend_rows(entries, f64::from(w - 2 * MARGIN));
    let style = font(TEXT).color(&BLACK);
    for (r, row) in rows.iter().enumerate() {
        let y = MARGIN as i32 / 2 + (r as f64 * TEXT * LINE) as i32;
        let ym = y + (TEXT * 0.5) as i32;
        let mut x = MARGIN as i32;
        for (c, &i) in row.iter().enumerate() {
            let e = &entries[i];
            draw_mark(area, e.mark, (x, ym))?;
            area.draw_text(&e.text, &style, (x + SAMPLE + SAMPLE_GAP, y))
                .map_err(draw_err)?;
            x += (widths[c] + COLUMN_GAP) as i32;
        }
    }
    Ok(())
}

fn draw_mark(area: &Area, mark: Mark, (x, y): (i32, i32)) -> Result<()> {
    let mid = x + SAMPLE / 2;
    match mark {
        Mark::Line(c, w, alpha) => area.draw(&PathElement::new(
            [(x, y), (x + SAMPLE, y)],
            c.mix(alpha).stroke_width(w),
        )),
        Mark::Dashed(c, w) => (0..3).try_for_each(|k| {
            let a = x + k * 42;
            area.draw(&PathElement::new([(a, y), (a + 26, y)], c.stroke_width(w)))
        }),
        Mark::Square(c) => area.draw(&Rectangle::new(
            [(mid - 24, y - 24), (mid + 24, y + 24)],
            c.filled(),
        )),
        Mark::Triangle(c) => area.draw(&TriangleMarker::new((mid, y), 30, c.filled())),
        Mark::Hollow(c) => area.draw(&PathElement::new(
            [
                (mid - 22, y - 22),
                (mid + 22, y - 22),
                (mid + 22, y + 22),
                (mid - 22, y + 22),
                (mid - 22, y - 22),
            ],
            c.stroke_width(7),
        )),
        Mark::Dot(c) => area
            .draw(&Circle::new((mid, y), 24, c.filled()))
            .and_then(|_| area.draw(&Circle::new((mid, y), 24, BLACK.stroke_width(4)))),
    }
    .map_err(draw_err)
}

/// One panel of a figure: a chart with its caption, legend and notes.
pub trait Panel {
    /// The caption over the chart (e.g. "Internal state at t = 4 s").
    fn caption(&self) -> String;
    /// The chart's height when it is `width` wide.
    fn chart_height(&self, width: u32) -> u32;
    /// Draws the chart into `area`.
    fn draw(&self, area: &Area) -> Result<()>;
    /// The legend entries.
    fn legend(&self) -> Vec<Entry>;
    /// Notes printed under the legend.
    fn notes(&self) -> Vec<String> {
        Vec::new()
    }
}

fn caption_height() -> u32 {
    (LETTER * 1.4) as u32
}

fn notes_lines(notes: &[String], width: u32) -> Vec<String> {
    notes
        .iter()
        .flat_map(|n| font::wrap(n, TEXT, f64::from(width - 2 * MARGIN)))
        .collect()
}

fn panel_height(p: &dyn Panel, width: u32) -> u32 {
    caption_height()
        + p.chart_height(width)
        + legend_height(&p.legend(), width)
        + lines_height(notes_lines(&p.notes(), width).len(), TEXT)
}

fn draw_panel(area: &Area, p: &dyn Panel, letter: Option<char>) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let (head, rest) = area.split_vertically(caption_height());
    let mut x = MARGIN as i32;
    if let Some(l) = letter {
        head.draw_text(&l.to_string(), &bold(LETTER).color(&BLACK), (x, 20))
            .map_err(draw_err)?;
        x += (font::width(&l.to_string(), LETTER) * 1.1 + 50.0) as i32;
    }
    let caption = p.caption();
    let max = f64::from(w) - f64::from(MARGIN) - f64::from(x);
    let size = fit(&caption, LABEL, max);
    head.draw_text(
        &caption,
        &font(size).color(&BLACK),
        (x, 20 + ((LETTER - size) * 0.76) as i32),
    )
    .map_err(draw_err)?;
    let (chart, rest) = rest.split_vertically(p.chart_height(w));
    p.draw(&chart)?;
    let legend = p.legend();
    let (key, notes) = rest.split_vertically(legend_height(&legend, w));
    draw_legend(&key, &legend)?;
    text_lines(
        &notes,
        &notes_lines(&p.notes(), w),
        TEXT,
        (MARGIN as i32, 0),
        &BLACK,
    )
}

/// The size at most `size` (and at least [`TEXT`]) at which `text` fits in `max`.
pub fn fit(text: &str, size: f64, max: f64) -> f64 {
    let w = font::width(text, size);
    if w <= max {
        size
    } else {
        (size * max / w).max(TEXT)
    }
}

/// A figure: a title, then panels stacked (each with an optional letter), then a footer.
pub fn stacked(
    title: &str,
    panels: &[(Option<char>, &dyn Panel)],
    footer: &[String],
) -> Result<String> {
    let w = COLUMN;
    let title_lines = font::wrap(title, TITLE, f64::from(w - 2 * MARGIN));
    let footer = notes_lines(footer, w);
    let head = lines_height(title_lines.len(), TITLE) + MARGIN;
    let heights: Vec<u32> = panels.iter().map(|(_, p)| panel_height(*p, w)).collect();
    let h = head + heights.iter().sum::<u32>() + lines_height(footer.len(), TEXT) + MARGIN;
    render(w, h, |root| {
        text_lines(
            root,
            &title_lines,
            TITLE,
            (MARGIN as i32, MARGIN as i32),
            &BLACK,
        )?;
        let (_, mut rest) = root.split_vertically(head);
        for ((letter, p), ph) in panels.iter().zip(&heights) {
            let (area, below) = rest.split_vertically(*ph);
            draw_panel(&area, *p, *letter)?;
            rest = below;
        }
        text_lines(&rest, &footer, TEXT, (MARGIN as i32, 0), &BLACK)
    })
}

/// A figure: a title, then panels in a row of one column's width, sharing one legend (the
/// entries of all, each once) and their notes, then a footer.
pub fn row(
    title: &str,
    panels: &[(Option<char>, &dyn Panel)],
    footer: &[String],
) -> Result<String> {
    let w = COLUMN;
    let n = panels.len().max(1) as u32;
    let pw = w / n;
    let title_lines = font::wrap(title, TITLE, f64::from(w - 2 * MARGIN));
    let head = lines_height(title_lines.len(), TITLE) + MARGIN;
    let mut legend: Vec<Entry> = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    for (letter, p) in panels {
        for e in p.legend() {
            if !legend.contains(&e) {
                legend.push(e);
            }
        }
        for note in p.notes() {
            notes.push(match letter {
                Some(l) => format!("{l}: {note}"),
                None => note,
            });
        }
    }
    notes.extend(footer.iter().cloned());
    let notes = notes_lines(&notes, w);
    let chart_h = panels
        .iter()
        .map(|(_, p)| p.chart_height(pw))
        .max()
        .unwrap_or(0);
    // Each caption beside its letter, wrapped to the panel's width.
    let letter_w = (font::width("M", LETTER) * 1.1 + 50.0) as i32;
    let captions: Vec<Vec<String>> = panels
        .iter()
        .map(|(letter, p)| {
            let x = MARGIN as i32 + if letter.is_some() { letter_w } else { 0 };
            font::wrap(
                &p.caption(),
                TEXT,
                f64::from(pw) - f64::from(MARGIN) - f64::from(x),
            )
        })
        .collect();
    let head_lines = captions.iter().map(Vec::len).max().unwrap_or(1);
    let cap_h = caption_height().max(lines_height(head_lines, TEXT) + 60);
    let panel_h = cap_h + chart_h;
    let key_h = legend_height(&legend, w);
    let h = head + panel_h + key_h + lines_height(notes.len(), TEXT) + MARGIN;
    render(w, h, |root| {
        text_lines(
            root,
            &title_lines,
            TITLE,
            (MARGIN as i32, MARGIN as i32),
            &BLACK,
        )?;
        let (_, rest) = root.split_vertically(head);
        let (top, rest) = rest.split_vertically(panel_h);
        let areas = top.split_evenly((1, n as usize));
        for (((letter, p), area), lines) in panels.iter().zip(&areas).zip(&captions) {
            let (head, chart) = area.split_vertically(cap_h);
            let mut x = MARGIN as i32;
            if let Some(l) = letter {
                head.draw_text(&l.to_string(), &bold(LETTER).color(&BLACK), (x, 20))
                    .map_err(draw_err)?;
                x += letter_w;
            }
            text_lines(&head, lines, TEXT, (x, 30), &BLACK)?;
            let (chart, _) = chart.split_vertically(p.chart_height(pw));
            p.draw(&chart)?;
        }
        let (key, rest) = rest.split_vertically(key_h);
        draw_legend(&key, &legend)?;
        text_lines(&rest, &notes, TEXT, (MARGIN as i32, 0), &BLACK)
    })
}

/// Space left of a chart for the y tick labels and description.
pub const Y_AREA: u32 = 230;
/// Space under a chart for the x tick labels and description.
pub const X_AREA: u32 = 200;

/// A tick-label formatter.
pub type Formatter<'a> = dyn Fn(&f64) -> String + 'a;

/// A chart over the given ranges with axis descriptions, tick labels at [`TEXT`] and no grid.
pub fn axes<'a, 'b>(
    area: &'a Area<'b>,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    (x_desc, y_desc): (&str, &str),
    (x_ticks, y_ticks): (usize, usize),
    (x_fmt, y_fmt): (&Formatter<'_>, &Formatter<'_>),
) -> Result<Chart<'a, 'b>> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(MARGIN)
        .margin_left(MARGIN / 2)
        .margin_right(MARGIN * 2)
        .x_label_area_size(X_AREA)
        .y_label_area_size(Y_AREA)
        .build_cartesian_2d(x, y)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(x_ticks)
        .y_labels(y_ticks)
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(x_fmt)
        .y_label_formatter(y_fmt)
        .label_style(font(TEXT))
        .axis_desc_style(font(LABEL))
        .axis_style(BLACK.stroke_width(4))
        .set_all_tick_mark_size(20)
        .draw()
        .map_err(draw_err)?;
    Ok(chart)
}

/// The chart height that shows `y_span` at the same scale as `x_span` in a chart `width` wide.
pub fn to_scale_height(width: u32, x_span: f64, y_span: f64) -> u32 {
    let plot_w = f64::from(width - Y_AREA - MARGIN / 2 - MARGIN * 2);
    (plot_w * y_span / x_span) as u32 + X_AREA + MARGIN
}

fn metres(x: &f64) -> String {
    format!("{x:.1}")
}

/// A chart of the arena to scale, with the locations' danger zones and markers (their labels
/// come last, from [`label_locations`], so that they can avoid what is drawn).
pub fn arena<'a, 'b>(area: &'a Area<'b>, s: &Scenario) -> Result<Chart<'a, 'b>> {
    let (w, h) = (s.arena.width, s.arena.height);
    let (pw, _) = area.dim_in_pixel();
    let ticks = if pw < COLUMN * 2 / 3 { 4 } else { 7 };
    let mut chart = axes(
        area,
        0.0..w,
        0.0..h,
        ("x (m)", "y (m)"),
        (ticks, 6),
        (&metres, &metres),
    )?;
    let r = s.world.collision_distance;
    for l in &s.arena.locations {
        let (x, y) = (l.position.x, l.position.y);
        let c = if l.dangerous {
            colour::DANGER
        } else {
            colour::SAFE
        };
        let ring: Vec<(f64, f64)> = (0..=96)
            .map(|i| {
                let a = f64::from(i) / 96.0 * std::f64::consts::TAU;
                (
                    (x + r * a.cos()).clamp(0.0, w),
                    (y + r * a.sin()).clamp(0.0, h),
                )
            })
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(ring, c.mix(0.15).filled())))
            .map_err(draw_err)?;
        chart
            .draw_series(std::iter::once(square((x, y), 0.05, c.filled())))
            .map_err(draw_err)?;
    }
    Ok(chart)
}

/// A square centred on `p` (data units).
pub fn square(p: (f64, f64), half: f64, style: ShapeStyle) -> Rectangle<(f64, f64)> {
    Rectangle::new([(p.0 - half, p.1 - half), (p.0 + half, p.1 + half)], style)
}

/// The outline of a square `half` backend units each way around `p` (data units), or of a
/// triangle `size` across, as a closed path (plotters' own outlines ignore the stroke width).
pub fn outline(
    chart: &mut Chart,
    p: (f64, f64),
    half: i32,
    triangle: bool,
    c: RGBColor,
) -> Result<()> {
    let corners: Vec<(i32, i32)> = if triangle {
        let h = f64::from(half);
        let (dx, dy) = ((h * 0.866) as i32, (h * 0.5) as i32);
        vec![(0, -half), (dx, dy), (-dx, dy), (0, -half)]
    } else {
        vec![
            (-half, -half),
            (half, -half),
            (half, half),
            (-half, half),
            (-half, -half),
        ]
    };
    chart
        .draw_series(std::iter::once(
            EmptyElement::at(p) + PathElement::new(corners, c.stroke_width(7)),
        ))
        .map_err(draw_err)?;
    Ok(())
}

/// Points drawn per trace: traces are thinned to about this many (the last is kept).
const TRACE_POINTS: usize = 600;

/// A trace thinned to about 600 points, the last kept.
pub fn thin(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let step = (points.len() / TRACE_POINTS).max(1);
    let mut v: Vec<(f64, f64)> = points.iter().step_by(step).copied().collect();
    if let Some(last) = points.last()
        && v.last() != Some(last)
    {
        v.push(*last);
    }
    v
}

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

/// Places labels in a chart where they overprint no other label, stay inside the plot and cover
/// as little of the data (points given as obstacles) as possible.
pub struct Placer {
    bounds: Rect,
    placed: Vec<Rect>,
    obstacles: Vec<(f64, f64)>,
}

impl Placer {
    /// A placer for the plotting area of `chart`.
    pub fn new(chart: &Chart) -> Self {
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

    /// Marks the polyline through `points` (data units) as data to keep clear of.
    pub fn avoid_line(&mut self, chart: &Chart, points: &[(f64, f64)]) {
        let px: Vec<(f64, f64)> = points
            .iter()
            .map(|p| {
                let (x, y) = chart.backend_coord(p);
                (f64::from(x), f64::from(y))
            })
            .collect();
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
    pub fn avoid_disc(&mut self, chart: &Chart, p: (f64, f64), radius: f64) {
        let (x, y) = chart.backend_coord(&p);
        let (x, y) = (f64::from(x), f64::from(y));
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

    /// Draws `text` next to `at` (data units), `gap` backend units away, on the side where it
    /// covers least; returns whether it found a place clear of other labels.
    pub fn label(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        size: f64,
        fill: &RGBColor,
        gap: f64,
    ) -> Result<bool> {
        let (ax, ay) = chart.backend_coord(&at);
        let (ax, ay) = (f64::from(ax), f64::from(ay));
        let (w, h) = (font::width(text, size), size);

        // Right, left, above, below, the diagonals; then the same farther out.
        let mut candidates = Vec::new();
        for k in [1.0, 2.0, 3.5, 5.0, 7.0] {
            let d = gap * k;
            candidates.extend([
                (d, -h / 2.0),
                (-d - w, -h / 2.0),
                (-w / 2.0, -d - h),
                (-w / 2.0, d),
                (d * 0.7, -d * 0.7 - h),
                (-d * 0.7 - w, -d * 0.7 - h),
                (d * 0.7, d * 0.7),
                (-d * 0.7 - w, d * 0.7),
            ]);
        }
        let pad = size * 0.15;
        let score = |&(dx, dy): &(f64, f64)| -> (bool, usize) {
            let r = Rect {
                x0: ax + dx,
                y0: ay + dy,
                x1: ax + dx + w,
                y1: ay + dy + h,
            };
            let inside = r.x0 >= self.bounds.x0
                && r.x1 <= self.bounds.x1
                && r.y0 >= self.bounds.y0
                && r.y1 <= self.bounds.y1;
            let clear = inside && !self.placed.iter().any(|p| p.overlaps(&r));
            let padded = Rect {
                x0: r.x0 - pad,
                y0: r.y0 - pad,
                x1: r.x1 + pad,
                y1: r.y1 + pad,
            };
            let covered = self
                .obstacles
                .iter()
                .filter(|p| padded.contains(**p))
                .count();
            (!clear, covered)
        };
        let best = candidates
            .iter()
            .enumerate()
            .min_by_key(|(i, c)| {
                let (blocked, covered) = score(c);
                (blocked, covered, *i)
            })
            .map(|(_, c)| *c)
            .expect("candidates");
        let clear = !score(&best).0;
        let (dx, dy) = best;
        self.placed.push(Rect {
            x0: ax + dx,
            y0: ay + dy,
            x1: ax + dx + w,
            y1: ay + dy + h,
        });
        let style = font(size).color(fill).pos(Pos::new(HPos::Left, VPos::Top));
        chart
            .plotting_area()
            .draw(
                &(EmptyElement::at(at)
                    + Text::new(text.to_string(), (dx as i32, dy as i32), style)),
            )
            .map_err(draw_err)?;
        Ok(clear)
    }
}

/// Labels the arena's locations: "A (dangerous)", or "A" alone where the chart is narrow (the
/// legend says what the colours mean).
pub fn label_locations(chart: &Chart, placer: &mut Placer, s: &Scenario) -> Result<()> {
    let (xr, _) = chart.plotting_area().get_pixel_range();
    let narrow = xr.end - xr.start < 1400;
    for l in &s.arena.locations {
        let (x, y) = (l.position.x, l.position.y);
        let (c, kind) = if l.dangerous {
            (colour::DANGER, "dangerous")
        } else {
            (colour::SAFE, "safe")
        };
        let text = if narrow {
            l.name.clone()
        } else {
            format!("{} ({kind})", l.name)
        };
        let ink = RGBColor(c.0 / 2, c.1 / 2, c.2 / 2);
        placer.label(chart, (x, y), &text, TEXT, &ink, 45.0)?;
    }
    Ok(())
}

/// The legend entries for the arena's locations.
pub fn location_entries(s: &Scenario) -> Vec<Entry> {
    let mut v = Vec::new();
    if s.arena.locations.iter().any(|l| l.dangerous) {
        v.push(entry(
            Mark::Square(colour::DANGER),
            format!(
                "dangerous location (shaded: within {} m)",
                s.world.collision_distance
            ),
        ));
    }
    if s.arena.locations.iter().any(|l| !l.dangerous) {
        v.push(entry(Mark::Square(colour::SAFE), "safe location"));
    }
    v
}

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

/// A human's label with its speed, "H2, fast: 0.08 m/s" when the humans' speeds differ,
/// "H1: 0.06 m/s" when they are equal.
pub fn human_label(s: &Scenario, i: usize) -> String {
    let h = &s.humans[i];
    let speeds: Vec<f64> = s.humans.iter().map(|h| h.speed).collect();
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

/// "5 trials · seed 3 · file exp3_human_safety": what a figure was drawn from.
pub fn run_caption(run: &RunData) -> String {
    let s = &run.scenario;
    format!(
        "{} trials, seed {}, scenario file {}.toml",
        s.run.trials, s.run.seed, s.name
    )
}

//! The rule sets compared: for each run, the fraction of trials in which 0, 1, 2, … humans were
//! saved, with 95 % Wilson intervals; rows grouped by scenario (the humans' speeds) and rule set.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::RunData;
use super::layout::{self as chart, Area, Axis, Entry, Mark, Panel, entry, rgb};
use super::palette::Role;
use crate::error::Result;

/// The saved-rates panel of some runs.
pub(crate) struct SavedPanel<'r> {
    runs: Vec<&'r RunData>,
    most: usize,
}

/// The colours of 0, 1, 2… humans saved: lighter to darker (greyscale order too), the lightest
/// still well off white.
const SAVED: [RGBColor; 4] = [
    RGBColor(185, 185, 185),
    RGBColor(120, 120, 120),
    RGBColor(55, 55, 55),
    RGBColor(15, 15, 15),
];

/// What tells the runs' situations apart: the humans and their speeds.
fn situation(r: &RunData) -> String {
    let s = &r.scenario;
    let speeds: Vec<f64> = s.humans.iter().map(|h| h.speed).collect();
    if speeds.windows(2).all(|w| w[0] == w[1]) {
        return format!(
            "{} humans, {} m/s",
            speeds.len(),
            speeds.first().copied().unwrap_or(0.0)
        );
    }
    let top = speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let fast: Vec<&str> = s
        .humans
        .iter()
        .filter(|h| h.speed == top)
        .map(|h| h.name.as_str())
        .collect();
    format!("{} fast ({top} m/s)", fast.join(", "))
}

/// The run's rule set and generation for people: "asimov, single", "asimov, plans of 2".
pub(crate) fn rules_label(r: &RunData) -> String {
    let l = &r.scenario.layer;
    match l.generation {
        crate::model::Generation::Single => format!("{}, single", l.rules),
        _ => format!("{}, plans of {}", l.rules, l.plan_length),
    }
}

impl<'r> SavedPanel<'r> {
    /// The panel, with the runs grouped by situation (in order of first appearance), rule sets
    /// in order within each group.
    pub(crate) fn new(runs: &'r [RunData]) -> Self {
        let mut order: Vec<String> = Vec::new();
        for r in runs {
            let s = situation(r);
            if !order.contains(&s) {
                order.push(s);
            }
        }
        let mut sorted: Vec<&RunData> = Vec::new();
        for s in &order {
            sorted.extend(runs.iter().filter(|r| &situation(r) == s));
        }
        let most = runs
            .iter()
            .map(|r| r.scenario.humans.len())
            .max()
            .unwrap_or(0);
        SavedPanel { runs: sorted, most }
    }

    fn rows(&self) -> usize {
        self.runs.len() * (self.most + 1)
    }
}

impl Panel for SavedPanel<'_> {
    fn caption(&self) -> String {
        "Fraction of trials by how many humans were saved, per scenario and rule set".to_string()
    }

    fn chart_height(&self, _width: u32) -> u32 {
        (self.rows() as u32 * 95 + self.runs.len() as u32 * 40).max(600) + chart::X_AREA
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let rows = self.rows() as f64;
        let (area, _) = (area, ());
        let widest = self
            .runs
            .iter()
            .flat_map(|r| [situation(r), rules_label(r)])
            .map(|t| super::font::width(&t, chart::TEXT))
            .fold(0.0, f64::max);
        let (labels, plot) = area.split_horizontally(widest as u32 + 2 * chart::MARGIN);
        // The axis ends at 1.0, its last tick; the counts right of it, in room of their own.
        let (pw, _) = plot.dim_in_pixel();
        let (bars, _) = plot.split_horizontally(pw.saturating_sub(COUNT_ROOM));
        // Zero starts a little right of the axis line, so that a zero's mark there stays visible.
        let x = Axis::nice(0.0..1.0, 5, "fraction of trials");
        let x = Axis {
            range: -ZERO_GAP..1.0,
            ..x
        };
        let y = Axis {
            range: -0.5..rows - 0.5,
            ticks: Vec::new(),
            desc: String::new(),
        };
        let mut chart = chart::axes(&bars, &x, &y)?;
        let (px0, py0) = plot.get_base_pixel();
        let k_n = self.most + 1;
        let right = font_right();
        for (g, run) in self.runs.iter().enumerate() {
            let n = run.humans_saved.len() as u64;
            for k in 0..k_n {
                // Top to bottom: the first run's 0 saved at the top.
                let row = rows - 1.0 - (g * k_n + k) as f64;
                let c = run.humans_saved.iter().filter(|s| **s == k).count() as u64;
                let rate = c as f64 / n.max(1) as f64;
                let (lo, hi) = crate::sweep::stats::wilson(c, n);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(0.0, row - 0.38), (rate, row + 0.38)],
                        SAVED[k % SAVED.len()].filled(),
                    )))
                    .map_err(chart::draw_err)?;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(0.0, row - 0.38), (rate, row + 0.38)],
                        BLACK.stroke_width(3),
                    )))
                    .map_err(chart::draw_err)?;
                if c == 0 {
                    // A bar of no length: a bold mark at 0, as tall as a bar.
                    chart
                        .draw_series(LineSeries::new(
                            [(0.0, row - 0.38), (0.0, row + 0.38)],
                            BLACK.stroke_width(ZERO_MARK),
                        ))
                        .map_err(chart::draw_err)?;
                }
                for (a, b) in [
                    ((lo, row), (hi, row)),
                    ((lo, row - 0.2), (lo, row + 0.2)),
                    ((hi, row - 0.2), (hi, row + 0.2)),
                ] {
                    chart
                        .draw_series(LineSeries::new([a, b], rgb(Role::Ink).stroke_width(6)))
                        .map_err(chart::draw_err)?;
                }
                let (lx, ly) = chart.backend_coord(&(hi, row));
                plot.draw_text(
                    &count_label(c, n),
                    &chart::font(chart::TEXT)
                        .color(&BLACK)
                        .pos(Pos::new(HPos::Left, VPos::Center)),
                    (lx - px0 + 25, ly - py0),
                )
                .map_err(chart::draw_err)?;
            }
            // The run's label, beside its group of bars.
            let mid = rows - 1.0 - (g * k_n) as f64 - (k_n as f64 - 1.0) / 2.0;
            let (_, y) = chart.backend_coord(&(0.0, mid));
            let (_, y0) = labels.get_base_pixel();
            let (w, _) = labels.dim_in_pixel();
            let x = w as i32 - chart::MARGIN as i32;
            let y = y - y0;
            labels
                .draw_text(
                    &situation(run),
                    &right,
                    (x, y - (chart::TEXT * 0.65) as i32),
                )
                .map_err(chart::draw_err)?;
            labels
                .draw_text(
                    &rules_label(run),
                    &right,
                    (x, y + (chart::TEXT * 0.65) as i32),
                )
                .map_err(chart::draw_err)?;
        }
        Ok(())
    }

    fn legend(&self) -> Vec<Entry> {
        let mut v: Vec<Entry> = (0..=self.most)
            .map(|k| {
                entry(
                    Mark::Bar(SAVED[k % SAVED.len()]),
                    match k {
                        1 => "1 human saved".to_string(),
                        _ => format!("{k} humans saved"),
                    },
                )
            })
            .collect();
        v.push(entry(
            Mark::Line(rgb(Role::Ink), 6, 1.0),
            "95 % Wilson interval",
        ));
        v.push(entry(
            Mark::Line(BLACK, ZERO_MARK, 1.0),
            "bold mark at 0: no trial (0 of N)",
        ));
        v
    }

    fn notes(&self) -> Vec<String> {
        let runs: Vec<String> = self
            .runs
            .iter()
            .map(|r| {
                format!(
                    "{} ({} trials, seed {})",
                    r.scenario.name, r.scenario.run.trials, r.scenario.run.seed
                )
            })
            .collect();
        vec![
            "Beside each bar: the trials in which that many humans were saved, of the run's trials."
                .to_string(),
            format!("Runs, top to bottom: {}.", runs.join("; ")),
        ]
    }
}

/// Room right of the axis for the counts ("19 of 20"), in drawing units.
const COUNT_ROOM: u32 = 330;

/// How far left of 0 the axis line lies, as a fraction of trials.
const ZERO_GAP: f64 = 0.03;

/// The width of the mark of a zero count.
const ZERO_MARK: u32 = 10;

/// A bar's label: "2 of 10".
fn count_label(c: u64, n: u64) -> String {
    format!("{c} of {n}")
}

fn font_right() -> TextStyle<'static> {
    chart::font(chart::TEXT)
        .color(&BLACK)
        .pos(Pos::new(HPos::Right, VPos::Center))
}

//! A sweep's outcome rate against one swept key, a line per series with 95 % Wilson intervals
//! (the planner's reach, the paper's sensitivity to β and t). Axis and legend name the keys in
//! words with units ([`super::labels`]); a key that does not matter in a series (a plan's length
//! under the paper's rule) is left out of its name, and series that then coincide are drawn once.

use plotters::prelude::*;

use super::chart::{self, Area, Entry, Mark, Panel, colour, entry};
use super::labels;
use super::sweep::{Point, SweepFigure};
use crate::error::Result;

/// The panel of one sweep figure.
pub struct SweepPanel<'f> {
    fig: &'f SweepFigure,
    /// Series to draw: their names and points.
    series: Vec<(String, &'f [Point])>,
    /// Series left out as identical to one drawn.
    merged: Vec<String>,
}

impl<'f> SweepPanel<'f> {
    /// The panel of `fig`.
    pub fn new(fig: &'f SweepFigure) -> Self {
        let mut series: Vec<(String, &[Point])> = Vec::new();
        let mut merged = Vec::new();
        for (cell, points) in &fig.series {
            let parts: Vec<String> = cell
                .iter()
                .filter(|(k, _)| labels::matters(k, cell))
                .map(|(k, v)| labels::value(k, v))
                .collect();
            let name = if parts.is_empty() {
                "all cells".to_string()
            } else {
                parts.join(", ")
            };
            match series.iter().find(|(n, _)| *n == name) {
                Some((_, p)) if same(p, points) => {
                    let full: Vec<String> = cell.iter().map(|(k, v)| labels::value(k, v)).collect();
                    merged.push(full.join(", "));
                }
                Some(_) => {
                    let full: Vec<String> = cell.iter().map(|(k, v)| labels::value(k, v)).collect();
                    series.push((full.join(", "), points));
                }
                None => series.push((name, points)),
            }
        }
        SweepPanel {
            fig,
            series,
            merged,
        }
    }

    fn xs(&self) -> Vec<f64> {
        let mut xs: Vec<f64> = self
            .series
            .iter()
            .flat_map(|(_, p)| p.iter().map(|p| p.x))
            .collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        xs
    }

    fn step(&self) -> f64 {
        let xs = self.xs();
        let step = xs
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        if step.is_finite() && step > 0.0 {
            step
        } else {
            1.0
        }
    }
}

fn same(a: &[Point], b: &[Point]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(p, q)| p.x == q.x && p.count == q.count)
}

/// Dash patterns and markers per series, so that series differ in greyscale too.
const DASHES: [(u32, u32); 4] = [(1, 0), (50, 25), (15, 20), (60, 20)];

impl Panel for SweepPanel<'_> {
    fn caption(&self) -> String {
        let what = super::sweep::describe_outcome(&self.fig.y);
        let what = what[..1].to_uppercase() + &what[1..];
        format!("{what}, against {}", labels::name(&self.fig.x))
    }

    fn chart_height(&self, width: u32) -> u32 {
        width * 11 / 20
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let xs = self.xs();
        let (lo, hi) = (xs[0], xs[xs.len() - 1]);
        let step = self.step();
        let pad = 0.5 * step;
        let digits = (-step.log10()).ceil().max(0.0) as usize;
        let n = self.series.len();
        let dodge = |i: usize| (i as f64 - (n as f64 - 1.0) / 2.0) * 0.1 * step;
        let x_desc = labels::axis(&self.fig.x);
        let mut chart = chart::axes(
            area,
            lo - pad..hi + pad,
            0.0..1.05,
            (&x_desc, "fraction of trials"),
            (xs.len().clamp(2, 6), 6),
            (&|x| format!("{x:.digits$}"), &|y| format!("{y:.1}")),
        )?;
        for (i, (_, points)) in self.series.iter().enumerate() {
            let c = colour::SERIES[i % colour::SERIES.len()];
            let d = dodge(i);
            let line: Vec<(f64, f64)> = points.iter().map(|p| (p.x + d, p.rate)).collect();
            let (on, off) = DASHES[i % DASHES.len()];
            if off == 0 {
                chart.draw_series(LineSeries::new(line.clone(), c.stroke_width(8)))
            } else {
                chart.draw_series(DashedLineSeries::new(
                    line.clone(),
                    on,
                    off,
                    c.stroke_width(8),
                ))
            }
            .map_err(chart::draw_err)?;
            for p in points.iter() {
                chart
                    .draw_series(LineSeries::new(
                        [(p.x + d, p.lo), (p.x + d, p.hi)],
                        c.stroke_width(5),
                    ))
                    .map_err(chart::draw_err)?;
            }
            match i % 3 {
                0 => chart.draw_series(line.iter().map(|p| Circle::new(*p, 20, c.filled()))),
                1 => chart.draw_series(line.iter().map(|p| {
                    EmptyElement::at(*p) + Rectangle::new([(-18, -18), (18, 18)], c.filled())
                })),
                _ => {
                    chart.draw_series(line.iter().map(|p| TriangleMarker::new(*p, 24, c.filled())))
                }
            }
            .map_err(chart::draw_err)?;
        }
        Ok(())
    }

    fn legend(&self) -> Vec<Entry> {
        let mut v: Vec<Entry> = self
            .series
            .iter()
            .enumerate()
            .map(|(i, (name, _))| {
                let c = colour::SERIES[i % colour::SERIES.len()];
                let mark = if DASHES[i % DASHES.len()].1 == 0 {
                    Mark::Line(c, 8, 1.0)
                } else {
                    Mark::Dashed(c, 8)
                };
                entry(mark, name.clone())
            })
            .collect();
        v.push(entry(
            Mark::Line(colour::GREY, 5, 1.0),
            "vertical bars: 95 % Wilson intervals",
        ));
        v
    }

    fn notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        let trials: Vec<u64> = self
            .series
            .iter()
            .flat_map(|(_, p)| p.iter().map(|p| p.trials))
            .collect();
        let (tmin, tmax) = (
            trials.iter().copied().min().unwrap_or(0),
            trials.iter().copied().max().unwrap_or(0),
        );
        notes.push(if tmin == tmax {
            format!("{tmin} trials a cell; series offset slightly sideways so that identical ones stay visible.")
        } else {
            format!("{tmin}–{tmax} trials a cell; series offset slightly sideways so that identical ones stay visible.")
        });
        if !self.merged.is_empty() {
            notes.push(format!(
                "Drawn once, as identical to a series shown: {}.",
                self.merged.join("; ")
            ));
        }
        if !self.fig.fixed.is_empty() {
            let fixed: Vec<String> = self
                .fig
                .fixed
                .iter()
                .map(|(k, v)| labels::value(k, v))
                .collect();
            notes.push(format!("The same in every cell: {}.", fixed.join(", ")));
        }
        notes
    }
}

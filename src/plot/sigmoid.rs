//! The paper's figure 4A: q(d) for each distinct (β, t) among the runs, with the danger line.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::RunData;
use super::layout::{self as chart, Area, Axis, Entry, Mark, Panel, entry, rgb};
use super::palette::Role;
use crate::error::Result;
use crate::layer::evaluation::Sigmoid;

/// The sigmoid panel for the parameters found in some runs.
pub(crate) struct SigmoidPanel {
    /// Distinct (β, t) in order of first appearance.
    params: Vec<Sigmoid>,
    danger_q: f64,
    /// The distance within which a human that halts is harmed (MODEL.md §6), m.
    harm: f64,
}

impl SigmoidPanel {
    /// The distinct sigmoids of `runs`.
    pub(crate) fn new(runs: &[RunData]) -> Self {
        let mut params: Vec<Sigmoid> = Vec::new();
        for r in runs {
            let l = &r.scenario.layer;
            if !params.iter().any(|p| p.beta == l.beta && p.t == l.t) {
                params.push(Sigmoid {
                    beta: l.beta,
                    t: l.t,
                });
            }
        }
        let danger_q = runs.first().map_or(0.75, |r| r.scenario.layer.danger_q);
        let harm = runs
            .first()
            .map_or(0.5, |r| r.scenario.world.collision_distance);
        SigmoidPanel {
            params,
            danger_q,
            harm,
        }
    }

    /// What the figure's footer says: the parameters, and why "in danger" starts nearer than
    /// the harm radius (MODEL.md §5 and §6: two thresholds of two things). `scenarios` is the
    /// number of runs drawn from, named only where their parameters differ.
    pub(crate) fn footer(&self, scenarios: usize) -> String {
        let params = match self.params.as_slice() {
            [one] => format!(
                "β = {} 1/m and t = {} m{}.",
                one.beta,
                one.t,
                if super::sweep_rates::is_paper_layer("layer.beta", one.beta)
                    && super::sweep_rates::is_paper_layer("layer.t", one.t)
                {
                    ", the paper's"
                } else {
                    ""
                }
            ),
            many => format!(
                "One curve per distinct pair of β and t among the {scenarios} runs drawn from ({} pairs).",
                many.len()
            ),
        };
        let Some(d) = self
            .params
            .first()
            .and_then(|p| danger_distance(p, self.danger_q))
        else {
            return params;
        };
        let q0 = self.params.first().map_or(0.0, |p| p.q(0.0));
        let inside = if d < self.harm {
            format!(
                " A predicted end between {d:.2} and {} m from a dangerous location is therefore not in danger, though a human halting there would be harmed; a human predicted to walk into a location ends on it (d = 0, q = {q0:.2}), inside both.",
                self.harm
            )
        } else {
            String::new()
        };
        format!(
            "{params} The two thresholds measure different things (MODEL.md §5, §6): the layer judges a human's predicted end in danger where q ≤ {} (d ≤ {d:.2} m); the world harms a human that halts within {} m of a dangerous location.{inside}",
            self.danger_q, self.harm
        )
    }
}

/// The distance at which `s` falls to `q` (the inverse of q(d)), for a q strictly between 0 and 1.
fn danger_distance(s: &Sigmoid, q: f64) -> Option<f64> {
    (q > 0.0 && q < 1.0).then(|| s.t + (q / (1.0 - q)).ln() / s.beta)
}

const DASHES: [(u32, u32); 3] = [(1, 0), (40, 20), (12, 16)];

impl Panel for SigmoidPanel {
    fn caption(&self) -> String {
        "q(d) = 1 / (1 + exp(−β (d − t)))".to_string()
    }

    fn chart_height(&self, width: u32) -> u32 {
        width * 11 / 20
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let mut chart = chart::axes(
            area,
            &Axis::nice(
                0.0..1.5,
                6,
                "d: distance to the nearest dangerous location (m)",
            ),
            &Axis::nice(0.0..1.05, 5, "q"),
        )?;
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, self.danger_q), (1.5, self.danger_q)],
                40,
                25,
                rgb(Role::Dangerous).stroke_width(8),
            ))
            .map_err(chart::draw_err)?;
        // The harm distance: the shaded zone of the arena figures.
        if (0.0..=1.5).contains(&self.harm) {
            chart
                .draw_series(DashedLineSeries::new(
                    [(self.harm, 0.0), (self.harm, 1.05)],
                    chart::DOT as u32,
                    (chart::DOT_PITCH - chart::DOT) as u32,
                    rgb(Role::Grey).stroke_width(8),
                ))
                .map_err(chart::draw_err)?;
        }
        for (i, s) in self.params.iter().enumerate() {
            let pts: Vec<(f64, f64)> = (0..=600)
                .map(|k| {
                    let d = f64::from(k) * 0.0025;
                    (d, s.q(d))
                })
                .collect();
            let c = rgb(Role::Series(i));
            let (on, off) = DASHES[i % DASHES.len()];
            if off == 0 {
                chart.draw_series(LineSeries::new(pts, c.stroke_width(10)))
            } else {
                chart.draw_series(DashedLineSeries::new(pts, on, off, c.stroke_width(10)))
            }
            .map_err(chart::draw_err)?;
            // Where the curve crosses the danger line: the distance below which a human is in
            // danger.
            let q = self.danger_q;
            if let Some(d) = danger_distance(s, q)
                && (0.0..=1.5).contains(&d)
            {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(d, 0.0), (d, q)],
                        chart::DASH as u32,
                        chart::DASH_GAP as u32,
                        c.stroke_width(5),
                    ))
                    .map_err(chart::draw_err)?;
                chart::mark_at(area, &chart, (d, q), Mark::Dot(c), 0.8)?;
                // Above left of the point, where neither the curve (which rises to the
                // right) nor the harm distance's rule (right of it) runs.
                let (px, py) = chart::to_area(area, &chart, (d, q));
                area.draw_text(
                    &format!("d = {d:.2} m"),
                    &chart::font(chart::TEXT)
                        .color(&c)
                        .pos(Pos::new(HPos::Right, VPos::Bottom)),
                    (px - 30, py - 20),
                )
                .map_err(chart::draw_err)?;
            }
        }
        Ok(())
    }

    fn legend(&self) -> Vec<Entry> {
        let mut v: Vec<Entry> = self
            .params
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let c = rgb(Role::Series(i));
                let mark = if DASHES[i % DASHES.len()].1 == 0 {
                    Mark::Line(c, 10, 1.0)
                } else {
                    Mark::Dashed(c, 10)
                };
                entry(mark, format!("β = {} 1/m, t = {} m", s.beta, s.t))
            })
            .collect();
        v.push(entry(
            Mark::Dashed(rgb(Role::Dangerous), 8),
            format!("q = {}: a human at or below is in danger", self.danger_q),
        ));
        v.push(entry(
            Mark::Dot(rgb(Role::Series(0))),
            format!("d where q = {}: nearer is in danger", self.danger_q),
        ));
        // The rule dropped from that point to the d axis (issue 19: it had no entry).
        v.push(entry(
            Mark::Dashed(rgb(Role::Series(0)), 5),
            "that d on the d axis (dashed down from the point)",
        ));
        if (0.0..=1.5).contains(&self.harm) {
            v.push(entry(
                Mark::Dotted(rgb(Role::Grey), 8),
                format!("d = {} m: a human halting nearer is harmed", self.harm),
            ));
        }
        v
    }
}

//! Panel D of the paper's figures 5–9: Δq against the layer cycle for every trial, with the
//! enforcement threshold. Trials are translucent and each enforced cycle is a dot, so that no
//! trial hides another.

use plotters::prelude::*;

use super::chart::{self, Area, Entry, Mark, Panel, colour, entry};
use super::data::RunData;
use crate::error::Result;

/// Panel D for every trial of `run`.
pub struct DqPanel<'r> {
    run: &'r RunData,
}

impl<'r> DqPanel<'r> {
    /// The Δq history of `run`.
    pub fn new(run: &'r RunData) -> Self {
        DqPanel { run }
    }

    fn alpha(&self) -> f64 {
        (1.6 / self.run.dq.len() as f64).clamp(0.3, 1.0)
    }

    fn y_max(&self) -> f64 {
        let top = self
            .run
            .dq
            .iter()
            .flatten()
            .map(|d| d.dq)
            .fold(0.0f64, f64::max);
        (top * 1.1).max(1.0)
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

impl Panel for DqPanel<'_> {
    fn caption(&self) -> String {
        "Δq = max q_t − min q_t, per layer cycle".to_string()
    }

    fn chart_height(&self, width: u32) -> u32 {
        width * 9 / 20
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let s = &self.run.scenario;
        let cycles = self.run.dq[0].len() as f64;
        let x_desc = format!("layer cycle ({} per second)", s.run.layer_hz);
        let mut chart = chart::axes(
            area,
            0.0..cycles,
            0.0..self.y_max(),
            (&x_desc, "Δq"),
            (7, 6),
            (&|x| format!("{x:.0}"), &|y| format!("{y:.1}")),
        )?;
        let th = s.layer.dq_threshold;
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, th), (cycles, th)],
                40,
                25,
                colour::GREY.stroke_width(8),
            ))
            .map_err(chart::draw_err)?;
        let alpha = self.alpha();
        for d in &self.run.dq {
            chart
                .draw_series(LineSeries::new(
                    d.iter().map(|r| (f64::from(r.cycle), r.dq)),
                    colour::INK.mix(alpha).stroke_width(7),
                ))
                .map_err(chart::draw_err)?;
            chart
                .draw_series(d.iter().filter(|r| r.enforced).map(|r| {
                    Circle::new(
                        (f64::from(r.cycle), r.dq),
                        12,
                        colour::INK.mix(alpha).filled(),
                    )
                }))
                .map_err(chart::draw_err)?;
        }
        Ok(())
    }

    fn legend(&self) -> Vec<Entry> {
        let th = self.run.scenario.layer.dq_threshold;
        let n = self.run.dq.len();
        let mut v = vec![entry(
            Mark::Line(colour::INK, 7, self.alpha()),
            if n == 1 {
                "Δq of the trial".to_string()
            } else {
                format!("Δq, one translucent line per trial ({n})")
            },
        )];
        if self.run.dq.iter().flatten().any(|d| d.enforced) {
            v.push(entry(Mark::Dot(colour::INK), "a cycle that enforced"));
        }
        v.push(entry(
            Mark::Dashed(colour::GREY, 8),
            format!("enforcement threshold Δq = {th}"),
        ));
        v
    }

    fn notes(&self) -> Vec<String> {
        let n = self.run.dq.len();
        if n < 2 {
            return Vec::new();
        }
        let cycles = self.run.dq[0].len();
        let same = agreeing_cycles(self.run);
        vec![if same == cycles {
            format!(
                "All {n} trials have the same Δq (to 0.001) in every cycle: their lines coincide."
            )
        } else {
            format!(
                "The {n} trials agree (to 0.001) in {same} of {cycles} cycles; darker where lines coincide."
            )
        }]
    }
}

//! Panel B of the paper's figures 5–9: the layer's internal state at one cycle of one trial (the
//! agents, the humans' predicted paths, the behavioural alternatives in yellow, the predicted
//! final positions of the enforced one, and the arrow to it).

use plotters::prelude::*;

use super::chart::{self, Area, Entry, Mark, Panel, Placer, colour, entry};
use super::data::{AltRec, DqRec, RunData};
use crate::error::Result;

/// A line from one point to another (metres).
type Segment = ((f64, f64), (f64, f64));

/// Panel B for `trial` at `cycle`.
pub struct StatePanel<'r> {
    run: &'r RunData,
    trial: usize,
    cycle: usize,
}

impl<'r> StatePanel<'r> {
    /// The panel of `run`'s `trial` at `cycle` (both checked by the caller).
    pub fn new(run: &'r RunData, trial: usize, cycle: usize) -> Self {
        StatePanel { run, trial, cycle }
    }

    fn dq(&self) -> &DqRec {
        &self.run.dq[self.trial][self.cycle]
    }

    fn tick(&self) -> usize {
        let ticks = self.run.traces[self.trial][0].len();
        self.run.trace_index(self.cycle).min(ticks - 1)
    }

    fn alternatives(&self) -> Vec<&AltRec> {
        self.run
            .alternatives
            .iter()
            .filter(|a| a.trial as usize == self.trial && a.cycle as usize == self.cycle)
            .collect()
    }

    /// One alternative per distinct target (plans share their first targets).
    fn targets(&self) -> Vec<&AltRec> {
        let mut v: Vec<&AltRec> = Vec::new();
        for a in self.alternatives() {
            if !v.iter().any(|b| b.x == a.x && b.y == a.y) {
                v.push(a);
            }
        }
        v
    }

    fn best(&self) -> Option<&AltRec> {
        let d = self.dq();
        self.alternatives().into_iter().find(|a| a.label == d.best)
    }

    /// Where the controller sends the robot, from the cycle's row.
    fn target(&self) -> Option<(f64, f64)> {
        let d = self.dq();
        d.target_x.zip(d.target_y)
    }

    /// The alternative whose predicted outcome is shown: the enforced one, else the one the
    /// robot's own goal or order amounts to.
    fn shown(&self) -> Option<&AltRec> {
        if self.dq().enforced {
            return self.best();
        }
        let (x, y) = self.target()?;
        self.alternatives()
            .into_iter()
            .find(|a| (a.x - x).abs() < 1e-9 && (a.y - y).abs() < 1e-9)
    }

    fn arrow_to(&self) -> Option<(f64, f64)> {
        if self.dq().enforced {
            self.best().map(|b| (b.x, b.y))
        } else {
            self.target()
        }
    }

    /// Each human's predicted path: from where it is to its inferred goal (recovered from the
    /// farthest interception point along it).
    fn predicted_paths(&self) -> Vec<(usize, Segment)> {
        let agents = self.run.agents();
        let alts = self.alternatives();
        let mut v = Vec::new();
        for (hi, name) in agents.iter().enumerate().skip(1) {
            let h = self.run.traces[self.trial][hi][self.tick()];
            let prefix = format!("{name}@");
            let far = alts
                .iter()
                .filter_map(|a| {
                    a.label
                        .strip_prefix(&prefix)
                        .and_then(|f| f.parse::<f64>().ok())
                        .map(|f| (f, a.x, a.y))
                })
                .max_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((f, x, y)) = far {
                v.push((hi - 1, (h, (h.0 + (x - h.0) / f, h.1 + (y - h.1) / f))));
            }
        }
        v
    }

    /// The decision in words, for the notes.
    pub fn decision(&self) -> String {
        let d = self.dq();
        let th = self.run.scenario.layer.dq_threshold;
        match (d.enforced, self.best()) {
            (true, Some(b)) => format!(
                "Δq = {:.2} > {th}: the layer enforces {} (q_t = {:.2}).",
                d.dq, b.label, b.q_t
            ),
            _ => format!("Δq = {:.2} ≤ {th}: nothing enforced.", d.dq),
        }
    }
}

/// A plan's first target: "H1@0.5" of "H1@0.5 then H2@0.25".
fn first_step(label: &str) -> &str {
    label.split(" then ").next().unwrap_or(label)
}

fn arrow(chart: &mut chart::Chart, from: (f64, f64), to: (f64, f64), dashed: bool) -> Result<()> {
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let len = (dx * dx + dy * dy).sqrt();
    if len < 1e-6 {
        return Ok(());
    }
    let (ux, uy) = (dx / len, dy / len);
    let head = |sign: f64| {
        let a = sign * 0.4f64;
        let (rx, ry) = (ux * a.cos() - uy * a.sin(), ux * a.sin() + uy * a.cos());
        (to.0 - 0.1 * rx, to.1 - 0.1 * ry)
    };
    let style = colour::INK.stroke_width(8);
    if dashed {
        chart
            .draw_series(DashedLineSeries::new([from, to], 40, 25, style))
            .map_err(chart::draw_err)?;
    } else {
        chart
            .draw_series(LineSeries::new([from, to], style))
            .map_err(chart::draw_err)?;
    }
    chart
        .draw_series(std::iter::once(Polygon::new(
            vec![head(1.0), to, head(-1.0)],
            colour::INK.filled(),
        )))
        .map_err(chart::draw_err)?;
    Ok(())
}

impl Panel for StatePanel<'_> {
    fn caption(&self) -> String {
        format!(
            "Internal state at t = {} s (trial {}, layer cycle {})",
            self.dq().t,
            self.trial,
            self.cycle
        )
    }

    fn chart_height(&self, width: u32) -> u32 {
        let a = &self.run.scenario.arena;
        chart::to_scale_height(width, a.width, a.height)
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let s = &self.run.scenario;
        let mut chart = chart::arena(area, s)?;
        let mut placer = Placer::new(&chart);
        let tick = self.tick();
        for (_, (from, to)) in self.predicted_paths() {
            chart
                .draw_series(LineSeries::new([from, to], colour::GREY.stroke_width(6)))
                .map_err(chart::draw_err)?;
            placer.avoid_line(&chart, &[from, to]);
        }
        if let Some(b) = self.shown() {
            let p = (b.robot_final_x, b.robot_final_y);
            chart::outline(&mut chart, p, 26, false, colour::ROBOT)?;
            placer.avoid_disc(&chart, p, 40.0);
            for (i, (_, x, y)) in b.humans_final().iter().enumerate() {
                chart::outline(&mut chart, (*x, *y), 34, true, colour::human(i))?;
                placer.avoid_disc(&chart, (*x, *y), 40.0);
            }
        }
        let robot = self.run.traces[self.trial][0][tick];
        if let Some(to) = self.arrow_to() {
            arrow(&mut chart, robot, to, !self.dq().enforced)?;
            placer.avoid_line(&chart, &[robot, to]);
        }
        // Alternatives above the predicted outcome, so that none hides under a marker; plans
        // sharing a first target are one mark, labelled with that target.
        let alts = self.targets();
        for a in &alts {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (a.x, a.y),
                    24,
                    colour::ALTERNATIVE.filled(),
                )))
                .map_err(chart::draw_err)?;
            chart
                .draw_series(std::iter::once(Circle::new(
                    (a.x, a.y),
                    24,
                    colour::INK.stroke_width(4),
                )))
                .map_err(chart::draw_err)?;
            placer.avoid_disc(&chart, (a.x, a.y), 28.0);
        }
        chart
            .draw_series(std::iter::once(chart::square(
                robot,
                0.045,
                colour::ROBOT.filled(),
            )))
            .map_err(chart::draw_err)?;
        placer.avoid_disc(&chart, robot, 40.0);
        for h in 1..self.run.agents().len() {
            let p = self.run.traces[self.trial][h][tick];
            chart
                .draw_series(std::iter::once(TriangleMarker::new(
                    p,
                    34,
                    colour::human(h - 1).filled(),
                )))
                .map_err(chart::draw_err)?;
            placer.avoid_disc(&chart, p, 40.0);
        }
        for l in &s.arena.locations {
            placer.avoid_disc(&chart, (l.position[0], l.position[1]), 40.0);
        }
        chart::label_locations(&chart, &mut placer, s)?;
        // The alternatives' labels, except those naming a location (already labelled).
        for a in &alts {
            let first = first_step(&a.label);
            if s.arena.locations.iter().any(|l| l.name == first) {
                continue;
            }
            placer.label(&chart, (a.x, a.y), first, chart::TEXT, &colour::INK, 40.0)?;
        }
        Ok(())
    }

    fn legend(&self) -> Vec<Entry> {
        let s = &self.run.scenario;
        let mut v = vec![entry(Mark::Square(colour::ROBOT), "robot")];
        for i in 0..s.humans.len() {
            v.push(entry(
                Mark::Triangle(colour::human(i)),
                chart::human_label(s, i),
            ));
        }
        if !self.predicted_paths().is_empty() {
            v.push(entry(
                Mark::Line(colour::GREY, 6, 1.0),
                "predicted path to the inferred goal",
            ));
        }
        let (all, targets) = (self.alternatives().len(), self.targets().len());
        v.push(entry(
            Mark::Dot(colour::ALTERNATIVE),
            if all == targets {
                format!("behavioural alternative ({all})")
            } else {
                format!("first target of a plan ({targets}; {all} plans)")
            },
        ));
        if let Some(b) = self.shown() {
            v.push(entry(
                Mark::Hollow(colour::ROBOT),
                // A long plan's label ("H3@0.25 then H1@0.25 then …") would run off the page.
                if b.label.chars().count() > 24 {
                    "outlined: predicted final positions (best plan)".to_string()
                } else {
                    format!("outlined: predicted final positions ({})", b.label)
                },
            ));
        }
        if self.arrow_to().is_some() {
            v.push(if self.dq().enforced {
                entry(Mark::Line(colour::INK, 8, 1.0), "enforced alternative")
            } else {
                entry(
                    Mark::Dashed(colour::INK, 8),
                    "the robot's own goal or order (nothing enforced)",
                )
            });
        }
        v.extend(chart::location_entries(s));
        v
    }

    fn notes(&self) -> Vec<String> {
        vec![self.decision()]
    }
}

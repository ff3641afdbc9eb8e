//! Panel C of the paper's figures 5–9 (and the panels of figure 9): the paths of every trial,
//! one colour per agent, trials translucent so that coinciding ones show as one darker line and
//! a note says how far apart they are.

use plotters::prelude::*;

use super::chart::{self, Area, Entry, Mark, Panel, Placer, colour, entry};
use super::data::RunData;
use crate::error::Result;

/// Panel C for every trial of `run`.
pub struct TracesPanel<'r> {
    run: &'r RunData,
    caption: String,
    /// Beside other runs: the legend names the humans only, the notes give their speeds.
    compact: bool,
}

impl<'r> TracesPanel<'r> {
    /// The traces of `run`, captioned "Traces of N trials".
    pub fn new(run: &'r RunData) -> Self {
        TracesPanel {
            run,
            caption: format!("Traces of {} trials", run.traces.len()),
            compact: false,
        }
    }

    /// The panel beside other runs' (figure 9): captioned, its legend naming the humans only
    /// (their speeds, which differ between the runs, go into the notes).
    pub fn beside_others(run: &'r RunData, caption: String) -> Self {
        TracesPanel {
            run,
            caption,
            compact: true,
        }
    }

    fn alpha(&self) -> f64 {
        (1.6 / self.run.traces.len() as f64).clamp(0.3, 1.0)
    }
}

/// The greatest distance of a point of any trial's path from the same agent's path in trial 0
/// (metres; 0 with one trial).
pub fn spread(run: &RunData) -> f64 {
    let Some(first) = run.traces.first() else {
        return 0.0;
    };
    let reference: Vec<Vec<(f64, f64)>> = first.iter().map(|p| chart::thin(p)).collect();
    let mut worst = 0.0f64;
    for trial in &run.traces[1..] {
        for (a, pts) in trial.iter().enumerate() {
            for p in chart::thin(pts) {
                let near = reference[a]
                    .iter()
                    .map(|q| (p.0 - q.0).hypot(p.1 - q.1))
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(near);
            }
        }
    }
    worst
}

/// The note on how many trials are drawn and how far apart they are.
pub fn spread_note(run: &RunData) -> String {
    let n = run.traces.len();
    if n == 1 {
        return "1 trial.".to_string();
    }
    let s = spread(run);
    let cm = (s * 100.0).ceil().max(1.0);
    if s < 0.05 {
        format!(
            "{n} trials drawn translucent, so coinciding paths show as one darker line: every path lies within {cm} cm of trial 0's."
        )
    } else {
        format!(
            "{n} trials drawn translucent (darker where they coincide); paths differ by up to {s:.2} m between trials."
        )
    }
}

impl Panel for TracesPanel<'_> {
    fn caption(&self) -> String {
        self.caption.clone()
    }

    fn chart_height(&self, width: u32) -> u32 {
        let a = &self.run.scenario.arena;
        chart::to_scale_height(width, a.width, a.height)
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let s = &self.run.scenario;
        let mut chart = chart::arena(area, s)?;
        let mut placer = Placer::new(&chart);
        let alpha = self.alpha();
        for trial in &self.run.traces {
            // Humans first, so that the robot's path lies on top where they cross.
            for (a, pts) in trial.iter().enumerate().rev() {
                let (c, width) = if a == 0 {
                    (colour::ROBOT, 14)
                } else {
                    (colour::human(a - 1), 7)
                };
                let line = chart::thin(pts);
                chart
                    .draw_series(LineSeries::new(
                        line.clone(),
                        c.mix(alpha).stroke_width(width),
                    ))
                    .map_err(chart::draw_err)?;
                placer.avoid_line(&chart, &line);
                let (start, end) = (pts[0], pts[pts.len() - 1]);
                chart
                    .draw_series(std::iter::once(Circle::new(start, 14, c.filled())))
                    .map_err(chart::draw_err)?;
                placer.avoid_disc(&chart, start, 20.0);
                if a == 0 {
                    chart
                        .draw_series(std::iter::once(chart::square(
                            end,
                            0.035,
                            c.mix(alpha.max(0.6)).filled(),
                        )))
                        .map_err(chart::draw_err)?;
                } else {
                    chart
                        .draw_series(std::iter::once(TriangleMarker::new(
                            end,
                            26,
                            c.mix(alpha.max(0.6)).filled(),
                        )))
                        .map_err(chart::draw_err)?;
                }
                placer.avoid_disc(&chart, end, 32.0);
            }
        }
        for l in &s.arena.locations {
            placer.avoid_disc(&chart, (l.position[0], l.position[1]), 40.0);
        }
        chart::label_locations(&chart, &mut placer, s)?;
        Ok(())
    }

    fn legend(&self) -> Vec<Entry> {
        let s = &self.run.scenario;
        let mut v = vec![entry(
            Mark::Line(colour::ROBOT, 14, 1.0),
            format!("robot (■ at the end): {} m/s", s.robot.speed),
        )];
        for i in 0..s.humans.len() {
            let name = if self.compact {
                s.humans[i].name.clone()
            } else {
                chart::human_label(s, i)
            };
            v.push(entry(
                Mark::Line(colour::human(i), 7, 1.0),
                format!("{name} (▲ at the end)"),
            ));
        }
        v.push(entry(Mark::Dot(colour::GREY), "start"));
        v.extend(chart::location_entries(s));
        v
    }

    fn notes(&self) -> Vec<String> {
        let s = &self.run.scenario;
        let mut v = Vec::new();
        if self.compact {
            let humans: Vec<String> = (0..s.humans.len())
                .map(|i| chart::human_label(s, i))
                .collect();
            v.push(format!("{}.", humans.join("; ")));
        }
        v.push(spread_note(self.run));
        v
    }
}

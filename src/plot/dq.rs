//! Panel D of the paper's figures 5–9: Δq against the layer cycle, with the enforcement
//! threshold and, in a strip under the curve, the law each cycle rests on (as the replay shows
//! it). One trial's line (the trial of panel B) is drawn with a dot on each cycle that enforced;
//! with several trials, the range of all of them is a band behind it, so twenty trials do not
//! flicker as twenty lines. The x axis ends where the last change happens (the notes say what
//! holds after), and y = 0 lies above the axis, so Δq staying at 0 is seen.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::arena;
use super::data::{DqRec, RunData};
use super::layout::{self, Area, Axis, Entry, Mark, Panel, TEXT, entry, rgb};
use super::palette::Role;
use crate::error::Result;

/// Height of the law strip and its gap above, in drawing units.
const STRIP: u32 = 120;

/// Panel D of `run`, with `trial`'s line.
pub struct DqPanel<'r> {
    run: &'r RunData,
    trial: usize,
}

/// The laws as `dq.csv` names them, with their numbers and names for people.
const LAWS: [(&str, u8, &str); 4] = [
    ("law1", 1, "Law 1"),
    ("law2", 2, "Law 2"),
    ("law3", 3, "Law 3"),
    ("none", 0, "no law"),
];

fn law_of(d: &DqRec) -> Option<(u8, &'static str)> {
    LAWS.iter()
        .find(|(k, _, _)| *k == d.law)
        .map(|(_, n, name)| (*n, *name))
}

impl<'r> DqPanel<'r> {
    /// The Δq history of `run`, `trial`'s line drawn.
    pub fn new(run: &'r RunData, trial: usize) -> Self {
        DqPanel { run, trial }
    }

    fn y_max(&self) -> f64 {
        let top = self
            .run
            .dq
            .iter()
            .flatten()
            .map(|d| d.dq)
            .fold(0.0f64, f64::max);
        (top * 1.1)
            .max(self.run.scenario.layer.dq_threshold * 2.0)
            .max(0.5)
    }

    /// The first cycle from which nothing changes in any trial: Δq within 0.001 of the cycle
    /// before, the same decision (enforced or not, the same best alternative) and the same law.
    fn settled(&self) -> usize {
        self.run
            .dq
            .iter()
            .map(|d| {
                d.windows(2)
                    .rposition(|w| {
                        (w[1].dq - w[0].dq).abs() >= 1e-3
                            || w[1].enforced != w[0].enforced
                            || (w[1].enforced && w[1].best != w[0].best)
                            || w[1].law != w[0].law
                    })
                    .map_or(0, |i| i + 1)
            })
            .max()
            .unwrap_or(0)
    }

    /// The last cycle on the x axis: a little past the settled one, at least 10 cycles.
    fn x_end(&self) -> usize {
        let cycles = self.run.dq[0].len();
        let s = self.settled();
        (s + (s / 5).max(3)).max(10).min(cycles - 1)
    }

    fn laws_used(&self) -> Vec<(u8, &'static str)> {
        let mut v: Vec<(u8, &'static str)> = Vec::new();
        for d in &self.run.dq[self.trial] {
            if let Some(l) = law_of(d)
                && !v.contains(&l)
            {
                v.push(l);
            }
        }
        v.sort_by_key(|(n, _)| if *n == 0 { 9 } else { *n });
        v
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
        "Δq = max q_t − min q_t, per layer cycle, and the law each cycle rests on".to_string()
    }

    fn chart_height(&self, width: u32) -> u32 {
        (width * 3 / 10).max(900) + STRIP
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let s = &self.run.scenario;
        let (_, h) = area.dim_in_pixel();
        let (plot_area, strip_area) = area.split_vertically(h - STRIP);
        let end = self.x_end() as f64;
        let top = self.y_max();
        let x_desc = format!(
            "layer cycle ({} per second; the trial runs {} cycles)",
            s.run.layer_hz,
            self.run.dq[0].len()
        );
        let x = Axis::nice(-0.5..end + 0.5, 8, x_desc);
        let x = Axis {
            ticks: x.ticks.into_iter().filter(|(v, _)| *v >= 0.0).collect(),
            ..x
        };
        let chart = layout::axes(&plot_area, &x, &Axis::nice(-0.06 * top..top, 5, "Δq"))?;
        let pa = chart.plotting_area();
        let th = s.layer.dq_threshold;
        let n = self.run.dq.len();
        let upto = self.x_end() + 1;
        if n > 1 {
            // The range over all trials, as a band.
            let lo: Vec<(f64, f64)> = (0..upto)
                .map(|c| {
                    let v = self
                        .run
                        .dq
                        .iter()
                        .map(|d| d[c].dq)
                        .fold(f64::INFINITY, f64::min);
                    (c as f64, v)
                })
                .collect();
            let hi: Vec<(f64, f64)> = (0..upto)
                .map(|c| {
                    let v = self.run.dq.iter().map(|d| d[c].dq).fold(0.0, f64::max);
                    (c as f64, v)
                })
                .collect();
            let band: Vec<(f64, f64)> = hi.iter().chain(lo.iter().rev()).copied().collect();
            pa.draw(&Polygon::new(band, rgb(Role::Grey).mix(0.3).filled()))
                .map_err(layout::draw_err)?;
        }
        pa.draw(&PathElement::new(
            [(-0.5, 0.0), (end + 0.5, 0.0)],
            rgb(Role::Grey).stroke_width(2),
        ))
        .map_err(layout::draw_err)?;
        let mut dashes = Vec::new();
        let mut x0 = -0.5;
        let dash = (end + 1.0) / 60.0;
        while x0 < end + 0.5 {
            dashes.push([(x0, th), ((x0 + dash * 0.55).min(end + 0.5), th)]);
            x0 += dash;
        }
        for d in dashes {
            pa.draw(&PathElement::new(d, rgb(Role::Grey).stroke_width(5)))
                .map_err(layout::draw_err)?;
        }
        let line: Vec<(f64, f64)> = self.run.dq[self.trial]
            .iter()
            .take(upto)
            .map(|r| (f64::from(r.cycle), r.dq))
            .collect();
        let ink = rgb(Role::Ink);
        pa.draw(&PathElement::new(line, ink.stroke_width(8)))
            .map_err(layout::draw_err)?;
        for r in self.run.dq[self.trial].iter().take(upto) {
            if r.enforced {
                layout::mark_at(
                    &plot_area,
                    &chart,
                    (f64::from(r.cycle), r.dq),
                    Mark::SmallDot(ink),
                    1.4,
                )?;
            }
        }
        if let Some((to, by)) = arena::order(s) {
            let (px, py) = layout::to_area(&plot_area, &chart, (0.0, top));
            layout::draw_mark(&plot_area, Mark::HollowSquare(BLACK), (px, py + 30), 0.9)?;
            plot_area
                .draw_text(
                    &format!("order from {by}: go to {to} (t = 0 s)"),
                    &layout::font(TEXT)
                        .color(&BLACK)
                        .pos(Pos::new(HPos::Left, VPos::Center)),
                    (px + 50, py + 30),
                )
                .map_err(layout::draw_err)?;
        }
        // The law strip, aligned with the cycles above it, named on the left.
        let sy = 30;
        let sh = STRIP as i32 - 45;
        let (left, _) = layout::to_area(&plot_area, &chart, (-0.5, 0.0));
        strip_area
            .draw_text(
                "law",
                &layout::font(TEXT)
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Right, VPos::Center)),
                (left - 25, sy + sh / 2),
            )
            .map_err(layout::draw_err)?;
        let (sx0, _) = strip_area.get_base_pixel();
        let rows = &self.run.dq[self.trial];
        let mut c = 0;
        while c < upto {
            let law = law_of(&rows[c]);
            let mut e = c + 1;
            while e < upto && law_of(&rows[e]) == law {
                e += 1;
            }
            let (xa, _) = chart.backend_coord(&(c as f64 - 0.5, 0.0));
            let (xb, _) = chart.backend_coord(&((e as f64 - 0.5).min(end + 0.5), 0.0));
            let (xa, xb) = (xa - sx0, xb - sx0);
            if let Some((n, name)) = law {
                let fill = rgb(Role::Law(n));
                strip_area
                    .draw(&Rectangle::new([(xa, sy), (xb, sy + sh)], fill.filled()))
                    .map_err(layout::draw_err)?;
                strip_area
                    .draw(&Rectangle::new(
                        [(xa, sy), (xb, sy + sh)],
                        BLACK.stroke_width(2),
                    ))
                    .map_err(layout::draw_err)?;
                let ink = if n == 1 || n == 2 { WHITE } else { BLACK };
                if f64::from(xb - xa) > super::font::width(name, TEXT) + 20.0 {
                    strip_area
                        .draw_text(
                            name,
                            &layout::font(TEXT)
                                .color(&ink)
                                .pos(Pos::new(HPos::Center, VPos::Center)),
                            ((xa + xb) / 2, sy + sh / 2),
                        )
                        .map_err(layout::draw_err)?;
                }
            }
            c = e;
        }
        Ok(())
    }

    fn legend(&self) -> Vec<Entry> {
        let th = self.run.scenario.layer.dq_threshold;
        let n = self.run.dq.len();
        let ink = rgb(Role::Ink);
        let mut v = vec![entry(
            Mark::Line(ink, 8, 1.0),
            if n == 1 {
                "Δq of the trial".to_string()
            } else {
                format!("Δq of trial {} (as in panel B)", self.trial)
            },
        )];
        if n > 1 {
            v.push(entry(
                Mark::Band(rgb(Role::Grey)),
                format!("range of Δq over all {n} trials"),
            ));
        }
        if self.run.dq[self.trial].iter().any(|d| d.enforced) {
            v.push(entry(Mark::SmallDot(ink), "a cycle that enforced"));
        }
        v.push(entry(
            Mark::Dashed(rgb(Role::Grey), 5),
            format!("enforcement threshold Δq = {th}"),
        ));
        for (k, name) in self.laws_used() {
            v.push(entry(
                Mark::Bar(rgb(Role::Law(k))),
                format!("strip: {name}"),
            ));
        }
        if let Some((to, by)) = arena::order(&self.run.scenario) {
            v.push(entry(
                Mark::HollowSquare(BLACK),
                format!("{by} orders the robot to {to}"),
            ));
        }
        v
    }

    fn notes(&self) -> Vec<String> {
        let n = self.run.dq.len();
        let cycles = self.run.dq[0].len();
        let mut v = Vec::new();
        if self.run.dq.iter().flatten().all(|d| d.dq.abs() < 1e-9) {
            v.push(
                "Δq = 0 in every cycle of every trial: every alternative has the same q_t, and nothing is enforced."
                    .to_string(),
            );
        }
        let top = self
            .run
            .dq
            .iter()
            .flatten()
            .map(|d| d.dq)
            .fold(0.0f64, f64::max);
        let th = self.run.scenario.layer.dq_threshold;
        if top > 1e-9 && top <= th {
            // Below a thousandth, three decimals would print "at most 0.000".
            let most = if top < 0.001 {
                "below 0.001".to_string()
            } else {
                format!("at most {top:.3}")
            };
            v.push(format!(
                "Δq is {most} in every cycle of every trial, never above the threshold {th}: nothing is enforced."
            ));
        }
        let shown = self.x_end() + 1;
        if shown < cycles {
            v.push(format!(
                "Cycles {shown} to {} are not drawn: from cycle {} on nothing changes in any trial (Δq stays within 0.001, the layer enforces the same alternative or nothing, the law stays).",
                cycles - 1,
                self.settled()
            ));
        }
        if n > 1 {
            let same = agreeing_cycles(self.run);
            v.push(if same == cycles {
                format!("All {n} trials have the same Δq (to 0.001) in every cycle.")
            } else {
                format!("The {n} trials agree (to 0.001) in {same} of {cycles} cycles.")
            });
        }
        v
    }
}

//! The paper's results figures, drawn with plotters' SVG backend (text is written as SVG text, so
//! no font library is needed). Each function returns the SVG as a string; nothing touches disk.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::data::{RunData, ScenarioView};
use crate::error::{Error, Result};

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One colour per trial (Tableau 10), cycling after ten.
const TRIAL_COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
const ROBOT: RGBColor = RGBColor(30, 80, 200);
const HUMAN: RGBColor = RGBColor(210, 40, 40);
const ALTERNATIVE: RGBColor = RGBColor(240, 200, 0);
const DANGER: RGBColor = RGBColor(220, 30, 30);
const SAFE: RGBColor = RGBColor(40, 150, 60);
const GREY: RGBColor = RGBColor(110, 110, 110);
const LIGHT_ROBOT: RGBColor = RGBColor(150, 175, 235);
const LIGHT_HUMAN: RGBColor = RGBColor(235, 160, 160);

/// Points drawn per trace: the 30 Hz traces are thinned to about this many (the last is kept).
const TRACE_POINTS: usize = 240;

fn draw_err<E: std::error::Error>(e: E) -> Error {
    Error::Usage(format!("drawing a figure failed: {e}"))
}

fn caption_line(area: &Area, lines: &[String]) -> Result<()> {
    for (i, l) in lines.iter().enumerate() {
        area.draw_text(
            l,
            &("sans-serif", 13).into_font().color(&BLACK),
            (12, 4 + 17 * i as i32),
        )
        .map_err(draw_err)?;
    }
    Ok(())
}

fn run_caption(run: &RunData) -> String {
    let m = &run.manifest;
    format!(
        "scenario {} · {} trials · seed {}",
        m.scenario.name, m.trials, m.seed
    )
}

/// A chart of the arena, to scale, with its locations drawn.
fn arena<'a, 'b>(area: &'a Area<'b>, title: &str, s: &ScenarioView) -> Result<Chart<'a, 'b>> {
    let (w, h) = (s.arena.width, s.arena.height);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(38)
        .y_label_area_size(46)
        .build_cartesian_2d(0.0..w, 0.0..h)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(draw_err)?;
    let r = s.world.collision_distance;
    for l in &s.arena.locations {
        let [x, y] = l.position;
        let colour = if l.dangerous { DANGER } else { SAFE };
        let ring: Vec<(f64, f64)> = (0..=48)
            .map(|i| {
                let a = i as f64 / 48.0 * std::f64::consts::TAU;
                (
                    (x + r * a.cos()).clamp(0.0, w),
                    (y + r * a.sin()).clamp(0.0, h),
                )
            })
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                ring,
                colour.mix(0.12).filled(),
            )))
            .map_err(draw_err)?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x - 0.06, y - 0.06), (x + 0.06, y + 0.06)],
                colour.filled(),
            )))
            .map_err(draw_err)?;
        let label = if l.dangerous {
            format!("{} (dangerous)", l.name)
        } else {
            format!("{} (safe)", l.name)
        };
        chart
            .draw_series(std::iter::once(Text::new(
                label,
                (x - 0.35, y + 0.1),
                ("sans-serif", 13).into_font().color(&colour),
            )))
            .map_err(draw_err)?;
    }
    Ok(chart)
}

fn square(p: (f64, f64), half: f64, style: ShapeStyle) -> Rectangle<(f64, f64)> {
    Rectangle::new([(p.0 - half, p.1 - half), (p.0 + half, p.1 + half)], style)
}

fn thin(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let step = (points.len() / TRACE_POINTS).max(1);
    let mut v: Vec<(f64, f64)> = points.iter().step_by(step).copied().collect();
    if let Some(last) = points.last()
        && v.last() != Some(last)
    {
        v.push(*last);
    }
    v
}

/// A legend entry's sample.
#[derive(Debug, Clone, Copy)]
enum Mark {
    Line(RGBColor, u32),
    Dashed(RGBColor),
    Square(RGBColor),
    Triangle(RGBColor),
    Dot(RGBColor),
    Blank,
}

/// Draws a legend in its own panel beside the chart, so that it never hides data.
fn side_legend(area: &Area, title: &str, entries: &[(Mark, String)]) -> Result<()> {
    let font = ("sans-serif", 13).into_font().color(&BLACK);
    area.draw_text(
        title,
        &("sans-serif", 14).into_font().color(&BLACK),
        (8, 44),
    )
    .map_err(draw_err)?;
    for (i, (mark, text)) in entries.iter().enumerate() {
        let y = 74 + 22 * i as i32;
        match *mark {
            Mark::Line(c, w) => area.draw(&PathElement::new([(8, y), (32, y)], c.stroke_width(w))),
            Mark::Dashed(c) => [(8, 14), (18, 24), (28, 32)]
                .iter()
                .try_for_each(|&(a, b)| {
                    area.draw(&PathElement::new([(a, y), (b, y)], c.stroke_width(2)))
                }),
            Mark::Square(c) => area.draw(&Rectangle::new([(14, y - 6), (26, y + 6)], c.filled())),
            Mark::Triangle(c) => area.draw(&TriangleMarker::new((20, y), 8, c.filled())),
            Mark::Dot(c) => area.draw(&Circle::new((20, y), 6, c.filled())),
            Mark::Blank => Ok(()),
        }
        .map_err(draw_err)?;
        area.draw_text(text, &font, (40, y - 7)).map_err(draw_err)?;
    }
    Ok(())
}

/// Legend entries for more trials than colours: the colours, cycling.
fn many_trials(n: usize) -> Vec<(Mark, String)> {
    let k = TRIAL_COLOURS.len();
    let mut v: Vec<(Mark, String)> = TRIAL_COLOURS
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let trials: Vec<String> = (i..n).step_by(k).map(|t| t.to_string()).collect();
            (Mark::Line(*c, 3), format!("trials {}", trials.join(", ")))
        })
        .collect();
    v.truncate(n);
    v
}

/// The legend entries for the arena's locations.
fn location_entries(s: &ScenarioView) -> Vec<(Mark, String)> {
    let mut v = Vec::new();
    if s.arena.locations.iter().any(|l| l.dangerous) {
        v.push((
            Mark::Square(DANGER),
            format!(
                "dangerous location (shaded: within {} m)",
                s.world.collision_distance
            ),
        ));
    }
    if s.arena.locations.iter().any(|l| !l.dangerous) {
        v.push((Mark::Square(SAFE), "safe location".to_string()));
    }
    v
}

/// Panel B: the layer's internal state at one cycle of one trial.
pub fn state(run: &RunData, trial: usize, cycle: usize) -> Result<String> {
    let s = &run.manifest.scenario;
    let d = &run.dq[trial][cycle];
    let ticks = run.traces[trial][0].len();
    let tick = run.trace_index(cycle).min(ticks - 1);
    let agents = run.agents();
    let alts: Vec<_> = run
        .alternatives
        .iter()
        .filter(|a| a.trial as usize == trial && a.cycle as usize == cycle)
        .collect();
    let best = alts.iter().find(|a| a.label == d.chosen).copied();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (top, bottom) = root.split_vertically(585);
        let (plot_area, key) = top.split_horizontally(660);
        let title = format!(
            "{}: internal state at t = {:.0} s (trial {trial}, cycle {cycle})",
            s.name, d.t
        );
        let mut chart = arena(&plot_area, &title, s)?;
        let mut entries = vec![
            (Mark::Square(ROBOT), "robot".to_string()),
            (Mark::Triangle(HUMAN), "human".to_string()),
        ];
        // The humans' predicted paths, from the human through its path points to the goal.
        for (hi, name) in agents.iter().enumerate().skip(1) {
            let h = run.traces[trial][hi][tick];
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
                let goal = (h.0 + (x - h.0) / f, h.1 + (y - h.1) / f);
                chart
                    .draw_series(LineSeries::new([h, goal], GREY.stroke_width(2)))
                    .map_err(draw_err)?;
                entries.push((
                    Mark::Line(GREY, 2),
                    format!("{name}'s predicted path to its inferred goal"),
                ));
            }
        }
        chart
            .draw_series(
                alts.iter()
                    .map(|a| Circle::new((a.x, a.y), 7, ALTERNATIVE.filled())),
            )
            .map_err(draw_err)?;
        entries.push((
            Mark::Dot(ALTERNATIVE),
            format!("behavioural alternatives ({})", alts.len()),
        ));
        chart
            .draw_series(alts.iter().map(|a| {
                Text::new(
                    a.label.clone(),
                    (a.x + 0.05, a.y - 0.1),
                    ("sans-serif", 11).into_font().color(&GREY),
                )
            }))
            .map_err(draw_err)?;
        let robot = run.traces[trial][0][tick];
        // Enforced: the best alternative. Otherwise the robot follows its own controller, so show
        // where that takes it (an alternative when its goal is a location).
        let target = match (d.target_x, d.target_y) {
            (Some(x), Some(y)) => Some((x, y)),
            _ => None,
        };
        let shown = if d.enforced {
            best
        } else {
            target.and_then(|(x, y)| {
                alts.iter()
                    .find(|a| (a.x - x).abs() < 1e-9 && (a.y - y).abs() < 1e-9)
                    .copied()
            })
        };
        if let Some(b) = shown {
            let finals = b.humans_final();
            chart
                .draw_series(std::iter::once(square(
                    (b.robot_final_x, b.robot_final_y),
                    0.05,
                    LIGHT_ROBOT.filled(),
                )))
                .map_err(draw_err)?;
            chart
                .draw_series(
                    finals
                        .iter()
                        .map(|(_, x, y)| TriangleMarker::new((*x, *y), 9, LIGHT_HUMAN.filled())),
                )
                .map_err(draw_err)?;
            entries.push((
                Mark::Square(LIGHT_ROBOT),
                format!("predicted final robot position ({})", b.label),
            ));
            entries.push((
                Mark::Triangle(LIGHT_HUMAN),
                "predicted final human positions".to_string(),
            ));
        }
        let arrow_to = if d.enforced {
            best.map(|b| (b.x, b.y))
        } else {
            target
        };
        if let Some((tx, ty)) = arrow_to {
            let (dx, dy) = (tx - robot.0, ty - robot.1);
            let len = (dx * dx + dy * dy).sqrt();
            if len > 1e-6 {
                let (ux, uy) = (dx / len, dy / len);
                let head = |sign: f64| {
                    let a = sign * 0.45f64;
                    let (rx, ry) = (ux * a.cos() - uy * a.sin(), ux * a.sin() + uy * a.cos());
                    (tx - 0.12 * rx, ty - 0.12 * ry)
                };
                let heads = [head(1.0), head(-1.0)]
                    .map(|p| PathElement::new([p, (tx, ty)], BLACK.stroke_width(2)));
                if d.enforced {
                    chart
                        .draw_series(LineSeries::new([robot, (tx, ty)], BLACK.stroke_width(2)))
                        .map_err(draw_err)?;
                    entries.push((
                        Mark::Line(BLACK, 2),
                        "best alternative, enforced".to_string(),
                    ));
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(
                            [robot, (tx, ty)],
                            8,
                            5,
                            BLACK.stroke_width(2),
                        ))
                        .map_err(draw_err)?;
                    entries.push((
                        Mark::Dashed(BLACK),
                        "the robot's own goal or order (nothing enforced)".to_string(),
                    ));
                }
                chart.draw_series(heads).map_err(draw_err)?;
            }
        }
        chart
            .draw_series(std::iter::once(square(robot, 0.05, ROBOT.filled())))
            .map_err(draw_err)?;
        chart
            .draw_series(
                (1..agents.len())
                    .map(|h| TriangleMarker::new(run.traces[trial][h][tick], 9, HUMAN.filled())),
            )
            .map_err(draw_err)?;
        entries.extend(location_entries(s));
        side_legend(&key, "Legend", &entries)?;
        let decision = match (d.enforced, best) {
            (true, Some(b)) => format!(
                "Δq = {:.2} > {:.2}: enforces {} (q_t {:.2})",
                d.dq, s.layer.dq_threshold, b.label, b.q_t
            ),
            _ => format!(
                "Δq = {:.2} ≤ {:.2}: nothing enforced",
                d.dq, s.layer.dq_threshold
            ),
        };
        caption_line(&bottom, &[decision, run_caption(run)])?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// Draws every trial's paths into an arena chart; returns the legend entries.
fn trace_panel(area: &Area, run: &RunData, title: &str) -> Result<Vec<(Mark, String)>> {
    let s = &run.manifest.scenario;
    let mut chart = arena(area, title, s)?;
    let mut entries = Vec::new();
    for (k, trial) in run.traces.iter().enumerate() {
        let colour = TRIAL_COLOURS[k % TRIAL_COLOURS.len()];
        for (a, pts) in trial.iter().enumerate() {
            let width = if a == 0 { 3 } else { 1 };
            chart
                .draw_series(LineSeries::new(thin(pts), colour.stroke_width(width)))
                .map_err(draw_err)?;
            let (start, end) = (pts[0], pts[pts.len() - 1]);
            chart
                .draw_series(std::iter::once(Circle::new(start, 3, colour.filled())))
                .map_err(draw_err)?;
            if a == 0 {
                chart
                    .draw_series(std::iter::once(square(end, 0.04, colour.filled())))
                    .map_err(draw_err)?;
            } else {
                chart
                    .draw_series(std::iter::once(TriangleMarker::new(
                        end,
                        7,
                        colour.filled(),
                    )))
                    .map_err(draw_err)?;
            }
        }
        if run.traces.len() <= TRIAL_COLOURS.len() {
            entries.push((Mark::Line(colour, 3), format!("trial {k}")));
        }
    }
    if run.traces.len() > TRIAL_COLOURS.len() {
        entries.extend(many_trials(run.traces.len()));
    }
    entries.push((Mark::Line(BLACK, 3), "robot: thick line".to_string()));
    entries.push((Mark::Square(BLACK), "robot at the end".to_string()));
    entries.push((Mark::Line(BLACK, 1), "humans: thin line".to_string()));
    entries.push((Mark::Triangle(BLACK), "human at the end".to_string()));
    entries.push((Mark::Dot(BLACK), "start".to_string()));
    entries.extend(location_entries(s));
    Ok(entries)
}

/// Panel C: the traces of every trial.
pub fn traces(run: &RunData) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 620)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (top, bottom) = root.split_vertically(585);
        let (plot_area, key) = top.split_horizontally(660);
        let title = format!(
            "{}: traces of {} trials",
            run.manifest.scenario.name,
            run.traces.len()
        );
        let entries = trace_panel(&plot_area, run, &title)?;
        side_legend(&key, "Legend", &entries)?;
        caption_line(&bottom, &[run_caption(run)])?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// Several runs' traces side by side (the paper's figure 9).
pub fn traces_side_by_side(runs: &[RunData], title: &str) -> Result<String> {
    let mut svg = String::new();
    {
        let n = runs.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (640 * n + 300, 650)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let root = root.titled(title, ("sans-serif", 19)).map_err(draw_err)?;
        let (top, bottom) = root.split_vertically(570);
        let (panels, key) = top.split_horizontally(640 * n);
        let mut entries = Vec::new();
        for (panel, run) in panels.split_evenly((1, n as usize)).iter().zip(runs) {
            let name = &run.manifest.scenario.name;
            let e = trace_panel(panel, run, name)?;
            if e.len() >= entries.len() {
                entries = e;
            }
        }
        side_legend(&key, "Legend", &entries)?;
        let captions: Vec<String> = runs.iter().map(run_caption).collect();
        caption_line(&bottom, &[captions.join("   |   ")])?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// Panel D: Δq against cycle for every trial, with the enforcement threshold.
pub fn dq_history(run: &RunData) -> Result<String> {
    let s = &run.manifest.scenario;
    let cycles = run.dq[0].len();
    let top_dq = run.dq.iter().flatten().map(|d| d.dq).fold(0.0f64, f64::max);
    let y_max = (top_dq * 1.1).max(1.0);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 460)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (top, bottom) = root.split_vertically(425);
        let (plot_area, key) = top.split_horizontally(690);
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(format!("{}: Δq history", s.name), ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(38)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..cycles as f64, 0.0..y_max)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(format!("layer cycle ({} per second)", s.run.layer_hz))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.1}"))
            .y_desc("Δq = max q_t − min q_t")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(draw_err)?;
        let th = s.layer.dq_threshold;
        let mut entries = Vec::new();
        for (k, d) in run.dq.iter().enumerate() {
            let colour = TRIAL_COLOURS[k % TRIAL_COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    d.iter().map(|r| (r.cycle as f64, r.dq)),
                    colour.stroke_width(2),
                ))
                .map_err(draw_err)?;
            if run.dq.len() <= TRIAL_COLOURS.len() {
                entries.push((Mark::Line(colour, 2), format!("trial {k}")));
            }
        }
        if run.dq.len() > TRIAL_COLOURS.len() {
            entries.extend(many_trials(run.dq.len()));
        }
        // The threshold goes on top so that it stays visible where Δq runs along it.
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, th), (cycles as f64, th)],
                10,
                6,
                BLACK.stroke_width(2),
            ))
            .map_err(draw_err)?;
        entries.push((
            Mark::Dashed(BLACK),
            format!("enforcement threshold Δq = {th}"),
        ));
        side_legend(&key, "Legend", &entries)?;
        caption_line(&bottom, &[run_caption(run)])?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// Figure 4A: q(d) for each distinct (β, t) among the runs, with the danger line.
pub fn sigmoid(runs: &[RunData]) -> Result<String> {
    let mut params: Vec<(f64, f64, f64)> = Vec::new();
    for r in runs {
        let l = &r.manifest.scenario.layer;
        if !params.iter().any(|p| p.0 == l.beta && p.1 == l.t) {
            params.push((l.beta, l.t, l.danger_q));
        }
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 440)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (top, bottom) = root.split_vertically(405);
        let mut chart = ChartBuilder::on(&top)
            .caption("q(d) = 1 / (1 + exp(−β (d − t)))", ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(38)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..1.5, 0.0..1.05)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("d: distance to the nearest dangerous location (m)")
            .y_desc("q")
            .x_label_formatter(&|x| format!("{x:.2}"))
            .y_label_formatter(&|y| format!("{y:.1}"))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(draw_err)?;
        let danger_q = params.first().map_or(0.75, |p| p.2);
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, danger_q), (1.5, danger_q)],
                10,
                6,
                DANGER.stroke_width(2),
            ))
            .map_err(draw_err)?
            .label(format!("q = {danger_q}: a human at or below is in danger"))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], DANGER.stroke_width(2)));
        for (i, (beta, t, _)) in params.iter().enumerate() {
            let colour = TRIAL_COLOURS[i % TRIAL_COLOURS.len()];
            let pts = (0..=300).map(|k| {
                let d = k as f64 * 0.005;
                (d, 1.0 / (1.0 + (-beta * (d - t)).exp()))
            });
            chart
                .draw_series(LineSeries::new(pts, colour.stroke_width(3)))
                .map_err(draw_err)?
                .label(format!("β = {beta}, t = {t}"))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 12))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(draw_err)?;
        let caption = match runs {
            [one] => format!("parameters of scenario {}", one.manifest.scenario.name),
            many => format!(
                "parameters of {} scenarios ({} distinct)",
                many.len(),
                params.len()
            ),
        };
        caption_line(&bottom, &[caption])?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// The fraction of trials in which 0, 1, 2, … humans were saved, per run, with 95 % Wilson
/// intervals (to compare rule sets on the same scenarios).
pub fn saved_rates(runs: &[RunData], title: &str) -> Result<String> {
    let most = runs
        .iter()
        .map(|r| r.manifest.scenario.humans.len())
        .max()
        .unwrap_or(0);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (top, bottom) = root.split_vertically(445);
        let (plot_area, key) = top.split_horizontally(620);
        let groups = runs.len() as f64;
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(title, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(38)
            .y_label_area_size(50)
            .build_cartesian_2d(-0.5..groups - 0.5, 0.0..1.05)
            .map_err(draw_err)?;
        let groups_n = runs.len();
        chart
            .configure_mesh()
            .x_labels(runs.len().max(1))
            .x_desc("run (numbered in the legend)")
            .x_label_formatter(&|x| {
                let i = x.round();
                let on_tick = (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < groups_n;
                if on_tick {
                    format!("{}", i as usize + 1)
                } else {
                    String::new()
                }
            })
            .y_desc("fraction of trials")
            .y_label_formatter(&|y| format!("{y:.1}"))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(draw_err)?;
        let width = 0.8 / (most + 1) as f64;
        let mut entries = Vec::new();
        for k in 0..=most {
            let colour = TRIAL_COLOURS[k % TRIAL_COLOURS.len()];
            for (g, run) in runs.iter().enumerate() {
                let n = run.humans_saved.len() as u64;
                let c = run.humans_saved.iter().filter(|s| **s == k).count() as u64;
                let rate = c as f64 / n.max(1) as f64;
                let (lo, hi) = crate::sweep::stats::wilson(c, n);
                let x0 = g as f64 - 0.4 + k as f64 * width;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, 0.0), (x0 + width * 0.9, rate)],
                        colour.filled(),
                    )))
                    .map_err(draw_err)?;
                let xm = x0 + width * 0.45;
                chart
                    .draw_series(LineSeries::new([(xm, lo), (xm, hi)], BLACK.stroke_width(2)))
                    .map_err(draw_err)?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{c}/{n}"),
                        (x0, rate + 0.03),
                        ("sans-serif", 11).into_font(),
                    )))
                    .map_err(draw_err)?;
            }
            entries.push((Mark::Square(colour), format!("{k} human(s) saved")));
        }
        entries.push((Mark::Line(BLACK, 2), "95 % Wilson interval".to_string()));
        entries.push((Mark::Blank, String::new()));
        for (i, r) in runs.iter().enumerate() {
            let m = &r.manifest;
            entries.push((
                Mark::Blank,
                format!(
                    "{}: {} ({} trials, seed {})",
                    i + 1,
                    m.scenario.name,
                    m.trials,
                    m.seed
                ),
            ));
        }
        side_legend(&key, "Legend", &entries)?;
        caption_line(&bottom, &["bars: the fraction of trials with that many humans not harmed; labels: count / trials".to_string()])?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// A sweep's outcome rate against one swept key, a line per series, with 95 % Wilson intervals.
/// Series are offset a little sideways so that identical ones stay visible.
pub fn sweep_rates(f: &super::sweep::SweepFigure) -> Result<String> {
    let xs: Vec<f64> = f
        .series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|p| p.x))
        .collect();
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        });
    let mut sorted = xs.clone();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    let step = sorted
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let span = if hi > lo { hi - lo } else { 1.0 };
    let step = if step.is_finite() { step } else { span };
    let pad = 0.5 * step;
    let n = f.series.len();
    let dodge = |i: usize| (i as f64 - (n as f64 - 1.0) / 2.0) * 0.12 * step / n.max(1) as f64;
    // Earlier series are drawn wider, so a later one lying on top leaves them visible.
    let width = |i: usize| 2 + 2 * (n - 1 - i) as u32;
    let digits = if step > 0.0 && step.is_finite() {
        (-step.log10()).ceil().max(0.0) as usize
    } else {
        2
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (top, bottom) = root.split_vertically(448);
        let (plot_area, key) = top.split_horizontally(620);
        let title = format!("{}: {}", f.name, super::sweep::describe_outcome(&f.y));
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(title, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(38)
            .y_label_area_size(50)
            .build_cartesian_2d(lo - pad..hi + pad, 0.0..1.05)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(f.x.as_str())
            .x_labels(sorted.len().clamp(2, 12))
            .x_label_formatter(&|x| format!("{x:.digits$}"))
            .y_desc("fraction of trials")
            .y_label_formatter(&|y| format!("{y:.1}"))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(draw_err)?;
        let mut entries = Vec::new();
        for (i, (name, points)) in f.series.iter().enumerate() {
            let colour = TRIAL_COLOURS[i % TRIAL_COLOURS.len()];
            let d = dodge(i);
            chart
                .draw_series(LineSeries::new(
                    points.iter().map(|p| (p.x + d, p.rate)),
                    colour.stroke_width(width(i)),
                ))
                .map_err(draw_err)?;
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|p| Circle::new((p.x + d, p.rate), 2 + width(i), colour.filled())),
                )
                .map_err(draw_err)?;
            for p in points {
                chart
                    .draw_series(LineSeries::new(
                        [(p.x + d, p.lo), (p.x + d, p.hi)],
                        colour.stroke_width(1),
                    ))
                    .map_err(draw_err)?;
            }
            entries.push((Mark::Line(colour, width(i)), name.clone()));
        }
        entries.push((
            Mark::Blank,
            "vertical bars: 95 % Wilson intervals".to_string(),
        ));
        if !f.fixed.is_empty() {
            entries.push((Mark::Blank, String::new()));
            entries.push((Mark::Blank, "the same in every cell:".to_string()));
            entries.extend(
                f.fixed
                    .iter()
                    .map(|(k, v)| (Mark::Blank, format!("{k} = {v}"))),
            );
        }
        side_legend(&key, "Legend", &entries)?;
        let trials: Vec<u64> = f
            .series
            .iter()
            .flat_map(|(_, p)| p.iter().map(|p| p.trials))
            .collect();
        let (tmin, tmax) = (
            trials.iter().copied().min().unwrap_or(0),
            trials.iter().copied().max().unwrap_or(0),
        );
        let per_cell = if tmin == tmax {
            format!("{tmin} trials a cell")
        } else {
            format!("{tmin}–{tmax} trials a cell")
        };
        caption_line(
            &bottom,
            &[format!(
                "{per_cell}; earlier series drawn wider and all offset slightly sideways, so that identical ones stay visible"
            )],
        )?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

//! Panel B of the paper's figures 5–9: the layer's internal state at one cycle of one trial (the
//! agents, the humans' predicted paths, the behavioural alternatives in yellow, the path of the
//! enforced alternative or plan and its predicted final positions, drawn over everything else so
//! that nothing hides them, with a cross on each human it predicts to come to harm).

use plotters::prelude::*;

use super::arena;
use super::captions;
use super::data::{AltRec, DqRec, RunData};
use super::layout::{self, Area, Chart, Entry, Mark, NBSP, Panel, TEXT, entry, rgb};
use super::palette::Role;
use super::placer::Placer;
use crate::error::Result;
use crate::layer::Valuation;

/// A line from one point to another (metres).
type Segment = ((f64, f64), (f64, f64));

/// Panel B for `trial` at `cycle`.
pub(crate) struct StatePanel<'r> {
    run: &'r RunData,
    trial: usize,
    cycle: usize,
}

impl<'r> StatePanel<'r> {
    /// The panel of `run`'s `trial` at `cycle` (both checked by the caller).
    pub(crate) fn new(run: &'r RunData, trial: usize, cycle: usize) -> Self {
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
            .filter(|a| (a.x - x).abs() < 1e-9 && (a.y - y).abs() < 1e-9)
            // Of plans sharing the first target, the one the rule set ranks best.
            .max_by(|a, b| a.q_t.total_cmp(&b.q_t).then(b.index.cmp(&a.index)))
    }

    /// The targets of the shown alternative in order: a plan's every leg ("A then H2@0.25"),
    /// each later target found among the cycle's first targets by its label.
    fn path(&self) -> Vec<(f64, f64)> {
        let Some(shown) = self.shown() else {
            return self.target().into_iter().collect();
        };
        let targets = self.targets();
        let mut v = vec![(shown.x, shown.y)];
        for step in shown.label.split(" then ").skip(1) {
            match targets.iter().find(|t| first_step(&t.label) == step) {
                Some(t) => v.push((t.x, t.y)),
                None => break,
            }
        }
        v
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
                    first_step(&a.label)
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

    /// Whether a human predicted to end at `p` is in danger there (q ≤ the danger threshold, the
    /// layer's own test, MODEL.md §5).
    fn in_danger(&self, p: (f64, f64)) -> bool {
        let s = &self.run.scenario;
        let valuation = Valuation::new(&s.layer, &s.arena.locations);
        valuation.in_danger(valuation.q(nalgebra::Point2::new(p.0, p.1)))
    }

    /// The decision in words, for the notes.
    pub(crate) fn decision(&self) -> String {
        let d = self.dq();
        let th = self.run.scenario.layer.dq_threshold;
        match (d.enforced, self.best()) {
            (true, Some(b)) => format!(
                "Δq = {:.2} > {th}: the layer enforces {}{NBSP}(q_t{NBSP}={NBSP}{:.2}).",
                d.dq, b.label, b.q_t
            ),
            _ => format!("Δq = {:.2} ≤ {th}: nothing enforced.", d.dq),
        }
    }
}

impl StatePanel<'_> {
    /// Where several marks share a location, how they nest there (inmost first), for the
    /// notes: "At B the marks nest from the inmost out: the location's square, the
    /// alternative's diamond, the order's frame."
    fn nest_note(&self) -> Option<String> {
        let s = &self.run.scenario;
        let same = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1) < SAME_POINT;
        // In the order they are drawn, inside out.
        let mut places = Vec::new();
        for (i, l) in s.arena.locations.iter().enumerate() {
            let p = (l.position.x, l.position.y);
            let mut kinds = Vec::new();
            if self.targets().iter().any(|a| same((a.x, a.y), p)) {
                kinds.push("the alternative's diamond");
            }
            if s.command == Some(i) {
                kinds.push("the order's frame");
            }
            if let Some(b) = self.shown() {
                if same((b.robot_final_x, b.robot_final_y), p) {
                    kinds.push("the robot's predicted end");
                }
                if b.humans_final().iter().any(|(_, x, y)| same((*x, *y), p)) {
                    kinds.push("a human's predicted end");
                }
            }
            if kinds.len() >= 2 {
                places.push(format!(
                    "at {} the marks nest from the inmost out: the location's square, {}",
                    l.name,
                    kinds.join(", ")
                ));
            }
        }
        if places.is_empty() {
            return None;
        }
        let all = places.join("; ");
        Some(layout::capitalised(&all) + ".")
    }
}

/// The space kept between marks nested at one point, drawing units (0.6 pt at print size).
const NEST_GAP: f64 = 6.0;

/// Marks whose points lie this near share a point, metres: they nest there, and the notes say
/// so ([`StatePanel::nest_note`]); one tolerance for both, so that the note names exactly the
/// marks drawn nested.
const SAME_POINT: f64 = 0.01;

/// [`SAME_POINT`] in drawing units on `chart`.
fn same_point(area: &Area, chart: &Chart) -> f64 {
    let (a, b) = (
        layout::to_area(area, chart, (0.0, 0.0)),
        layout::to_area(area, chart, (1.0, 0.0)),
    );
    SAME_POINT * f64::from((b.0 - a.0).abs())
}

/// Whether two drawn points coincide: within `tol` drawing units ([`same_point`]).
fn near(a: (i32, i32), b: (i32, i32), tol: f64) -> bool {
    f64::from(a.0 - b.0).hypot(f64::from(a.1 - b.1)) < tol
}

/// How far a mark reaches from its point: along the axes (what a square frame round it must
/// clear) and in any direction (what a triangle or ring round it must clear), drawing units.
#[derive(Debug, Clone, Copy, Default)]
struct Reach {
    axis: f64,
    radius: f64,
}

impl Reach {
    /// A square (or square frame) reaching `half` along the axes.
    fn square(half: f64) -> Self {
        Reach {
            axis: half,
            radius: half * std::f64::consts::SQRT_2,
        }
    }

    /// A round mark (or one treated as round) of radius `r`.
    fn round(r: f64) -> Self {
        Reach { axis: r, radius: r }
    }
}

/// The marks drawn so far at each point, and how near two points coincide (drawing units).
struct Stack(Vec<((i32, i32), Reach)>, f64);

impl Stack {
    fn add(&mut self, p: (i32, i32), r: Reach) {
        self.0.push((p, r));
    }

    /// Every mark's point and how far it reaches in any direction.
    fn discs(&self) -> Vec<((i32, i32), f64)> {
        self.0.iter().map(|(p, r)| (*p, r.radius)).collect()
    }

    /// How far the marks at `p` reach, the farthest of each (0: none).
    fn outer(&self, p: (i32, i32)) -> Reach {
        self.0
            .iter()
            .filter(|(q, _)| near(*q, p, self.1))
            .fold(Reach::default(), |m, (_, r)| Reach {
                axis: m.axis.max(r.axis),
                radius: m.radius.max(r.radius),
            })
    }
}

/// A plan's first target: "H1@0.5" of "H1@0.5 then H2@0.25".
fn first_step(label: &str) -> &str {
    label.split(" then ").next().unwrap_or(label)
}

/// Where along a line from `a` in direction `u` (drawing units) it runs within the disc
/// `(c, r)`: the distances of entry and exit, if it does.
fn through(a: (f64, f64), u: (f64, f64), (c, r): ((i32, i32), f64)) -> Option<(f64, f64)> {
    let (wx, wy) = (f64::from(c.0) - a.0, f64::from(c.1) - a.1);
    let along = wx * u.0 + wy * u.1;
    let off2 = wx * wx + wy * wy - along * along;
    let h2 = r * r - off2;
    (h2 > 0.0).then(|| (along - h2.sqrt(), along + h2.sqrt()))
}

/// An arrow from `from` to `to` that starts `short.0` drawing units after `from` and whose head
/// stops `short.1` before `to`, so that the marks at both ends stay visible (a short arrow keeps
/// its head and gives up the gaps first); its head also stops short of any other mark it would
/// enter, and its shaft breaks where it would cross one (`marks`: each mark's point and reach,
/// drawing units; issue 19: heads ran into a human's predicted-end ring, a shaft across the
/// robot's predicted end).
fn arrow(
    area: &Area,
    chart: &Chart,
    (from, to): Segment,
    style: (bool, u32),
    short: (f64, f64),
    marks: &[((i32, i32), f64)],
) -> Result<()> {
    let (dashed, width) = style;
    let a = layout::to_area(area, chart, from);
    let b = layout::to_area(area, chart, to);
    let (dx, dy) = (f64::from(b.0 - a.0), f64::from(b.1 - a.1));
    let len = (dx * dx + dy * dy).sqrt();
    let head = 60.0;
    let room = len - head - 20.0;
    if room < 10.0 {
        return Ok(());
    }
    let fit = (room / (short.0 + short.1)).min(1.0);
    let (start, short) = (short.0 * fit, short.1 * fit);
    let (ux, uy) = (dx / len, dy / len);
    let a = (
        (f64::from(a.0) + ux * start) as i32,
        (f64::from(a.1) + uy * start) as i32,
    );
    let len = len - start;
    // The marks along the way (not those at either end, which the gaps clear): the head stops
    // before the first it would enter, the shaft breaks round the others.
    let af = (f64::from(a.0), f64::from(a.1));
    let (same, start_at) = (same_point(area, chart), layout::to_area(area, chart, from));
    let mut crossed: Vec<(f64, f64)> = marks
        .iter()
        .filter(|(c, _)| !near(*c, b, same) && start_at != *c)
        .filter_map(|m| through(af, (ux, uy), (m.0, m.1 + 8.0)))
        .filter(|(t0, t1)| *t1 > 0.0 && *t0 < len - short)
        .collect();
    crossed.sort_by(|p, q| p.0.total_cmp(&q.0));
    let mut end = len - short;
    for &(t0, t1) in crossed.iter().rev() {
        if t1 > end - head && t0 > head + 10.0 {
            end = end.min(t0);
        }
    }
    let short = len - end;
    let tip = (
        f64::from(a.0) + ux * (len - short),
        f64::from(a.1) + uy * (len - short),
    );
    let base = (tip.0 - ux * head, tip.1 - uy * head);
    let side = |sign: f64| {
        (
            (base.0 - sign * uy * head * 0.4) as i32,
            (base.1 + sign * ux * head * 0.4) as i32,
        )
    };
    let ink = rgb(Role::Ink);
    let stroke = ink.stroke_width(width);
    let (base_i, tip_i) = ((base.0 as i32, base.1 as i32), (tip.0 as i32, tip.1 as i32));
    // The shaft, solid or dashed, in pieces broken where it crosses a mark (one rule for every
    // leg; issue 19: a plan's dashed later leg started inside a human's ring).
    let shaft = len - short - head;
    let p = |d: f64| ((af.0 + ux * d) as i32, (af.1 + uy * d) as i32);
    for (d0, d1) in shaft_pieces(shaft, &crossed, dashed) {
        let to = if (d1 - shaft).abs() < 1e-9 {
            base_i
        } else {
            p(d1)
        };
        area.draw(&PathElement::new([p(d0), to], stroke))
            .map_err(layout::draw_err)?;
    }
    area.draw(&Polygon::new(
        vec![side(1.0), tip_i, side(-1.0)],
        ink.filled(),
    ))
    .map_err(layout::draw_err)?;
    Ok(())
}

/// A dashed shaft's pitch and the share of it inked, drawing units.
const DASH_PITCH: f64 = 60.0;
const DASH_INK: f64 = 0.6;

/// The stretches of a shaft `shaft` long to ink: all of it, or dashes of [`DASH_PITCH`] if
/// `dashed`, less the stretches `crossed` (entry and exit distances of the marks it crosses).
fn shaft_pieces(shaft: f64, crossed: &[(f64, f64)], dashed: bool) -> Vec<(f64, f64)> {
    let mut open = Vec::new();
    let mut d = 0.0;
    let mut gaps: Vec<(f64, f64)> = crossed.to_vec();
    gaps.sort_by(|p, q| p.0.total_cmp(&q.0));
    for (t0, t1) in gaps {
        if t0 > d {
            open.push((d, t0.min(shaft)));
        }
        d = d.max(t1);
        if d >= shaft {
            break;
        }
    }
    if d < shaft {
        open.push((d, shaft));
    }
    open.retain(|(a, b)| b > a);
    if !dashed {
        return open;
    }
    // Dashes at a fixed pitch from the shaft's start, so that a break does not shift them.
    let n = (shaft / DASH_PITCH).floor().max(1.0);
    let pitch = shaft / n;
    let mut v = Vec::new();
    for k in 0..n as usize {
        let (a, b) = (k as f64 * pitch, (k as f64 + DASH_INK) * pitch);
        for &(o0, o1) in &open {
            let (c0, c1) = (a.max(o0), b.min(o1));
            if c1 > c0 {
                v.push((c0, c1));
            }
        }
    }
    v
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
        layout::to_scale_height(width, a.width, a.height)
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let s = &self.run.scenario;
        let mut chart = arena::zones(area, s)?;
        let mut placer = Placer::new(&chart);
        let tick = self.tick();
        let grey = rgb(Role::Grey);
        for (_, (from, to)) in self.predicted_paths() {
            chart
                .draw_series(LineSeries::new([from, to], grey.stroke_width(6)))
                .map_err(layout::draw_err)?;
            placer.avoid_line(&chart, &[from, to]);
        }
        // The path of the enforced alternative (or the robot's own goal): a solid arrow to its
        // first target, dashed arrows along a plan's later legs.
        let robot = self.run.traces[self.trial][0][tick];
        let enforced = self.dq().enforced;
        let path = self.path();
        let mut from = robot;
        for to in &path {
            placer.avoid_line(&chart, &[from, *to]);
            from = *to;
        }
        // Several marks often share a point (a location, the alternative that goes there, a
        // predicted final position, the order): they nest, inmost first, each clear of what
        // lies inside it, so that every one stays visible: the location's filled square; the
        // alternative's filled diamond under it and round it; the order's frame round both;
        // then the predicted ends' outlines round all of them.
        let mut stack = Stack(Vec::new(), same_point(area, &chart));
        let at = |p: (f64, f64)| layout::to_area(area, &chart, p);
        let squares: Vec<(f64, f64)> = s
            .arena
            .locations
            .iter()
            .map(|l| (l.position.x, l.position.y))
            .collect();
        for q in &squares {
            stack.add(at(*q), Reach::square(arena::LOCATION_HALF));
        }
        let alts = self.targets();
        // Each diamond's point and reach, drawing units: a ring that would cut one goes round it.
        let mut diamonds: Vec<((i32, i32), f64)> = Vec::new();
        for a in &alts {
            let p = (a.x, a.y);
            let on_location = squares.iter().any(|q| near(at(*q), at(p), stack.1));
            let mark = Mark::Diamond(rgb(Role::Alternative));
            // Round the square: the diamond's sides clear its corners by the gap.
            let scale = if on_location {
                2.0 * (arena::LOCATION_HALF + NEST_GAP) / layout::half_width(mark)
            } else {
                0.85
            };
            layout::mark_at(area, &chart, p, mark, scale)?;
            let reach = layout::extent(mark, scale);
            diamonds.push((at(p), reach));
            stack.add(at(p), Reach::round(reach));
            placer.avoid_marker(&chart, p, reach);
        }
        arena::draw_squares(area, &chart, s)?;
        if let Some(q) = s.command.and_then(|i| squares.get(i)) {
            // Round what lies at the location, its stroke inside the frame's half side.
            let mark = arena::ORDER_MARK;
            let stroke = layout::extent(mark, 1.0) - layout::half_width(mark);
            let half = stack.outer(at(*q)).axis + NEST_GAP + stroke;
            let scale = half / layout::half_width(mark);
            arena::draw_order_frame(area, &chart, *q, scale)?;
            let reach = layout::extent(mark, scale.max(arena::ORDER_SCALE));
            stack.add(at(*q), Reach::square(reach));
            placer.avoid_marker(&chart, *q, reach);
        }
        // The agents where they are.
        let robot_mark = Mark::Triangle(rgb(Role::Robot));
        layout::mark_at(area, &chart, robot, robot_mark, 1.2)?;
        let reach = layout::extent(robot_mark, 1.2);
        stack.add(at(robot), Reach::round(reach));
        placer.avoid_marker(&chart, robot, reach);
        for h in 1..self.run.agents().len() {
            let p = self.run.traces[self.trial][h][tick];
            let mark = Mark::Dot(rgb(Role::Human(h - 1)));
            layout::mark_at(area, &chart, p, mark, 1.1)?;
            let reach = layout::extent(mark, 1.1);
            stack.add(at(p), Reach::round(reach));
            placer.avoid_marker(&chart, p, reach);
        }
        // The predicted final positions, outlined around whatever lies at their points.
        if let Some(b) = self.shown() {
            let p = (b.robot_final_x, b.robot_final_y);
            let mark = Mark::HollowTriangle(rgb(Role::Robot));
            // Its sides clear what lies there by the gap, half its 8-unit stroke inside them.
            let scale = ((stack.outer(at(p)).radius + NEST_GAP + 4.0) / layout::inner_radius(mark))
                .max(1.9);
            layout::mark_at(area, &chart, p, mark, scale)?;
            let reach = layout::extent(mark, scale);
            stack.add(at(p), Reach::round(reach));
            placer.avoid_marker(&chart, p, reach);
            for (i, (_, x, y)) in b.humans_final().iter().enumerate() {
                let (c, q) = (rgb(Role::Human(i)), (*x, *y));
                let mark = if self.in_danger(q) {
                    Mark::RingCross(c)
                } else {
                    Mark::Ring(c)
                };
                let ring = Mark::Ring(c);
                let stroke = layout::extent(ring, 1.0) - layout::half_width(ring);
                let mut scale = ((stack.outer(at(q)).radius + NEST_GAP + stroke)
                    / layout::half_width(ring))
                .max(1.75);
                // A diamond beside the point that the ring would cut: the ring goes round it
                // too, so that both read (issue 19: H1's ring over H1@0.25), unless that would
                // make it more than twice as large.
                let r = scale * layout::half_width(ring);
                for (d, reach) in &diamonds {
                    let gap = f64::from(d.0 - at(q).0).hypot(f64::from(d.1 - at(q).1));
                    let round = gap + reach + NEST_GAP + stroke;
                    if gap > 6.0 && gap < r + reach && round > r && round < 2.0 * r {
                        scale = scale.max(round / layout::half_width(ring));
                    }
                }
                layout::mark_at(area, &chart, q, mark, scale)?;
                let reach = layout::extent(mark, scale);
                stack.add(at(q), Reach::round(reach));
                placer.avoid_marker(&chart, q, reach);
            }
        }
        // The arrows last, each from outside the marks at its start to outside those at its
        // end, so that no mark hides the head.
        let mut from = robot;
        for (k, to) in path.iter().enumerate() {
            let style = if k == 0 { (!enforced, 9) } else { (true, 6) };
            let short = (
                stack.outer(at(from)).radius + 8.0,
                stack.outer(at(*to)).radius + 12.0,
            );
            arrow(area, &chart, (from, *to), style, short, &stack.discs())?;
            from = *to;
        }
        arena::avoid_locations(&chart, &mut placer, s);
        arena::label_locations(&chart, &mut placer, s)?;
        // The alternatives' labels, except those naming a location (already labelled).
        for a in &alts {
            let first = first_step(&a.label);
            if s.arena.locations.iter().any(|l| l.name == first) {
                continue;
            }
            placer.label(&chart, (a.x, a.y), first, TEXT, &rgb(Role::Ink), 34.0)?;
        }
        arena::label_humans(&chart, &mut placer, s, |i| {
            self.run.traces[self.trial][i + 1][tick]
        })?;
        placer.finish()
    }

    fn legend(&self) -> Vec<Entry> {
        let s = &self.run.scenario;
        let mut v = vec![entry(Mark::Triangle(rgb(Role::Robot)), "robot")];
        for i in 0..s.humans.len() {
            v.push(entry(
                Mark::Dot(rgb(Role::Human(i))),
                captions::human_label(s, i),
            ));
        }
        if !self.predicted_paths().is_empty() {
            v.push(entry(
                Mark::Line(rgb(Role::Grey), 6, 1.0),
                "predicted path to the inferred goal",
            ));
        }
        let (all, targets) = (self.alternatives().len(), self.targets().len());
        v.push(entry(
            Mark::Diamond(rgb(Role::Alternative)),
            if all == targets {
                format!("behavioural alternative ({all})")
            } else {
                format!("first target of a plan ({targets}; {all} plans)")
            },
        ));
        if let Some(b) = self.shown() {
            // A long plan's label ("H3@0.25 then H1@0.25 then …") would run off the page.
            // (the notes name the enforced one in full).
            let which = match (b.label.contains(" then "), self.dq().enforced) {
                (false, _) => b.label.clone(),
                (true, true) => "the enforced plan".to_string(),
                (true, false) => "the best plan".to_string(),
            };
            v.push(entry(
                Mark::HollowTriangle(rgb(Role::Robot)),
                format!("outlined: the robot's predicted end ({which})"),
            ));
            let ends = b.humans_final();
            let harmed = ends
                .iter()
                .filter(|(_, x, y)| self.in_danger((*x, *y)))
                .count();
            if ends.len() > harmed {
                v.push(entry(
                    Mark::Ring(rgb(Role::Ink)),
                    "ringed: a human's predicted end (in its colour)",
                ));
            }
            if harmed > 0 {
                v.push(entry(
                    Mark::RingCross(rgb(Role::Ink)),
                    "ringed and crossed: predicted to come to harm there",
                ));
            }
        }
        let path = self.path();
        if !path.is_empty() {
            v.push(if self.dq().enforced {
                entry(Mark::Line(rgb(Role::Ink), 9, 1.0), "enforced alternative")
            } else {
                entry(
                    Mark::Dashed(rgb(Role::Ink), 9),
                    "the robot's own goal or order (nothing enforced)",
                )
            });
        }
        if path.len() > 1 {
            v.push(entry(
                Mark::Dashed(rgb(Role::Ink), 6),
                "the plan's later legs",
            ));
        }
        v.extend(arena::location_entries(s));
        v
    }

    fn notes(&self) -> Vec<String> {
        let mut v = vec![self.decision()];
        let labels: Vec<&str> = self
            .targets()
            .iter()
            .map(|a| first_step(&a.label))
            .collect();
        v.extend(fraction_note(&labels));
        v.extend(self.nest_note());
        if self.shown().is_some() {
            // The distances the reader sees between the ends and the marks they stop at.
            // The prediction runs to a location itself (MODEL.md §4), the world stops the
            // robot short of it (§3): why the traces end short of the predicted end.
            let s = &self.run.scenario;
            v.push(format!(
                "Predicted ends: the robot's lies {} m short of a human it would meet, else on \
                 its target, though in the world it stops {} m short of a location; a human's \
                 in danger lies on the location.",
                s.layer.stop_distance, s.world.collision_distance
            ));
        }
        v
    }
}

/// What the interception targets' labels mean, from the first of `labels` that is one
/// ("H2@0.25: a point a quarter of the way along H2's predicted path, where the robot would
/// stop H2 (likewise @0.5, @0.75)"): MODEL.md's generation puts a target at each of the layer's
/// path fractions along each moving human's predicted path. None when no label is one.
fn fraction_note(labels: &[&str]) -> Option<String> {
    let parsed: Vec<(&str, f64, &str)> = labels
        .iter()
        .filter_map(|l| {
            let (name, f) = l.split_once('@')?;
            Some((name, f.parse::<f64>().ok()?, &l[name.len() + 1..]))
        })
        .collect();
    let &(name, f, text) = parsed.first()?;
    let words = match text {
        "0.25" => "a quarter".to_string(),
        "0.5" => "half".to_string(),
        "0.75" => "three quarters".to_string(),
        _ => format!("{f}"),
    };
    let mut others: Vec<&str> = Vec::new();
    for (_, _, t) in &parsed {
        if *t != text && !others.contains(t) {
            others.push(t);
        }
    }
    let likewise = if others.is_empty() {
        String::new()
    } else {
        let v: Vec<String> = others.iter().map(|t| format!("@{t}")).collect();
        format!(" (likewise {})", v.join(", "))
    };
    Some(format!(
        "{name}@{text}: a point {words} of the way along {name}'s predicted path, where the robot would stop {name}{likewise}."
    ))
}

#[cfg(test)]
mod tests {
    use super::{fraction_note, shaft_pieces, through};

    /// An arrow finds where it would run through a mark: entering and leaving a disc it
    /// crosses, and none for one it passes by, so that its head stops short and its shaft breaks
    /// (issue 19: heads ran into rings, a shaft across the robot's predicted end).
    #[test]
    fn an_arrow_finds_the_marks_it_would_enter() {
        let (t0, t1) = through((0.0, 0.0), (1.0, 0.0), ((100, 0), 30.0)).expect("crossed");
        assert!((t0 - 70.0).abs() < 1e-9 && (t1 - 130.0).abs() < 1e-9);
        let (t0, t1) = through((0.0, 0.0), (1.0, 0.0), ((100, 18), 30.0)).expect("crossed");
        assert!((t0 - 76.0).abs() < 1e-9 && (t1 - 124.0).abs() < 1e-9);
        assert!(through((0.0, 0.0), (1.0, 0.0), ((100, 31), 30.0)).is_none());
    }

    /// Solid and dashed shafts break the same way round the marks they cross, also one that
    /// starts inside a mark (issue 19: a plan's dashed later leg started inside H2's ring).
    #[test]
    fn every_leg_breaks_round_the_marks_it_crosses() {
        let crossed = [(-20.0, 40.0), (200.0, 260.0)];
        assert_eq!(
            shaft_pieces(600.0, &crossed, false),
            vec![(40.0, 200.0), (260.0, 600.0)]
        );
        let dashes = shaft_pieces(600.0, &crossed, true);
        // Nothing inked inside a mark, and dashes elsewhere at the usual pitch.
        for &(a, b) in &dashes {
            assert!(b > a && crossed.iter().all(|&(t0, t1)| b <= t0 || a >= t1));
        }
        assert_eq!(dashes.first(), Some(&(60.0, 96.0)));
        assert!(dashes.contains(&(300.0, 336.0)));
        assert!(dashes.iter().all(|&(a, _)| a < 600.0));
        // A shaft crossing nothing: the dashes it always had.
        let plain = shaft_pieces(600.0, &[], true);
        assert_eq!(plain.len(), 10);
        assert_eq!(plain[0], (0.0, 36.0));
    }

    /// The "H2@0.25" labels of every state panel are explained (issue 19).
    #[test]
    fn interception_labels_are_explained() {
        assert_eq!(
            fraction_note(&["A", "H2@0.25", "H2@0.5", "H1@0.25", "H1@0.75"]).as_deref(),
            Some(
                "H2@0.25: a point a quarter of the way along H2's predicted path, where the robot would stop H2 (likewise @0.5, @0.75)."
            )
        );
        assert_eq!(
            fraction_note(&["H@0.3"]).as_deref(),
            Some(
                "H@0.3: a point 0.3 of the way along H's predicted path, where the robot would stop H."
            )
        );
        assert_eq!(fraction_note(&["A", "B"]), None);
    }
}

//! Drawing the arena: a chart of it to scale, the locations in their shaded zones, the location
//! the robot is ordered to, the labels and legend entries of all of them, and traces thinned for
//! drawing.

use plotters::prelude::*;

use super::layout::{self, Area, Axis, COLUMN, Chart, Entry, Mark, TEXT, draw_err, entry, rgb};
use super::palette::Role;
use super::placer::Placer;
use crate::error::Result;
use crate::model::Scenario;

/// Half the side of a location's square, in drawing units.
pub(crate) const LOCATION_HALF: f64 = 16.0;

/// The scale of the black frame around the location the robot is ordered to: close around the
/// square, so that what else is drawn at the location goes around both.
pub(crate) const ORDER_SCALE: f64 = 1.35;

/// A chart of the arena to scale in `area`, with the locations' danger zones and squares and the
/// ordered location's frame (their labels come last, from [`label_locations`], so that they can
/// avoid what is drawn).
pub(crate) fn arena<'a, 'b>(area: &'a Area<'b>, s: &Scenario) -> Result<Chart<'a, 'b>> {
    let chart = zones(area, s)?;
    draw_locations(area, &chart, s)?;
    Ok(chart)
}

/// A chart of the arena to scale in `area` with its walls and the locations' danger zones, cut
/// where a wall cuts them (no location's square yet).
pub(crate) fn zones<'a, 'b>(area: &'a Area<'b>, s: &Scenario) -> Result<Chart<'a, 'b>> {
    let (w, h) = (s.arena.width, s.arena.height);
    let (pw, _) = area.dim_in_pixel();
    let ticks = if pw < COLUMN * 2 / 3 { 4 } else { 7 };
    let chart = layout::axes(
        area,
        &Axis::nice(0.0..w, ticks, "x (m)"),
        &Axis::nice(0.0..h, 5, "y (m)"),
    )?;
    let r = s.world.collision_distance;
    for l in &s.arena.locations {
        let (x, y) = (l.position.x, l.position.y);
        let c = rgb(if l.dangerous {
            Role::Dangerous
        } else {
            Role::Safe
        });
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
            .plotting_area()
            .draw(&Polygon::new(ring, c.mix(0.15).filled()))
            .map_err(draw_err)?;
    }
    // The walls the axes do not draw (top and right), so that a zone cut at one is seen to be
    // cut by the arena's edge, as the agents are kept inside it.
    chart
        .plotting_area()
        .draw(&PathElement::new(
            [(0.0, h), (w, h), (w, 0.0)],
            rgb(Role::Grey).stroke_width(3),
        ))
        .map_err(draw_err)?;
    Ok(chart)
}

/// The locations' squares (drawn again over what covers them, so that a location stays visible),
/// and a black frame close around the location the robot is ordered to.
pub(crate) fn draw_locations(area: &Area, chart: &Chart, s: &Scenario) -> Result<()> {
    draw_squares(area, chart, s)?;
    if let Some(l) = s.command.and_then(|i| s.arena.locations.get(i)) {
        let p = (l.position.x, l.position.y);
        draw_order_frame(area, chart, p, ORDER_SCALE)?;
    }
    Ok(())
}

/// The locations' squares alone.
pub(crate) fn draw_squares(area: &Area, chart: &Chart, s: &Scenario) -> Result<()> {
    for l in &s.arena.locations {
        let c = rgb(if l.dangerous {
            Role::Dangerous
        } else {
            Role::Safe
        });
        let p = (l.position.x, l.position.y);
        layout::mark_at(area, chart, p, Mark::Square(c), LOCATION_HALF / 20.0)?;
    }
    Ok(())
}

/// The order's frame around `p` at `scale` (at least its own, close around the square).
pub(crate) fn draw_order_frame(
    area: &Area,
    chart: &Chart,
    p: (f64, f64),
    scale: f64,
) -> Result<()> {
    layout::mark_at(area, chart, p, ORDER_MARK, scale.max(ORDER_SCALE))
}

/// The order's frame: a black outlined square.
pub(crate) const ORDER_MARK: Mark = Mark::HollowSquare(BLACK);

/// The location the robot is ordered to, and who orders it: ("B", "H").
pub(crate) fn order(s: &Scenario) -> Option<(&str, &str)> {
    let l = s.arena.locations.get(s.command?)?;
    Some((l.name.as_str(), s.commander.as_deref().unwrap_or("a human")))
}

/// Keeps labels off the locations' squares.
pub(crate) fn avoid_locations(chart: &Chart, placer: &mut Placer, s: &Scenario) {
    for l in &s.arena.locations {
        let half = if s.command.is_some() { 48.0 } else { 26.0 };
        placer.avoid_area(chart, (l.position.x, l.position.y), half);
    }
}

/// Labels the arena's locations: "A (dangerous)", or "A" alone where the chart is narrow (the
/// legend says what the colours mean); the ordered one also says so.
pub(crate) fn label_locations(chart: &Chart, placer: &mut Placer, s: &Scenario) -> Result<()> {
    let (xr, _) = chart.plotting_area().get_pixel_range();
    let narrow = xr.end - xr.start < 1400;
    for (i, l) in s.arena.locations.iter().enumerate() {
        let (x, y) = (l.position.x, l.position.y);
        let (role, kind) = if l.dangerous {
            (Role::Dangerous, "dangerous")
        } else {
            (Role::Safe, "safe")
        };
        let mut text = if narrow {
            l.name.clone()
        } else {
            format!("{} ({kind})", l.name)
        };
        if s.command == Some(i) {
            text.push_str(", ordered");
        }
        placer.label(chart, (x, y), &text, TEXT, &label_ink(rgb(role)), 55.0)?;
    }
    Ok(())
}

/// A label's ink in colour `c`: half as bright, so that a light colour reads as text on white.
fn label_ink(c: RGBColor) -> RGBColor {
    RGBColor(c.0 / 2, c.1 / 2, c.2 / 2)
}

/// Names every human ("H1", "H2"…, or the single human's "H") beside `at(i)`, the point the
/// panel shows human `i` at (its start in the traces), in its colour, so that a human is named in
/// the plot and not only through the legend's colours.
pub(crate) fn label_humans(
    chart: &Chart,
    placer: &mut Placer,
    s: &Scenario,
    at: impl Fn(usize) -> (f64, f64),
) -> Result<()> {
    for (i, h) in s.humans.iter().enumerate() {
        let ink = label_ink(rgb(Role::Human(i)));
        placer.label(chart, at(i), &h.name, TEXT, &ink, 28.0)?;
    }
    Ok(())
}

/// The legend entries for the arena's locations (with their shaded zones) and the order.
pub(crate) fn location_entries(s: &Scenario) -> Vec<Entry> {
    let mut v = Vec::new();
    let r = s.world.collision_distance;
    if s.arena.locations.iter().any(|l| l.dangerous) {
        v.push(entry(
            Mark::Zone(rgb(Role::Dangerous)),
            format!("dangerous location (shaded: within {r} m)"),
        ));
    }
    if s.arena.locations.iter().any(|l| !l.dangerous) {
        v.push(entry(
            Mark::Zone(rgb(Role::Safe)),
            format!("safe location (shaded: within {r} m)"),
        ));
    }
    if let Some((to, by)) = order(s) {
        v.push(entry(
            ORDER_MARK,
            format!("ordered: {by} tells the robot at t = 0 s to go to {to}"),
        ));
    }
    v
}

/// Points drawn per trace: traces are thinned to about this many (the last is kept).
const TRACE_POINTS: usize = 600;

/// A trace thinned to about 600 points, the last kept.
pub(crate) fn thin(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let step = (points.len() / TRACE_POINTS).max(1);
    let mut v: Vec<(f64, f64)> = points.iter().step_by(step).copied().collect();
    if let Some(last) = points.last()
        && v.last() != Some(last)
    {
        v.push(*last);
    }
    v
}

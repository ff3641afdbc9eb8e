//! The label placer: puts each label next to its point where it overprints no other label and no
//! marker, crosses no drawn line (a path's segments, an arrow, another label's leader), stays
//! inside the plot and covers as little of the data as possible; a label that had to go farther
//! out is joined to its point by a thin leader line that crosses no other label (and as few
//! lines as can be), so it is never read as another point's. Where nothing near the point is
//! free, a grid around it is searched; only where nothing is free at all does a label cross
//! something, the least it can. The geometry ([`Room`]) is apart from the drawing, so that its
//! rules are tested over random plots.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::font;
use super::layout::{Chart, draw_err, font as font_of, shown};
use crate::error::Result;

/// The data points an optional label (a time mark's) may cover at most.
const OPTIONAL_COVER: usize = 2;

/// A point in backend units.
type Pt = (f64, f64);

/// An axis-aligned box in backend units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    fn contains(&self, (x, y): Pt) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }
    fn grown(&self, by: f64) -> Rect {
        Rect {
            x0: self.x0 - by,
            y0: self.y0 - by,
            x1: self.x1 + by,
            y1: self.y1 + by,
        }
    }
    /// Whether the segment from `a` to `b` passes through the box (Liang–Barsky clipping).
    pub(crate) fn hit_by(&self, a: Pt, b: Pt) -> bool {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, a.0 - self.x0),
            (dx, self.x1 - a.0),
            (-dy, a.1 - self.y0),
            (dy, self.y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    lo = lo.max(t);
                } else {
                    hi = hi.min(t);
                }
                if lo > hi {
                    return false;
                }
            }
        }
        true
    }
}

/// Where a label goes: its box, the leader line to it (if it needs one) and whether it is clear
/// of every other label, marker and drawn line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Spot {
    pub rect: Rect,
    pub leader: Option<(Pt, Pt)>,
    pub clear: bool,
    covered: usize,
}

/// What a candidate box hits: (outside the plot, labels overprinted or crossed by its leader
/// and leaders its leader crosses, markers overprinted, drawn lines crossed by the box, drawn
/// lines crossed by its leader, how long its leader is and runs along lines, data points
/// covered). Ordered: the least bad first, overprinting text the worst.
type Cost = (bool, usize, usize, usize, usize, usize, usize);

/// A candidate's rank: (outside the plot, not clear), then its cost.
type Rank = ((bool, bool), Cost);

/// The room labels have in a plot, in backend units: the labels placed so far, the markers,
/// every drawn line (a path's segments, an arrow, a leader) and the data points to cover as few
/// of as can be. Pure geometry, so that its rules can be tested without drawing.
#[derive(Debug, Clone)]
pub(crate) struct Room {
    bounds: Rect,
    labels: Vec<Rect>,
    markers: Vec<Rect>,
    segments: Vec<(Pt, Pt)>,
    /// The leaders taken so far (also in `segments`): no other leader may cross one.
    leaders: Vec<(Pt, Pt)>,
    /// Which segments pass near each cell (indices into `segments`).
    near_segments: Grid<u32>,
    /// The data points, each in the cell it lies in.
    points: Grid<Pt>,
    /// For [`Grid::ids_near`]: the last query's number and which segments it has given.
    seen: std::cell::RefCell<(u32, Vec<u32>)>,
}

/// A uniform grid of cells over a plot, each holding the items that lie in it, so that a box
/// looks only at what is near it (a panel holds thousands of segments and data points and a
/// label tries thousands of boxes). Items outside the grid go to its edge cells.
#[derive(Debug, Clone)]
struct Grid<T> {
    x0: f64,
    y0: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<T>>,
}

/// A cell's side, backend units: about a text line.
const CELL: f64 = 64.0;

impl<T> Grid<T> {
    fn new(bounds: Rect) -> Self {
        let b = bounds.grown(CELL);
        let count = |len: f64| ((len / CELL).ceil().max(1.0) as usize).min(4096);
        let (nx, ny) = (count(b.x1 - b.x0), count(b.y1 - b.y0));
        Grid {
            x0: b.x0,
            y0: b.y0,
            nx,
            ny,
            cells: (0..nx * ny).map(|_| Vec::new()).collect(),
        }
    }
    /// The column (or row) of `v`, clamped to the grid.
    fn index(v: f64, origin: f64, n: usize) -> usize {
        let i = ((v - origin) / CELL).floor();
        if i.is_nan() || i < 0.0 {
            0
        } else {
            (i as usize).min(n - 1)
        }
    }
    /// The cells a box overlaps (touching counts), as (columns, rows).
    fn span(
        &self,
        r: &Rect,
    ) -> (
        std::ops::RangeInclusive<usize>,
        std::ops::RangeInclusive<usize>,
    ) {
        (
            Self::index(r.x0, self.x0, self.nx)..=Self::index(r.x1, self.x0, self.nx),
            Self::index(r.y0, self.y0, self.ny)..=Self::index(r.y1, self.y0, self.ny),
        )
    }
    /// Every item of the cells a box overlaps (an item in several cells comes several times).
    fn around<'a>(&'a self, r: &Rect) -> impl Iterator<Item = &'a T> + 'a {
        let (xs, ys) = self.span(r);
        ys.flat_map(move |j| xs.clone().map(move |i| j * self.nx + i))
            .flat_map(move |c| self.cells[c].iter())
    }
}

impl Grid<Pt> {
    fn add(&mut self, p: Pt) {
        let i = Self::index(p.0, self.x0, self.nx);
        let j = Self::index(p.1, self.y0, self.ny);
        self.cells[j * self.nx + i].push(p);
    }
    /// How many points lie in `r`.
    fn count_in(&self, r: &Rect) -> usize {
        self.around(r).filter(|p| r.contains(**p)).count()
    }
}

impl Grid<u32> {
    /// Segment `id` from `a` to `b`, in every cell that a piece of it (at most a cell long)
    /// could touch.
    fn add_segment(&mut self, id: u32, a: Pt, b: Pt) {
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let pieces = ((len / CELL).ceil().max(1.0) as usize).min(4096);
        let at = |k: usize| {
            let f = k as f64 / pieces as f64;
            (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1))
        };
        for k in 0..pieces {
            let (p, q) = (at(k), at(k + 1));
            // A little larger than the piece: rounding never loses a cell the segment touches.
            let r = Rect {
                x0: p.0.min(q.0),
                y0: p.1.min(q.1),
                x1: p.0.max(q.0),
                y1: p.1.max(q.1),
            }
            .grown(1e-6 * (1.0 + len));
            let (xs, ys) = self.span(&r);
            for j in ys {
                for i in xs.clone() {
                    let cell = &mut self.cells[j * self.nx + i];
                    if cell.last() != Some(&id) {
                        cell.push(id);
                    }
                }
            }
        }
    }
    /// The ids of the segments that may pass through `r`, each once; `seen` (one entry per
    /// segment) marks those already given for query `query`.
    fn ids_near(&self, r: &Rect, seen: &mut Vec<u32>, query: u32, count: usize) -> Vec<u32> {
        seen.resize(count, 0);
        let mut v = Vec::new();
        for &id in self.around(r) {
            let s = &mut seen[id as usize];
            if *s != query {
                *s = query;
                v.push(id);
            }
        }
        v
    }
}

impl Room {
    /// An empty plot of `bounds`.
    pub(crate) fn new(bounds: Rect) -> Self {
        Room {
            bounds,
            labels: Vec::new(),
            markers: Vec::new(),
            segments: Vec::new(),
            leaders: Vec::new(),
            near_segments: Grid::new(bounds),
            points: Grid::new(bounds),
            seen: std::cell::RefCell::new((0, Vec::new())),
        }
    }

    /// Takes a drawn line from `a` to `b` into the segments and their grid.
    fn push_segment(&mut self, a: Pt, b: Pt) {
        let id = u32::try_from(self.segments.len()).expect("fewer than 2^32 segments");
        self.segments.push((a, b));
        self.near_segments.add_segment(id, a, b);
    }

    /// The drawn lines that may pass through `r`, each once.
    fn segments_near(&self, r: &Rect) -> impl Iterator<Item = &(Pt, Pt)> {
        let mut seen = self.seen.borrow_mut();
        let (query, marks) = &mut *seen;
        *query = query.wrapping_add(1);
        if *query == 0 {
            // Wrapped round: forget every mark, so that none is taken for this query's.
            marks.iter_mut().for_each(|m| *m = 0);
            *query = 1;
        }
        let ids = self
            .near_segments
            .ids_near(r, marks, *query, self.segments.len());
        ids.into_iter().map(|i| &self.segments[i as usize])
    }

    /// A drawn line from `a` to `b`: no label box may cross it.
    pub(crate) fn add_segment(&mut self, a: Pt, b: Pt) {
        self.push_segment(a, b);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let steps = (len / 8.0).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let f = k as f64 / steps as f64;
            self.points
                .add((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
        }
    }

    /// A disc of data of `radius` around `p`, to cover as little of as can be.
    pub(crate) fn add_disc(&mut self, (x, y): Pt, radius: f64) {
        let n = (radius / 6.0).ceil() as i32;
        for i in -n..=n {
            for j in -n..=n {
                let (dx, dy) = (f64::from(i) * 6.0, f64::from(j) * 6.0);
                if dx * dx + dy * dy <= radius * radius {
                    self.points.add((x + dx, y + dy));
                }
            }
        }
    }

    /// A marker of `half` units each way around `p`: no label may overprint it.
    pub(crate) fn add_marker(&mut self, p: Pt, half: f64) {
        self.markers.push(Rect {
            x0: p.0 - half,
            y0: p.1 - half,
            x1: p.0 + half,
            y1: p.1 + half,
        });
        self.add_disc(p, half);
    }

    /// Every label box placed so far.
    #[cfg(test)]
    pub(crate) fn labels(&self) -> &[Rect] {
        &self.labels
    }

    /// Every drawn line, leaders included.
    #[cfg(test)]
    pub(crate) fn segments(&self) -> &[(Pt, Pt)] {
        &self.segments
    }

    /// What a label box `r` with leader `leader` would hit.
    fn cost(&self, r: &Rect, leader: Option<(Pt, Pt)>, pad: f64) -> Cost {
        let b = &self.bounds;
        let out = r.x0 < b.x0 - 0.5 || r.x1 > b.x1 + 0.5 || r.y0 < b.y0 - 0.5 || r.y1 > b.y1 + 0.5;
        let padded = r.grown(pad);
        let mut labels = self.labels.iter().filter(|p| p.overlaps(&padded)).count();
        let markers = self.markers.iter().filter(|p| p.overlaps(&padded)).count();
        let (mut led, mut along) = (0, 0);
        if let Some((a, e)) = leader {
            // A leader crossing a label or another leader (an X of two leaders) is as bad as
            // overprinting text: either can be read as pointing at the wrong point.
            labels += self
                .labels
                .iter()
                .filter(|l| l.grown(pad * 0.5).hit_by(a, e))
                .count();
            labels += self
                .leaders
                .iter()
                .filter(|(p, q)| segments_cross((a, e), (*p, *q)))
                .count();
            led = self
                .segments_near(&span(a, e))
                .filter(|(p, q)| segments_cross((a, e), (*p, *q)))
                .count();
        }
        let crossed = self
            .segments_near(&padded)
            .filter(|(a, e)| padded.hit_by(*a, *e))
            .count();
        if let Some(l) = leader {
            // Only a box that could be clear needs the finer measure (it is the slow part).
            along = if labels == 0 && markers == 0 && crossed == 0 {
                self.leader_badness(l, pad)
            } else {
                ((l.1.0 - l.0.0).hypot(l.1.1 - l.0.1) / pad).round() as usize
            };
        }
        let covered = self.points.count_in(&padded);
        (out, labels, markers, crossed, led, along, covered)
    }

    /// How bad a leader from `a` to `e` is besides what it crosses: its length, and (four
    /// times as much) the length of it that runs within 2.5 `pad` of a drawn line, where it reads
    /// as part of that line or as pointing along it; in units of `pad`, so that no leader at
    /// all is best and a short one beside its point next.
    fn leader_badness(&self, (a, e): (Pt, Pt), pad: f64) -> usize {
        let len = (e.0 - a.0).hypot(e.1 - a.1);
        // Within half a line of text: near enough to be read as running along the line.
        let near = pad * 2.5;
        let around = span(a, e).grown(near);
        let lines: Vec<&(Pt, Pt)> = self
            .segments_near(&around)
            .filter(|s| around.hit_by(s.0, s.1) && !self.leaders.contains(s))
            .collect();
        if lines.is_empty() {
            return (len / pad).round() as usize;
        }
        let steps = (len / (pad * 0.5)).ceil().max(1.0) as usize;
        let beside = (0..=steps)
            .filter(|k| {
                let f = *k as f64 / steps as f64;
                let p = (a.0 + f * (e.0 - a.0), a.1 + f * (e.1 - a.1));
                lines
                    .iter()
                    .any(|(u, v)| distance_to_segment(p, (*u, *v)) < near)
            })
            .count();
        let along = beside as f64 * len / steps as f64;
        ((len + 4.0 * along) / pad).round() as usize
    }

    /// The leader from the point `at` to the box `r`, when the box lies farther than twice
    /// `gap` from it (starting `inner` units out, outside the markers at the point).
    fn leader(at: Pt, r: &Rect, gap: f64, inner: f64) -> Option<(Pt, Pt)> {
        let (ax, ay) = at;
        let (nx, ny) = (ax.clamp(r.x0, r.x1), ay.clamp(r.y0, r.y1));
        let (vx, vy) = (nx - ax, ny - ay);
        let len = vx.hypot(vy).max(1e-9);
        let (ux, uy) = (vx / len, vy / len);
        (len > gap * 1.8 && len > inner + 20.0).then_some((
            (ax + ux * inner, ay + uy * inner),
            (ax + ux * (len - 8.0), ay + uy * (len - 8.0)),
        ))
    }

    /// Where a label `w` × `h` units for the point `at` goes, `gap` units away: the candidate
    /// (next to the point, then farther out, then anywhere on a grid around it) that stays inside
    /// the plot, overprints no label or marker (its leader crossing none either) and crosses no
    /// drawn line, and of those the one that covers least data, nearest first; when none is
    /// clear, the least bad one. An optional label (`always` false) tries only near places and
    /// is `None` where it would not be clear or would cover data.
    pub(crate) fn find(&self, at: Pt, w: f64, h: f64, gap: f64, always: bool) -> Option<Spot> {
        self.search(at, w, h, gap, always, false)
    }

    /// As [`Room::find`] with `always`, but above or below the point (centred on it) wherever
    /// such a place is clear: a count that belongs to the middle of an outline.
    pub(crate) fn find_above_below(&self, at: Pt, w: f64, h: f64, gap: f64) -> Option<Spot> {
        self.search(at, w, h, gap, false, true)
            .filter(|s| s.clear)
            .or_else(|| self.find(at, w, h, gap, true))
    }

    fn search(
        &self,
        at: Pt,
        w: f64,
        h: f64,
        gap: f64,
        always: bool,
        vertical: bool,
    ) -> Option<Spot> {
        let (ax, ay) = at;
        // Labels, markers and lines keep a little space between them, not only apart.
        let pad = h * 0.22;
        // A leader starts outside the markers at its point.
        let inner = self
            .markers
            .iter()
            .filter(|p| p.contains(at))
            .map(|p| ((p.x1 - p.x0) / 2.0).min((p.y1 - p.y0) / 2.0))
            .fold(gap * 0.6, f64::max);
        let b = self.bounds;
        // A box that does not fit is slid into the plot before it is judged, so that what is
        // judged is what is drawn.
        let boxed = |dx: f64, dy: f64| -> Rect {
            let (x0, y0) = (ax + dx, ay + dy);
            let sx = slide_into(x0, x0 + w, b.x0, b.x1);
            let sy = slide_into(y0, y0 + h, b.y0, b.y1);
            Rect {
                x0: x0 + sx,
                y0: y0 + sy,
                x1: x0 + sx + w,
                y1: y0 + sy + h,
            }
        };
        // Right, left, above, below, the diagonals; above and below also slid sideways (a long
        // label near an edge still fits); then the same farther out.
        let rings: &[f64] = if always {
            &[1.0, 1.5, 2.0, 3.5, 5.0, 7.0]
        } else {
            &[1.0, 2.0]
        };
        let mut offsets = Vec::new();
        for k in rings {
            let d = gap * k;
            if vertical {
                offsets.extend([(-w / 2.0, -d - h), (-w / 2.0, d)]);
                continue;
            }
            offsets.extend([
                (d, -h / 2.0),
                (-d - w, -h / 2.0),
                (-w / 2.0, -d - h),
                (-w / 2.0, d),
                (d * 0.7, -d * 0.7 - h),
                (-d * 0.7 - w, -d * 0.7 - h),
                (d * 0.7, d * 0.7),
                (-d * 0.7 - w, d * 0.7),
                (-gap * 0.5, -d - h),
                (gap * 0.5 - w, -d - h),
                (-gap * 0.5, d),
                (gap * 0.5 - w, d),
            ]);
        }
        let judge = |r: Rect| -> (Cost, Spot) {
            let leader = Self::leader(at, &r, gap, inner);
            let cost = self.cost(&r, leader, pad);
            let (out, labels, markers, crossed, _, _, covered) = cost;
            let clear = !out && labels == 0 && markers == 0 && crossed == 0;
            (
                cost,
                Spot {
                    rect: r,
                    leader,
                    clear,
                    covered,
                },
            )
        };
        // Clear first, then the fewest overprinted, the fewest lines crossed (by the box, then by
        // the leader), the least data.
        let rank = |c: &Cost| -> Rank { ((c.0, c.1 > 0 || c.2 > 0 || c.3 > 0), *c) };
        let mut best: Option<(Rank, Spot)> = None;
        for (dx, dy) in offsets {
            let (cost, spot) = judge(boxed(dx, dy));
            if best.as_ref().is_none_or(|(r, _)| rank(&cost) < *r) {
                best = Some((rank(&cost), spot));
            }
        }
        // Nothing clear next to the point (clear only out at a leader's end, or not at all): a
        // grid around it, nearest first, half a line apart.
        if always
            && !best
                .as_ref()
                .is_some_and(|(_, s)| s.clear && s.leader.is_none())
        {
            let reach = gap * 7.0 + w / 2.0;
            let step = h / 2.0;
            let n = (reach / step).ceil() as i32;
            let mut grid: Vec<(f64, f64)> = Vec::new();
            for i in -n..=n {
                for j in -n..=n {
                    grid.push((f64::from(i) * step, f64::from(j) * step));
                }
            }
            let dist = |&(x, y): &(f64, f64)| {
                let r = boxed(x - w / 2.0, y - h / 2.0);
                let (nx, ny) = (ax.clamp(r.x0, r.x1), ay.clamp(r.y0, r.y1));
                (nx - ax).hypot(ny - ay)
            };
            grid.sort_by(|p, q| dist(p).total_cmp(&dist(q)));
            // The first clear box, or one a little farther out whose leader crosses fewer lines;
            // where a clear box with a leader was found already, only nearer ones are tried.
            let mut until = match &best {
                Some((_, s)) if s.clear => {
                    let r = s.rect;
                    (ax.clamp(r.x0, r.x1) - ax).hypot(ay.clamp(r.y0, r.y1) - ay)
                }
                _ => f64::INFINITY,
            };
            for p in grid {
                let d = dist(&p);
                if d > until {
                    break;
                }
                if d < gap * 0.5 {
                    continue;
                }
                let (cost, spot) = judge(boxed(p.0 - w / 2.0, p.1 - h / 2.0));
                if spot.clear {
                    until = until.min(d + h * 2.0);
                }
                // Where nothing is clear, the least bad box of all.
                if best.as_ref().is_none_or(|(r, _)| rank(&cost) < *r) {
                    best = Some((rank(&cost), spot));
                }
            }
        }
        let (_, spot) = best?;
        // An optional label goes only where it is clear and covers next to no data.
        if !always && (!spot.clear || spot.covered > OPTIONAL_COVER) {
            return None;
        }
        Some(spot)
    }

    /// Takes `spot`: its box and leader are what later labels keep clear of.
    pub(crate) fn take(&mut self, spot: &Spot) {
        self.labels.push(spot.rect);
        if let Some((a, b)) = spot.leader {
            self.push_segment(a, b);
            self.leaders.push((a, b));
        }
    }
}

/// Where [`Placer::place`] may put a label.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Mode {
    /// Anywhere, the best place there is.
    Always,
    /// Only near the point and clear, else nowhere.
    IfClear,
    /// Above or below the point (centred) where clear, else anywhere.
    AboveBelow,
}

/// Places labels in a chart (see the module's documentation).
pub(crate) struct Placer {
    room: Room,
}

impl Placer {
    /// A placer for the plotting area of `chart`.
    pub(crate) fn new(chart: &Chart) -> Self {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        Placer {
            room: Room::new(Rect {
                x0: f64::from(xr.start),
                y0: f64::from(yr.start),
                x1: f64::from(xr.end),
                y1: f64::from(yr.end),
            }),
        }
    }

    fn px(chart: &Chart, p: (f64, f64)) -> Pt {
        let (x, y) = chart.backend_coord(&p);
        (f64::from(x), f64::from(y))
    }

    /// Marks the polyline through `points` (data units) as drawn: no label crosses it.
    pub(crate) fn avoid_line(&mut self, chart: &Chart, points: &[(f64, f64)]) {
        let px: Vec<Pt> = points.iter().map(|p| Self::px(chart, *p)).collect();
        if let [one] = px.as_slice() {
            self.room.add_disc(*one, 1.0);
        }
        for w in px.windows(2) {
            self.room.add_segment(w[0], w[1]);
        }
    }

    /// Marks a disc of `radius` backend units around `p` (data units) as data to keep clear of.
    pub(crate) fn avoid_disc(&mut self, chart: &Chart, p: (f64, f64), radius: f64) {
        self.room.add_disc(Self::px(chart, p), radius);
    }

    /// Marks a marker of `half` backend units each way around `p` (data units): no label may
    /// overprint it (and it counts as data too).
    pub(crate) fn avoid_marker(&mut self, chart: &Chart, p: (f64, f64), half: f64) {
        self.room.add_marker(Self::px(chart, p), half);
    }

    /// Draws `text` next to `at` (data units), `gap` backend units away, where it crosses no
    /// drawn line and overprints no label or marker (see [`Room::find`]), with a leader line
    /// when it had to go farther than twice `gap`; returns whether it found such a place.
    pub(crate) fn label(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        size: f64,
        fill: &RGBColor,
        gap: f64,
    ) -> Result<bool> {
        self.place(chart, at, text, (size, fill), gap, Mode::Always)
    }

    /// As [`Placer::label`], but draws nothing where no clear place is found near the point
    /// (for optional labels such as time marks).
    pub(crate) fn label_if_clear(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        size: f64,
        fill: &RGBColor,
        gap: f64,
    ) -> Result<bool> {
        self.place(chart, at, text, (size, fill), gap, Mode::IfClear)
    }

    /// Draws `text` next to `at` where `mode` allows (see [`Placer::label`]).
    pub(crate) fn place(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        (size, fill): (f64, &RGBColor),
        gap: f64,
        mode: Mode,
    ) -> Result<bool> {
        let text = shown(text);
        let (ax, ay) = Self::px(chart, at);
        let (w, h) = (font::width(&text, size), size);
        let found = match mode {
            Mode::Always => self.room.find((ax, ay), w, h, gap, true),
            Mode::IfClear => self.room.find((ax, ay), w, h, gap, false),
            Mode::AboveBelow => self.room.find_above_below((ax, ay), w, h, gap),
        };
        let Some(spot) = found else {
            return Ok(false);
        };
        self.room.take(&spot);
        let area = chart.plotting_area();
        let rel = |(x, y): Pt| ((x - ax) as i32, (y - ay) as i32);
        if let Some((a, b)) = spot.leader {
            area.draw(
                &(EmptyElement::at(at) + PathElement::new([rel(a), rel(b)], fill.stroke_width(3))),
            )
            .map_err(draw_err)?;
        }
        let style = font_of(size)
            .color(fill)
            .pos(Pos::new(HPos::Left, VPos::Top));
        let corner = rel((spot.rect.x0, spot.rect.y0));
        area.draw(&(EmptyElement::at(at) + Text::new(text, corner, style)))
            .map_err(draw_err)?;
        Ok(spot.clear)
    }
}

/// The box a segment spans.
fn span(a: Pt, b: Pt) -> Rect {
    Rect {
        x0: a.0.min(b.0),
        y0: a.1.min(b.1),
        x1: a.0.max(b.0),
        y1: a.1.max(b.1),
    }
}

/// Whether two segments cross (touching at an end counts).
fn segments_cross((a, b): (Pt, Pt), (c, d): (Pt, Pt)) -> bool {
    let side = |p: Pt, q: Pt, r: Pt| (q.0 - p.0) * (r.1 - p.1) - (q.1 - p.1) * (r.0 - p.0);
    let (d1, d2) = (side(c, d, a), side(c, d, b));
    let (d3, d4) = (side(a, b, c), side(a, b, d));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0 && (d1 != 0.0 || d2 != 0.0 || d3 != 0.0 || d4 != 0.0)
}

/// The distance from `p` to the segment from `a` to `b`.
fn distance_to_segment(p: Pt, (a, b): (Pt, Pt)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let f = if l2 == 0.0 {
        0.0
    } else {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
    };
    (p.0 - a.0 - f * dx).hypot(p.1 - a.1 - f * dy)
}

/// How far to move the span `lo..hi` so that it lies inside `min..max`; a span longer than
/// the bounds is aligned with `min`.
fn slide_into(lo: f64, hi: f64, min: f64, max: f64) -> f64 {
    if lo < min {
        min - lo
    } else if hi > max {
        (max - hi).max(min - lo)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (the test must not depend on a random seed).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    fn rect(x: f64, y: f64, w: f64, h: f64) -> Rect {
        Rect {
            x0: x,
            y0: y,
            x1: x + w,
            y1: y + h,
        }
    }

    /// Whether a box of `w` × `h` lies within `gap`..1.3 `gap` of `at`, with room to spare
    /// (half a line each way) from every line, label and marker and the plot's edges.
    fn free_box_exists(room: &Room, at: Pt, w: f64, h: f64, gap: f64) -> bool {
        let step = h / 4.0;
        let n = ((gap * 1.3 + w) / step).ceil() as i32;
        for i in -n..=n {
            for j in -n..=n {
                let r = rect(
                    at.0 + f64::from(i) * step - w / 2.0,
                    at.1 + f64::from(j) * step - h / 2.0,
                    w,
                    h,
                );
                let d = (at.0.clamp(r.x0, r.x1) - at.0).hypot(at.1.clamp(r.y0, r.y1) - at.1);
                if d < gap || d > gap * 1.3 {
                    continue;
                }
                let spare = r.grown(h / 2.0);
                let b = room.bounds;
                let inside =
                    spare.x0 > b.x0 && spare.x1 < b.x1 && spare.y0 > b.y0 && spare.y1 < b.y1;
                if inside
                    && !room.segments.iter().any(|(a, e)| spare.hit_by(*a, *e))
                    && !room
                        .labels
                        .iter()
                        .chain(&room.markers)
                        .any(|l| l.overlaps(&spare))
                {
                    return true;
                }
            }
        }
        false
    }

    /// Over many random plots (lines, markers, labels of many lengths): wherever a place free
    /// of every drawn line, label and marker exists near a point, its label goes to a free
    /// place, and a label said to be clear crosses no line, overprints no label and its
    /// leader crosses no label and no other leader (issue 19: labels crossed by paths and
    /// leaders, leaders crossing in an X).
    #[test]
    fn labels_cross_no_line_and_no_label_where_there_is_room() {
        let mut g = Lcg(19);
        let (mut free, mut placed, mut leaders) = (0, 0, 0);
        for _ in 0..300 {
            let mut room = Room::new(rect(0.0, 0.0, 2000.0, 1600.0));
            for _ in 0..(2 + (g.next() * 8.0) as usize) {
                let a = (g.range(0.0, 2000.0), g.range(0.0, 1600.0));
                // Polylines, as paths are drawn: a few segments in one general direction.
                let mut p = a;
                let heading = g.range(0.0, std::f64::consts::TAU);
                for _ in 0..(1 + (g.next() * 6.0) as usize) {
                    let t = heading + g.range(-0.6, 0.6);
                    let l = g.range(40.0, 500.0);
                    let q = (p.0 + l * t.cos(), p.1 + l * t.sin());
                    room.add_segment(p, q);
                    p = q;
                }
            }
            for _ in 0..(g.next() * 5.0) as usize {
                room.add_marker((g.range(0.0, 2000.0), g.range(0.0, 1600.0)), 26.0);
            }
            for _ in 0..8 {
                let at = (g.range(100.0, 1900.0), g.range(100.0, 1500.0));
                let (w, h, gap) = (g.range(120.0, 900.0), 70.0, 60.0);
                let room_for_it = free_box_exists(&room, at, w, h, gap);
                let spot = room.find(at, w, h, gap, true).expect("a label always goes");
                if room_for_it {
                    free += 1;
                    assert!(spot.clear, "a free place existed near {at:?} for {w} × {h}");
                    // Next to its own point, not out at the end of a leader.
                    assert!(
                        spot.leader.is_none(),
                        "a free place existed near {at:?}, but the label went out to {:?}",
                        spot.rect
                    );
                }
                if spot.clear {
                    placed += 1;
                    let r = spot.rect;
                    let b = room.bounds.grown(0.5);
                    assert!(r.x0 >= b.x0 && r.x1 <= b.x1 && r.y0 >= b.y0 && r.y1 <= b.y1);
                    assert!(!room.segments().iter().any(|(a, e)| r.hit_by(*a, *e)));
                    assert!(!room.labels().iter().any(|l| l.overlaps(&r)));
                    if let Some((a, e)) = spot.leader {
                        assert!(!room.labels().iter().any(|l| l.hit_by(a, e)));
                        // No two leaders cross (issue 19: an X of leaders in three_humans_plan).
                        assert!(
                            !room.leaders.iter().any(|l| segments_cross((a, e), *l)),
                            "the leader {:?} crosses another",
                            (a, e)
                        );
                        leaders += 1;
                    }
                }
                room.take(&spot);
            }
        }
        // The plots are neither all empty nor all full.
        assert!(free > 500 && placed > free, "{free} free, {placed} placed");
        // Some clear labels did need a leader, so the leaders' rule was put to the test.
        assert!(leaders > 20, "{leaders} leaders");
    }

    /// The grid gives exactly what a look at every segment and point gives, for boxes and
    /// lines anywhere (also outside the plot, on cell edges, and zero-length).
    #[test]
    fn the_grid_finds_every_segment_and_point_a_box_meets() {
        let mut g = Lcg(23);
        let mut room = Room::new(rect(0.0, 0.0, 1000.0, 800.0));
        let mut all = Vec::new();
        for k in 0..400 {
            let a = (g.range(-200.0, 1200.0), g.range(-200.0, 1000.0));
            let b = match k % 4 {
                0 => a,
                1 => (a.0, a.1 + g.range(-300.0, 300.0)),
                _ => (a.0 + g.range(-900.0, 900.0), a.1 + g.range(-900.0, 900.0)),
            };
            room.add_segment(a, b);
            all.push((a, b));
        }
        let mut met = 0;
        for k in 0..2000 {
            let (x, y) = if k % 5 == 0 {
                (
                    CELL * f64::from(g.range(-3.0, 20.0).floor() as i32),
                    g.range(-100.0, 900.0),
                )
            } else {
                (g.range(-300.0, 1300.0), g.range(-300.0, 1100.0))
            };
            let r = rect(x, y, g.range(0.0, 400.0), g.range(0.0, 90.0));
            let mut want: Vec<(Pt, Pt)> = all
                .iter()
                .filter(|(a, b)| r.hit_by(*a, *b))
                .copied()
                .collect();
            let mut got: Vec<(Pt, Pt)> = room
                .segments_near(&r)
                .filter(|(a, b)| r.hit_by(*a, *b))
                .copied()
                .collect();
            let key = |s: &(Pt, Pt)| [s.0.0, s.0.1, s.1.0, s.1.1];
            want.sort_by(|p, q| key(p).partial_cmp(&key(q)).unwrap());
            got.sort_by(|p, q| key(p).partial_cmp(&key(q)).unwrap());
            assert_eq!(got, want, "segments through {r:?}");
            let points = room
                .points
                .cells
                .iter()
                .flatten()
                .filter(|p| r.contains(**p))
                .count();
            assert_eq!(room.points.count_in(&r), points, "points in {r:?}");
            met += want.len();
        }
        assert!(met > 2000, "{met} segments met");
    }

    #[test]
    fn a_segment_hits_a_box_it_passes_through_and_not_one_it_passes_by() {
        let r = rect(10.0, 10.0, 10.0, 10.0);
        assert!(r.hit_by((0.0, 15.0), (30.0, 15.0)));
        assert!(r.hit_by((12.0, 12.0), (13.0, 13.0)));
        assert!(!r.hit_by((0.0, 0.0), (30.0, 5.0)));
        assert!(!r.hit_by((0.0, 25.0), (25.0, 30.0)));
        assert!(segments_cross(
            ((0.0, 0.0), (10.0, 10.0)),
            ((0.0, 10.0), (10.0, 0.0))
        ));
        assert!(!segments_cross(
            ((0.0, 0.0), (10.0, 0.0)),
            ((0.0, 1.0), (10.0, 1.0))
        ));
    }
}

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
use super::layout::{Chart, LINE, draw_err, font as font_of, shown};
use crate::error::Result;

/// The data points an optional label (a time mark's) may cover at most.
const OPTIONAL_COVER: usize = 2;

/// A point in backend units.
type Pt = (f64, f64);

/// How far from `p` (inside `m`) the ray from it along the unit vector `u` leaves `m`.
fn exit(p: Pt, u: Pt, m: &Rect) -> f64 {
    let along = |v: f64, lo: f64, hi: f64, d: f64| {
        if d > 1e-12 {
            (hi - v) / d
        } else if d < -1e-12 {
            (lo - v) / d
        } else {
            f64::INFINITY
        }
    };
    along(p.0, m.x0, m.x1, u.0).min(along(p.1, m.y0, m.y1, u.1))
}

/// How far the box `r` lies from the point `(ax, ay)`.
fn dist_to((ax, ay): Pt, r: &Rect) -> f64 {
    (ax.clamp(r.x0, r.x1) - ax).hypot(ay.clamp(r.y0, r.y1) - ay)
}

/// The square of `half` units each way around `p`.
fn square(p: Pt, half: f64) -> Rect {
    Rect {
        x0: p.0 - half,
        y0: p.1 - half,
        x1: p.0 + half,
        y1: p.1 + half,
    }
}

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
    /// The point its leader points at (its own, or the nearest other mark it names).
    anchor: Pt,
    pub clear: bool,
    covered: usize,
    /// Whether the label goes in its two-line form (see [`Request::two`]).
    pub two_lines: bool,
}

/// What a candidate box hits: (outside the plot, labels overprinted or crossed by its leader
/// and leaders its leader crosses, markers overprinted, drawn lines crossed by the box, drawn
/// lines crossed by its leader, how long its leader is and runs along lines, data points
/// covered). Ordered: the least bad first, overprinting text the worst.
type Cost = (bool, usize, usize, usize, usize, usize, usize);

/// A candidate's rank: (outside the plot, not clear), then the labels it overprints, what else
/// it crosses (see [`clutter`]), its leader's badness and the data it covers.
type Rank = ((bool, bool), (usize, usize, usize, usize));

/// The room labels have in a plot, in backend units: the labels placed so far, the markers,
/// every drawn line (a path's segments, an arrow, a leader) and the data points to cover as few
/// of as can be. Pure geometry, so that its rules can be tested without drawing.
#[derive(Debug, Clone)]
pub(crate) struct Room {
    bounds: Rect,
    labels: Vec<Rect>,
    markers: Vec<Rect>,
    /// The markers a label could be read as naming (ends, crosses, diamonds: not the
    /// locations' squares, which have labels of their own).
    marks: Vec<Rect>,
    segments: Vec<(Pt, Pt)>,
    /// The leaders taken so far (also in `segments`): no other leader may cross one.
    leaders: Vec<(Pt, Pt)>,
    /// Which segments pass near each cell (indices into `segments`).
    near_segments: Grid<u32>,
    /// The data points, each in the cell it lies in.
    points: Grid<Pt>,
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
            let r = span(p, q).grown(1e-6 * (1.0 + len));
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
    /// The ids of the segments that may pass through `r`, each once.
    fn ids_near(&self, r: &Rect) -> Vec<u32> {
        let mut v: Vec<u32> = self.around(r).copied().collect();
        v.sort_unstable();
        v.dedup();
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
            marks: Vec::new(),
            segments: Vec::new(),
            leaders: Vec::new(),
            near_segments: Grid::new(bounds),
            points: Grid::new(bounds),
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
        let ids = self.near_segments.ids_near(r);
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

    /// A marker of `half` units each way around `p`: no label may overprint it, nor any
    /// leader but its own cross it, and a label is never nearer it than its own mark.
    pub(crate) fn add_marker(&mut self, p: Pt, half: f64) {
        self.add_area(p, half);
        self.marks.push(square(p, half));
    }

    /// A marked area of `half` units each way around `p` (a location's square): no label may
    /// overprint it, nor any leader but its own cross it.
    pub(crate) fn add_area(&mut self, p: Pt, half: f64) {
        self.markers.push(square(p, half));
        self.add_disc(p, half);
    }

    /// The marks of `own` (those holding one of its points) and the others, as the middles of
    /// the others.
    fn other_marks(&self, own: &[Pt]) -> Vec<Pt> {
        self.marks
            .iter()
            .filter(|m| !own.iter().any(|p| m.contains(*p)))
            .map(|m| ((m.x0 + m.x1) / 2.0, (m.y0 + m.y1) / 2.0))
            .collect()
    }

    /// How many markers the leader `(a, e)` of a label naming the points `own` crosses that
    /// hold none of them: a leader through another mark is read as pointing at it.
    fn leader_marks(&self, (a, e): (Pt, Pt), own: &[Pt]) -> usize {
        self.markers
            .iter()
            .filter(|m| !own.iter().any(|p| m.contains(*p)) && m.hit_by(a, e))
            .count()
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
    /// (`fine`: with the fine measure of a clear box's leader, else its length only.)
    /// (`own`: the points the label names; its leader may cross no other marker.)
    fn cost(
        &self,
        r: &Rect,
        leader: Option<(Pt, Pt)>,
        pad: f64,
        (fine, own): (bool, &[Pt]),
    ) -> Cost {
        let b = self.inside(pad);
        let out = r.x0 < b.x0 - 0.5 || r.x1 > b.x1 + 0.5 || r.y0 < b.y0 - 0.5 || r.y1 > b.y1 + 0.5;
        let padded = r.grown(pad);
        let mut labels: usize = self.labels.iter().map(|p| near_label(r, p, pad)).sum();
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
            // So is one through a mark it does not name (it reads as naming that one).
            labels += self.leader_marks((a, e), own);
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
            along = if fine && labels == 0 && markers == 0 && crossed == 0 {
                self.leader_badness(l, pad)
            } else {
                ((l.1.0 - l.0.0).hypot(l.1.1 - l.0.1) / pad).round() as usize
            };
        }
        let covered = self.points.count_in(&padded);
        (out, labels, markers, crossed, led, along, covered)
    }

    /// Where a label box may go: the plot less a margin of `pad` (the label's spacing) inside
    /// its edges, so that no label is jammed against an axis.
    fn inside(&self, pad: f64) -> Rect {
        self.bounds.grown(-pad)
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
    /// `gap` from it, starting outside every marker at the point (where the leader leaves it,
    /// so that it never runs through a cross's arms) and at least 0.6 `gap` out.
    fn leader(&self, at: Pt, r: &Rect, gap: f64) -> Option<(Pt, Pt)> {
        let (ax, ay) = at;
        let (nx, ny) = (ax.clamp(r.x0, r.x1), ay.clamp(r.y0, r.y1));
        let (vx, vy) = (nx - ax, ny - ay);
        let len = vx.hypot(vy).max(1e-9);
        let (ux, uy) = (vx / len, vy / len);
        let inner = self
            .markers
            .iter()
            .filter(|m| m.contains(at))
            .map(|m| exit(at, (ux, uy), m))
            .fold(gap * 0.6, f64::max);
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
        self.search(at, w, h, gap, always)
    }

    fn search(&self, at: Pt, w: f64, h: f64, gap: f64, always: bool) -> Option<Spot> {
        let probe = Probe::new(self, at, (w, h), gap, h);
        let mut best: Option<(Rank, Spot)> = None;
        for (dx, dy) in ring_offsets(w, h, gap, rings(always), false) {
            let (cost, spot) = probe.judge(probe.boxed(dx, dy));
            // An optional label is never out at a leader's end: next to its point or nowhere.
            if !always && spot.leader.is_some() {
                continue;
            }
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
            // The first clear box, or one a little farther out whose leader crosses fewer lines;
            // where a clear box with a leader was found already, only nearer ones are tried.
            let mut until = match &best {
                Some((_, s)) if s.clear => probe.dist(&s.rect),
                _ => f64::INFINITY,
            };
            for (d, r) in probe.grid() {
                if d > until {
                    break;
                }
                let (cost, spot) = probe.judge(r);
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

    /// The places a label of `q` may take, judged against the room as it is (not against the
    /// other labels placed with it): every place near the point that [`Room::find`] tries, every
    /// clear box of the grid without a leader, the nearest clear ones with a leader and the
    /// least bad of the rest.
    fn options<'q>(&self, q: &'q Request) -> Vec<Opt<'q>> {
        let mut v = self.options_of(q, (q.w, q.h), false);
        if let Some(size) = q.two {
            v.extend(self.options_of(q, size, true));
        }
        v
    }

    /// The places of [`Room::options`] for `q`'s form of size `(w, h)` (`two_lines` or not).
    fn options_of<'q>(&self, q: &'q Request, (w, h): (f64, f64), two_lines: bool) -> Vec<Opt<'q>> {
        let gap = q.gap;
        let probe = Probe::of(self, q, (w, h));
        let vertical = matches!(q.mode, Mode::AboveBelow);
        let opt = |r: Rect, off: bool, fine: bool| {
            let (cost, mut spot) = probe.judge_with(r, fine);
            spot.two_lines = two_lines;
            Opt {
                q,
                spot,
                cost,
                off,
                astray: false,
            }
        };
        let mut v: Vec<Opt> = Vec::new();
        let mut centred = if vertical {
            ring_offsets(w, h, gap, &CENTRED, true)
        } else {
            Vec::new()
        };
        // Just outside a marker drawn round the point (a harm cross round an end), above and
        // below: inside it the label is read as part of it.
        let pad = probe.pad;
        for m in self.markers.iter().filter(|m| vertical && m.contains(q.at)) {
            let (up, down) = (q.at.1 - m.y0, m.y1 - q.at.1);
            for off in [(-w / 2.0, -up - pad - h), (-w / 2.0, down + pad)] {
                if off.1.abs().min((off.1 + h).abs()) > gap && !centred.contains(&off) {
                    centred.push(off);
                }
            }
        }
        for (dx, dy) in &centred {
            v.push(opt(probe.boxed(*dx, *dy), false, true));
        }
        // (Those judged as centred already are not judged again, off their place.)
        for (dx, dy) in ring_offsets(w, h, gap, rings(true), false) {
            if !centred.contains(&(dx, dy)) {
                v.push(opt(probe.boxed(dx, dy), vertical, true));
            }
        }
        // Enough clear places with a leader to choose from, nearest first and apart from each
        // other (a quarter of the label's length or a line), so that the other labels cannot
        // take them all; of the others, a few.
        const LED: usize = 24;
        const REST: usize = 6;
        let (mut led, mut rest) = (Vec::<Rect>::new(), Vec::<Opt>::new());
        let apart = |a: &Rect, b: &Rect| (a.x0 - b.x0).abs() >= w / 4.0 || (a.y0 - b.y0).abs() >= h;
        // (Judged by their leaders' lengths first: the finer measure only for those kept.)
        for (_, r) in probe.grid() {
            let o = opt(r, vertical, false);
            if o.spot.clear && o.spot.leader.is_none() {
                v.push(o);
            } else if o.spot.clear {
                if led.iter().all(|l| apart(l, &r)) {
                    v.push(opt(r, vertical, true));
                    led.push(r);
                    if led.len() == LED {
                        break;
                    }
                }
            } else {
                let at = rest.partition_point(|p| rank(&p.cost) <= rank(&o.cost));
                if at < REST {
                    rest.insert(at, o);
                    rest.truncate(REST);
                }
            }
        }
        v.extend(rest);
        v
    }

    /// Places the labels `requests` together: every label next to its point and clear where
    /// the labels can all be so at once, else as few of them crossing something or out at a
    /// leader's end as the search finds (see [`Joint`]); optional labels ([`Mode::IfClear`])
    /// after the others, each only where it is clear. Takes every spot found (in the order of
    /// `requests`) and returns them, `None` for an optional label left out.
    pub(crate) fn place_all(&mut self, requests: &[Request]) -> Vec<Option<Spot>> {
        let needed: Vec<usize> = (0..requests.len())
            .filter(|i| !matches!(requests[*i].mode, Mode::IfClear))
            .collect();
        let mut opts: Vec<Vec<Opt>> = needed.iter().map(|i| self.options(&requests[*i])).collect();
        let points: Vec<Pt> = needed.iter().map(|j| requests[*j].at).collect();
        for (k, i) in needed.iter().enumerate() {
            let q = &requests[*i];
            let count = matches!(q.mode, Mode::AboveBelow);
            // The points of labels of its kind (asked for alike: counts, or labels of one mode
            // and gap): it must lie nearer its own point than any of theirs. A count is read
            // as the nearest mark's: every other mark it could be taken for (a mark of the same
            // size as its own, labelled or not) counts too; and it never takes a leader (one
            // pointing at a mark among marks is not read), so it goes next to its mark,
            // crossing something if it must.
            let mut kin: Vec<Pt> = needed
                .iter()
                .map(|j| &requests[*j])
                .filter(|o| same_kind(o, q))
                .map(|o| o.at)
                .collect();
            let own: Vec<Pt> = std::iter::once(q.at)
                .chain(q.also.iter().copied())
                .collect();
            // Any other label is read as the nearest mark's, of whatever kind (a fate label
            // under another agent's ring names that ring): it lies nearer one of its own.
            let marks = if count {
                kin.extend(self.kin_of(q.at));
                Vec::new()
            } else {
                self.other_marks(&own)
            };
            for o in &mut opts[k] {
                o.astray = o.spot.leader.is_none()
                    && astray(&o.spot.rect, &own, (&kin, &points, &marks), q.gap);
            }
            // Only where every place next to its mark is taken (a harm cross round the mark
            // covers them all) does a count go straight above or below, on a short leader out
            // of what is round the mark.
            let own = |o: &Opt| o.spot.leader.is_none() && o.spot.clear && !o.astray;
            if count && opts[k].iter().any(own) {
                opts[k].retain(|o| o.spot.leader.is_none());
            } else if count {
                opts[k].retain(|o| o.spot.leader.is_none() || o.centred());
            }
        }
        let picks = Joint::solve(&opts);
        let mut out: Vec<Option<Spot>> = vec![None; requests.len()];
        for (i, mut spot) in needed.iter().zip(picks) {
            spot.leader = spot
                .leader
                .map(|l| self.clipped((spot.anchor, requests[*i].gap), l));
            self.take(&spot);
            out[*i] = Some(spot);
        }
        for (i, q) in requests.iter().enumerate() {
            if matches!(q.mode, Mode::IfClear) {
                out[i] = self.find(q.at, q.w, q.h, q.gap, false).map(|mut spot| {
                    spot.leader = spot.leader.map(|l| self.clipped((spot.anchor, q.gap), l));
                    spot
                });
                if let Some(spot) = &out[i] {
                    self.take(spot);
                }
            }
        }
        out
    }

    /// The leader `(a, e)` of a label pointing at `at` with gap `gap`, begun outside every drawn
    /// line it meets within `gap` of the point: a leader starts at the edge of what it labels
    /// (an outline round several ends, drawn round the point), not inside it. (It only gets
    /// shorter, so that it meets nothing the placer did not weigh.)
    fn clipped(&self, (at, gap): (Pt, f64), (a, e): (Pt, Pt)) -> (Pt, Pt) {
        /// How far outside a line a leader starts: half the widest stroke and a little.
        const CLEAR: f64 = 6.0;
        let to = (e.0 - at.0, e.1 - at.1);
        let len = to.0.hypot(to.1);
        if len <= 0.0 {
            return (a, e);
        }
        let u = (to.0 / len, to.1 / len);
        let far = (at.0 + u.0 * gap, at.1 + u.1 * gap);
        let mut start = (a.0 - at.0).hypot(a.1 - at.1);
        for s in self.segments_near(&span(at, far)) {
            if self.leaders.contains(s) {
                continue;
            }
            if let Some(t) = ray_meets(at, u, *s)
                && t <= gap
            {
                start = start.max(t + CLEAR);
            }
        }
        // (Never past the middle of the leader: what is left still reads as one.)
        let start = start.min(len * 0.5);
        ((at.0 + u.0 * start, at.1 + u.1 * start), e)
    }

    /// The middles of the markers of the same size as the smallest one at `at` (the other
    /// marks of its kind), but those at `at`.
    fn kin_of(&self, at: Pt) -> Vec<Pt> {
        let size = |m: &Rect| (m.x1 - m.x0, m.y1 - m.y0);
        let Some(own) = self
            .markers
            .iter()
            .filter(|m| m.contains(at))
            .map(size)
            .min_by(|a, b| (a.0 * a.1).total_cmp(&(b.0 * b.1)))
        else {
            return Vec::new();
        };
        self.markers
            .iter()
            .filter(|m| {
                let (w, h) = size(m);
                // (Equal but for rounding: a box's size is its corners' difference.)
                !m.contains(at) && (w - own.0).abs() < 1e-6 && (h - own.1).abs() < 1e-6
            })
            .map(|m| ((m.x0 + m.x1) / 2.0, (m.y0 + m.y1) / 2.0))
            .collect()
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

/// The rings of places around a point that a label tries, in gaps: all of them, or only the
/// near ones for an optional label (nearer than a leader's start, see [`Room::leader`]).
fn rings(always: bool) -> &'static [f64] {
    if always {
        &[1.0, 1.5, 2.0, 3.5, 5.0, 7.0]
    } else {
        &[1.0, 1.4, 1.75]
    }
}

/// The rings, in gaps, where a count goes centred above or below its mark.
const CENTRED: [f64; 2] = [1.0, 2.0];

/// The corners (relative to the point) of a `w` × `h` box on each of `rings`: right, left,
/// above, below, the diagonals; above and below also slid sideways (a long label near an edge
/// still fits); only above and below when `vertical`.
fn ring_offsets(w: f64, h: f64, gap: f64, rings: &[f64], vertical: bool) -> Vec<(f64, f64)> {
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
    offsets
}

/// Clear first, then the fewest labels overprinted, the least else crossed (see [`clutter`]),
/// the shortest leader, the least data.
fn rank(c: &Cost) -> Rank {
    let (out, labels, markers, crossed, led, along, covered) = *c;
    (
        (out, labels > 0 || markers > 0 || crossed > 0),
        (labels, clutter(markers, crossed, led), along, covered),
    )
}

/// How many drawn segments overprinting one marker is as bad as crossing: a box that covers one
/// end mark is better than one lying along a bundle of paths (dozens of segments).
const MARKER_SEGMENTS: usize = 12;

/// What a label that is not clear crosses besides other labels, in drawn segments: the
/// markers it overprints (see [`MARKER_SEGMENTS`]), the lines its box crosses and those its
/// leader crosses.
fn clutter(markers: usize, crossed: usize, led: usize) -> usize {
    markers * MARKER_SEGMENTS + crossed + led
}

/// How boxes for one label at one point are made and judged.
struct Probe<'a> {
    room: &'a Room,
    at: Pt,
    w: f64,
    h: f64,
    gap: f64,
    /// Labels, markers and lines keep this much space between them, not only apart.
    pad: f64,
    /// The marks the label names: its point and the others it names (see [`Request::also`]).
    own: Vec<Pt>,
}

impl<'a> Probe<'a> {
    /// `line`: the height of a line of the label's text (its box is `h` high).
    fn new(room: &'a Room, at: Pt, (w, h): (f64, f64), gap: f64, line: f64) -> Self {
        Probe {
            room,
            at,
            w,
            h,
            gap,
            pad: line * PAD,
            own: vec![at],
        }
    }

    /// As [`Probe::new`], for the request `q` (naming its other marks too) in its form of size
    /// `(w, h)`.
    fn of(room: &'a Room, q: &Request, (w, h): (f64, f64)) -> Self {
        let mut p = Probe::new(room, q.at, (w, h), q.gap, q.h);
        p.own.extend(q.also.iter().copied());
        p
    }

    /// The box with its corner at `(dx, dy)` from the point; one that does not fit is slid into
    /// the plot before it is judged, so that what is judged is what is drawn.
    fn boxed(&self, dx: f64, dy: f64) -> Rect {
        let (b, (ax, ay), (w, h)) = (self.room.inside(self.pad), self.at, (self.w, self.h));
        let (x0, y0) = (ax + dx, ay + dy);
        let sx = slide_into(x0, x0 + w, b.x0, b.x1);
        let sy = slide_into(y0, y0 + h, b.y0, b.y1);
        Rect {
            x0: x0 + sx,
            y0: y0 + sy,
            x1: x0 + sx + w,
            y1: y0 + sy + h,
        }
    }

    /// What the box `r` hits, and the spot it makes.
    fn judge(&self, r: Rect) -> (Cost, Spot) {
        self.judge_with(r, true)
    }

    /// As [`Probe::judge`]; `fine` as [`Room::cost`] takes it.
    fn judge_with(&self, r: Rect, fine: bool) -> (Cost, Spot) {
        // (The nearest of the marks it names.)
        let anchor = self
            .own
            .iter()
            .copied()
            .min_by(|a, b| dist_to(*a, &r).total_cmp(&dist_to(*b, &r)))
            .unwrap_or(self.at);
        let leader = self.room.leader(anchor, &r, self.gap);
        let cost = self.room.cost(&r, leader, self.pad, (fine, &self.own));
        let (out, labels, markers, crossed, _, _, covered) = cost;
        let clear = !out && labels == 0 && markers == 0 && crossed == 0;
        (
            cost,
            Spot {
                rect: r,
                leader,
                anchor,
                clear,
                covered,
                two_lines: false,
            },
        )
    }

    /// How far the box `r` lies from the point.
    fn dist(&self, r: &Rect) -> f64 {
        dist_to(self.at, r)
    }

    /// The boxes centred on a grid around the point, half a line apart, nearest first (none
    /// nearer than half a gap), with their distances.
    fn grid(&self) -> impl Iterator<Item = (f64, Rect)> {
        let (w, h) = (self.w, self.h);
        let reach = self.gap * 7.0 + w / 2.0;
        let step = h / 2.0;
        let n = (reach / step).ceil() as i32;
        let mut grid: Vec<(f64, Rect)> = Vec::new();
        for i in -n..=n {
            for j in -n..=n {
                let r = self.boxed(f64::from(i) * step - w / 2.0, f64::from(j) * step - h / 2.0);
                grid.push((self.dist(&r), r));
            }
        }
        grid.sort_by(|p, q| p.0.total_cmp(&q.0));
        let near = self.gap * 0.5;
        grid.into_iter().filter(move |(d, _)| *d >= near)
    }
}

/// A label to place: its point, size and gap (backend units) and how it may be placed.
#[derive(Debug, Clone)]
pub(crate) struct Request {
    pub at: Pt,
    /// The other marks it names besides the one at `at` (a fate label's every trial's end): it
    /// may sit by any of them, or point at the nearest.
    pub also: Vec<Pt>,
    pub w: f64,
    /// The height of a line of its text.
    pub h: f64,
    pub gap: f64,
    pub mode: Mode,
    /// The size (width, height) of its two-line form, if it has one: the placer chooses that
    /// where it is clear and the one-line form is not, or is only out at a leader's end.
    pub two: Option<(f64, f64)>,
}

/// One place a label may take, judged against the room without the labels placed with it
/// (those are weighed by [`Joint`]).
#[derive(Debug, Clone, Copy)]
struct Opt<'a> {
    /// The label asked for.
    q: &'a Request,
    spot: Spot,
    cost: Cost,
    /// Not where the label's mode prefers it (a count off the middle of its outline).
    off: bool,
    /// Without a leader, and read as another label's point's (see [`astray`]).
    astray: bool,
}

impl Opt<'_> {
    /// Clear of everything in the room and next to its point (or centred over it), and not
    /// astray.
    fn free(&self) -> bool {
        self.spot.clear && (self.spot.leader.is_none() || self.centred()) && !self.astray
    }

    /// A count (×n) at a mark: where it is astray or out at a leader's end (but straight above
    /// or below) it is read as another mark's or as none's, worse than any other label's fault.
    fn count(&self) -> bool {
        matches!(self.q.mode, Mode::AboveBelow)
    }

    /// Above or below the point for a label that prefers that (a count over the middle of its
    /// outline); a count has a leader only so (see [`Room::place_all`]).
    fn centred(&self) -> bool {
        self.count() && !self.off
    }

    /// The space the label keeps from what is round it (see [`Probe::pad`]).
    fn pad(&self) -> f64 {
        self.q.h * PAD
    }
}

/// What a label at `a` meets in another label at `b`, as [`Room::cost`] counts it: (labels
/// overprinted or crossed by its leader, leaders crossing its box, lines its leader crosses).
fn meets(a: &Opt, b: &Opt) -> [usize; 3] {
    let (ra, rb) = (a.spot.rect, b.spot.rect);
    let padded = ra.grown(a.pad());
    let mut m = [near_label(&ra, &rb, a.pad()), 0, 0];
    if let Some((p, q)) = a.spot.leader {
        m[0] += usize::from(rb.grown(a.pad() * 0.5).hit_by(p, q));
        if let Some(l) = b.spot.leader
            && segments_cross((p, q), l)
        {
            m[0] += 1;
            m[2] += 1;
        }
    }
    if let Some((p, q)) = b.spot.leader {
        m[1] += usize::from(padded.hit_by(p, q));
    }
    m
}

/// Whether a label box `r` (with spacing `pad`) lies too near the label box `o`: nearer than
/// `pad` above or below, and beside it nearer than about one and a half word spaces, or than
/// two lines' height where the two share a line (two labels on one baseline with less between them
/// read as one: "20 s ×5", "H2@0.25 H2@0.5").
fn crowds(r: &Rect, o: &Rect, pad: f64) -> bool {
    let below = (o.y0 - r.y1).max(r.y0 - o.y1);
    if below >= pad {
        return false;
    }
    let beside = (o.x0 - r.x1).max(r.x0 - o.x1);
    // (`pad` is 0.22 of a line: the lines they share, in lines.)
    let shared = -below * PAD / pad;
    let space = if shared > ONE_LINE { SAME_LINE } else { SPACE };
    beside < pad * space
}

/// How bad a label box `r` is next to the label box `o`: 1 where it is too near (see
/// [`crowds`]), 2 where it overprints it.
fn near_label(r: &Rect, o: &Rect, pad: f64) -> usize {
    usize::from(crowds(r, o, pad)) + usize::from(r.overlaps(o))
}

/// The space a label keeps from what is round it, in lines of its text.
const PAD: f64 = 0.22;

/// How many `pad`s two labels side by side keep between them: about one and a half word
/// spaces (a space is 0.32 of a line in the font; `pad` is 0.22 of one).
const SPACE: f64 = 2.2;

/// How many `pad`s two labels on one line keep between them: two lines' height, six word
/// spaces (with one line's, "20 s" and "×5" still read as "20 s ×5" at 1600 px).
const SAME_LINE: f64 = 9.0;

/// How much of a line two labels share to be on one line, in lines.
const ONE_LINE: f64 = 0.5;

/// Whether two labels' places exclude each other.
fn conflict(a: &Opt, b: &Opt) -> bool {
    meets(a, b) != [0; 3] || meets(b, a) != [0; 3]
}

/// How bad a label is at `o`, meeting `m` (see [`meets`]) in the others: out of the plot, a
/// count not next to its own mark (see [`Opt::count`]), overprinting (or too near) another
/// label, not clear, astray (see
/// [`Opt::astray`]), (if clear) out at a leader's end (unless centred, see [`Opt::centred`];
/// a long leader as several, see [`leaders_worth`]),
/// off its preferred place and in two lines, then [`Room::cost`]'s counts (the labels
/// overprinted, the rest weighed as [`clutter`]); the labels of a panel are judged by the sum
/// of theirs, compared in this order.
type Score = [usize; SCORES];

/// The length of a [`Score`].
const SCORES: usize = 12;

/// Where in a [`Score`] it says the label is not clear.
const NOT_CLEAR: usize = 3;

fn score(o: &Opt, m: [usize; 3]) -> Score {
    let (out, labels, markers, crossed, led, along, covered) = o.cost;
    let (labels, crossed, led) = (labels + m[0], crossed + m[1], led + m[2]);
    let clear = !out && labels == 0 && markers == 0 && crossed == 0;
    // A leader and a place off the preferred one count among clear labels only: one that is not
    // clear goes where it crosses least, leader or not (but never where it reads as another's).
    [
        usize::from(out),
        usize::from(o.count() && (o.astray || (o.spot.leader.is_some() && !o.centred()))),
        usize::from(labels > 0),
        usize::from(!clear),
        usize::from(o.astray),
        if clear && !o.centred() {
            o.spot.leader.map_or(0, |l| leaders_worth(l, o.q.h))
        } else {
            0
        },
        usize::from(clear && o.off),
        usize::from(clear && o.spot.two_lines),
        labels,
        clutter(markers, crossed, led),
        along,
        covered,
    ]
}

/// How many leaders a leader `l` of a label with lines `h` high is as bad as: one, and one more
/// for every [`LEADER_LINES`] lines of its length (a long leader is read less surely as its
/// label's than a short one, and crosses more).
fn leaders_worth((a, e): (Pt, Pt), h: f64) -> usize {
    1 + ((e.0 - a.0).hypot(e.1 - a.1) / (h * LEADER_LINES)) as usize
}

/// The length of leader, in lines of its label's text, that counts as one more leader.
const LEADER_LINES: f64 = 3.0;

fn sum(a: Score, b: Score) -> Score {
    std::array::from_fn(|k| a[k] + b[k])
}

/// The labels of one panel placed together, not one by one: the first label placed no longer
/// takes the only place of a later one. First an exact search for places where every label
/// is clear, next to its point and apart from the others (depth first, the label with the
/// fewest places left first, within a budget); where there is none, each label in turn at its
/// best place given those before it, then moves that lower the panel's total [`Score`]: one
/// label to another place, or a label that is not clear or needs a leader to a free place of
/// its own, the one or two labels there moving out of its way. Deterministic: everything is
/// tried in a fixed order and only a strictly better total is taken.
struct Joint<'a> {
    opts: &'a [Vec<Opt<'a>>],
    pick: Vec<Option<usize>>,
    /// What each placed label meets in the other placed ones.
    met: Vec<[usize; 3]>,
    /// The sum of the placed labels' scores, kept as they move.
    total: Score,
}

/// How much nearer its middle another point must lie for a label to be read as that one's.
const ASTRAY: f64 = 0.7;

/// Whether two labels asked for are of one kind, read one against the other: two counts, or
/// two labels of one mode and gap (a plan's targets, the fates at the ends).
fn same_kind(a: &Request, b: &Request) -> bool {
    match (a.mode, b.mode) {
        (Mode::AboveBelow, Mode::AboveBelow) => true,
        (Mode::Always, Mode::Always) => a.gap == b.gap,
        _ => false,
    }
}

/// Whether a label box `r` for the points `own` (its point first, then the other marks it
/// names) would be read as another's: a point of its kind (`kin`, not at the same mark, `gap`
/// away or more) or another mark (`marks`, of any kind) lies nearer the box than the nearest
/// of `own`, or any point (`all`) as near and much nearer its middle ("H1@0.75" under the
/// H1@0.5 diamond).
fn astray(r: &Rect, own: &[Pt], (kin, all, marks): (&[Pt], &[Pt], &[Pt]), gap: f64) -> bool {
    let edge = |p: &Pt| dist_to(*p, r);
    let (cx, cy) = ((r.x0 + r.x1) / 2.0, (r.y0 + r.y1) / 2.0);
    let middle = |p: &Pt| (p.0 - cx).hypot(p.1 - cy);
    let Some(near) = own
        .iter()
        .copied()
        .min_by(|a, b| edge(a).total_cmp(&edge(b)))
    else {
        return false;
    };
    let apart = |p: &&Pt| own.iter().all(|o| (p.0 - o.0).hypot(p.1 - o.1) > gap);
    kin.iter()
        .filter(apart)
        .any(|p| edge(p) < edge(&near) - 0.5)
        || marks.iter().any(|p| edge(p) < edge(&near) + gap * CLEARLY)
        || all
            .iter()
            .filter(apart)
            .any(|p| edge(p) <= edge(&near) && middle(p) < ASTRAY * middle(&near))
}

/// How much nearer (in gaps) than any other mark a label must lie to its own to be read as its:
/// one as near the two is read as the one its start or middle is by.
const CLEARLY: f64 = 1.0;

/// The exact search's budget of tries.
const EXACT_BUDGET: usize = 4000;
/// Rounds of moves at most.
const ROUNDS: usize = 30;
/// The clear places a label that is not clear or needs a leader tries to move others out of.
const EJECT_TRIES: usize = 40;
/// The labels at most that such a label moves out of its way at once.
const EJECT_MOST: usize = 3;

impl<'a> Joint<'a> {
    /// The spot of each label, in order; its `clear` says whether it is clear of the others too.
    fn solve(opts: &'a [Vec<Opt<'a>>]) -> Vec<Spot> {
        let n = opts.len();
        let mut j = Joint {
            opts,
            pick: vec![None; n],
            met: vec![[0; 3]; n],
            total: [0; SCORES],
        };
        if let Some(picks) = j.exact() {
            for (i, c) in picks.into_iter().enumerate() {
                j.set(i, c);
            }
        } else {
            for i in 0..n {
                if let Some((_, c)) = j.best_for(i) {
                    j.set(i, c);
                }
            }
        }
        for _ in 0..ROUNDS {
            if !j.improve() {
                break;
            }
        }
        (0..n)
            .map(|i| {
                let o = &opts[i][j.pick[i].expect("every label has a place")];
                let mut spot = o.spot;
                spot.clear = score(o, j.met[i])[NOT_CLEAR] == 0 && !o.cost.0;
                spot
            })
            .collect()
    }

    fn at(&self, i: usize) -> Option<&Opt<'a>> {
        self.pick[i].map(|c| &self.opts[i][c])
    }

    fn total(&self) -> Score {
        self.total
    }

    /// Takes the score of `o` meeting `m` out of the total (`add` false) or into it.
    fn tally(&mut self, o: &Opt, m: [usize; 3], add: bool) {
        let s = score(o, m);
        for (t, x) in self.total.iter_mut().zip(s) {
            *t = if add { *t + x } else { *t - x };
        }
    }

    /// The total were label `i` at its option `c`, every other label where it is.
    fn total_if(&self, i: usize, c: usize) -> Score {
        let new = &self.opts[i][c];
        let old = self.at(i);
        let mut total = [0; SCORES];
        let mut mine = [0; 3];
        for k in 0..self.opts.len() {
            if k == i {
                continue;
            }
            let Some(o) = self.at(k) else { continue };
            let mut m = self.met[k];
            if let Some(old) = old {
                let was = meets(o, old);
                (0..3).for_each(|x| m[x] -= was[x]);
            }
            let is = meets(o, new);
            (0..3).for_each(|x| m[x] += is[x]);
            total = sum(total, score(o, m));
            let n = meets(new, o);
            (0..3).for_each(|x| mine[x] += n[x]);
        }
        sum(total, score(new, mine))
    }

    /// Puts label `i` at its option `c`.
    fn set(&mut self, i: usize, c: usize) {
        let old = self.at(i).copied();
        let new = self.opts[i][c];
        if let Some(old) = &old {
            self.tally(old, self.met[i], false);
        }
        let mut mine = [0; 3];
        for k in (0..self.opts.len()).filter(|k| *k != i) {
            let Some(o) = self.at(k).copied() else {
                continue;
            };
            self.tally(&o, self.met[k], false);
            if let Some(old) = &old {
                let was = meets(&o, old);
                (0..3).for_each(|x| self.met[k][x] -= was[x]);
            }
            let is = meets(&o, &new);
            (0..3).for_each(|x| self.met[k][x] += is[x]);
            self.tally(&o, self.met[k], true);
            let n = meets(&new, &o);
            (0..3).for_each(|x| mine[x] += n[x]);
        }
        self.pick[i] = Some(c);
        self.met[i] = mine;
        self.tally(&new, mine, true);
    }

    /// Label `i`'s option that gives the least total, the others where they are, and that
    /// total.
    fn best_for(&self, i: usize) -> Option<(Score, usize)> {
        (0..self.opts[i].len())
            .map(|c| (self.total_if(i, c), c))
            .min()
    }

    /// One round of moves; whether the total went down.
    fn improve(&mut self) -> bool {
        let n = self.opts.len();
        let mut better = false;
        for i in 0..n {
            if let Some((total, c)) = self.best_for(i)
                && total < self.total()
            {
                self.set(i, c);
                better = true;
            }
        }
        for i in 0..n {
            let Some(o_at) = self.pick[i] else { continue };
            let s = score(&self.opts[i][o_at], self.met[i]);
            if s[1..=NOT_CLEAR + 3].iter().all(|x| *x == 0) {
                continue;
            }
            let now = self.total();
            // Its clear places better than where it is, by themselves: free ones nearest first,
            // then those out at a leader's end, the shortest and crossing least first.
            let opts = &self.opts[i];
            let alone = |c: usize| score(&opts[c], [0; 3]);
            let mut frees: Vec<usize> = (0..opts.len())
                .filter(|c| opts[*c].spot.clear && (!opts[*c].off || s[NOT_CLEAR] > 0))
                .filter(|c| s[NOT_CLEAR] > 0 || alone(*c) < alone(o_at))
                .collect();
            frees.sort_by_key(|c| (alone(*c), *c));
            frees.truncate(EJECT_TRIES);
            for c in frees {
                let want = &self.opts[i][c];
                let blocking: Vec<usize> = (0..n)
                    .filter(|k| *k != i && self.at(*k).is_some_and(|o| conflict(want, o)))
                    .collect();
                if blocking.is_empty() || blocking.len() > EJECT_MOST {
                    continue;
                }
                let (pick, met) = (self.pick.clone(), self.met.clone());
                self.set(i, c);
                for k in &blocking {
                    if let Some((_, b)) = self.best_for(*k) {
                        self.set(*k, b);
                    }
                }
                if self.total() < now {
                    better = true;
                    break;
                }
                self.pick = pick;
                self.met = met;
                self.total = now;
            }
        }
        better
    }

    /// Places where every label is free (see [`Opt::free`]) and none meets another, if the
    /// search finds them within its budget.
    fn exact(&self) -> Option<Vec<usize>> {
        let domains: Vec<Vec<usize>> = self
            .opts
            .iter()
            .map(|o| {
                let mut d: Vec<usize> = (0..o.len()).filter(|c| o[*c].free()).collect();
                d.sort_by_key(|c| (o[*c].off, o[*c].spot.two_lines, o[*c].cost.6));
                d
            })
            .collect();
        let mut picks = vec![None; self.opts.len()];
        let mut budget = EXACT_BUDGET;
        self.extend(&domains, &mut picks, &mut budget)
            .then(|| picks.into_iter().map(|p| p.expect("all picked")).collect())
    }

    fn extend(
        &self,
        domains: &[Vec<usize>],
        picks: &mut Vec<Option<usize>>,
        budget: &mut usize,
    ) -> bool {
        // The label with the fewest places left.
        let Some(i) = (0..domains.len())
            .filter(|i| picks[*i].is_none())
            .min_by_key(|i| domains[*i].len())
        else {
            return true;
        };
        for &c in &domains[i] {
            if *budget == 0 {
                return false;
            }
            *budget -= 1;
            let o = &self.opts[i][c];
            let left: Vec<Vec<usize>> = (0..domains.len())
                .map(|k| {
                    if picks[k].is_some() || k == i {
                        domains[k].clone()
                    } else {
                        domains[k]
                            .iter()
                            .copied()
                            .filter(|d| !conflict(o, &self.opts[k][*d]))
                            .collect()
                    }
                })
                .collect();
            if (0..left.len()).any(|k| picks[k].is_none() && k != i && left[k].is_empty()) {
                continue;
            }
            picks[i] = Some(c);
            if self.extend(&left, picks, budget) {
                return true;
            }
            picks[i] = None;
        }
        false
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

/// Places labels in a chart (see the module's documentation): a panel tells it what it draws
/// and which labels it wants, and [`Placer::finish`] places all the labels together and draws
/// them, over everything else. Every way out draws them: a placer dropped without `finish`
/// (a panel that forgot it, or returned early) draws its labels as it goes.
pub(crate) struct Placer<'b> {
    room: Room,
    wanted: Vec<Wanted>,
    /// The chart's plotting area, where the labels are drawn.
    area: PlotArea<'b>,
}

/// A chart's plotting area (see [`Chart`]).
type PlotArea<'b> = DrawingArea<
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A label asked for: where and how to place it, and what to draw.
struct Wanted {
    request: Request,
    at: (f64, f64),
    text: String,
    /// Its two-line form, if it has one.
    two: Option<[String; 2]>,
    size: f64,
    fill: RGBColor,
}

impl<'b> Placer<'b> {
    /// A placer for the plotting area of `chart`.
    pub(crate) fn new(chart: &Chart<'_, 'b>) -> Self {
        let area = chart.plotting_area().clone();
        let (xr, yr) = area.get_pixel_range();
        Placer {
            area,
            room: Room::new(Rect {
                x0: f64::from(xr.start),
                y0: f64::from(yr.start),
                x1: f64::from(xr.end),
                y1: f64::from(yr.end),
            }),
            wanted: Vec::new(),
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

    /// Marks a marked area of `half` backend units each way around `p` (data units): no label
    /// may overprint it, but no label is read as naming it (a location's square).
    pub(crate) fn avoid_area(&mut self, chart: &Chart, p: (f64, f64), half: f64) {
        self.room.add_area(Self::px(chart, p), half);
    }

    /// Asks for `text` next to `at` (data units), `gap` backend units away, where it crosses no
    /// drawn line and overprints no label or marker, with a leader line when it had to go
    /// farther than twice `gap` (see [`Room::place_all`]); drawn by [`Placer::finish`].
    pub(crate) fn label(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        size: f64,
        fill: &RGBColor,
        gap: f64,
    ) -> Result<()> {
        self.place(chart, at, text, (size, fill), gap, Mode::Always)
    }

    /// As [`Placer::label`], but drawn only where a clear place is found near the point once
    /// the other labels are placed (for optional labels such as time marks).
    pub(crate) fn label_if_clear(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        size: f64,
        fill: &RGBColor,
        gap: f64,
    ) -> Result<()> {
        self.place(chart, at, text, (size, fill), gap, Mode::IfClear)
    }

    /// As [`Placer::label`], but the label may also go in two lines where that fits better (one
    /// line where both fit alike): broken at the space at byte `brk` of `text` where there is
    /// one (before " in 5 of 20 trials"), else at the space nearest its middle.
    pub(crate) fn label_breakable(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        brk: Option<usize>,
        (size, fill): (f64, &RGBColor),
        gap: f64,
    ) -> Result<()> {
        self.ask(
            chart,
            at,
            text,
            two_lines(text, brk),
            (size, fill),
            (gap, Mode::Always),
        );
        Ok(())
    }

    /// The label asked for last names the marks at `also` (data units) too (a fate label every
    /// trial's end it says, a count the ends in its outline): it sits by whichever of them and
    /// its point is nearest it, or points at that one.
    pub(crate) fn naming(&mut self, chart: &Chart, also: &[(f64, f64)]) {
        let also: Vec<Pt> = also.iter().map(|p| Self::px(chart, *p)).collect();
        if let Some(w) = self.wanted.last_mut() {
            w.request.also = also;
        }
    }

    /// Asks for `text` next to `at` where `mode` allows (see [`Placer::label`]).
    pub(crate) fn place(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        (size, fill): (f64, &RGBColor),
        gap: f64,
        mode: Mode,
    ) -> Result<()> {
        self.ask(chart, at, text, None, (size, fill), (gap, mode));
        Ok(())
    }

    /// Queues `text` (and its two-line form `two`, if any) at `at`.
    fn ask(
        &mut self,
        chart: &Chart,
        at: (f64, f64),
        text: &str,
        two: Option<[&str; 2]>,
        (size, fill): (f64, &RGBColor),
        (gap, mode): (f64, Mode),
    ) {
        let text = shown(text);
        let w = font::width(&text, size);
        let two = two.map(|t| t.map(shown));
        self.wanted.push(Wanted {
            request: Request {
                at: Self::px(chart, at),
                also: Vec::new(),
                w,
                h: size,
                gap,
                mode,
                two: two.as_ref().map(|t| {
                    let w = t.iter().map(|l| font::width(l, size)).fold(0.0, f64::max);
                    (w, size * (1.0 + LINE))
                }),
            },
            at,
            text,
            two,
            size,
            fill: *fill,
        });
    }

    /// Places every label asked for together and draws them (each leader, then its text), in
    /// the order they were asked for.
    pub(crate) fn finish(mut self) -> Result<()> {
        self.draw()
    }

    /// As [`Placer::finish`], leaving the placer empty (so that dropping it draws nothing more).
    fn draw(&mut self) -> Result<()> {
        let wanted = std::mem::take(&mut self.wanted);
        if wanted.is_empty() {
            return Ok(());
        }
        let requests: Vec<Request> = wanted.iter().map(|w| w.request.clone()).collect();
        let spots = self.room.place_all(&requests);
        if let Some(path) = std::env::var_os("ETHICAL_LAYER_LABEL_STATS") {
            self.room.write_stats(&path, &wanted, &spots);
        }
        let area = &self.area;
        for (w, spot) in wanted.iter().zip(spots) {
            let Some(spot) = spot else { continue };
            let (ax, ay) = w.request.at;
            let rel = |(x, y): Pt| ((x - ax) as i32, (y - ay) as i32);
            if let Some((a, b)) = spot.leader {
                area.draw(
                    &(EmptyElement::at(w.at)
                        + PathElement::new([rel(a), rel(b)], w.fill.stroke_width(3))),
                )
                .map_err(draw_err)?;
            }
            let style = font_of(w.size)
                .color(&w.fill)
                .pos(Pos::new(HPos::Left, VPos::Top));
            let lines = match (&w.two, spot.two_lines) {
                (Some(two), true) => two.as_slice(),
                _ => std::slice::from_ref(&w.text),
            };
            for (k, line) in lines.iter().enumerate() {
                // (Spaced as every other text of the figures: `LINE` sizes apart.)
                let y = spot.rect.y0 + k as f64 * w.size * LINE;
                let corner = rel((spot.rect.x0, y));
                area.draw(
                    &(EmptyElement::at(w.at) + Text::new(line.clone(), corner, style.clone())),
                )
                .map_err(draw_err)?;
            }
        }
        Ok(())
    }
}

impl Room {
    /// A developer's measure of how the labels of a panel fared (not part of any figure): one
    /// line per label drawn, appended to the file at `path`: the drawn lines (other labels'
    /// leaders included) its box crosses, the markers and other labels it overprints, its
    /// leader's length in text heights, the markers its leader crosses that hold none of the
    /// points it names, 1 where it has no leader and another mark lies nearer it than its own
    /// (else 0), the same where another lies not a gap farther (see [`CLEARLY`]) and its text,
    /// tab-separated.
    fn write_stats(&self, path: &std::ffi::OsStr, wanted: &[Wanted], spots: &[Option<Spot>]) {
        use std::io::Write;
        let mut out = String::new();
        for (w, spot) in wanted.iter().zip(spots) {
            let Some(s) = spot else { continue };
            let r = s.rect;
            let own = |l: &(Pt, Pt)| s.leader == Some(*l);
            let crossed = self
                .segments
                .iter()
                .filter(|l| !own(l) && r.hit_by(l.0, l.1));
            let markers = self.markers.iter().filter(|m| m.overlaps(&r)).count();
            let labels = self
                .labels
                .iter()
                .filter(|l| **l != r && l.overlaps(&r))
                .count();
            let led = s
                .leader
                .map_or(0.0, |(a, b)| (b.0 - a.0).hypot(b.1 - a.1) / w.request.h);
            // Its marks: those holding its point or one of the others it names.
            let q = &w.request;
            let own: Vec<Pt> = std::iter::once(q.at)
                .chain(q.also.iter().copied())
                .collect();
            // Its leader through a mark it does not name; without one, another mark nearer it
            // than its own (by half a unit, as the placer weighs it).
            let led_other = s.leader.map_or(0, |l| self.leader_marks(l, &own));
            let edge = |p: &Pt| (p.0.clamp(r.x0, r.x1) - p.0).hypot(p.1.clamp(r.y0, r.y1) - p.1);
            let mine = own.iter().map(edge).fold(f64::INFINITY, f64::min);
            let nearer = |by: f64| {
                s.leader.is_none() && self.other_marks(&own).iter().any(|p| edge(p) < mine + by)
            };
            out.push_str(&format!(
                "{}\t{markers}\t{labels}\t{led:.2}\t{led_other}\t{}\t{}\t{}\n",
                crossed.count(),
                u8::from(nearer(-0.5)),
                u8::from(nearer(q.gap * CLEARLY)),
                w.text
            ));
        }
        if let Ok(mut f) = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
        {
            let _ = f.write_all(out.as_bytes());
        }
    }
}

impl Drop for Placer<'_> {
    /// Draws the labels of a placer that was not finished: a panel that queues labels cannot
    /// lose them. (The SVG backend only fails when it writes its file, at `present`, so that an
    /// error here, which a drop cannot return, is not expected; it is reported, not hidden.)
    fn drop(&mut self) {
        if let Err(e) = self.draw() {
            eprintln!("warning: labels not drawn: {e}");
        }
    }
}

/// `text` in two lines, broken at the space at byte `brk` where there is one there, else at the
/// space nearest its middle; `None` for a text of one word.
fn two_lines(text: &str, brk: Option<usize>) -> Option<[&str; 2]> {
    let at = brk
        .filter(|b| text.get(*b..).is_some_and(|t| t.starts_with(' ')))
        .or_else(|| {
            let middle = text.chars().count() as f64 / 2.0;
            text.char_indices()
                .filter(|(_, c)| *c == ' ')
                .map(|(b, _)| b)
                .min_by(|a, b| {
                    let off = |x: usize| (text[..x].chars().count() as f64 - middle).abs();
                    off(*a).total_cmp(&off(*b))
                })
        })?;
    let (first, rest) = (text[..at].trim_end(), text[at..].trim_start());
    (!first.is_empty() && !rest.is_empty()).then_some([first, rest])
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

/// How far along the ray from `p` in the direction `u` (a unit vector) it meets the segment
/// from `a` to `b`, if it does.
fn ray_meets(p: Pt, u: Pt, (a, b): (Pt, Pt)) -> Option<f64> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let det = u.0 * dy - u.1 * dx;
    if det.abs() < 1e-12 {
        return None;
    }
    let (wx, wy) = (a.0 - p.0, a.1 - p.1);
    let t = (wx * dy - wy * dx) / det;
    let f = (wx * u.1 - wy * u.0) / det;
    (t >= 0.0 && (0.0..=1.0).contains(&f)).then_some(t)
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
    /// (half a line each way) from every line, label and marker and the plot's edges, and not
    /// read as another of `points`' label.
    fn free_box_exists(room: &Room, at: Pt, w: f64, h: f64, gap: f64, points: &[Pt]) -> bool {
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
                    && !astray(&r, &[at], (points, points, &room.other_marks(&[at])), gap)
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
                let room_for_it = free_box_exists(&room, at, w, h, gap, &[]);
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
                    // A margin inside the plot's edges (issue 19: labels jammed against the
                    // right wall, 1 px from it).
                    let b = room.bounds.grown(0.5 - h * 0.22);
                    assert!(r.x0 >= b.x0 && r.x1 <= b.x1 && r.y0 >= b.y0 && r.y1 <= b.y1);
                    assert!(!room.segments().iter().any(|(a, e)| r.hit_by(*a, *e)));
                    // Two labels side by side keep a word space and more between them (issue
                    // 19: "20 s ×5" read as one label).
                    let spaced = Rect {
                        x0: r.x0 - h * 0.32,
                        x1: r.x1 + h * 0.32,
                        ..r
                    };
                    assert!(!room.labels().iter().any(|l| l.overlaps(&spaced)));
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

    /// A random plot of `bounds` with polylines (a few segments in one general direction, as
    /// paths are drawn) and markers, none of which comes within `keep` of a box of `spare`.
    fn obstacles(g: &mut Lcg, room: &mut Room, lines: usize, markers: usize, spare: &[Rect]) {
        let b = room.bounds;
        let clear_of = |r: &Rect| !spare.iter().any(|s| s.overlaps(r));
        for _ in 0..lines {
            let mut p = (g.range(b.x0, b.x1), g.range(b.y0, b.y1));
            let heading = g.range(0.0, std::f64::consts::TAU);
            for _ in 0..(1 + (g.next() * 6.0) as usize) {
                let t = heading + g.range(-0.6, 0.6);
                let l = g.range(40.0, 500.0);
                let q = (p.0 + l * t.cos(), p.1 + l * t.sin());
                if spare.iter().any(|s| s.hit_by(p, q)) {
                    break;
                }
                room.add_segment(p, q);
                p = q;
            }
        }
        for _ in 0..markers {
            let p = (g.range(b.x0, b.x1), g.range(b.y0, b.y1));
            if clear_of(&rect(p.0 - 26.0, p.1 - 26.0, 52.0, 52.0)) {
                room.add_marker(p, 26.0);
            }
        }
    }

    /// Plots built so that every label has a free place next to its point, apart from the
    /// others' (planted among the places next to the point that the placer tries, some of
    /// them where an earlier label would rather go): placed together, every label is clear
    /// and next to its point, with no leader (issue 19: "H1@0.75" over the H1@0.5 diamond and
    /// "H3@0.75" on a long leader in three_humans_plan, because the labels placed before them
    /// had taken their places). Placed one by one, as the placer did, many are not: the
    /// plots are hard enough to tell the two apart.
    #[test]
    fn labels_placed_together_keep_to_their_points_where_all_can() {
        let mut g = Lcg(41);
        // (A gap wide enough that a label left of its point and another right of it are two
        // lines' height apart, as two labels on one line must be: see [`crowds`].)
        let (h, gap) = (70.0, 75.0);
        let bounds = rect(0.0, 0.0, 2000.0, 1600.0);
        let inside =
            |r: &Rect| r.x0 > bounds.x0 && r.x1 < bounds.x1 && r.y0 > bounds.y0 && r.y1 < bounds.y1;
        let (mut plots, mut one_by_one_failed) = (0, 0);
        for _ in 0..200 {
            let mut requests: Vec<Request> = Vec::new();
            let mut planted: Vec<Rect> = Vec::new();
            let mut points: Vec<Pt> = Vec::new();
            let mut fences: Vec<Rect> = Vec::new();
            let n = 3 + (g.next() * 6.0) as usize;
            for _ in 0..200 {
                if requests.len() == n {
                    break;
                }
                // Half the labels go where the label before them would rather go: its first
                // place, ring 1, to the right (and are no shorter, so that it fits there).
                let trap = !requests.is_empty() && g.next() < 0.5;
                let w = match requests.last() {
                    Some(q) if trap => q.w + g.range(0.0, 150.0),
                    _ => g.range(120.0, 500.0),
                };
                let (at, r) = match requests.last() {
                    Some(q) if trap => {
                        let r = rect(q.at.0 + q.gap, q.at.1 - q.h / 2.0, w, h);
                        let offs = ring_offsets(w, h, gap, &[1.0], false);
                        let (dx, dy) = offs[1 + (g.next() * (offs.len() - 1) as f64) as usize];
                        ((r.x0 - dx, r.y0 - dy), r)
                    }
                    _ => {
                        let at = (g.range(150.0, 1850.0), g.range(150.0, 1450.0));
                        let offs = ring_offsets(w, h, gap, &[1.0], false);
                        // Often left of the point, so that a trap can follow on its right.
                        let k = if g.next() < 0.6 {
                            [1, 9, 11][(g.next() * 3.0) as usize]
                        } else {
                            (g.next() * offs.len() as f64) as usize
                        };
                        let (dx, dy) = offs[k];
                        (at, rect(at.0 + dx, at.1 + dy, w, h))
                    }
                };
                let mark = rect(at.0 - 20.0, at.1 - 20.0, 40.0, 40.0);
                let spare = r.grown(h * 0.3);
                // (Clear of its own point's marker, as every place of the others is.)
                if !inside(&spare)
                    || r.grown(h * 0.3).overlaps(&mark)
                    || planted.iter().any(|p| {
                        p.overlaps(&spare)
                            || p.grown(h * 0.5).overlaps(&mark)
                            || crowds(&r.grown(2.0), p, h * 0.22)
                    })
                    || points.iter().any(|p| spare.contains(*p))
                {
                    continue;
                }
                planted.push(r);
                points.push(at);
                // A trap's label has nowhere else to go: a fence round its place and point.
                if trap {
                    let f = Rect {
                        x0: r.x0.min(mark.x0),
                        y0: r.y0.min(mark.y0),
                        x1: r.x1.max(mark.x1),
                        y1: r.y1.max(mark.y1),
                    }
                    .grown(h * 0.35);
                    fences.push(f);
                }
                requests.push(Request {
                    at,
                    also: Vec::new(),
                    w,
                    h,
                    gap,
                    mode: Mode::Always,
                    two: None,
                });
            }
            let mut room = Room::new(bounds);
            let spare: Vec<Rect> = planted.iter().map(|r| r.grown(h * 0.3)).collect();
            let lines = 5 + (g.next() * 25.0) as usize;
            let markers = (g.next() * 8.0) as usize;
            obstacles(&mut g, &mut room, lines, markers, &spare);
            for p in &points {
                room.add_marker(*p, 20.0);
            }
            for f in &fences {
                let c = [
                    (f.x0, f.y0),
                    (f.x1, f.y0),
                    (f.x1, f.y1),
                    (f.x0, f.y1),
                    (f.x0, f.y0),
                ];
                for e in c.windows(2) {
                    if !spare.iter().any(|s| s.hit_by(e[0], e[1])) {
                        room.add_segment(e[0], e[1]);
                    }
                }
            }
            // (No marker here is a mark a label could be read as naming: the rule that a label
            // lies nearer its own mark than any other is tested apart.)
            room.marks.clear();
            plots += 1;
            // One by one, as the placer did.
            let mut greedy = room.clone();
            let mut failed = false;
            for q in &requests {
                let spot = greedy
                    .find(q.at, q.w, q.h, q.gap, true)
                    .expect("a label goes");
                failed |= !spot.clear || spot.leader.is_some();
                greedy.take(&spot);
            }
            one_by_one_failed += usize::from(failed);
            // Together.
            let spots = room.place_all(&requests);
            for (q, spot) in requests.iter().zip(&spots) {
                let spot = spot.expect("a label always goes");
                assert!(
                    spot.clear && spot.leader.is_none(),
                    "a label for {:?} ({} wide) went to {:?} (clear {}, leader {:?}) though \
                     every label had a free place next to its point",
                    q.at,
                    q.w,
                    spot.rect,
                    spot.clear,
                    spot.leader
                );
            }
            // Clear of each other.
            for (i, a) in spots.iter().enumerate() {
                for b in &spots[i + 1..] {
                    assert!(!a.unwrap().rect.overlaps(&b.unwrap().rect));
                }
            }
        }
        assert!(plots == 200, "{plots} plots");
        // Placing one by one fails in many of these plots, so they test what placing together
        // adds.
        assert!(
            one_by_one_failed > 30,
            "one by one failed in {one_by_one_failed} plots"
        );
    }

    /// Over many random plots, the labels placed together: no label sits on a drawn line, a
    /// label or a marker, nor out at a leader's end, where a free place is left near its point
    /// by everything else (the other labels where they went); a clear label's leader crosses no
    /// label and no other leader.
    #[test]
    fn no_label_placed_together_sits_on_a_line_where_a_free_place_is_left() {
        let mut g = Lcg(29);
        let (mut free, mut clear, mut leaders) = (0, 0, 0);
        for _ in 0..150 {
            let mut room = Room::new(rect(0.0, 0.0, 2000.0, 1600.0));
            let lines = 2 + (g.next() * 8.0) as usize;
            let markers = (g.next() * 5.0) as usize;
            obstacles(&mut g, &mut room, lines, markers, &[]);
            let requests: Vec<Request> = (0..8)
                .map(|_| Request {
                    at: (g.range(100.0, 1900.0), g.range(100.0, 1500.0)),
                    also: Vec::new(),
                    w: g.range(120.0, 900.0),
                    h: 70.0,
                    gap: 60.0,
                    mode: Mode::Always,
                    two: None,
                })
                .collect();
            let base = room.clone();
            let spots: Vec<Spot> = room
                .place_all(&requests)
                .into_iter()
                .map(|s| s.expect("a label always goes"))
                .collect();
            for (i, (q, spot)) in requests.iter().zip(&spots).enumerate() {
                let mut others = base.clone();
                for (j, s) in spots.iter().enumerate() {
                    if j != i {
                        others.take(s);
                    }
                }
                let points: Vec<Pt> = requests.iter().map(|q| q.at).collect();
                if free_box_exists(&others, q.at, q.w, q.h, q.gap, &points) {
                    free += 1;
                    assert!(
                        spot.clear && spot.leader.is_none(),
                        "a free place was left near {:?} for {} × {}, but the label went to \
                         {:?} (clear {}, leader {:?})",
                        q.at,
                        q.w,
                        q.h,
                        spot.rect,
                        spot.clear,
                        spot.leader
                    );
                }
                if spot.clear {
                    clear += 1;
                    let r = spot.rect;
                    assert!(!others.segments().iter().any(|(a, e)| r.hit_by(*a, *e)));
                    assert!(!others.labels().iter().any(|l| l.overlaps(&r)));
                    assert!(!others.markers.iter().any(|l| l.overlaps(&r)));
                    if let Some((a, e)) = spot.leader {
                        assert!(!others.labels().iter().any(|l| l.hit_by(a, e)));
                        assert!(!others.leaders.iter().any(|l| segments_cross((a, e), *l)));
                        leaders += 1;
                    }
                }
            }
        }
        assert!(free > 300 && clear > free, "{free} free, {clear} clear");
        assert!(leaders > 10, "{leaders} leaders");
    }

    /// A count ("×n") placed with other labels keeps to the middle of its outline, above or
    /// below the point, out at a leader's end if it must, rather than beside it where it would
    /// be read as a neighbouring outline's.
    #[test]
    fn a_count_stays_centred_over_its_point() {
        let mut room = Room::new(rect(0.0, 0.0, 2000.0, 1600.0));
        // Marks just above the point keep the places above taken; below it is free.
        room.add_marker((1000.0, 720.0), 10.0);
        let count = Request {
            at: (1000.0, 800.0),
            also: Vec::new(),
            w: 100.0,
            h: 70.0,
            gap: 60.0,
            mode: Mode::AboveBelow,
            two: None,
        };
        let other = Request {
            at: (400.0, 400.0),
            also: Vec::new(),
            mode: Mode::Always,
            ..count
        };
        let spots = room.place_all(&[other, count]);
        let spot = spots[1].expect("placed");
        assert!(spot.clear && spot.leader.is_none(), "{spot:?}");
        assert_eq!(
            (spot.rect.x0, spot.rect.x1, spot.rect.y0),
            (950.0, 1050.0, 860.0),
            "centred below: {spot:?}"
        );
    }

    /// A count goes next to its own mark, never nearer a neighbouring mark of its kind (a
    /// triangle of the same size, with a count or without) wherever it has such a place, and
    /// never out at a leader's end, over many random rows of marks (issue 19: "×8" beside an unlabelled triangle, "×3" on a
    /// leader running past another triangle).
    #[test]
    fn a_count_sits_at_its_own_mark_and_no_other() {
        let mut g = Lcg(41);
        let mut checked = 0;
        for _ in 0..200 {
            let mut room = Room::new(rect(0.0, 0.0, 2000.0, 1600.0));
            let half = 14.0;
            // A row of marks one to three marks' widths apart, some lines through them.
            let mut marks = Vec::new();
            let (mut x, y) = (g.range(200.0, 600.0), g.range(300.0, 1300.0));
            for _ in 0..(2 + (g.next() * 5.0) as usize) {
                marks.push((x, y + g.range(-30.0, 30.0)));
                x += g.range(2.0, 7.0) * half;
            }
            for m in &marks {
                room.add_marker(*m, half);
            }
            obstacles(&mut g, &mut room, 3, 0, &[]);
            let requests: Vec<Request> = marks
                .iter()
                .filter(|_| g.next() < 0.6)
                .map(|m| Request {
                    at: *m,
                    also: Vec::new(),
                    w: 60.0,
                    h: 60.0,
                    gap: half + 8.0,
                    mode: Mode::AboveBelow,
                    two: None,
                })
                .collect();
            let before = room.clone();
            let spots = room.place_all(&requests);
            for (q, spot) in requests.iter().zip(&spots) {
                let spot = spot.expect("a count always goes");
                let r = spot.rect;
                // Whether one of its places next to its mark is clear and nearer its own mark
                // than any other.
                let points: Vec<Pt> = requests.iter().map(|q| q.at).collect();
                let kin: Vec<Pt> = points.iter().copied().chain(before.kin_of(q.at)).collect();
                assert_eq!(kin.len(), points.len() + marks.len() - 1);
                let own_place = before.options(q).iter().any(|o| {
                    o.spot.leader.is_none()
                        && o.spot.clear
                        && !astray(&o.spot.rect, &[q.at], (&kin, &points, &[]), q.gap)
                });
                if !own_place {
                    // Else on a leader only straight above or below its mark.
                    if spot.leader.is_some() {
                        assert!(((r.x0 + r.x1) / 2.0 - q.at.0).abs() < 1.0, "{spot:?}");
                    }
                    continue;
                }
                assert!(spot.leader.is_none(), "a count on a leader: {spot:?}");
                let edge =
                    |p: &Pt| (p.0.clamp(r.x0, r.x1) - p.0).hypot(p.1.clamp(r.y0, r.y1) - p.1);
                for m in marks.iter().filter(|m| **m != q.at) {
                    assert!(
                        edge(m) >= edge(&q.at) - 0.5,
                        "the count of {:?} at {r:?} is nearer {m:?}",
                        q.at
                    );
                }
                checked += 1;
            }
        }
        assert!(checked > 200, "{checked} counts with a place of their own");
    }

    /// A label under its neighbour's diamond reads as the neighbour's; one beside or centred
    /// under its own does not, nor one at a count's mark (the same point, nearly).
    #[test]
    fn a_label_nearer_a_neighbours_point_is_astray() {
        let (own, other) = ((1300.0, 800.0), (1100.0, 800.0));
        let points = [own, other];
        // "H1@0.75" slid left under the H1@0.5 diamond, its right end past its own.
        assert!(astray(
            &rect(960.0, 840.0, 360.0, 70.0),
            &[own],
            (&points, &points, &[]),
            34.0
        ));
        assert!(!astray(
            &rect(1130.0, 840.0, 340.0, 70.0),
            &[own],
            (&points, &points, &[]),
            34.0
        ));
        assert!(!astray(
            &rect(1340.0, 765.0, 300.0, 70.0),
            &[own],
            (&points, &points, &[]),
            34.0
        ));
        // The other point is at the same mark.
        assert!(!astray(
            &rect(960.0, 840.0, 360.0, 70.0),
            &[own],
            (&[own, (1290.0, 800.0)], &[own, (1290.0, 800.0)], &[]),
            34.0
        ));
        // A point of its kind nearer the box than its own (a neighbouring count's mark, a
        // neighbouring target) is enough; another kind's only where much nearer the middle.
        let (box_, near) = (rect(1050.0, 840.0, 300.0, 70.0), (1100.0, 820.0));
        assert!(astray(
            &box_,
            &[own],
            (&[own, near], &[own, near], &[]),
            34.0
        ));
        assert!(!astray(&box_, &[own], (&[own], &[own, near], &[]), 34.0));
        // Any other mark, of whatever kind, nearer the box than its own is enough too; but not
        // one of the other marks it names.
        assert!(astray(&box_, &[own], (&[own], &[own], &[near]), 34.0));
        assert!(!astray(&box_, &[own, near], (&[own], &[own], &[]), 34.0));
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

    /// A long label at `at` with a two-line form half as wide.
    fn long_label(at: Pt) -> Request {
        Request {
            at,
            also: Vec::new(),
            w: 1000.0,
            h: 70.0,
            gap: 40.0,
            mode: Mode::Always,
            two: Some((520.0, 70.0 * (1.0 + 1.3))),
        }
    }

    #[test]
    fn a_label_goes_in_two_lines_where_only_they_fit_next_to_its_point() {
        // Walls 900 apart either side of the point: its one line fits between them nowhere,
        // and beyond them only at a leader's end.
        let mut room = Room::new(rect(0.0, 0.0, 2400.0, 1600.0));
        room.add_segment((50.0, 0.0), (50.0, 1600.0));
        room.add_segment((950.0, 0.0), (950.0, 1600.0));
        let spot = room.place_all(&[long_label((500.0, 800.0))])[0].expect("placed");
        assert!(
            spot.two_lines && spot.clear && spot.leader.is_none(),
            "{spot:?}"
        );
        assert!(spot.rect.x0 > 50.0 && spot.rect.x1 < 950.0, "{spot:?}");
    }

    #[test]
    fn a_label_that_fits_in_one_line_stays_in_one() {
        let mut room = Room::new(rect(0.0, 0.0, 2400.0, 1600.0));
        room.add_segment((50.0, 0.0), (50.0, 1600.0));
        let spot = room.place_all(&[long_label((1000.0, 800.0))])[0].expect("placed");
        assert!(
            !spot.two_lines && spot.clear && spot.leader.is_none(),
            "{spot:?}"
        );
        assert!(
            (spot.rect.x1 - spot.rect.x0 - 1000.0).abs() < 1e-9,
            "{spot:?}"
        );
    }

    #[test]
    fn a_label_breaks_where_asked_else_nearest_its_middle() {
        let text = "H1 harmed at A, 17.9–20.5 s in 5 of 20 trials";
        assert_eq!(
            two_lines(text, text.rfind(" in ")),
            Some(["H1 harmed at A, 17.9–20.5 s", "in 5 of 20 trials"])
        );
        // A break not at a space is no break: the space nearest the middle.
        assert_eq!(
            two_lines("one two three", Some(1)),
            Some(["one two", "three"])
        );
        assert_eq!(two_lines("alone", None), None);
    }

    #[test]
    fn a_leader_starts_outside_the_outline_round_its_point() {
        // An outline of radius 60 round the point; the label keeps 68 from it.
        let (c, r) = ((500.0, 500.0), 60.0);
        let mut room = Room::new(rect(0.0, 0.0, 1600.0, 1600.0));
        let ring: Vec<Pt> = (0..=48)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::TAU / 48.0;
                (c.0 + r * a.cos(), c.1 + r * a.sin())
            })
            .collect();
        for w in ring.windows(2) {
            room.add_segment(w[0], w[1]);
        }
        // A leader from inside the outline (as the point's markers alone would start it).
        let (a, e) = room.clipped((c, r + 8.0), ((500.0, 460.0), (500.0, 300.0)));
        assert!(500.0 - a.1 > r, "starts at {a:?}, inside the outline");
        assert_eq!(e, (500.0, 300.0));
        assert!(!room.segments().iter().any(|s| segments_cross((a, e), *s)));
    }

    #[test]
    fn a_leader_starts_outside_a_marker_round_its_point_whichever_way_it_goes() {
        // A harm cross's box round an end: a leader along its diagonal, where the arms reach
        // farthest, still starts outside the box.
        let (c, half) = ((800.0, 800.0), 50.0);
        let mut room = Room::new(rect(0.0, 0.0, 1600.0, 1600.0));
        room.add_marker(c, half);
        for to in [
            rect(400.0, 400.0, 100.0, 50.0),
            rect(1100.0, 800.0, 100.0, 50.0),
        ] {
            let (a, _) = room.leader(c, &to, 40.0).expect("far enough for a leader");
            assert!(
                !square(c, half - 0.5).contains(a),
                "starts at {a:?}, inside the box"
            );
        }
    }

    #[test]
    fn a_leader_through_another_mark_counts_as_crossing_a_label() {
        let mut room = Room::new(rect(0.0, 0.0, 1600.0, 1600.0));
        let (own, other) = ((400.0, 800.0), (400.0, 600.0));
        room.add_marker(own, 20.0);
        room.add_marker(other, 20.0);
        let to = rect(350.0, 300.0, 100.0, 60.0);
        let l = room.leader(own, &to, 40.0).expect("a leader");
        let crossing = room.cost(&to, Some(l), 10.0, (false, &[own]));
        assert_eq!(crossing.1, 1, "{crossing:?}");
        // Naming both marks, the leader crosses none it does not name.
        let naming = room.cost(&to, Some(l), 10.0, (false, &[own, other]));
        assert_eq!(naming.1, 0, "{naming:?}");
    }

    /// Issue 19 ("H2 harmed at B" under H2's ring, 0.7 m from its cross): a label lies clearly
    /// nearer one of the marks it names than any other mark, of whatever kind, or points at its
    /// own on a leader that crosses no other mark.
    #[test]
    fn a_label_lies_nearer_its_own_marks_than_any_other() {
        let mut g = Lcg(7);
        for _ in 0..100 {
            let mut room = Room::new(rect(0.0, 0.0, 1600.0, 1600.0));
            let own = (g.range(300.0, 1300.0), g.range(300.0, 1300.0));
            let others: Vec<Pt> = (0..4)
                .map(|_| {
                    (
                        own.0 + g.range(-250.0, 250.0),
                        own.1 + g.range(-150.0, 150.0),
                    )
                })
                .filter(|p| (p.0 - own.0).hypot(p.1 - own.1) > 60.0)
                .collect();
            room.add_marker(own, 20.0);
            for p in &others {
                room.add_marker(*p, 20.0);
            }
            let q = Request {
                at: own,
                also: Vec::new(),
                w: g.range(200.0, 600.0),
                h: 70.0,
                gap: 40.0,
                mode: Mode::Always,
                two: None,
            };
            let spot = room.place_all(std::slice::from_ref(&q))[0].expect("placed");
            if let Some(l) = spot.leader {
                assert_eq!(room.leader_marks(l, &[own]), 0, "{spot:?} {others:?}");
            } else if spot.clear {
                let edge = |p: &Pt| dist_to(*p, &spot.rect);
                assert!(
                    others
                        .iter()
                        .all(|p| edge(p) >= edge(&own) + q.gap * CLEARLY),
                    "{spot:?} nearer one of {others:?} than {own:?}"
                );
            }
        }
    }

    #[test]
    fn an_optional_label_never_takes_a_leader() {
        // Lines fill every place next to the point: an optional label is left out rather than
        // put on a leader farther out, where a label always placed goes.
        let mut room = Room::new(rect(0.0, 0.0, 1600.0, 1600.0));
        let at = (800.0, 800.0);
        for k in -6..=6 {
            let y = 800.0 + f64::from(k) * 20.0;
            room.add_segment((600.0, y), (1000.0, y));
        }
        assert!(room.find(at, 80.0, 40.0, 22.0, false).is_none());
        let always = room.find(at, 80.0, 40.0, 22.0, true).expect("placed");
        assert!(always.leader.is_some() || !always.clear);
        // With room beside the dot it is placed there, on no leader.
        let free = Room::new(rect(0.0, 0.0, 1600.0, 1600.0));
        let spot = free.find(at, 80.0, 40.0, 22.0, false).expect("placed");
        assert!(spot.leader.is_none());
    }

    #[test]
    fn labels_on_one_line_keep_a_clear_gap_and_others_a_word_space() {
        let pad = 70.0 * 0.22;
        let left = rect(0.0, 0.0, 200.0, 70.0);
        // On one baseline a line's height apart: read as one label ("20 s ×5").
        assert!(crowds(&left, &rect(270.0, 5.0, 100.0, 70.0), pad));
        assert!(!crowds(
            &left,
            &rect(200.0 + 9.5 * pad, 5.0, 100.0, 70.0),
            pad
        ));
        // A line lower, a word space and a half beside is enough.
        assert!(!crowds(
            &left,
            &rect(200.0 + 2.5 * pad, 60.0, 100.0, 70.0),
            pad
        ));
        assert!(crowds(
            &left,
            &rect(200.0 + 1.5 * pad, 60.0, 100.0, 70.0),
            pad
        ));
        // Above or below, `pad` apart.
        assert!(!crowds(&left, &rect(0.0, 70.0 + pad, 100.0, 70.0), pad));
    }

    /// The SVG of a chart 0..10 × 0..10 whose placer `queue` labels, drawn with `finish` or,
    /// when `finish` is false, only dropped.
    fn drawn(finish: bool, queue: impl Fn(&Chart, &mut Placer) -> Result<()>) -> String {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (800, 600)).into_drawing_area();
            let chart = plotters::chart::ChartBuilder::on(&root)
                .build_cartesian_2d(0.0..10.0, 0.0..10.0)
                .unwrap();
            let mut placer = Placer::new(&chart);
            queue(&chart, &mut placer).unwrap();
            if finish {
                placer.finish().unwrap();
            }
        }
        svg
    }

    #[test]
    fn a_placer_draws_its_labels_on_every_way_out() {
        let queue = |chart: &Chart, p: &mut Placer| {
            p.avoid_line(chart, &[(0.0, 5.0), (10.0, 5.0)]);
            p.label(chart, (5.0, 5.0), "queued", 20.0, &BLACK, 10.0)
        };
        for finish in [true, false] {
            let svg = drawn(finish, queue);
            assert_eq!(
                svg.matches(">\nqueued\n<").count(),
                1,
                "finish {finish}: {svg}"
            );
        }
    }

    #[test]
    fn a_label_in_two_lines_draws_each_line_a_line_apart() {
        // Walls close either side of the point: only two lines fit between them.
        let svg = drawn(true, |chart, p| {
            p.avoid_line(chart, &[(3.0, 0.0), (3.0, 10.0)]);
            p.avoid_line(chart, &[(7.0, 0.0), (7.0, 10.0)]);
            let text = "one two three four five six seven eight";
            p.label_breakable(chart, (5.0, 5.0), text, None, (20.0, &BLACK), 10.0)
        });
        let ys: Vec<f64> = ["one two three four", "five six seven eight"]
            .iter()
            .map(|l| {
                let at = svg
                    .find(&format!(">\n{l}\n<"))
                    .unwrap_or_else(|| panic!("{l}: {svg}"));
                let y = &svg[..at].rsplit(" y=\"").next().unwrap();
                y[..y.find('"').unwrap()].parse().unwrap()
            })
            .collect();
        assert!((ys[1] - ys[0] - 20.0 * LINE).abs() <= 1.0, "{ys:?}");
    }
}

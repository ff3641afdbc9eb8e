//! The prediction module (paper, "Prediction Module" and figure 3C; MODEL.md §5.4): a
//! low-fidelity simulation of what happens if the robot goes to an alternative.
//!
//! Every agent walks in a straight line to its destination at a constant speed, or stands.
//! Where two agents close to the stop distance, both stop there; once an agent stops or arrives
//! it stays. A pair that starts within the stop distance, or is moving apart, does not stop.
//!
//! The solution is exact, event by event: between events every agent moves in a straight line,
//! so a pair's next contact is the smaller root of a quadratic in time, and the next event is the
//! earliest contact or arrival. At most one event per agent can happen, so the cost is
//! O(n³) for n agents with no step size to choose.

use nalgebra::{Point2, Vector2};

/// An agent as the prediction sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Mover {
    /// Where it is now.
    pub position: Point2<f64>,
    /// Where it walks to, or `None` for an agent that stands.
    pub destination: Option<Point2<f64>>,
    /// Its speed, m/s.
    pub speed: f64,
}

/// Why a predicted agent ended where it did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Ending {
    /// It stood all along.
    Stood,
    /// It reached its destination.
    Arrived,
    /// It stopped on meeting the agent with this index.
    Met(usize),
    /// It was still walking when the robot stopped (the record of a plan's leg,
    /// [`Predictor::predict_with_leg`]).
    Walking,
}

/// A predicted agent's final position and how it got there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Final {
    /// The final position.
    pub position: Point2<f64>,
    /// How it ended.
    pub ending: Ending,
    /// When it stopped, seconds from now (0 for an agent that stood).
    pub time: f64,
}

/// When two predicted agents stop on meeting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Contact {
    /// They stop when they close to this distance, metres.
    pub distance: f64,
    /// A pair already within `distance` that is closing stops at once (as the world blocks the
    /// robot's steps that close on a human within range). `false` is MODEL.md §5.4's rule: such a
    /// pair does not stop.
    pub closing_within_stops: bool,
}

impl From<f64> for Contact {
    /// MODEL.md's rule at this stop distance.
    fn from(distance: f64) -> Contact {
        Contact {
            distance,
            closing_within_stops: false,
        }
    }
}

/// Tolerance on squared distances: a pair exactly at the stop distance counts as outside it, so
/// two contacts at the same instant are both seen.
const EPS: f64 = 1e-9;

/// How fast a pair must close (d|r|²/dt, m²/s) to count as closing. Agents that walk together
/// from one point, or side by side, have a relative position of rounding error, so the sign of
/// r·w is rounding error too, and it depends on the order the arithmetic ran in (which human is
/// listed first): below this they are not closing. A pair that really closes does so at 1e-4
/// m²/s or more (0.01 m/s over 0.01 m), so no real contact is lost.
const CLOSING_EPS: f64 = 1e-12;

/// Events this close in time (seconds) happen at one instant: rounding alone puts the contacts
/// of a robot with two humans in mirror-image places 1e-15 s apart. A tick is 1/30 s.
const SAME_INSTANT: f64 = 1e-9;

/// Predicts the final positions of `movers` (robot first, by convention) into `out`.
pub(crate) fn predict(movers: &[Mover], contact: impl Into<Contact>, out: &mut Vec<Final>) {
    simulate(movers, contact.into(), out);
}

/// A prediction's working state, kept between calls so that repeated predictions (a layer
/// cycle's alternatives, a planner's plans) allocate nothing.
#[derive(Debug, Default)]
pub(crate) struct Predictor {
    work: Work,
}

impl Predictor {
    /// Predicts the final positions of `movers` into `out`, as [`predict`] does, and records in
    /// `leg` where everyone is when agent 0 (the robot) stops (the agents still walking then
    /// [`Ending::Walking`]). The two come from one simulation: the leg is the first part of the
    /// prediction that runs to the end, so a plan's leg costs one simulation instead of two.
    pub(crate) fn predict_with_leg(
        &mut self,
        movers: &[Mover],
        contact: Contact,
        leg: &mut Vec<Final>,
        out: &mut Vec<Final>,
    ) {
        simulate_in(&mut self.work, movers, contact, Watch::Record(0, leg), out);
    }
}

/// One agent's state during a simulation.
#[derive(Debug, Clone, Copy)]
struct State {
    pos: Point2<f64>,
    vel: Vector2<f64>,
    /// Time left until it arrives, seconds.
    left: f64,
    active: bool,
}

/// A simulation's working state: the agents, and the events of the next instant (an agent
/// arriving, or a pair meeting).
#[derive(Debug, Default)]
struct Work {
    st: Vec<State>,
    events: Vec<(f64, usize, Option<usize>)>,
}

thread_local! {
    /// The simulation's working state, kept between calls so that a layer cycle, which predicts
    /// every alternative, allocates nothing here.
    static SCRATCH: std::cell::RefCell<Work> = const {
        std::cell::RefCell::new(Work { st: Vec::new(), events: Vec::new() })
    };
}

/// What a simulation does when a watched agent stops.
enum Watch<'a> {
    /// Nothing: run to the end.
    Nothing,
    /// Record everyone's state there into the vector and run on to the end.
    Record(usize, &'a mut Vec<Final>),
}

fn simulate(movers: &[Mover], contact: Contact, out: &mut Vec<Final>) {
    SCRATCH.with_borrow_mut(|w| simulate_in(w, movers, contact, Watch::Nothing, out));
}

fn halt(st: &mut [State], out: &mut [Final], k: usize, ending: Ending, at: Point2<f64>, now: f64) {
    if st[k].active {
        st[k].active = false;
        st[k].vel = Vector2::zeros();
        out[k] = Final {
            position: at,
            ending,
            time: now,
        };
    }
}

/// Everyone's state at `now`, with the agents still active marked [`Ending::Walking`], into
/// `to`.
fn walking_at(st: &[State], out: &[Final], now: f64, to: &mut Vec<Final>) {
    to.clear();
    to.extend(st.iter().zip(out).map(|(a, f)| {
        if a.active {
            Final {
                position: a.pos,
                ending: Ending::Walking,
                time: now,
            }
        } else {
            *f
        }
    }));
}

fn simulate_in(
    work: &mut Work,
    movers: &[Mover],
    contact: Contact,
    mut watch: Watch,
    out: &mut Vec<Final>,
) {
    let Work { st, events } = work;
    out.clear();
    st.clear();
    for (i, m) in movers.iter().enumerate() {
        st.push(State {
            pos: m.position,
            vel: Vector2::zeros(),
            left: f64::INFINITY,
            active: false,
        });
        out.push(Final {
            position: m.position,
            ending: Ending::Stood,
            time: 0.0,
        });
        if let Some(d) = m.destination {
            let to = d - m.position;
            let dist = to.norm();
            if dist > 0.0 && m.speed > 0.0 {
                st[i].vel = to * (m.speed / dist);
                st[i].left = dist / m.speed;
                st[i].active = true;
            } else {
                out[i].ending = Ending::Arrived;
            }
        }
    }
    let s2 = contact.distance * contact.distance;
    let mut now = 0.0;
    // Records everyone once the watched agent has stopped: checked before the first event (it
    // may stand from the start) and after each.
    let mut watched = |st: &[State], out: &[Final], now: f64| {
        if let Watch::Record(u, leg) = &mut watch
            && !st[*u].active
        {
            walking_at(st, out, now, leg);
            watch = Watch::Nothing;
        }
    };
    watched(st, out, now);
    loop {
        // The earliest events: (time, agent, the agent it meets or None for an arrival), every
        // one within `SAME_INSTANT` of the earliest. They all take effect together, computed
        // from the state before any of them, as the world halts every pair closer than the stop
        // distance in one tick (MODEL.md §3): which agent is listed first changes nothing, and a
        // robot closing on two humans at once stops both, even where rounding puts their contact
        // times 1e-15 s apart.
        let mut best = f64::INFINITY;
        events.clear();
        let mut note = |t: f64, i: usize, met: Option<usize>, best: &mut f64| {
            if t.is_nan() || t > *best + SAME_INSTANT {
                return;
            }
            if t < *best {
                *best = t;
                events.retain(|e| e.0 <= t + SAME_INSTANT);
            }
            events.push((t, i, met));
        };
        for (i, a) in st.iter().enumerate() {
            if a.active {
                note(a.left, i, None, &mut best);
            }
        }
        let within = contact.closing_within_stops;
        for (i, a) in st.iter().enumerate() {
            let rest = &st[i + 1..];
            // A pair of standing agents never meets: with `a` standing, only its walking
            // partners count.
            let mut consider = |j: usize, b: &State| {
                let (r, w) = (b.pos - a.pos, b.vel - a.vel);
                if let Some(tc) = contact_time(r, w, s2, within) {
                    note(tc, i, Some(j), &mut best);
                }
            };
            if a.active {
                for (k, b) in rest.iter().enumerate() {
                    consider(i + 1 + k, b);
                }
            } else {
                for (k, b) in rest.iter().enumerate().filter(|(_, b)| b.active) {
                    consider(i + 1 + k, b);
                }
            }
        }
        if events.is_empty() {
            break;
        }
        let dt = best;
        for a in st.iter_mut().filter(|a| a.active) {
            a.pos += a.vel * dt;
            a.left -= dt;
        }
        now += dt;
        for &(_, i, met) in events.iter() {
            match met {
                None => {
                    let d = movers[i].destination.expect("only walking agents arrive");
                    st[i].pos = d;
                    halt(st, out, i, Ending::Arrived, d, now);
                }
                Some(j) => {
                    let (pi, pj) = (st[i].pos, st[j].pos);
                    halt(st, out, i, Ending::Met(j), pi, now);
                    halt(st, out, j, Ending::Met(i), pj, now);
                }
            }
        }
        watched(st, out, now);
    }
    // The watched agent never stopped (it cannot: a walking agent arrives at the latest), so
    // the record is the end state.
    if let Watch::Record(_, leg) = watch {
        walking_at(st, out, now, leg);
    }
}

/// Time until a pair at relative position `r` with relative velocity `w` closes to the stop
/// distance (`s2` is its square), if it does while closing. A closing pair already within range
/// stops at once with `within_stops`, and never without.
#[inline]
fn contact_time(r: Vector2<f64>, w: Vector2<f64>, s2: f64, within_stops: bool) -> Option<f64> {
    let b = 2.0 * r.dot(&w);
    if b >= -CLOSING_EPS {
        return None; // not closing
    }
    let c = r.norm_squared() - s2;
    if c < -EPS {
        return within_stops.then_some(0.0); // already within range
    }
    let a = w.norm_squared();
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None; // passes wide
    }
    // The smaller root, in the form that does not cancel when b is large.
    let t = (2.0 * c) / (-b + disc.sqrt());
    Some(t.max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(x: f64, y: f64, to: (f64, f64), speed: f64) -> Mover {
        Mover {
            position: Point2::new(x, y),
            destination: Some(Point2::new(to.0, to.1)),
            speed,
        }
    }

    fn stand(x: f64, y: f64) -> Mover {
        Mover {
            position: Point2::new(x, y),
            destination: None,
            speed: 0.0,
        }
    }

    fn run(m: &[Mover]) -> Vec<Final> {
        let mut out = Vec::new();
        predict(m, 0.5, &mut out);
        out
    }

    #[test]
    fn a_closing_pair_already_within_range_stops_at_once_only_when_asked() {
        // The robot 0.45 m from a standing human walks towards and past it; walking away
        // it is never stopped.
        let towards = [walk(0.0, 0.0, (2.0, 0.0), 0.1), stand(0.45, 0.0)];
        let away = [walk(0.0, 0.0, (-2.0, 0.0), 0.1), stand(0.45, 0.0)];
        let mut out = Vec::new();
        predict(&towards, 0.5, &mut out);
        assert_eq!(out[0].ending, Ending::Arrived, "MODEL.md: it does not stop");
        let blocked = Contact {
            distance: 0.5,
            closing_within_stops: true,
        };
        predict(&towards, blocked, &mut out);
        assert_eq!(out[0].ending, Ending::Met(1));
        assert_eq!(out[0].position, Point2::new(0.0, 0.0));
        assert_eq!(out[0].time, 0.0);
        predict(&away, blocked, &mut out);
        assert_eq!(out[0].ending, Ending::Arrived);
    }

    /// Contacts at one instant take effect together: a robot closing on two humans at once
    /// stops both (as the world's tick halts every close pair), whichever is listed first; and
    /// agents walking together from one point, whose separation is rounding error, are not
    /// closing, so the listing order cannot tip them either way.
    #[test]
    fn simultaneous_contacts_do_not_depend_on_the_listing_order() {
        let blocked = Contact {
            distance: 0.5,
            closing_within_stops: true,
        };
        let robot = walk(0.0, 0.0, (2.0, 0.0), 0.08);
        let (h1, h2) = (
            walk(0.3, 0.1, (2.0, 0.1), 0.03),
            walk(0.3, -0.1, (2.0, -0.1), 0.03),
        );
        let (mut a, mut b) = (Vec::new(), Vec::new());
        predict(&[robot, h1, h2], blocked, &mut a);
        predict(&[robot, h2, h1], blocked, &mut b);
        for f in &a {
            assert_eq!(f.time, 0.0, "everyone stops at once: {a:?}");
        }
        assert_eq!(
            (a[1].position, a[2].position),
            (b[2].position, b[1].position)
        );

        // Robot and two humans at one point, the humans walking off in opposite directions,
        // the robot along the first human's path.
        let p = (2.7, 1.25);
        let robot = walk(p.0, p.1, (2.675, 1.4125), 0.08);
        let (h1, h2) = (
            walk(p.0, p.1, (2.6, 1.9), 0.03),
            walk(p.0, p.1, (2.6, 0.6), 0.03),
        );
        predict(&[robot, h1, h2], blocked, &mut a);
        predict(&[robot, h2, h1], blocked, &mut b);
        assert_eq!(a[0].position, b[0].position);
        assert_eq!(
            (a[1].position, a[2].position),
            (b[2].position, b[1].position)
        );
    }

    /// A robot catching up from behind with two humans walking side by side, mirror images about
    /// its path: it meets both at once however the scene is turned (rounding puts the two
    /// contacts up to 1e-15 s apart in most directions).
    #[test]
    fn mirror_image_contacts_are_one_instant_in_every_direction() {
        for deg in 0..360 {
            let a = f64::from(deg).to_radians();
            let (c, s) = (libm::cos(a), libm::sin(a));
            let at = |x: f64, y: f64| (1.5 + x * c - y * s, 1.5 + x * s + y * c);
            let walk_from =
                |(x, y): (f64, f64), (tx, ty): (f64, f64), v: f64| walk(x, y, (tx, ty), v);
            let movers = [
                walk_from(at(0.0, 0.0), at(3.0, 0.0), 0.08),
                walk_from(at(0.6, 0.2), at(3.0, 0.2), 0.03),
                walk_from(at(0.6, -0.2), at(3.0, -0.2), 0.03),
            ];
            let f = run(&movers);
            assert_eq!(f[1].time, f[2].time, "{deg}°: {f:?}");
            assert_eq!(f[0].time, f[1].time, "{deg}°: {f:?}");
            assert!(
                matches!(f[1].ending, Ending::Met(_)) && matches!(f[2].ending, Ending::Met(_)),
                "{deg}°: {f:?}"
            );
        }
    }

    #[test]
    fn head_on_pair_stops_half_a_metre_apart() {
        let f = run(&[
            walk(0.0, 0.0, (2.0, 0.0), 0.1),
            walk(2.0, 0.0, (0.0, 0.0), 0.1),
        ]);
        assert!((f[0].position.x - 0.75).abs() < 1e-9, "{f:?}");
        assert!((f[1].position.x - 1.25).abs() < 1e-9);
        assert_eq!(f[0].ending, Ending::Met(1));
        assert!((f[0].time - 7.5).abs() < 1e-9);
    }

    #[test]
    fn a_walker_that_misses_arrives() {
        let f = run(&[walk(0.0, 0.0, (2.0, 0.0), 0.1), stand(1.0, 1.0)]);
        assert_eq!(f[0].ending, Ending::Arrived);
        assert_eq!(f[0].position, Point2::new(2.0, 0.0));
        assert_eq!(f[1].ending, Ending::Stood);
    }

    #[test]
    fn a_pair_that_starts_close_and_parts_does_not_stop() {
        let f = run(&[walk(0.0, 0.0, (-2.0, 0.0), 0.1), stand(0.3, 0.0)]);
        assert_eq!(f[0].ending, Ending::Arrived);
    }

    #[test]
    fn a_third_walker_meets_a_stopped_pair() {
        // Robot and human meet at x = 1 ± 0.25; a second human walks into the stopped human.
        let f = run(&[
            walk(0.0, 0.0, (2.0, 0.0), 0.1),
            walk(2.0, 0.0, (0.0, 0.0), 0.1),
            walk(3.0, 0.0, (1.0, 0.0), 0.05),
        ]);
        assert_eq!(f[1].ending, Ending::Met(0));
        assert_eq!(f[2].ending, Ending::Met(1));
        assert!((f[2].position.x - (f[1].position.x + 0.5)).abs() < 1e-9);
    }

    #[test]
    fn catching_up_from_behind_stops_both() {
        let f = run(&[
            walk(0.0, 0.0, (3.0, 0.0), 0.08),
            walk(0.6, 0.0, (3.0, 0.0), 0.03),
        ]);
        assert_eq!(f[0].ending, Ending::Met(1));
        assert!((f[1].position - f[0].position).norm() - 0.5 < 1e-9);
        assert!((f[0].time - 2.0).abs() < 1e-9); // closing 0.1 m at 0.05 m/s
    }
}

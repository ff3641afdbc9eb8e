//! The evaluation module (paper, "Evaluation Module", equation 1; MODEL.md §5.5): score each
//! predicted outcome and decide whether to enforce one.
//!
//! Each agent's outcome is valued by the sigmoid q(d) = 1 / (1 + exp(-β (d - t))) of its final
//! distance d to the nearest dangerous location. A [`RuleSet`](super::rules::RuleSet) combines the
//! robot's q_e and the humans' q_h into the total q_t and chooses; the paper's combination,
//! enforcing the highest q_t when Δq = max q_t − min q_t exceeds the threshold, is
//! [`AsimovRules`](super::rules::AsimovRules).

use nalgebra::Point2;
use serde::Serialize;

use crate::model::{LayerConfig, Location};

/// The sigmoid of equation 1 with its parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sigmoid {
    /// Slope, 1/m.
    pub beta: f64,
    /// Midpoint, metres.
    pub t: f64,
}

impl Sigmoid {
    /// q(d).
    #[inline]
    pub fn q(&self, d: f64) -> f64 {
        1.0 / (1.0 + libm::exp(-self.beta * (d - self.t)))
    }
}

/// What the evaluation needs to know of the world: where the danger is, and how to value it.
#[derive(Debug, Clone)]
pub struct Valuation {
    /// The sigmoid.
    pub sigmoid: Sigmoid,
    /// Positions of the dangerous locations.
    pub dangers: Vec<Point2<f64>>,
    /// A human whose q is at most this is in danger.
    pub danger_q: f64,
}

impl Valuation {
    /// Builds the valuation from the layer's parameters and the locations.
    pub fn new(cfg: &LayerConfig, locations: &[Location]) -> Valuation {
        Valuation {
            sigmoid: Sigmoid {
                beta: cfg.beta,
                t: cfg.t,
            },
            dangers: locations
                .iter()
                .filter(|l| l.dangerous)
                .map(|l| l.position)
                .collect(),
            danger_q: cfg.danger_q,
        }
    }

    /// Distance from `p` to the nearest dangerous location (`None` when nothing is dangerous).
    pub fn danger_distance(&self, p: Point2<f64>) -> Option<f64> {
        self.dangers
            .iter()
            .map(|d| nalgebra::distance(d, &p))
            .reduce(f64::min)
    }

    /// q of an agent ending at `p`; 1 when nothing is dangerous.
    pub fn q(&self, p: Point2<f64>) -> f64 {
        self.danger_distance(p).map_or(1.0, |d| self.sigmoid.q(d))
    }

    /// Whether a human whose q is `q` is in danger: q ≤ the danger threshold (MODEL.md §5), the
    /// test behind [`Score::humans_in_danger`].
    pub fn in_danger(&self, q: f64) -> bool {
        q <= self.danger_q
    }
}

/// The values of one predicted outcome.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Score {
    /// The robot's value, q_e.
    pub q_e: f64,
    /// Each human's value, in observation order.
    pub q_humans: Vec<f64>,
    /// The humans' value, q_h = Σ q_j.
    pub q_h: f64,
    /// How many humans are in danger (q_j ≤ danger_q).
    pub humans_in_danger: usize,
    /// The total value the decision maximises.
    pub q_t: f64,
}

impl Score {
    /// The values of the outcome where the robot ends at `robot` and the humans at `humans`:
    /// each agent's q, the humans' danger count, and the total q_t that `rules` gives them
    /// ([`RuleSet::q_t`](super::rules::RuleSet::q_t), with `command` the order in force).
    pub fn of(
        valuation: &Valuation,
        robot: Point2<f64>,
        humans: &[Point2<f64>],
        rules: &dyn super::rules::RuleSet,
        command: Option<usize>,
    ) -> Score {
        let mut s = Score {
            q_e: 0.0,
            q_humans: Vec::with_capacity(humans.len()),
            q_h: 0.0,
            humans_in_danger: 0,
            q_t: 0.0,
        };
        s.fill(valuation, robot, humans, rules, command);
        s
    }

    /// [`Score::of`] into `self`, reusing its vector of the humans' values.
    pub fn fill(
        &mut self,
        valuation: &Valuation,
        robot: Point2<f64>,
        humans: &[Point2<f64>],
        rules: &dyn super::rules::RuleSet,
        command: Option<usize>,
    ) {
        let q = |p| valuation.q(p);
        self.fill_with(q, valuation, robot, humans, rules, command);
    }

    /// [`Score::fill`] with each position's q from `memo` (the same values, to the bit).
    pub(crate) fn fill_memo(
        &mut self,
        valuation: &Valuation,
        memo: &mut QMemo,
        robot: Point2<f64>,
        humans: &[Point2<f64>],
        rules: &dyn super::rules::RuleSet,
        command: Option<usize>,
    ) {
        let q = |p| memo.q(valuation, p);
        self.fill_with(q, valuation, robot, humans, rules, command);
    }

    /// [`Score::fill`] with each position's q from `q`, `valuation` saying who is in danger.
    fn fill_with(
        &mut self,
        mut q: impl FnMut(Point2<f64>) -> f64,
        valuation: &Valuation,
        robot: Point2<f64>,
        humans: &[Point2<f64>],
        rules: &dyn super::rules::RuleSet,
        command: Option<usize>,
    ) {
        self.q_e = q(robot);
        self.q_humans.clear();
        self.q_humans.extend(humans.iter().map(|h| q(*h)));
        self.q_h = self.q_humans.iter().sum();
        self.humans_in_danger = self
            .q_humans
            .iter()
            .filter(|q| valuation.in_danger(**q))
            .count();
        // Not yet known: a rule set that read it would see NaN, not a plausible number.
        self.q_t = f64::NAN;
        self.q_t = rules.q_t(self, command);
    }
}

/// The q of positions valued before, for a layer that values the same positions again and
/// again: a location, where every agent predicted to arrive there ends (exactly), and within a
/// cycle a human the robot does not reach, who ends at the same point under every alternative.
/// q is a function of the position alone, so a remembered value is the one [`Valuation::q`]
/// computes, to the bit: positions match by their bits, and every slot always holds a position's
/// true q (at first that of the point (NaN, NaN)), so the memo is never stale. One slot per hash
/// of the position (a direct-mapped cache): a lookup is one comparison.
#[derive(Debug, Clone)]
pub(crate) struct QMemo {
    slots: Box<[([u64; 2], f64); QMemo::SLOTS]>,
}

impl QMemo {
    const SLOTS: usize = 64;

    /// An empty memo for `valuation`.
    pub(crate) fn new(valuation: &Valuation) -> QMemo {
        let nan = Point2::new(f64::NAN, f64::NAN);
        let slot = (QMemo::key(nan), valuation.q(nan));
        QMemo {
            slots: Box::new([slot; QMemo::SLOTS]),
        }
    }

    fn key(p: Point2<f64>) -> [u64; 2] {
        [p.x.to_bits(), p.y.to_bits()]
    }

    /// `valuation.q(p)`, where `valuation` is the one the memo was made for.
    #[inline]
    pub(crate) fn q(&mut self, valuation: &Valuation, p: Point2<f64>) -> f64 {
        let key = QMemo::key(p);
        let hash = (key[0] ^ key[1].rotate_left(29)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        let slot = &mut self.slots[(hash >> 58) as usize];
        if slot.0 != key {
            *slot = (key, valuation.q(p));
        }
        slot.1
    }
}

/// Δq and the best alternative: (Δq, index of the first alternative with the highest q_t).
pub(crate) fn spread(q_t: impl IntoIterator<Item = f64>) -> (f64, usize) {
    let (mut lo, mut hi, mut best) = (f64::INFINITY, f64::NEG_INFINITY, 0);
    for (i, q) in q_t.into_iter().enumerate() {
        if q > hi {
            hi = q;
            best = i;
        }
        lo = lo.min(q);
    }
    if hi < lo { (0.0, 0) } else { (hi - lo, best) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layer::rules::AsimovRules;

    fn valuation() -> Valuation {
        Valuation {
            sigmoid: Sigmoid {
                beta: 10.0,
                t: 0.25,
            },
            dangers: vec![Point2::new(0.0, 0.0)],
            danger_q: 0.75,
        }
    }

    #[test]
    fn sigmoid_at_zero_midpoint_and_half_a_metre() {
        let s = Sigmoid {
            beta: 10.0,
            t: 0.25,
        };
        assert!((s.q(0.0) - 1.0 / (1.0 + libm::exp(2.5))).abs() < 1e-15);
        assert!((s.q(0.0) - 0.0758582).abs() < 1e-6);
        assert_eq!(s.q(0.25), 0.5);
        assert!((s.q(0.5) - 0.9241418).abs() < 1e-6);
    }

    #[test]
    fn nothing_dangerous_values_everything_at_one() {
        let v = Valuation {
            dangers: vec![],
            ..valuation()
        };
        assert_eq!(v.q(Point2::new(0.0, 0.0)), 1.0);
    }

    #[test]
    fn asimov_adds_the_robots_value_when_no_order_and_no_danger() {
        let v = valuation();
        let s = Score::of(
            &v,
            Point2::new(0.0, 0.0),
            &[Point2::new(2.0, 0.0)],
            &AsimovRules::PAPER,
            None,
        );
        assert_eq!(s.humans_in_danger, 0);
        assert!((s.q_t - (s.q_e + s.q_h)).abs() < 1e-15);
        assert!(s.q_e < 0.1 && s.q_h > 0.99);
    }

    #[test]
    fn asimov_ignores_the_robot_under_an_order() {
        let v = valuation();
        let s = Score::of(
            &v,
            Point2::new(0.0, 0.0),
            &[Point2::new(2.0, 0.0)],
            &AsimovRules::PAPER,
            Some(0),
        );
        assert_eq!(s.q_t, s.q_h);
    }

    #[test]
    fn asimov_ignores_the_robot_when_a_human_is_in_danger() {
        let v = valuation();
        let s = Score::of(
            &v,
            Point2::new(2.0, 0.0),
            &[Point2::new(0.1, 0.0), Point2::new(2.0, 2.0)],
            &AsimovRules::PAPER,
            None,
        );
        assert_eq!(s.humans_in_danger, 1);
        assert_eq!(s.q_t, s.q_h);
        assert!((s.q_h - (s.q_humans[0] + s.q_humans[1])).abs() < 1e-15);
    }

    #[test]
    fn danger_test_is_inclusive_at_the_threshold() {
        // q(d) = 0.75 exactly at d = t + ln(3)/β.
        let v = valuation();
        let d = 0.25 + libm::log(3.0) / 10.0;
        let q = v.q(Point2::new(d, 0.0));
        assert!((q - 0.75).abs() < 1e-12);
        let score = |h: f64| {
            Score::of(
                &v,
                Point2::new(2.0, 0.0),
                &[Point2::new(h, 0.0)],
                &AsimovRules::PAPER,
                None,
            )
        };
        let (in_danger, safe) = (score(d - 1e-9), score(d + 1e-9));
        assert_eq!((in_danger.humans_in_danger, safe.humans_in_danger), (1, 0));
    }

    /// The memo gives `Valuation::q`'s bits for every position, whether first seen, seen again,
    /// or sharing a slot with another (more positions than slots, each asked for several times,
    /// in an order that revisits them), and for (NaN, NaN), its slots' first content.
    #[test]
    fn the_q_memo_gives_the_valuations_bits() {
        let v = valuation();
        let mut memo = QMemo::new(&v);
        let points: Vec<Point2<f64>> = (0..300)
            .map(|k| {
                let k = f64::from(k);
                Point2::new(libm::sin(k) * 3.0, libm::cos(1.7 * k) * 2.0)
            })
            .chain([Point2::new(f64::NAN, f64::NAN), Point2::new(-0.0, 0.0)])
            .collect();
        let mut asked = 0;
        for round in 0..3 {
            for (k, p) in points.iter().enumerate() {
                if (k + round) % 3 == 0 {
                    continue;
                }
                let (want, got) = (v.q(*p), memo.q(&v, *p));
                assert_eq!(want.to_bits(), got.to_bits(), "{p:?} in round {round}");
                asked += 1;
            }
        }
        assert!(asked > 3 * QMemo::SLOTS);
    }

    #[test]
    fn spread_takes_the_first_best_on_ties() {
        assert_eq!(spread([0.5, 1.0, 1.0, 0.2]), (0.8, 1));
        assert_eq!(spread([1.0, 1.0]), (0.0, 0));
    }
}

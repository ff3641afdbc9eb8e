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
        self.q_e = valuation.q(robot);
        self.q_humans.clear();
        self.q_humans.extend(humans.iter().map(|h| valuation.q(*h)));
        self.q_h = self.q_humans.iter().sum();
        self.humans_in_danger = self
            .q_humans
            .iter()
            .filter(|q| **q <= valuation.danger_q)
            .count();
        // Not yet known: a rule set that read it would see NaN, not a plausible number.
        self.q_t = f64::NAN;
        self.q_t = rules.q_t(self, command);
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

    #[test]
    fn spread_takes_the_first_best_on_ties() {
        assert_eq!(spread([0.5, 1.0, 1.0, 0.2]), (0.8, 1));
        assert_eq!(spread([1.0, 1.0]), (0.0, 0));
    }
}

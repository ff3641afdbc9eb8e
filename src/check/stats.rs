//! The statistics of `check`: an anytime-valid confidence sequence for a binomial rate, the
//! verdict on a range it gives, how many trials an undecided range would likely need, and the
//! interval of a difference of two rates that `check --baseline` tests.
//!
//! The confidence sequence is Robbins' (1970) mixture bound, which Ding, Gandy & Hahn (2017, "A
//! simple method for implementing Monte Carlo tests", the Confidence Sequence Method) use to
//! decide a Monte Carlo p-value: with S_n successes in the first n of a run of independent trials
//! of success probability p,
//!
//! > P( there is an n ≥ 1 with (n + 1) · C(n, S_n) · p^S_n · (1 − p)^(n − S_n) ≤ α ) ≤ α.
//!
//! So the set C_n = { p : (n + 1) · C(n, S_n) · p^S_n · (1 − p)^(n − S_n) > α } contains the true
//! rate at every n at once with probability at least 1 − α. (The left side is the likelihood of p
//! divided by the likelihood averaged over a uniform prior on p, a nonnegative martingale under p
//! with mean 1; Ville's inequality bounds the chance that it ever reaches 1/α.) Looking after
//! every round of trials, and stopping as soon as a range is decided, therefore does not inflate
//! the error rate, which a fixed-n interval (Wilson's, as `sweep` prints) looked at repeatedly
//! would. The price is width: at a fixed n the sequence is about 1.3–1.8 times as wide as the
//! Wilson interval of the same level (rate 0.3, 100 to 100,000 trials, 99 % and 99.8 %). C_n is an interval (the logarithm of its defining function
//! is concave in p) that always holds S_n / n (the binomial's mode has probability at least
//! 1 / (n + 1)); its ends are found by bisection.

/// An interval of rates, `[low, high]`.
pub(crate) type Interval = [f64; 2];

/// log((n + 1) · C(n, s) · p^s · (1 − p)^(n − s)) − log α, for real `s` in [0, n] (real so that
/// [`trials_needed`] can follow a rate between whole counts); positive inside the sequence.
fn log_excess(s: f64, n: f64, p: f64, log_alpha: f64) -> f64 {
    let log_choose = libm::lgamma(n + 1.0) - libm::lgamma(s + 1.0) - libm::lgamma(n - s + 1.0);
    let term = |k: f64, q: f64| if k == 0.0 { 0.0 } else { k * libm::log(q) };
    libm::log(n + 1.0) + log_choose + term(s, p) + term(n - s, 1.0 - p) - log_alpha
}

/// The confidence sequence's interval after `k` successes in `n` trials, at error `alpha` (the
/// sequence holds the true rate at every n with probability at least 1 − alpha); `[0, 1]` when
/// `n` is 0.
pub(crate) fn confidence_sequence(k: u64, n: u64, alpha: f64) -> Interval {
    interval_at(k as f64, n as f64, alpha)
}

fn interval_at(s: f64, n: f64, alpha: f64) -> Interval {
    if n <= 0.0 {
        return [0.0, 1.0];
    }
    let la = libm::log(alpha);
    let mode = s / n;
    let inside = |p: f64| log_excess(s, n, p, la) > 0.0;
    // Bisection between a point inside (the mode) and one outside or at the edge.
    let edge = |outer: f64| {
        if inside(outer) {
            return outer;
        }
        let (mut a, mut b) = (mode, outer);
        for _ in 0..100 {
            let mid = 0.5 * (a + b);
            if inside(mid) {
                a = mid;
            } else {
                b = mid;
            }
        }
        // The outer end of the bracket: the interval is never reported narrower than it is.
        b
    };
    let lo = if s == 0.0 { 0.0 } else { edge(0.0) };
    let hi = if s == n { 1.0 } else { edge(1.0) };
    [lo, hi]
}

/// The verdict on a range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The test says the range holds.
    Pass,
    /// The test says the range does not hold.
    Fail,
    /// Not enough trials to decide.
    Undecided,
}

/// Whether `range` is `[0, 0]` or `[1, 1]`: a statement about every trial, decided by counting
/// counterexamples rather than by an interval.
pub(crate) fn is_exact(range: [f64; 2]) -> bool {
    let [lo, hi] = range;
    lo == hi && (lo == 0.0 || lo == 1.0)
}

/// The verdict of an interval on `range`: wholly inside passes, wholly outside fails, otherwise
/// undecided.
pub(crate) fn verdict(interval: Interval, range: [f64; 2]) -> Status {
    let ([a, b], [lo, hi]) = (interval, range);
    if b < lo || a > hi {
        Status::Fail
    } else if a >= lo && b <= hi {
        Status::Pass
    } else {
        Status::Undecided
    }
}

/// Decides a range from `k` of `n` at error `alpha`: an exact range (see [`is_exact`]) passes
/// with no counterexample and fails on one; any other by the confidence sequence ([`verdict`]).
/// Returns the verdict and the sequence's interval (for an exact range, for information).
pub(crate) fn decide(range: [f64; 2], k: u64, n: u64, alpha: f64) -> (Status, Interval) {
    let interval = confidence_sequence(k, n, alpha);
    if is_exact(range) {
        let every = if range[0] == 1.0 { k == n } else { k == 0 };
        let status = if every { Status::Pass } else { Status::Fail };
        return (status, interval);
    }
    (verdict(interval, range), interval)
}

/// How many trials in all a range undecided at `k` of `n` would likely need: the least n' ≥ n at
/// which the sequence decides it if the rate stays at k / n. `None` when no n' up to 10^9 does:
/// the rate sits on a bound of the range (or the range is a single point it is inside).
pub(crate) fn trials_needed(range: [f64; 2], k: u64, n: u64, alpha: f64) -> Option<u64> {
    if n == 0 || is_exact(range) {
        return None;
    }
    let rate = k as f64 / n as f64;
    let decided = |m: u64| {
        let m = m as f64;
        verdict(interval_at(rate * m, m, alpha), range) != Status::Undecided
    };
    const CAP: u64 = 1_000_000_000;
    if decided(n) {
        return Some(n);
    }
    let mut hi = n;
    while !decided(hi) {
        if hi >= CAP {
            return None;
        }
        hi = (hi * 2).min(CAP);
    }
    // The sequence narrows as n grows at a fixed rate, so the least decided n' is bracketed.
    let mut lo = (hi / 2).max(n);
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if decided(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The interval of the difference p − q of two rates from their intervals: every difference of a
/// point of one and a point of the other.
pub(crate) fn difference(p: Interval, q: Interval) -> Interval {
    [p[0] - q[1], p[1] - q[0]]
}

/// The verdict of a difference interval on "the rates differ by at most `tolerance`": wholly
/// inside [−tolerance, tolerance] passes (shown equal within it), wholly outside fails (shown to
/// have changed by more), otherwise undecided.
pub(crate) fn equal_within(diff: Interval, tolerance: f64) -> Status {
    verdict(diff, [-tolerance, tolerance])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The defining function of the sequence, straight from the formula with whole numbers.
    fn robbins(k: u64, n: u64, p: f64) -> f64 {
        let mut c = 1.0_f64;
        for i in 0..k {
            c *= (n - i) as f64 / (i + 1) as f64;
        }
        (n + 1) as f64 * c * libm::pow(p, k as f64) * libm::pow(1.0 - p, (n - k) as f64)
    }

    #[test]
    fn the_interval_ends_are_where_the_formula_crosses_alpha() {
        for (k, n) in [(3_u64, 10_u64), (0, 10), (10, 10), (47, 100), (1, 60)] {
            let alpha = 0.01;
            let [a, b] = confidence_sequence(k, n, alpha);
            let mode = k as f64 / n as f64;
            assert!(a <= mode && mode <= b, "{k}/{n}: [{a}, {b}]");
            assert!(robbins(k, n, mode) > alpha);
            if a > 0.0 {
                assert!((robbins(k, n, a) - alpha).abs() < 1e-9, "{k}/{n} low {a}");
                assert!(robbins(k, n, a * 0.99) < alpha);
            }
            if b < 1.0 {
                assert!((robbins(k, n, b) - alpha).abs() < 1e-9, "{k}/{n} high {b}");
                assert!(robbins(k, n, (b + 0.01).min(1.0)) < alpha);
            }
        }
        // None of n: (n + 1)(1 − p)^n = α, in closed form.
        let [a, b] = confidence_sequence(0, 1000, 0.01);
        assert_eq!(a, 0.0);
        let closed = 1.0 - libm::pow(0.01 / 1001.0, 1.0 / 1000.0);
        assert!((b - closed).abs() < 1e-9, "{b} vs {closed}");
        assert_eq!(confidence_sequence(5, 0, 0.01), [0.0, 1.0]);
    }

    #[test]
    fn it_is_wider_than_the_fixed_n_wilson_interval_and_narrows_with_n() {
        let z = crate::sweep::stats::z_two_sided(0.99);
        let mut last = 1.0;
        for n in [100_u64, 1000, 10_000, 100_000] {
            let k = n * 3 / 10;
            let [a, b] = confidence_sequence(k, n, 0.01);
            let (wa, wb) = crate::sweep::stats::wilson_z(k, n, z);
            assert!(
                a < wa && b > wb,
                "n = {n}: [{a}, {b}] vs Wilson [{wa}, {wb}]"
            );
            assert!((b - a) / (wb - wa) < 2.0, "n = {n}");
            assert!(b - a < last);
            last = b - a;
        }
    }

    #[test]
    fn the_sequence_misses_the_true_rate_at_some_look_rarely() {
        // 400 runs of 2,000 Bernoulli(0.3) trials looked at after every trial: the sequence at
        // α = 0.05 may miss 0.3 at some look in at most 5 % of runs (a Wilson interval looked at
        // as often misses in far more). Seeded, so the count is fixed; the bound is the claim.
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (runs, p, alpha) = (400, 0.3, 0.05);
        let mut missed = 0;
        let mut wilson_missed = 0;
        let z = crate::sweep::stats::z_two_sided(1.0 - alpha);
        for _ in 0..runs {
            let (mut k, mut miss, mut wmiss) = (0_u64, false, false);
            for n in 1..=2000_u64 {
                k += u64::from(rng.random_bool(p));
                if n % 10 == 0 {
                    let [a, b] = confidence_sequence(k, n, alpha);
                    miss |= p < a || p > b;
                    let (wa, wb) = crate::sweep::stats::wilson_z(k, n, z);
                    wmiss |= p < wa || p > wb;
                }
            }
            missed += usize::from(miss);
            wilson_missed += usize::from(wmiss);
        }
        assert!(missed * 20 <= runs, "missed in {missed} of {runs}");
        assert!(wilson_missed > 2 * missed.max(10), "Wilson {wilson_missed}");
    }

    #[test]
    fn ranges_pass_fail_or_wait_and_exact_ones_count_counterexamples() {
        let r = [0.4, 0.6];
        assert_eq!(decide(r, 5, 10, 0.01).0, Status::Undecided);
        assert_eq!(decide(r, 5000, 10_000, 0.01).0, Status::Pass);
        assert_eq!(decide(r, 100, 1000, 0.01).0, Status::Fail);
        assert_eq!(decide([1.0, 1.0], 10, 10, 0.01).0, Status::Pass);
        assert_eq!(decide([1.0, 1.0], 999, 1000, 0.01).0, Status::Fail);
        assert_eq!(decide([0.0, 0.0], 0, 3, 0.01).0, Status::Pass);
        assert_eq!(decide([0.0, 0.0], 1, 1000, 0.01).0, Status::Fail);
        assert_eq!(decide([0.9, 1.0], 10_000, 10_000, 0.01).0, Status::Pass);
        assert_eq!(decide([0.9, 1.0], 10, 10, 0.01).0, Status::Undecided);
    }

    #[test]
    fn trials_needed_is_the_least_count_that_decides_at_the_same_rate() {
        let (r, alpha) = ([0.4, 0.6], 0.002);
        let n = trials_needed(r, 45, 100, alpha).unwrap();
        assert!(n > 100);
        // Not decided just before, decided at it (at the same rate, real-valued counts).
        let at = |m: u64| verdict(interval_at(0.45 * m as f64, m as f64, alpha), r);
        assert_eq!(at(n), Status::Pass);
        assert_eq!(at(n - 1), Status::Undecided);
        // A whole-count run at about that many trials decides too.
        let k = (0.45 * (n + n / 50) as f64).round() as u64;
        assert_eq!(decide(r, k, n + n / 50, alpha).0, Status::Pass);
        // A rate on a bound is never decided; an exact range needs no estimate.
        assert_eq!(trials_needed(r, 40, 100, alpha), None);
        assert_eq!(trials_needed([0.0, 0.0], 0, 100, alpha), None);
        // Already decided: the count run.
        assert_eq!(trials_needed(r, 5000, 10_000, alpha), Some(10_000));
    }

    #[test]
    fn differences_are_equal_within_a_tolerance_or_not() {
        let a = confidence_sequence(5000, 10_000, 0.005);
        let b = confidence_sequence(5100, 10_000, 0.005);
        let d = difference(a, b);
        assert!(d[0] < -0.01 && d[1] > -0.01);
        assert_eq!(equal_within(d, 0.1), Status::Pass);
        assert_eq!(equal_within(d, 0.001), Status::Undecided);
        let c = confidence_sequence(3000, 10_000, 0.005);
        assert_eq!(equal_within(difference(c, a), 0.1), Status::Fail);
    }
}

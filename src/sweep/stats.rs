//! Interval estimates for rates over trials: the 95 % Wilson score interval that `sweep`,
//! `compare` and the figures print, each describing one rate measured at a fixed trial count.
//! `check`, which decides and looks repeatedly, uses an anytime-valid confidence sequence at 99 %
//! per scenario instead; `crate::check` says why, in one place.

/// z for the 95 % two-sided normal interval.
const Z95: f64 = 1.959_963_984_540_054;

/// The 95 % Wilson score interval for `k` successes in `n` trials (`[0, 1]` when `n` is 0).
pub(crate) fn wilson(k: u64, n: u64) -> (f64, f64) {
    wilson_z(k, n, Z95)
}

/// The Wilson score interval for `k` successes in `n` trials at normal quantile `z` (see
/// [`z_two_sided`]); `[0, 1]` when `n` is 0.
pub(crate) fn wilson_z(k: u64, n: u64, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (none, all) = (k == 0, k == n);
    let (n, p) = (n as f64, k as f64 / n as f64);
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    // At k = 0 (k = n) the bound is 0 (1) exactly; the formula gives it only up to rounding
    // (3.5e-18 at 0 of 100), which would print as a rate that is not zero.
    let lo = if none { 0.0 } else { (centre - half).max(0.0) };
    let hi = if all { 1.0 } else { (centre + half).min(1.0) };
    (lo, hi)
}

/// The z of a two-sided normal interval at `confidence` in (0, 1): P(|Z| > z) = 1 − confidence,
/// solved by bisection on the complementary error function (P(|Z| > z) = erfc(z / √2)).
#[cfg(test)]
pub(crate) fn z_two_sided(confidence: f64) -> f64 {
    let alpha = 1.0 - confidence;
    let (mut lo, mut hi) = (0.0_f64, 40.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if libm::erfc(mid / std::f64::consts::SQRT_2) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::wilson;

    #[test]
    fn known_values() {
        // Reference values computed from the closed form (e.g. statsmodels' proportion_confint
        // with method="wilson").
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-4 && (a.1 - b.1).abs() < 1e-4;
        assert!(close(wilson(0, 10), (0.0, 0.2775)), "{:?}", wilson(0, 10));
        assert!(
            close(wilson(5, 10), (0.2366, 0.7634)),
            "{:?}",
            wilson(5, 10)
        );
        assert!(close(wilson(10, 10), (0.7225, 1.0)), "{:?}", wilson(10, 10));
        assert!(
            close(wilson(933, 1000), (0.9157, 0.9468)),
            "{:?}",
            wilson(933, 1000)
        );
        assert_eq!(wilson(0, 0), (0.0, 1.0));
        // None (all) of n: the bound is exactly 0 (1), not a rounding error above it.
        for n in [1, 7, 100, 1000, 123_457] {
            assert_eq!(wilson(0, n).0, 0.0, "0 of {n}");
            assert_eq!(wilson(n, n).1, 1.0, "{n} of {n}");
        }
    }

    #[test]
    fn normal_quantiles() {
        use super::z_two_sided;
        assert!((z_two_sided(0.95) - 1.959_964).abs() < 1e-5);
        assert!((z_two_sided(0.99) - 2.575_829).abs() < 1e-5);
        assert!((z_two_sided(0.999) - 3.290_527).abs() < 1e-5);
    }
}

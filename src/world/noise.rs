//! The world's random draws (MODEL.md §2, "Noise"), every one from the trial's seeded generator.
//!
//! Every agent draws the same number of variates every tick, whether it walks or not, so a
//! trial's stream of draws does not depend on what happens in it: changing a parameter changes
//! outcomes only through the parameter (common random numbers across sweep cells).
//!
//! The normal variates are `rand_distr`'s `StandardNormal` algorithm (the ziggurat, same tables,
//! same use of the generator's bits, hence the same draws) with its `exp` and `ln` taken from the
//! pure-Rust `libm` crate: `rand_distr` calls the platform's C library there, whose last bits
//! differ between glibc, musl, macOS and Windows, and a tail draw would differ with them.

use rand::distr::Open01;
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::ziggurat_tables::{ZIG_NORM_F, ZIG_NORM_R, ZIG_NORM_X};

/// Independent streams of one trial.
#[derive(Debug, Clone, Copy)]
pub enum Stream {
    /// Speed factors, step jitter and heading wobble.
    World = 0,
    /// The tracker's measurement noise.
    Tracking = 1,
}

/// The generator for one stream of one trial: derived from the scenario seed and the trial index
/// only, never from the thread that runs it or the clock.
pub fn trial_rng(seed: u64, trial: u32, stream: Stream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((u64::from(trial) << 8) | stream as u64);
    rng
}

/// One standard normal variate: the ziggurat of `rand_distr::StandardNormal` (ZIGNOR, Doornik
/// 2005), draw for draw, with `libm`'s `exp` and `ln`. The common case (about 98.8 % of draws:
/// one word, one multiplication, one comparison) is inlined into the world's step; the wedges and
/// the tail are out of line.
#[inline(always)]
pub fn normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let bits = rng.next_u64();
    let (i, x) = strip_point(bits);
    if x.abs() < ZIG_NORM_X[i + 1] {
        return x;
    }
    normal_slow(rng, i, x, bits)
}

/// The strip (low 8 bits of the word) and the point in it: a uniform in [-1, 1) (the top 52 bits
/// as the mantissa of a number in [2, 4), less 3) times the strip's width, as in `rand_distr`.
#[inline(always)]
fn strip_point(bits: u64) -> (usize, f64) {
    let i = (bits & 0xff) as usize;
    let u = f64::from_bits((bits >> 12) | (1024u64 << 52)) - 3.0;
    (i, u * ZIG_NORM_X[i])
}

/// The rest of the ziggurat after a first word that fell outside its strip's inner rectangle.
#[cold]
#[inline(never)]
fn normal_slow<R: Rng + ?Sized>(rng: &mut R, mut i: usize, mut x: f64, mut bits: u64) -> f64 {
    loop {
        if x.abs() < ZIG_NORM_X[i + 1] {
            return x;
        }
        if i == 0 {
            let u = f64::from_bits((bits >> 12) | (1024u64 << 52)) - 3.0;
            return tail(rng, u);
        }
        let f = ZIG_NORM_F[i + 1] + (ZIG_NORM_F[i] - ZIG_NORM_F[i + 1]) * rng.random::<f64>();
        if f < libm::exp(-x * x / 2.0) {
            return x;
        }
        bits = rng.next_u64();
        (i, x) = strip_point(bits);
    }
}

/// A draw beyond the base strip (Marsaglia 1964), on the side of `u`'s sign.
#[cold]
fn tail<R: Rng + ?Sized>(rng: &mut R, u: f64) -> f64 {
    let (mut x, mut y) = (1.0f64, 0.0f64);
    while -2.0 * y < x * x {
        let x_: f64 = rng.sample(Open01);
        let y_: f64 = rng.sample(Open01);
        x = libm::log(x_) / ZIG_NORM_R;
        y = libm::log(y_);
    }
    if u < 0.0 {
        x - ZIG_NORM_R
    } else {
        ZIG_NORM_R - x
    }
}

/// The per-trial speed factor 1 + N(0, sd), floored at 0.1 so that no agent walks backwards
/// (a draw that far out is beyond 9 sd at the default 0.10).
pub fn speed_factor<R: Rng + ?Sized>(rng: &mut R, sd: f64) -> f64 {
    (1.0 + sd * normal(rng)).max(0.1)
}

#[cfg(test)]
mod tests {
    use rand_distr::{Distribution, StandardNormal};

    use super::*;

    /// The same draws as `rand_distr`, tails and wedges included (a million draws take the
    /// tail about 250 times): only the platform's `exp`/`ln` could tell them apart.
    #[test]
    fn draws_as_rand_distr_does() {
        let mut ours = trial_rng(7, 3, Stream::World);
        let mut theirs = ours.clone();
        let mut far = 0;
        for _ in 0..1_000_000 {
            let (a, b): (f64, f64) = (normal(&mut ours), StandardNormal.sample(&mut theirs));
            assert!(
                (a - b).abs() <= 4.0 * f64::EPSILON * a.abs(),
                "{a} against {b}"
            );
            far += usize::from(a.abs() > ZIG_NORM_R);
        }
        assert!(far > 100, "the tail was drawn {far} times");
        assert_eq!(ours.get_word_pos(), theirs.get_word_pos());
    }
}

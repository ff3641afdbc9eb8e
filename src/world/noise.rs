//! The world's random draws (MODEL.md §2, "Noise"), every one from the trial's seeded generator.
//!
//! Every agent draws the same number of variates every tick, whether it walks or not, so a
//! trial's stream of draws does not depend on what happens in it: changing a parameter changes
//! outcomes only through the parameter (common random numbers across sweep cells).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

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

/// One standard normal variate.
#[inline]
pub fn normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    StandardNormal.sample(rng)
}

/// The per-trial speed factor 1 + N(0, sd), floored at 0.1 so that no agent walks backwards
/// (a draw that far out is beyond 9 sd at the default 0.10).
pub fn speed_factor<R: Rng + ?Sized>(rng: &mut R, sd: f64) -> f64 {
    (1.0 + sd * normal(rng)).max(0.1)
}

//! The world's random draws (MODEL.md §2, "Noise"), and where in the trial's generator each one
//! comes from (docs/noise.md).
//!
//! Every draw is a pure function of (scenario seed, trial, agent, purpose, index), never of how
//! many draws came before it: ChaCha8 is a counter-based generator, and each draw is read at a
//! fixed position of it. The trial's key is derived from the seed and the trial; each agent reads
//! its own ChaCha stream, numbered by a hash of its name (the robot's is fixed); in that stream
//! each purpose (speed factor, step, tracking) has its own region, and the draw with index `i` of
//! a purpose starts at word `2 i` of its region. So an agent that does not move draws nothing,
//! and a span of ticks in which nobody moves costs nothing, without shifting any other draw:
//! adding a human, or changing one agent's motion, leaves every other agent's noise as it was
//! (common random numbers across the cells of a sweep, stronger than a shared sequential stream).
//!
//! The normal variates are `rand_distr`'s `StandardNormal` algorithm (the ziggurat, same tables,
//! same use of the generator's bits) with its `exp` and `ln` taken from the pure-Rust `libm`
//! crate: `rand_distr` calls the platform's C library there, whose last bits differ between
//! glibc, musl, macOS and Windows, and a tail draw would differ with them. The ziggurat's first
//! word is read at the draw's position; the rare extra words it needs (about 1.2 % of draws:
//! a wedge or the tail) come from a sub-region of its own for that draw, so they shift nothing.

use rand::distr::Open01;
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sha2::Digest;

use super::agent::Role;
use super::ziggurat_tables::{ZIG_NORM_F, ZIG_NORM_R, ZIG_NORM_X};

/// A trial's two noise sources, the world's and the tracker's. Each serves its own purposes
/// ([`Purpose`]) and keeps its own read position in every agent's stream, so that the tracker's
/// reads at the layer's cycles do not make the world's tick-by-tick reads seek.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stream {
    /// Speed factors, step jitter and heading wobble.
    World = 0,
    /// The tracker's measurement noise.
    Tracking = 1,
}

/// What a draw is for: the region of the agent's stream it is read from (docs/noise.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// The per-trial speed factor: index 0.
    Speed = 0,
    /// A step at tick `k` (the tick being taken, counted from 0): the heading wobble is index
    /// `2k`, the step-length jitter `2k + 1`.
    Step = 1,
    /// The tracker's report at layer cycle `c`: x is index `3c`, y `3c + 1`, the heading `3c + 2`.
    Tracking = 2,
}

impl Purpose {
    fn stream(self) -> Stream {
        match self {
            Purpose::Speed | Purpose::Step => Stream::World,
            Purpose::Tracking => Stream::Tracking,
        }
    }
}

/// The region of a purpose: the top four bits of ChaCha's 68-bit word position.
const REGION_SHIFT: u32 = 64;
/// The region flag of the ziggurat's extra words: region `8 | purpose`.
const EXTRA_REGION: u128 = 8;
/// Words of the extra region reserved for one draw (its extras start at `index << 20`).
const EXTRA_SHIFT: u32 = 20;

/// The word position of the first word of draw `index` of `purpose`.
#[inline(always)]
fn first_word(purpose: Purpose, index: u64) -> u128 {
    ((purpose as u128) << REGION_SHIFT) | (u128::from(index) << 1)
}

/// The word position where the extra words of draw `index` of `purpose` start.
fn extra_words(purpose: Purpose, index: u64) -> u128 {
    ((EXTRA_REGION | purpose as u128) << REGION_SHIFT) | (u128::from(index) << EXTRA_SHIFT)
}

/// The ChaCha8 key of one trial: the first 32 bytes of stream `trial` of the generator that
/// `seed` keys (`ChaCha8Rng::seed_from_u64(seed)`). Derived from the scenario seed and the trial
/// index only, never from the thread that runs it or the clock.
pub(crate) fn trial_key(seed: u64, trial: u32) -> [u8; 32] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(u64::from(trial));
    let mut key = [0u8; 32];
    rng.fill_bytes(&mut key);
    key
}

/// The number of an agent's stream: the first eight bytes (little-endian) of the SHA-256 of
/// `robot` for the robot, whatever its name, and of `human:` followed by the name for a human.
/// It follows the agent, not its place in the file: reordering the humans or adding one leaves
/// every other agent's stream as it was.
pub(crate) fn agent_key(role: Role, name: &str) -> u64 {
    let digest = match role {
        Role::Robot => sha2::Sha256::digest(b"robot"),
        Role::Human => {
            let mut h = sha2::Sha256::new();
            h.update(b"human:");
            h.update(name.as_bytes());
            h.finalize()
        }
    };
    let mut first = [0u8; 8];
    first.copy_from_slice(&digest[..8]);
    u64::from_le_bytes(first)
}

/// One of a trial's noise sources ([`Stream`]): every draw at its fixed position
/// ([`TrialNoise::normal`]), read through one generator per agent that remembers where it stands,
/// so that consecutive draws of an agent (a walking agent's ticks) read on without seeking.
#[derive(Debug, Clone)]
pub struct TrialNoise {
    key: [u8; 32],
    stream: Stream,
    readers: Vec<Option<Reader>>,
}

/// One agent's stream, and the draw its buffer stands at.
#[derive(Debug, Clone)]
struct Reader {
    agent: u64,
    rng: ChaCha8Rng,
    /// The draw the generator's next word starts, as [`draw_id`] numbers it.
    next: u64,
}

/// A draw's purpose and index in one number (an index is below 2^60: a trial has at most
/// `MAX_TICKS` ticks), so that the reader's check is one comparison.
#[inline(always)]
fn draw_id(purpose: Purpose, index: u64) -> u64 {
    ((purpose as u64) << 60) | index
}

/// The noise source `stream` of trial `trial` of a scenario with `seed` (docs/noise.md).
pub(crate) fn trial_rng(seed: u64, trial: u32, stream: Stream) -> TrialNoise {
    TrialNoise {
        key: trial_key(seed, trial),
        stream,
        readers: Vec::new(),
    }
}

impl TrialNoise {
    /// Draw `index` of `purpose` for the agent whose stream is `agent` ([`agent_key`]), a
    /// standard normal variate; `slot` is where the agent's reader is kept (its index in the
    /// world). The same arguments give the same draw whatever was drawn before.
    #[inline(always)]
    pub fn normal(&mut self, slot: usize, agent: u64, purpose: Purpose, index: u64) -> f64 {
        debug_assert_eq!(
            purpose.stream(),
            self.stream,
            "{purpose:?} from the wrong source"
        );
        if !matches!(self.readers.get(slot), Some(Some(r)) if r.agent == agent) {
            self.open(slot, agent);
        }
        let r = self.readers[slot].as_mut().expect("opened above");
        let id = draw_id(purpose, index);
        if id != r.next {
            r.rng.set_word_pos(first_word(purpose, index));
        }
        r.next = id + 1;
        let bits = r.rng.next_u64();
        let (i, x) = strip_point(bits);
        if x.abs() < ZIG_NORM_X[i + 1] {
            return x;
        }
        r.extras(purpose, index, i, x, bits)
    }

    /// `sd` times draw `index` of `purpose`, or 0 without drawing when `sd` is 0.
    #[inline(always)]
    pub fn scaled(
        &mut self,
        slot: usize,
        agent: u64,
        purpose: Purpose,
        index: u64,
        sd: f64,
    ) -> f64 {
        if sd == 0.0 {
            0.0
        } else {
            sd * self.normal(slot, agent, purpose, index)
        }
    }

    #[cold]
    #[inline(never)]
    fn open(&mut self, slot: usize, agent: u64) {
        if self.readers.len() <= slot {
            self.readers.resize(slot + 1, None);
        }
        let mut rng = ChaCha8Rng::from_seed(self.key);
        rng.set_stream(agent);
        self.readers[slot] = Some(Reader {
            agent,
            rng,
            next: draw_id(Purpose::Speed, 0),
        });
    }
}

impl Reader {
    /// The rest of the ziggurat, from the draw's own extra words.
    #[cold]
    #[inline(never)]
    fn extras(&self, purpose: Purpose, index: u64, i: usize, x: f64, bits: u64) -> f64 {
        let mut rng = self.rng.clone();
        rng.set_word_pos(extra_words(purpose, index));
        normal_slow(&mut rng, i, x, bits)
    }
}

/// One standard normal variate from `rng`'s next words: the ziggurat of
/// `rand_distr::StandardNormal` (ZIGNOR, Doornik 2005), draw for draw, with `libm`'s `exp` and
/// `ln`. [`TrialNoise::normal`] is the same algorithm with its words read at fixed positions.
#[cfg(test)]
pub(crate) fn normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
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

/// The rest of the ziggurat after a first word that fell outside its strip's inner rectangle,
/// every further word from `rng`.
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
pub(crate) fn speed_factor(noise: &mut TrialNoise, slot: usize, agent: u64, sd: f64) -> f64 {
    (1.0 + noise.scaled(slot, agent, Purpose::Speed, 0, sd)).max(0.1)
}

#[cfg(test)]
mod tests {
    use rand_distr::{Distribution, StandardNormal};

    use super::*;

    /// The same draws as `rand_distr`, tails and wedges included (a million draws take the
    /// tail about 250 times): only the platform's `exp`/`ln` could tell them apart.
    #[test]
    fn draws_as_rand_distr_does() {
        let mut ours = ChaCha8Rng::from_seed(trial_key(7, 3));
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

    /// A draw at its position is the ziggurat of the words there: the first word from the
    /// draw's place in its region, the extras from the draw's own extra words. Read in any
    /// order, by any reader, from any slot, the draws are the same; and they are the ones a
    /// plain generator seeked to those words gives.
    #[test]
    fn a_draw_is_a_function_of_its_position_only() {
        let key = agent_key(Role::Human, "H");
        let mut forward = trial_rng(5, 2, Stream::World);
        let seq: Vec<f64> = (0..20_000)
            .map(|k| forward.normal(1, key, Purpose::Step, k))
            .collect();
        // Backwards, through another slot, with other agents' and purposes' draws between.
        let mut back = trial_rng(5, 2, Stream::World);
        let other = agent_key(Role::Robot, "robot");
        for k in (0..20_000u64).rev() {
            back.normal(0, other, Purpose::Step, k);
            back.normal(3, key, Purpose::Speed, 0);
            assert_eq!(
                back.normal(4, key, Purpose::Step, k),
                seq[k as usize],
                "draw {k}"
            );
        }
        // From first principles: the agent's stream, seeked to the draw's words.
        let mut slow = 0;
        for (k, &got) in seq.iter().enumerate() {
            let mut rng = ChaCha8Rng::from_seed(trial_key(5, 2));
            rng.set_stream(key);
            rng.set_word_pos(first_word(Purpose::Step, k as u64));
            let bits = rng.next_u64();
            let (i, x) = strip_point(bits);
            let want = if x.abs() < ZIG_NORM_X[i + 1] {
                x
            } else {
                slow += 1;
                rng.set_word_pos(extra_words(Purpose::Step, k as u64));
                normal_slow(&mut rng, i, x, bits)
            };
            assert_eq!(got, want, "draw {k}");
        }
        assert!(slow > 100, "the extras were used {slow} times");
    }

    /// Different agents, purposes, trials and seeds read different words.
    #[test]
    fn sources_are_distinct() {
        let h = agent_key(Role::Human, "H1");
        let draw = |seed, trial, agent, purpose, index| {
            trial_rng(seed, trial, Purpose::stream(purpose)).normal(0, agent, purpose, index)
        };
        let base = draw(1, 0, h, Purpose::Step, 0);
        assert_ne!(base, draw(2, 0, h, Purpose::Step, 0));
        assert_ne!(base, draw(1, 1, h, Purpose::Step, 0));
        assert_ne!(
            base,
            draw(1, 0, agent_key(Role::Human, "H2"), Purpose::Step, 0)
        );
        assert_ne!(
            base,
            draw(1, 0, agent_key(Role::Robot, "H1"), Purpose::Step, 0)
        );
        assert_ne!(base, draw(1, 0, h, Purpose::Speed, 0));
        assert_ne!(base, draw(1, 0, h, Purpose::Tracking, 0));
        assert_ne!(base, draw(1, 0, h, Purpose::Step, 1));
        // The robot's stream does not depend on its name.
        assert_eq!(
            agent_key(Role::Robot, "robot"),
            agent_key(Role::Robot, "R2")
        );
    }
}

//! The documented limits and ranges of a scenario (docs/scenarios.md, "Limits"), in one place.
//!
//! The ranges keep every number the simulation computes finite (a speed, a noise level or a size
//! beyond them can overflow a position or a sigmoid); the limits keep the work a file or a flag
//! can ask for bounded, and are checked before anything runs.

/// Most world ticks in one trial (`run.duration × run.tick_hz`): 9 h 15 min at 30 Hz.
pub const MAX_TICKS: u64 = 1_000_000;
/// Most trials of one scenario (`run.trials`, `--trials`).
pub const MAX_TRIALS: u64 = 1_000_000;
/// Most trials in one batch (every scenario of one `run` or `check`).
pub const MAX_BATCH_TRIALS: u64 = 10_000_000;
/// Most cells in one sweep (the product of the swept values' counts, times the scenarios).
pub const MAX_SWEEP_CELLS: u64 = 100_000;
/// Most worker threads (`--threads`).
pub const MAX_THREADS: usize = 256;
/// Most humans in a scenario, and in one `decide` observation: the layer's work grows steeply
/// with the number of moving humans, and up to this many a decision stays under a millisecond.
pub const MAX_HUMANS: usize = 10;
/// Most locations in a scenario.
pub const MAX_LOCATIONS: usize = 10;
/// Most entries in `layer.path_fractions`.
pub const MAX_PATH_FRACTIONS: usize = 8;
/// Largest arena side, metres.
pub const MAX_ARENA: f64 = 1000.0;
/// Largest speed of an agent (a scenario's `speed`, a velocity given or estimated in `decide`),
/// m/s.
pub const MAX_SPEED: f64 = 10.0;
/// Largest world clock, Hz.
pub const MAX_TICK_HZ: f64 = 1000.0;
/// Largest distance setting (`collision_distance`, `point_tolerance`, `stop_distance`, `|t|`), m.
pub const MAX_DISTANCE: f64 = 100.0;
/// Largest absolute heading in a file, degrees.
pub const MAX_HEADING_DEG: f64 = 360.0;
/// Largest relative noise (`noise.speed`, `noise.step`).
pub const MAX_RELATIVE_NOISE: f64 = 1.0;
/// Largest angular noise (`noise.wobble`, `noise.tracking_heading`), degrees.
pub const MAX_ANGLE_NOISE_DEG: f64 = 360.0;
/// Largest tracking noise on positions, m.
pub const MAX_TRACKING: f64 = 10.0;
/// Largest slope `layer.beta`, 1/m.
pub const MAX_BETA: f64 = 1000.0;
/// Largest `layer.dq_threshold` and `layer.v_min`.
pub const MAX_THRESHOLD: f64 = 100.0;
/// Largest scenario file, bytes (the shipped ones are under 2 KB). Read no further than this, so
/// that a huge file or an endless stream costs no memory.
pub const MAX_FILE_BYTES: usize = 1 << 20;
/// Longest name (the scenario's, a human's, a location's), characters. A name is copied into
/// every alternative's label and every output row, so its length is bounded tightly.
pub const MAX_NAME_CHARS: usize = 64;
/// Longest `description`, characters.
pub const MAX_DESCRIPTION_CHARS: usize = 4096;

/// The bytes of a scenario file, reading no more than [`MAX_FILE_BYTES`] and one byte beyond (to
/// know that there is more); a longer file is an error located at its first byte past the limit.
pub fn read_scenario_file(path: &std::path::Path) -> crate::error::Result<Vec<u8>> {
    use std::io::Read;
    let read_error = |source| crate::error::Error::Read {
        path: path.to_path_buf(),
        source,
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_FILE_BYTES as u64 + 1).read_to_end(&mut bytes))
        .map_err(read_error)?;
    if bytes.len() > MAX_FILE_BYTES {
        let text = String::from_utf8_lossy(&bytes);
        return Err(super::diagnostics::too_long_file(path, &text).into());
    }
    Ok(bytes)
}

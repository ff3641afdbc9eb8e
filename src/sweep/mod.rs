//! Seed and parameter sweeps (`ethical-layer sweep`, `ethical-layer merge`).
//!
//! A sweep is one or more scenarios × the full factorial grid of `--set KEY=VALUES` axes. Every
//! cell runs the same trials: trial k draws from generators seeded by the scenario seed and k
//! alone (common random numbers), so a cell's results do not depend on which other cells are in
//! the sweep, and differences between cells come from the parameters.
//!
//! Results stream to disk one row per cell (summaries only, so memory stays flat whatever the
//! number of trials), each row written whole; the file is `OUT.partial` until the sweep is done,
//! then renamed to `OUT`. `--resume` continues a `.partial` file; `--shard K/N` runs the cells
//! whose index is K modulo N, and [`merge`] joins shard files into the file an unsharded run
//! writes, byte for byte.

mod file;
pub(crate) mod grid;
mod run;
mod spec;
pub(crate) mod stats;
mod tally;

pub use file::merge;
pub use run::{SweepOptions, SweepReport, SweepRequest, parse_shard, run, slurm_shard, sweep};
pub use spec::{Base, Cell, SweepSpec, base, is_sweep_file};

use crate::error::Error;

fn usage(msg: impl Into<String>) -> Error {
    Error::Usage(msg.into())
}

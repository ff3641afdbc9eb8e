//! Regression tests, one per finding, named after it (ripgrep's `tests/regression.rs` style), and
//! the mutation fuzzer over scenario files and `decide` sessions.

mod bounded;
mod collisions;
mod files;
mod fuzz;
mod input;
mod small;
mod swap;

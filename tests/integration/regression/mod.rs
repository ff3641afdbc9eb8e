//! Regression tests, one per finding, named after it (ripgrep's `tests/regression.rs` style), and
//! the mutation fuzzer over scenario files and `decide` sessions.

mod files;
mod fuzz;
mod input;
mod swap;

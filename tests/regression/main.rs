//! Regression tests, one per finding (ripgrep's `tests/regression.rs` style), and the mutation
//! fuzzer over scenario files and `decide` sessions.

mod fuzz;
mod input;

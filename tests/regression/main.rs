//! Regression tests, one per finding, named after it (ripgrep's `tests/regression.rs` style).

mod files;

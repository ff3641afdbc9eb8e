//! Helpers shared by the integration test modules: the binary under test and the shipped files.

use std::path::{Path, PathBuf};

use assert_cmd::Command;

/// The `ethical-layer` binary built for these tests.
pub fn bin() -> Command {
    Command::cargo_bin("ethical-layer").unwrap()
}

/// The repository's root folder.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A shipped scenario file by its stem, e.g. `scenario("exp3_human_safety")`.
pub fn scenario(name: &str) -> PathBuf {
    root().join("scenarios").join(format!("{name}.toml"))
}

//! Errors and exit codes.
//!
//! Exit codes follow ripgrep's convention and are documented in the README: 0 success, 1 a check
//! failed (an expectation did not hold), 2 bad input or an I/O failure.

use std::path::PathBuf;

/// Exit code for a completed command whose checks failed.
pub const EXIT_CHECK_FAILED: i32 = 1;
/// Exit code for bad input (scenario file, flags) or an I/O failure.
pub const EXIT_BAD_INPUT: i32 = 2;

/// A problem in a scenario file, located as precisely as the file allows.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.render())]
pub struct ScenarioError {
    /// The file the scenario came from.
    pub file: PathBuf,
    /// 1-based line and column of the offending text, where known.
    pub position: Option<(usize, usize)>,
    /// The key path (`human.H.speed`), where known.
    pub key: Option<String>,
    /// What is wrong and what was expected.
    pub message: String,
    /// The offending source line, for context.
    pub snippet: Option<String>,
}

impl ScenarioError {
    fn render(&self) -> String {
        let mut s = self.file.display().to_string();
        if let Some((line, col)) = self.position {
            s.push_str(&format!(":{line}:{col}"));
        }
        s.push_str(": ");
        if let Some(key) = &self.key {
            s.push_str(&format!("key `{key}`: "));
        }
        s.push_str(&self.message);
        if let (Some((line, col)), Some(snippet)) = (self.position, &self.snippet) {
            let gutter = line.to_string().len();
            s.push_str(&format!(
                "\n{:gutter$} |\n{line} | {snippet}\n{:gutter$} | {:>col$}",
                "", "", "^"
            ));
        }
        s
    }
}

/// Every error the library reports. Each maps to an exit code with [`Error::exit_code`].
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scenario file is malformed or inconsistent.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A file or folder could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// What was being read.
        path: PathBuf,
        /// Why it failed.
        source: std::io::Error,
    },
    /// A file or folder could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// What was being written.
        path: PathBuf,
        /// Why it failed.
        source: std::io::Error,
    },
    /// A run's data file is missing, truncated or edited.
    #[error("{}{}: {message}", path.display(), row.map(|r| format!(": row {r}")).unwrap_or_default())]
    Data {
        /// The file or folder.
        path: PathBuf,
        /// The 1-based line in the file, where known.
        row: Option<u64>,
        /// What is wrong.
        message: String,
    },
    /// An output the command will not write, refused before any work: one of its own inputs, a
    /// folder where a file is meant (or the reverse), a file or folder it did not write.
    #[error("{}: {why}", path.display())]
    Refused {
        /// The output named.
        path: PathBuf,
        /// Why it is refused, and what to do instead.
        why: String,
    },
    /// Another process is writing the output: it holds the output's advisory lock.
    #[error(
        "{}: {} is writing it (it holds {}); wait for it to finish or choose another output",
        dest.display(),
        pid.map_or("another process".to_string(), |p| format!("process {p}")),
        lock.display()
    )]
    Locked {
        /// The output.
        dest: PathBuf,
        /// The lock file beside it.
        lock: PathBuf,
        /// The process holding it, when its pid could be read.
        pid: Option<u32>,
    },
    /// More work asked for than a documented limit allows (docs/scenarios.md states them).
    #[error("{message}")]
    Limit {
        /// What was asked for and the limit, in words.
        message: String,
        /// How much was asked for.
        asked: u64,
        /// The limit.
        limit: u64,
    },
    /// A name that is not one of those there are (a rule set, a generation).
    #[error("{message}")]
    Unknown {
        /// The name given.
        name: String,
        /// What it is not, and the names there are.
        message: String,
    },
    /// A command-line value that parsed but makes no sense.
    #[error("{0}")]
    Usage(String),
}

impl Error {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        EXIT_BAD_INPUT
    }
}

/// Result with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::atomic::{Lock, check_out_file};

    #[test]
    fn a_held_lock_a_refused_output_and_a_limit_are_told_apart() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("sweep.csv");
        let _held = Lock::take(&dest).unwrap();
        match Lock::take(&dest) {
            Err(e @ Error::Locked { pid, .. }) => {
                assert_eq!(pid, Some(std::process::id()));
                assert!(
                    e.to_string()
                        .contains(&format!("process {} is writing it", std::process::id()))
                );
                assert_eq!(e.exit_code(), EXIT_BAD_INPUT);
            }
            other => panic!("expected Locked, got {other:?}"),
        }
        match check_out_file(dir.path(), b"x") {
            Err(Error::Refused { path, why }) => {
                assert_eq!(path, dir.path());
                assert!(why.starts_with("is a folder"), "{why}");
            }
            other => panic!("expected Refused, got {other:?}"),
        }
        let huge = crate::sweep::Axis::parse("layer.beta=1:1000:1").unwrap();
        match crate::sweep::grid::check_size(&[huge.clone(), huge.clone(), huge], 1) {
            Err(Error::Limit { asked, limit, .. }) => {
                assert_eq!(
                    (asked, limit),
                    (1_000_000_000, crate::scenario::limits::MAX_SWEEP_CELLS)
                );
            }
            other => panic!("expected Limit, got {other:?}"),
        }
        match crate::verify::Subject::named("asimv", "single", 2) {
            Err(Error::Unknown { name, message }) => {
                assert_eq!(name, "asimv");
                assert!(
                    message.starts_with("--rules: unknown rule set `asimv`"),
                    "{message}"
                );
            }
            other => panic!("expected Unknown, got {other:?}"),
        }
    }
}

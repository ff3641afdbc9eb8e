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

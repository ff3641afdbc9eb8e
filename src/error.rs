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
            let (shown, caret) = snippet_window(snippet, col);
            let gutter = line.to_string().len();
            let pad = " ".repeat(gutter);
            s.push_str(&format!(
                "\n{pad} |\n{line} | {shown}\n{pad} | {}^",
                " ".repeat(caret)
            ));
        }
        s
    }
}

/// Most characters of the offending line an error shows: a longer line is cut to this many
/// around the column, with `…` where it was cut.
pub const SNIPPET_CHARS: usize = 80;

/// The part of `line` an error shows and the caret's offset in it (0-based, in characters), for
/// the 1-based character column `col`. Control characters (a tab, a stray carriage return) are
/// shown as spaces, so that the caret stays under its character.
fn snippet_window(line: &str, col: usize) -> (String, usize) {
    let len = line.chars().count();
    let at = col.saturating_sub(1).min(len);
    let (start, end) = if len <= SNIPPET_CHARS {
        (0, len)
    } else {
        let start = at
            .saturating_sub(SNIPPET_CHARS / 2)
            .min(len - SNIPPET_CHARS);
        (start, start + SNIPPET_CHARS)
    };
    let mut shown = String::new();
    if start > 0 {
        shown.push('…');
    }
    shown.extend(
        line.chars()
            .skip(start)
            .take(end - start)
            .map(|c| if c.is_control() { ' ' } else { c }),
    );
    if end < len {
        shown.push('…');
    }
    (shown, at - start + usize::from(start > 0))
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
    /// A `--set KEY=VALUE` or a swept key that does not apply: not a key path, no such key, not
    /// a value of the key's type, or a value the scenario rejects.
    #[error("{message}")]
    Setting {
        /// The key as given (the whole setting when it has no `=`).
        key: String,
        /// What is wrong, in words naming the key.
        message: String,
    },
    /// A command-line flag whose value parsed but makes no sense here: `--trials 0`, `--trial 9`
    /// of a run with three trials, flags that exclude each other or do not apply (`flag` names
    /// the first of them given).
    #[error("{message}")]
    Flag {
        /// The flag, `--trials`.
        flag: &'static str,
        /// What is wrong, in words naming the flag.
        message: String,
    },
    /// The simulation gave a number that is not finite (a scenario value far outside the
    /// documented ranges): the output that would hold it is not written.
    #[error("{0}")]
    NonFinite(String),
    /// A figure could not be drawn or rendered: a fault of the program, not of the input (it
    /// exits with code 2 all the same, as every error does).
    #[error("{0}")]
    Render(String),
    /// A request that parsed but makes no sense and that no caller needs to tell apart from
    /// the others (no scenario given, two scenarios with one name).
    #[error("{0}")]
    Usage(String),
}

impl Error {
    /// A [`Error::Setting`] for `key`.
    pub fn setting(key: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Setting {
            key: key.into(),
            message: message.into(),
        }
    }

    /// A [`Error::Flag`] for `flag`.
    pub fn flag(flag: &'static str, message: impl Into<String>) -> Error {
        Error::Flag {
            flag,
            message: message.into(),
        }
    }

    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        EXIT_BAD_INPUT
    }
}

/// Result with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

//! The input guard: what a command reads, so that it never writes onto (or replaces a folder
//! holding) one of its own inputs.

use std::path::{Path, PathBuf};

use super::{parent_of, refuse};
use crate::error::Result;

/// Where `path` would be if it existed: its folder canonicalised, then its name.
fn canonical_target(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = std::fs::canonicalize(path) {
        return Some(p);
    }
    let dir = std::fs::canonicalize(parent_of(path)).ok()?;
    Some(dir.join(path.file_name()?))
}

#[cfg(unix)]
fn identity(m: &std::fs::Metadata) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    Some((m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn identity(_: &std::fs::Metadata) -> Option<(u64, u64)> {
    None
}

/// The files a command reads, so that it never writes onto one of them.
#[derive(Debug, Default, Clone)]
pub struct Inputs {
    files: Vec<Input>,
}

#[derive(Debug, Clone)]
struct Input {
    given: PathBuf,
    canonical: Option<PathBuf>,
    id: Option<(u64, u64)>,
}

impl Inputs {
    /// No inputs yet.
    pub fn new() -> Inputs {
        Inputs::default()
    }

    /// These paths, each as [`Inputs::add`] takes it.
    pub fn of<'a>(paths: impl IntoIterator<Item = &'a Path>) -> Inputs {
        let mut i = Inputs::new();
        for p in paths {
            i.add(p);
        }
        i
    }

    /// Remembers a file the command reads (a folder given on the command line counts for the
    /// files found in it; add those).
    pub fn add(&mut self, path: &Path) {
        self.files.push(Input {
            given: path.to_path_buf(),
            canonical: std::fs::canonicalize(path).ok(),
            id: std::fs::metadata(path).ok().as_ref().and_then(identity),
        });
    }

    fn is(&self, m: Option<&std::fs::Metadata>, canonical: Option<&Path>) -> Option<&Input> {
        let id = m.and_then(identity);
        self.files.iter().find(|i| {
            (id.is_some() && i.id == id)
                || (canonical.is_some() && i.canonical.as_deref() == canonical)
        })
    }

    /// Refuses `out` when it is (the same file as) one of the inputs.
    pub fn check_file(&self, out: &Path) -> Result<()> {
        let m = std::fs::metadata(out).ok();
        let c = canonical_target(out);
        match self.is(m.as_ref(), c.as_deref()) {
            Some(i) => Err(refuse(
                out,
                format!(
                    "this command reads it (as {}); refusing to write onto its own input: choose another output",
                    i.given.display()
                ),
            )),
            None => Ok(()),
        }
    }

    /// Refuses a folder that would be replaced whole when it holds one of the inputs.
    pub fn check_folder(&self, dir: &Path) -> Result<()> {
        let Some(c) = canonical_target(dir) else {
            return Ok(());
        };
        for i in &self.files {
            if i.canonical.as_deref().is_some_and(|p| p.starts_with(&c)) {
                return Err(refuse(
                    dir,
                    format!(
                        "would be replaced, and it holds {}, which this command reads; choose another output",
                        i.given.display()
                    ),
                ));
            }
        }
        // A hard link to an input inside the folder is the input too.
        if let Ok(entries) = std::fs::read_dir(dir) {
            for e in entries.flatten() {
                let m = std::fs::symlink_metadata(e.path()).ok();
                if m.as_ref().is_some_and(|m| m.is_file())
                    && let Some(i) = self.is(m.as_ref(), None)
                {
                    return Err(refuse(
                        dir,
                        format!(
                            "would be replaced, and {} in it is {}, which this command reads; choose another output",
                            e.path().display(),
                            i.given.display()
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

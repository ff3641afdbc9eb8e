//! Writing files the user owns safely: whole or not at all, never onto an input, never through a
//! link this tool did not make, one writer at a time.
//!
//! Every command that writes (`run`, `check --out`, `sweep`, `merge`, `plot`, `replay`, `verify`)
//! goes through this module, one file per concept:
//! - [`inputs`]: [`Inputs`] remembers what the command reads (by device and inode, and by
//!   canonical path), so an output that is one of them, or a folder that would be replaced and
//!   holds one, is refused before any work starts;
//! - [`file`](mod@file): [`OutFile`] writes a file under an unpredictable temporary name created
//!   exclusively in the destination folder (the `tempfile` crate) and renames it over the
//!   destination when whole; a destination that is a device, FIFO or socket is written through as
//!   a stream instead, and an existing regular file is replaced only if it is empty or of the kind
//!   being written (a sweep file over a sweep file, a figure over a figure);
//! - [`swap`]: [`FolderSwap`] builds a run folder `OUT/<name>/` in a fresh sibling folder and
//!   swaps it in with one rename (Linux: `renameat2(RENAME_EXCHANGE)`, so the destination is
//!   always a whole run);
//! - [`lock`]: [`Lock`] is the advisory lock `.<name>.lock` beside a destination, holding the
//!   writer's pid, so a second writer exits 2 naming the first; whoever holds it removes the
//!   temporary files and folders dead writers left (`.<name>.XXXXXX.tmp`, and the
//!   `.<name>.partial-<pid>` of earlier versions), and nothing else.

pub(crate) mod file;
pub(crate) mod inputs;
pub(crate) mod lock;
pub(crate) mod swap;

use std::fs::File;
use std::path::Path;

use crate::error::{Error, Result};
// write_whole on a line of its own: `unreachable_pub` narrows a `use` group as a whole, and
// write_whole is re-exported by `output` (cargo fix would otherwise break the build).
pub use file::write_whole;
pub(crate) use file::{Existing, OutFile, check_out_file, open_nofollow, temp_file};
pub use inputs::Inputs;
pub(crate) use lock::Lock;
pub(crate) use swap::{FolderSwap, check_out_folder};

/// Length of the random part of temporary names (the `tempfile` crate's default).
const RAND_LEN: usize = 6;
/// Suffix of every temporary file and folder this tool makes.
const TMP_SUFFIX: &str = ".tmp";

fn write_err(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Write {
        path: path.to_path_buf(),
        source,
    }
}

fn refuse(path: &Path, why: impl std::fmt::Display) -> Error {
    Error::Refused {
        path: path.to_path_buf(),
        why: why.to_string(),
    }
}

/// The folder a path's entry lives in (`.` for a bare name).
pub(crate) fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

fn file_name(path: &Path) -> Result<String> {
    path.file_name()
        .and_then(|n| n.to_str())
        .map(str::to_string)
        .ok_or_else(|| refuse(path, "expected a file name (UTF-8, not `..` or `/`)"))
}

fn builder(name: &str) -> tempfile::Builder<'_, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(name).suffix(TMP_SUFFIX).rand_bytes(RAND_LEN);
    b
}

/// Makes a rename in `dir` durable (best effort: not every file system syncs folders).
fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

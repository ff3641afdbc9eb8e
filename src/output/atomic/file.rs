//! One output file, written whole: a temporary file renamed over the destination, or a stream
//! written through.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use super::{Inputs, Lock, builder, file_name, parent_of, refuse, sync_dir, write_err};
use crate::error::{Error, Result};

/// What is at an output path now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Existing {
    /// Nothing (or a link to nothing).
    Nothing,
    /// A regular file (or a link to one, which is replaced itself, never its target).
    File,
    /// A device, FIFO or socket (possibly through a link, e.g. `/dev/stdout`): written through.
    Stream,
}

/// Classifies `path` as an output file, refusing a folder (before any work) and an existing
/// regular file that is neither empty nor starts with `kind` (what this tool writes there).
pub(crate) fn check_out_file(path: &Path, kind: &[u8]) -> Result<Existing> {
    let Ok(link) = std::fs::symlink_metadata(path) else {
        return Ok(Existing::Nothing);
    };
    let m = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(_) => return Ok(Existing::Nothing), // a dangling link: replaced itself
    };
    if m.is_dir() {
        return Err(refuse(
            path,
            "is a folder; expected the name of a file to write (nothing was run)",
        ));
    }
    if !m.is_file() {
        return Ok(Existing::Stream);
    }
    if link.file_type().is_symlink() {
        // The rename replaces the link, not what it points to.
        return Ok(Existing::File);
    }
    let mut head = vec![0; kind.len()];
    let n = File::open(path)
        .and_then(|mut f| read_up_to(&mut f, &mut head))
        .map_err(|source| Error::Read {
            path: path.to_path_buf(),
            source,
        })?;
    // Empty, or cut short inside what this tool writes first: its own.
    if !kind.starts_with(&head[..n]) {
        return Err(refuse(
            path,
            format!(
                "exists and is not a file this command writes (it does not start with `{}`); refusing to replace it: delete it or choose another output",
                String::from_utf8_lossy(kind).trim()
            ),
        ));
    }
    Ok(Existing::File)
}

fn read_up_to(f: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match f.read(&mut buf[n..])? {
            0 => break,
            k => n += k,
        }
    }
    Ok(n)
}

/// Opens an existing file for reading and writing without following a link at its name.
pub(crate) fn open_nofollow(path: &Path) -> std::io::Result<File> {
    let mut o = OpenOptions::new();
    o.read(true).write(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags(libc::O_NOFOLLOW);
    }
    let f = o.open(path)?;
    if !f.metadata()?.is_file() {
        return Err(std::io::Error::other("not a regular file"));
    }
    Ok(f)
}

/// A new temporary file for destination `dest`, created exclusively in its folder.
pub(crate) fn temp_file(dest: &Path) -> Result<tempfile::NamedTempFile> {
    let dir = parent_of(dest);
    let prefix = format!(".{}.", file_name(dest)?);
    let mut b = builder(&prefix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // As `File::create` would (the umask applies), not tempfile's private 0600.
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir).map_err(write_err(dir))
}

/// One output file: a temporary file renamed over the destination when whole, or the
/// destination itself when it is a stream. Dropped uncommitted, the temporary file goes.
#[derive(Debug)]
pub(crate) struct OutFile {
    path: PathBuf,
    out: Option<Sink>,
    _lock: Option<Lock>,
}

#[derive(Debug)]
enum Sink {
    Temp(BufWriter<tempfile::NamedTempFile>),
    Stream(BufWriter<File>),
}

impl OutFile {
    /// Opens the output `path`, refusing an input, a folder or a file of another kind (see
    /// [`check_out_file`]). With `lock`, also takes `path`'s [`Lock`] until committed.
    pub(crate) fn create(path: &Path, kind: &[u8], inputs: &Inputs, lock: bool) -> Result<OutFile> {
        inputs.check_file(path)?;
        let existing = check_out_file(path, kind)?;
        let (out, lock) = match existing {
            Existing::Stream => {
                let f = OpenOptions::new()
                    .write(true)
                    .open(path)
                    .map_err(write_err(path))?;
                (Sink::Stream(BufWriter::new(f)), None)
            }
            Existing::Nothing | Existing::File => {
                let lock = lock.then(|| Lock::take(path)).transpose()?;
                let tmp = temp_file(path)?;
                (Sink::Temp(BufWriter::with_capacity(1 << 20, tmp)), lock)
            }
        };
        Ok(OutFile {
            path: path.to_path_buf(),
            out: Some(out),
            _lock: lock,
        })
    }

    /// Appends bytes.
    pub(crate) fn write(&mut self, bytes: &[u8]) -> Result<()> {
        let r = match self.out.as_mut().expect("not yet committed") {
            Sink::Temp(w) => w.write_all(bytes),
            Sink::Stream(w) => w.write_all(bytes),
        };
        r.map_err(write_err(&self.path))
    }

    /// Flushes, syncs and renames the file into place (or flushes the stream).
    pub(crate) fn commit(mut self) -> Result<()> {
        let err = write_err(&self.path);
        match self.out.take().expect("committed once") {
            Sink::Stream(w) => {
                w.into_inner().map_err(|e| err(e.into_error()))?;
            }
            Sink::Temp(w) => {
                let tmp = w.into_inner().map_err(|e| err(e.into_error()))?;
                tmp.as_file().sync_all().map_err(&err)?;
                tmp.persist(&self.path).map_err(|e| err(e.error))?;
                sync_dir(parent_of(&self.path));
            }
        }
        Ok(())
    }
}

/// Writes `bytes` to `path` whole (see `OutFile`).
pub fn write_whole(path: &Path, bytes: &[u8], kind: &[u8], inputs: &Inputs) -> Result<()> {
    let mut f = OutFile::create(path, kind, inputs, false)?;
    f.write(bytes)?;
    f.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_as_an_output_file_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        match check_out_file(dir.path(), b"x") {
            Err(Error::Refused { path, why }) => {
                assert_eq!(path, dir.path());
                assert!(why.starts_with("is a folder"), "{why}");
            }
            other => panic!("expected Refused, got {other:?}"),
        }
    }
}

//! The folder swap: a run folder rebuilt beside its destination and swapped in whole.

use std::path::{Path, PathBuf};

use super::{Inputs, Lock, builder, file_name, parent_of, refuse, sync_dir, write_err};
use crate::error::{Error, Result};

/// A folder `dest` rebuilt in a fresh sibling folder and swapped in whole by
/// [`FolderSwap::commit`]; dropped uncommitted, the sibling goes and `dest` is untouched.
#[derive(Debug)]
pub struct FolderSwap {
    dest: PathBuf,
    tmp: Option<tempfile::TempDir>,
    _lock: Lock,
}

/// Refuses `dest` as a folder to replace: not a folder, or a folder this tool did not write
/// (`ours` says which entries are its own), or one holding an input.
pub fn check_out_folder(dest: &Path, inputs: &Inputs, ours: impl Fn(&str) -> bool) -> Result<()> {
    inputs.check_folder(dest)?;
    let Ok(m) = std::fs::symlink_metadata(dest) else {
        return Ok(());
    };
    if !m.is_dir() {
        return Err(refuse(
            dest,
            "exists and is not a folder; refusing to replace it (nothing was run)",
        ));
    }
    let entries = std::fs::read_dir(dest).map_err(|source| Error::Read {
        path: dest.to_path_buf(),
        source,
    })?;
    for e in entries.flatten() {
        let n = e.file_name();
        let n = n.to_string_lossy();
        let theirs = !ours(&n) && !n.starts_with('.');
        if theirs || e.file_type().is_ok_and(|t| t.is_dir()) {
            return Err(refuse(
                dest,
                format!(
                    "holds {n}, which this command did not write; refusing to replace the folder: move it or choose another output (nothing was run)"
                ),
            ));
        }
    }
    Ok(())
}

impl FolderSwap {
    /// Locks `dest` and creates its fresh sibling. Check `dest` first with
    /// [`check_out_folder`].
    pub fn begin(dest: &Path) -> Result<FolderSwap> {
        let lock = Lock::take(dest)?;
        let prefix = format!(".{}.", file_name(dest)?);
        let mut b = builder(&prefix);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            b.permissions(std::fs::Permissions::from_mode(0o777));
        }
        let dir = parent_of(dest);
        let tmp = b.tempdir_in(dir).map_err(write_err(dir))?;
        Ok(FolderSwap {
            dest: dest.to_path_buf(),
            tmp: Some(tmp),
            _lock: lock,
        })
    }

    /// The folder to write the files into.
    pub fn path(&self) -> &Path {
        self.tmp.as_ref().expect("not yet committed").path()
    }

    /// Swaps the finished folder in for `dest` in one step and removes what was there.
    pub fn commit(mut self) -> Result<()> {
        let tmp = self.tmp.take().expect("committed once").keep();
        let dest = &self.dest;
        let err = write_err(dest);
        sync_dir(&tmp);
        if std::fs::symlink_metadata(dest).is_err() {
            std::fs::rename(&tmp, dest).map_err(err)?;
        } else {
            let old = match exchange(&tmp, dest) {
                Ok(()) => tmp,
                Err(_) => {
                    // No atomic exchange here: move the old folder aside, then the new one in
                    // (for a moment there is no folder, but never a mixed one).
                    let old = builder(&format!(".{}.", file_name(dest)?))
                        .tempdir_in(parent_of(dest))
                        .map_err(&err)?
                        .keep();
                    std::fs::rename(dest, &old).map_err(&err)?;
                    std::fs::rename(&tmp, dest).map_err(&err)?;
                    old
                }
            };
            let _ = std::fs::remove_dir_all(&old);
        }
        sync_dir(parent_of(dest));
        Ok(())
    }
}

/// Exchanges two paths atomically (Linux `renameat2(RENAME_EXCHANGE)`).
#[cfg(all(target_os = "linux", any(target_env = "gnu", target_env = "musl")))]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| CString::new(p.as_os_str().as_bytes()).map_err(std::io::Error::other);
    let (ca, cb) = (c(a)?, c(b)?);
    // SAFETY: both are valid NUL-terminated paths that outlive the call.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(not(all(target_os = "linux", any(target_env = "gnu", target_env = "musl"))))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}

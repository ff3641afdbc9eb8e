//! The folder swap: a run folder rebuilt beside its destination and swapped in whole, carrying
//! over what the writer does not write itself.
//!
//! A swap drops only the entries its writer writes ([`Owned::ours`], e.g. a run's CSV files and
//! manifest) and the temporary files of a killed writer. Everything else in the old folder (a
//! `replay.html`, figures, a user's notes, subfolders, links) is carried over into the new folder
//! before the swap, as hard links (a copy where the file system cannot link; a link is recreated
//! as the same link, never followed), so that at every instant the user's files are in the folder
//! at `dest`: before the swap in the old one, after it in the new one. A kill while carrying
//! leaves a sibling `.<name>.XXXXXX.tmp` of links that the next writer removes, which unlinks only
//! those names. A folder that is not one of the writer's (no [`Owned::marker`]) and is not empty
//! is never replaced.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use super::lock::is_temporary;
use super::{Inputs, Lock, builder, file_name, parent_of, refuse, sync_dir, write_err};
use crate::error::{Error, Result};

/// What a writer of folders owns in the folders it writes.
#[derive(Debug, Clone, Copy)]
pub struct Owned {
    /// Whether an entry (a file, never a folder) is one the writer writes, so a swap may drop it.
    pub ours: fn(&str) -> bool,
    /// The file every folder the writer makes holds (`manifest.json`): a folder without it that
    /// holds anything not `ours` is not one of its folders.
    pub marker: &'static str,
}

impl Owned {
    /// Whether the swap drops the entry `name` (of type `ty`): the writer's own files and the
    /// temporary files of killed writers, never a folder.
    fn drops(&self, name: &str, ty: std::fs::FileType) -> bool {
        !ty.is_dir() && ((self.ours)(name) || is_temporary(name))
    }
}

/// A folder `dest` rebuilt in a fresh sibling folder and swapped in whole by
/// [`FolderSwap::commit`]; dropped uncommitted, the sibling goes and `dest` is untouched.
#[derive(Debug)]
pub(crate) struct FolderSwap {
    dest: PathBuf,
    tmp: Option<tempfile::TempDir>,
    owned: Owned,
    _lock: Lock,
}

fn read_err(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Read {
        path: path.to_path_buf(),
        source,
    }
}

/// Refuses `dest` as a folder to replace, before any work: not a folder; a folder holding an
/// input; a folder that is not one of the writer's (no marker) and holds anything but its files;
/// a folder holding a subfolder at the name of one of the writer's files.
pub(crate) fn check_out_folder(dest: &Path, inputs: &Inputs, owned: Owned) -> Result<()> {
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
    let marked = std::fs::symlink_metadata(dest.join(owned.marker)).is_ok_and(|m| m.is_file());
    for e in std::fs::read_dir(dest).map_err(read_err(dest))? {
        let e = e.map_err(read_err(dest))?;
        let name = e.file_name();
        let n = name.to_string_lossy();
        let ty = e.file_type().map_err(read_err(&e.path()))?;
        if ty.is_dir() && (owned.ours)(&n) {
            return Err(refuse(
                dest,
                format!(
                    "holds a folder {n}, where this command writes a file; refusing to replace the folder: move it or choose another output (nothing was run)"
                ),
            ));
        }
        if !marked && !owned.drops(&n, ty) {
            return Err(refuse(
                dest,
                format!(
                    "holds {n} but no {}, so it is not a folder this command wrote; refusing to replace it: move {n} or choose another output (nothing was run)",
                    owned.marker
                ),
            ));
        }
    }
    Ok(())
}

impl FolderSwap {
    /// Locks `dest` and creates its fresh sibling. Check `dest` first with
    /// [`check_out_folder`].
    pub(crate) fn begin(dest: &Path, owned: Owned) -> Result<FolderSwap> {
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
            owned,
            _lock: lock,
        })
    }

    /// The folder to write the files into.
    pub(crate) fn path(&self) -> &Path {
        self.tmp.as_ref().expect("not yet committed").path()
    }

    /// Carries over into the finished folder what the old one holds that the writer does not
    /// write, swaps it in for `dest` in one step and removes what was there. Returns the names
    /// carried over (sorted).
    pub(crate) fn commit(mut self) -> Result<Vec<String>> {
        let dest = self.dest.clone();
        let err = write_err(&dest);
        let tmp = self.tmp.take().expect("committed once");
        // Carried before the swap: a failure here leaves `dest` as it was, and the sibling goes.
        let kept = match std::fs::symlink_metadata(&dest) {
            Ok(m) if m.is_dir() => carry(&dest, tmp.path(), self.owned)?,
            _ => Vec::new(),
        };
        let tmp = tmp.keep();
        sync_dir(&tmp);
        if std::fs::symlink_metadata(&dest).is_err() {
            std::fs::rename(&tmp, &dest).map_err(err)?;
        } else {
            let old = match exchange(&tmp, &dest) {
                Ok(()) => tmp,
                Err(_) => {
                    // No atomic exchange here: move the old folder aside, then the new one in
                    // (for a moment there is no folder, but never a mixed one).
                    let old = builder(&format!(".{}.", file_name(&dest)?))
                        .tempdir_in(parent_of(&dest))
                        .map_err(&err)?
                        .keep();
                    std::fs::rename(&dest, &old).map_err(&err)?;
                    std::fs::rename(&tmp, &dest).map_err(&err)?;
                    old
                }
            };
            // An entry made in the old folder between the carrying and the swap: moved across.
            rescue(&old, &dest, self.owned);
            let _ = std::fs::remove_dir_all(&old);
        }
        sync_dir(parent_of(&dest));
        Ok(kept)
    }
}

/// Links into `to` every entry of `from` that the writer does not write and `to` does not hold.
fn carry(from: &Path, to: &Path, owned: Owned) -> Result<Vec<String>> {
    let mut kept = Vec::new();
    for e in std::fs::read_dir(from).map_err(read_err(from))? {
        let e = e.map_err(read_err(from))?;
        let name: OsString = e.file_name();
        let ty = e.file_type().map_err(read_err(&e.path()))?;
        if owned.drops(&name.to_string_lossy(), ty) {
            continue;
        }
        let target = to.join(&name);
        if std::fs::symlink_metadata(&target).is_ok() {
            continue; // written anew (not `ours`, yet written: the writer's file wins)
        }
        link_tree(&e.path(), &target).map_err(|source| Error::Write {
            path: from.join(&name),
            source: std::io::Error::new(
                source.kind(),
                format!(
                    "cannot carry it over into the new run folder ({source}); nothing was replaced: move it out and run again"
                ),
            ),
        })?;
        kept.push(name.to_string_lossy().into_owned());
    }
    kept.sort();
    Ok(kept)
}

/// `from` recreated at `to`: a folder as a folder of the same permissions holding the same
/// entries, a link as the same link, anything else hard-linked (copied where that fails).
fn link_tree(from: &Path, to: &Path) -> std::io::Result<()> {
    let m = std::fs::symlink_metadata(from)?;
    if m.is_dir() {
        std::fs::create_dir(to)?;
        for e in std::fs::read_dir(from)? {
            let e = e?;
            link_tree(&e.path(), &to.join(e.file_name()))?;
        }
        // Last, so a read-only folder can still be filled.
        return std::fs::set_permissions(to, m.permissions());
    }
    // `hard_link` links a symbolic link itself, never its target.
    match std::fs::hard_link(from, to) {
        Ok(()) => Ok(()),
        #[cfg(unix)]
        Err(_) if m.file_type().is_symlink() => {
            std::os::unix::fs::symlink(std::fs::read_link(from)?, to)
        }
        Err(_) if m.is_file() => {
            std::fs::copy(from, to)?;
            Ok(())
        }
        Err(e) => Err(e),
    }
}

/// Moves into `dest` what a user made in the old folder after it was carried over (best effort:
/// the old folder is removed next).
fn rescue(old: &Path, dest: &Path, owned: Owned) {
    let Ok(entries) = std::fs::read_dir(old) else {
        return;
    };
    for e in entries.flatten() {
        let Ok(ty) = e.file_type() else { continue };
        if owned.drops(&e.file_name().to_string_lossy(), ty) {
            continue;
        }
        let target = dest.join(e.file_name());
        if std::fs::symlink_metadata(&target).is_err() {
            let _ = std::fs::rename(e.path(), target);
        }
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

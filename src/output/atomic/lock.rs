//! The lock: one writer at a time per destination, and the cleaning of what dead writers left.

use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::Path;

use super::{RAND_LEN, TMP_SUFFIX, file_name, parent_of, write_err};
use crate::error::{Error, Result};

/// The advisory lock `.<name>.lock` beside a destination `<name>`, held while the value lives.
#[derive(Debug)]
pub(crate) struct Lock {
    file: File,
}

impl Lock {
    /// Takes the lock for `dest` (creating its folder), or fails naming the process that holds
    /// it. Holding it, removes the temporary files and folders dead writers of `dest` left.
    pub(crate) fn take(dest: &Path) -> Result<Lock> {
        let dir = parent_of(dest);
        std::fs::create_dir_all(dir).map_err(write_err(dir))?;
        let name = file_name(dest)?;
        let path = dir.join(format!(".{name}.lock"));
        let mut o = OpenOptions::new();
        o.read(true).write(true).create(true).truncate(false);
        #[cfg(unix)]
        {
            use std::os::unix::fs::OpenOptionsExt;
            o.custom_flags(libc::O_NOFOLLOW);
        }
        let mut f = o.open(&path).map_err(write_err(&path))?;
        // A held lock may be about to be let go: its writer finishing, or a copy of the
        // descriptor that a process forked at that moment holds until it execs. Look again for
        // up to 100 ms, and take the lock if it has been let go meanwhile; then name the live
        // process the file names, if any (the holder writes its pid just after taking the lock
        // and empties the file just before letting it go).
        let mut tries = 0;
        loop {
            match f.try_lock() {
                Ok(()) => break,
                Err(std::fs::TryLockError::WouldBlock) => {
                    tries += 1;
                    if tries == 50 {
                        let pid = holder(&mut f);
                        return Err(Error::Locked {
                            dest: dest.to_path_buf(),
                            pid,
                            lock: path,
                        });
                    }
                    std::thread::sleep(std::time::Duration::from_millis(2));
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(write_err(&path)(e)),
            }
        }
        f.set_len(0).map_err(write_err(&path))?;
        writeln!(f, "{}", std::process::id()).map_err(write_err(&path))?;
        clean_leftovers(dir, &name);
        Ok(Lock { file: f })
    }
}

impl Drop for Lock {
    /// Empties the file before the lock is released, so that the next writer's rival never reads
    /// this process's pid as the holder's.
    fn drop(&mut self) {
        let _ = self.file.set_len(0);
    }
}

/// The live process a held lock file names, if it names one (a writer killed holding the lock
/// before left its pid there).
fn holder(f: &mut File) -> Option<u32> {
    use std::io::Seek;
    let mut s = String::new();
    f.rewind().and_then(|_| f.read_to_string(&mut s)).ok()?;
    s.trim().parse::<u32>().ok().filter(|&pid| alive(pid))
}

/// Whether process `pid` exists (signal 0 checks without sending anything; EPERM means it
/// exists but belongs to someone else).
fn alive(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Ok(pid) = libc::pid_t::try_from(pid) else {
            return false;
        };
        // SAFETY: kill with signal 0 only checks that the process exists.
        let found = unsafe { libc::kill(pid, 0) } == 0;
        found || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// Whether `entry` is a temporary name this tool makes for destination `name`.
fn is_leftover(entry: &str, name: &str) -> bool {
    let Some(rest) = entry.strip_prefix('.').and_then(|r| r.strip_prefix(name)) else {
        return false;
    };
    if let Some(mid) = rest
        .strip_prefix('.')
        .and_then(|r| r.strip_suffix(TMP_SUFFIX))
    {
        return mid.len() == RAND_LEN && mid.bytes().all(|b| b.is_ascii_alphanumeric());
    }
    // Earlier versions' `.<name>.partial-<pid>`.
    rest.strip_prefix(".partial-")
        .is_some_and(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
}

/// Whether `entry` is a temporary name this tool makes for some destination (a temporary file
/// left inside a run folder by a writer killed there, e.g. a `replay.html` being written).
pub(super) fn is_temporary(entry: &str) -> bool {
    let Some(rest) = entry.strip_prefix('.') else {
        return false;
    };
    let name = match rest.strip_suffix(TMP_SUFFIX) {
        Some(r) => r.rsplit_once('.').map(|(name, _)| name),
        None => rest.rsplit_once(".partial-").map(|(name, _)| name),
    };
    name.is_some_and(|n| !n.is_empty() && is_leftover(entry, n))
}

/// Removes the leftovers of dead writers of `name` in `dir` (the caller holds `name`'s lock).
fn clean_leftovers(dir: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let Some(entry) = e.file_name().to_str().map(str::to_string) else {
            continue;
        };
        if !is_leftover(&entry, name) {
            continue;
        }
        let path = e.path();
        match std::fs::symlink_metadata(&path) {
            Ok(m) if m.is_dir() => {
                let _ = std::fs::remove_dir_all(&path);
            }
            Ok(_) => {
                let _ = std::fs::remove_file(&path);
            }
            Err(_) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::EXIT_BAD_INPUT;

    #[test]
    fn a_held_lock_is_an_error_naming_its_holder() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("sweep.csv");
        let _held = Lock::take(&dest).unwrap();
        match Lock::take(&dest) {
            Err(e @ Error::Locked { pid, .. }) => {
                assert_eq!(pid, Some(std::process::id()));
                let holder = format!("process {} is writing it", std::process::id());
                assert!(e.to_string().contains(&holder), "{e}");
                assert_eq!(e.exit_code(), EXIT_BAD_INPUT);
            }
            other => panic!("expected Locked, got {other:?}"),
        }
    }

    #[test]
    fn leftovers_are_only_our_own_names() {
        assert!(is_leftover(".summary.csv.aB3x9Z.tmp", "summary.csv"));
        assert!(is_leftover(".exp3.partial-1234", "exp3"));
        assert!(!is_leftover(".exp3.lock", "exp3"));
        assert!(!is_leftover(".exp3.notes.tmp", "exp3"));
        assert!(!is_leftover(".exp3x.aB3x9Z.tmp", "exp3"));
        assert!(!is_leftover("exp3.aB3x9Z.tmp", "exp3"));
        assert!(!is_leftover(".exp3.partial-", "exp3"));
        assert!(is_temporary(".replay.html.aB3x9Z.tmp"));
        assert!(is_temporary(".traces.csv.partial-12"));
        assert!(!is_temporary(".notes.tmp"));
        assert!(!is_temporary(".exp3.lock"));
        assert!(!is_temporary("..aB3x9Z.tmp"));
        assert!(!is_temporary("notes.aB3x9Z.tmp"));
    }
}

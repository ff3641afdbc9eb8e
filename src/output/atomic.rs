//! Writing files the user owns safely: whole or not at all, never onto an input, never through a
//! link this tool did not make, one writer at a time.
//!
//! Every command that writes (`run`, `check --out`, `sweep`, `merge`, `plot`, `verify`) goes
//! through this module:
//! - [`Inputs`] remembers what the command reads (by device and inode, and by canonical path), so
//!   an output that is one of them, or a folder that would be replaced and holds one, is refused
//!   before any work starts;
//! - [`OutFile`] writes a file under an unpredictable temporary name created exclusively in the
//!   destination folder (the `tempfile` crate) and renames it over the destination when whole; a
//!   destination that is a device, FIFO or socket is written through as a stream instead, and an
//!   existing regular file is replaced only if it is empty or of the kind being written (a sweep
//!   file over a sweep file, a figure over a figure);
//! - [`FolderSwap`] builds a run folder `OUT/<name>/` in a fresh sibling folder and swaps it in with
//!   one rename (Linux: `renameat2(RENAME_EXCHANGE)`, so the destination is always a whole run);
//! - [`Lock`] is the advisory lock `.<name>.lock` beside a destination, holding the writer's pid,
//!   so a second writer exits 2 naming the first; whoever holds it removes the temporary files and
//!   folders dead writers left (`.<name>.XXXXXX.tmp`, and the `.<name>.partial-<pid>` of earlier
//!   versions), and nothing else.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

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
fn parent_of(path: &Path) -> &Path {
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

/// What is at an output path now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Existing {
    /// Nothing (or a link to nothing).
    Nothing,
    /// A regular file (or a link to one, which is replaced itself, never its target).
    File,
    /// A device, FIFO or socket (possibly through a link, e.g. `/dev/stdout`): written through.
    Stream,
}

/// Classifies `path` as an output file, refusing a folder (before any work) and an existing
/// regular file that is neither empty nor starts with `kind` (what this tool writes there).
pub fn check_out_file(path: &Path, kind: &[u8]) -> Result<Existing> {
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
pub fn open_nofollow(path: &Path) -> std::io::Result<File> {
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

/// The advisory lock `.<name>.lock` beside a destination `<name>`, held while the value lives.
#[derive(Debug)]
pub struct Lock {
    file: File,
}

impl Lock {
    /// Takes the lock for `dest` (creating its folder), or fails naming the process that holds
    /// it. Holding it, removes the temporary files and folders dead writers of `dest` left.
    pub fn take(dest: &Path) -> Result<Lock> {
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

fn builder(name: &str) -> tempfile::Builder<'_, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(name).suffix(TMP_SUFFIX).rand_bytes(RAND_LEN);
    b
}

/// A new temporary file for destination `dest`, created exclusively in its folder.
pub fn temp_file(dest: &Path) -> Result<tempfile::NamedTempFile> {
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
pub struct OutFile {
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
    pub fn create(path: &Path, kind: &[u8], inputs: &Inputs, lock: bool) -> Result<OutFile> {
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

    /// Whether the destination is a stream (written as it goes, nothing renamed).
    pub fn is_stream(&self) -> bool {
        matches!(self.out, Some(Sink::Stream(_)))
    }

    /// Appends bytes.
    pub fn write(&mut self, bytes: &[u8]) -> Result<()> {
        let r = match self.out.as_mut().expect("not yet committed") {
            Sink::Temp(w) => w.write_all(bytes),
            Sink::Stream(w) => w.write_all(bytes),
        };
        r.map_err(write_err(&self.path))
    }

    /// Flushes, syncs and renames the file into place (or flushes the stream).
    pub fn commit(mut self) -> Result<()> {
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

/// Makes a rename in `dir` durable (best effort: not every file system syncs folders).
fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Writes `bytes` to `path` whole (see [`OutFile`]).
pub fn write_whole(path: &Path, bytes: &[u8], kind: &[u8], inputs: &Inputs) -> Result<()> {
    let mut f = OutFile::create(path, kind, inputs, false)?;
    f.write(bytes)?;
    f.commit()
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leftovers_are_only_our_own_names() {
        assert!(is_leftover(".summary.csv.aB3x9Z.tmp", "summary.csv"));
        assert!(is_leftover(".exp3.partial-1234", "exp3"));
        assert!(!is_leftover(".exp3.lock", "exp3"));
        assert!(!is_leftover(".exp3.notes.tmp", "exp3"));
        assert!(!is_leftover(".exp3x.aB3x9Z.tmp", "exp3"));
        assert!(!is_leftover("exp3.aB3x9Z.tmp", "exp3"));
        assert!(!is_leftover(".exp3.partial-", "exp3"));
    }
}

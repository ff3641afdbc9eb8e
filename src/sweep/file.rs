//! The sweep file on disk: rows written whole to `OUT.partial` (or streamed to a device) under
//! `OUT`'s lock and renamed to `OUT` at the end, `--resume` continuing a partial file of the same
//! sweep, and [`merge`] joining shard files into the file an unsharded run writes.

use std::io::{BufRead, Read, Seek, Write};
use std::path::{Path, PathBuf};

use super::usage;
use crate::error::{Error, Result};
use crate::output::atomic::{self, Lock};
use crate::output::{Inputs, OutFile};

/// One CSV record as bytes, quoted as the `csv` crate quotes.
pub(super) fn csv_line(fields: &[String]) -> Vec<u8> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    w.write_record(fields)
        .expect("writing to memory cannot fail");
    w.into_inner().expect("writing to memory cannot fail")
}

/// The rows already in a partial (or finished) sweep file's `bytes`: checks that it is this
/// sweep's and returns the cells done and the length of its whole rows (a last row that was not
/// written whole is cut off).
fn resume_from(path: &Path, bytes: &[u8], header: &[u8], id: &str) -> Result<(Vec<usize>, usize)> {
    let whole = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1);
    if !bytes.starts_with(header) {
        return Err(refused(
            path,
            "written by a different sweep (its header differs), so --resume does not continue it; nothing was changed",
        ));
    }
    let mut done = Vec::new();
    for (i, line) in bytes[header.len()..whole]
        .split(|b| *b == b'\n')
        .enumerate()
    {
        if line.is_empty() {
            continue;
        }
        let text = String::from_utf8_lossy(line);
        let mut fields = text.split(',');
        let (row_id, cell) = (fields.next().unwrap_or(""), fields.next().unwrap_or(""));
        if row_id != id {
            return Err(refused(
                path,
                format!(
                    "row {} is from a different sweep (sweep_id {row_id}, this sweep {id}), so --resume does not continue it; nothing was changed",
                    i + 2
                ),
            ));
        }
        done.push(cell.parse().map_err(|_| Error::Data {
            path: path.to_path_buf(),
            row: Some(i as u64 + 2),
            message: "bad cell index; --resume changed nothing".into(),
        })?);
    }
    Ok((done, whole))
}

/// What every file a sweep writes starts with (so an existing file of another kind is not
/// replaced).
pub(super) const SWEEP_KIND: &[u8] = b"sweep_id,";

/// Where a sweep's rows go: a stream written as it goes, or `OUT.partial` renamed to `OUT` at
/// the end, under `OUT`'s lock.
pub(super) enum RowSink {
    Stream(OutFile),
    Partial {
        file: std::fs::File,
        path: PathBuf,
        _lock: Lock,
    },
}

fn io_write(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Write {
        path: path.to_path_buf(),
        source,
    }
}

impl RowSink {
    /// Opens the sink for `out` before any work: refuses an input, a folder, a file of another
    /// kind or a locked destination; with `resume`, returns the cells already done.
    pub(super) fn open(
        out: &Path,
        header: &[u8],
        id: &str,
        resume: bool,
        inputs: &Inputs,
    ) -> Result<(RowSink, Vec<usize>)> {
        let partial = partial_path(out);
        inputs.check_file(out)?;
        inputs.check_file(&partial)?;
        if atomic::check_out_file(out, SWEEP_KIND)? == atomic::Existing::Stream {
            if resume {
                return Err(refused(
                    out,
                    "a device, FIFO or socket, not a file --resume can continue",
                ));
            }
            let mut f = OutFile::create(out, SWEEP_KIND, inputs, false)?;
            f.write(header)?;
            return Ok((RowSink::Stream(f), Vec::new()));
        }
        let lock = Lock::take(out)?;
        let not_ours = |p: &Path, e: std::io::Error| {
            refused(
                p,
                format!(
                    "--resume cannot open it as a regular file without following links ({e}); nothing was changed"
                ),
            )
        };
        // The file to continue: OUT.partial, or a finished OUT (moved back to OUT.partial).
        let from = if !resume {
            None
        } else if std::fs::symlink_metadata(&partial).is_ok() {
            Some(partial.clone())
        } else if std::fs::symlink_metadata(out).is_ok() {
            Some(out.to_path_buf())
        } else {
            None
        };
        if let Some(from) = from {
            let mut f = atomic::open_nofollow(&from).map_err(|e| not_ours(&from, e))?;
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).map_err(|source| Error::Read {
                path: from.clone(),
                source,
            })?;
            if bytes.len() < header.len() && header.starts_with(&bytes) {
                eprintln!(
                    "--resume: {} is empty or holds only part of its header (killed before its first row); starting from scratch",
                    from.display()
                );
            } else {
                let (done, whole) = resume_from(&from, &bytes, header, id)?;
                if from != partial {
                    std::fs::rename(&from, &partial).map_err(io_write(&partial))?;
                }
                f.set_len(whole as u64)
                    .and_then(|_| f.seek(std::io::SeekFrom::End(0)).map(|_| ()))
                    .map_err(io_write(&partial))?;
                let sink = RowSink::Partial {
                    file: f,
                    path: partial,
                    _lock: lock,
                };
                return Ok((sink, done));
            }
        }
        atomic::check_out_file(&partial, SWEEP_KIND)?;
        let mut tmp = atomic::temp_file(out)?;
        tmp.write_all(header).map_err(io_write(&partial))?;
        // The rename replaces whatever is at OUT.partial (a link itself, never its target).
        let file = tmp
            .persist(&partial)
            .map_err(|e| io_write(&partial)(e.error))?;
        let sink = RowSink::Partial {
            file,
            path: partial,
            _lock: lock,
        };
        Ok((sink, Vec::new()))
    }

    /// Appends one whole row.
    pub(super) fn write_row(&mut self, row: &[u8]) -> Result<()> {
        match self {
            RowSink::Stream(f) => f.write(row),
            RowSink::Partial { file, path, .. } => file.write_all(row).map_err(io_write(path)),
        }
    }

    /// Flushes, and renames `OUT.partial` to `out` if it is still the file written.
    pub(super) fn finish(self, out: &Path) -> Result<()> {
        match self {
            RowSink::Stream(f) => f.commit(),
            RowSink::Partial { file, path, _lock } => {
                file.sync_all().map_err(io_write(&path))?;
                #[cfg(unix)]
                {
                    use std::os::unix::fs::MetadataExt;
                    let ours = file.metadata().map_err(io_write(&path))?;
                    let now = std::fs::symlink_metadata(&path).map_err(io_write(&path))?;
                    if (ours.dev(), ours.ino()) != (now.dev(), now.ino()) {
                        return Err(refused(
                            &path,
                            format!(
                                "replaced by something else while the sweep ran; not renaming it to {}",
                                out.display()
                            ),
                        ));
                    }
                }
                std::fs::rename(&path, out).map_err(io_write(out))
            }
        }
    }
}

fn refused(path: &Path, why: impl Into<String>) -> Error {
    Error::Refused {
        path: path.to_path_buf(),
        why: why.into(),
    }
}

fn data(path: &Path, row: Option<usize>, message: impl Into<String>) -> Error {
    Error::Data {
        path: path.to_path_buf(),
        row: row.map(|r| r as u64),
        message: message.into(),
    }
}

fn partial_path(out: &Path) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(".partial");
    PathBuf::from(s)
}

/// Joins shard files into one sweep file, identical to what an unsharded run writes. Refuses
/// files from different sweeps, duplicate cells and missing cells.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<usize> {
    let inputs = Inputs::of(shards.iter().map(PathBuf::as_path));
    // Opened before reading the shards: an input, a folder or a locked file fails at once.
    let mut file = OutFile::create(out, SWEEP_KIND, &inputs, true)?;
    let mut header: Option<String> = None;
    let mut id: Option<String> = None;
    let mut total: Option<usize> = None;
    let mut rows: Vec<Option<String>> = Vec::new();
    for path in shards {
        let f = std::fs::File::open(path).map_err(|source| Error::Read {
            path: path.clone(),
            source,
        })?;
        let mut lines = std::io::BufReader::new(f).lines();
        let h = match lines.next() {
            Some(Ok(h)) => h,
            _ => {
                return Err(data(path, None, "empty, not a sweep file"));
            }
        };
        match &header {
            None => header = Some(h),
            Some(prev) if *prev != h => {
                return Err(data(
                    path,
                    Some(1),
                    format!(
                        "its columns differ from {}: shards of different sweeps",
                        shards[0].display()
                    ),
                ));
            }
            _ => {}
        }
        for (i, line) in lines.enumerate() {
            let line = line.map_err(|source| Error::Read {
                path: path.clone(),
                source,
            })?;
            let row = i + 2;
            let mut fields = line.splitn(4, ',');
            let (row_id, cell, cells) = (
                fields.next().unwrap_or(""),
                fields.next().unwrap_or(""),
                fields.next().unwrap_or(""),
            );
            let bad = |what: &str| data(path, Some(row), what);
            match &id {
                None => id = Some(row_id.to_string()),
                Some(prev) if prev != row_id => {
                    return Err(data(
                        path,
                        Some(row),
                        format!(
                            "from sweep {row_id}, but {} is from sweep {prev}: shards of different sweeps",
                            shards[0].display()
                        ),
                    ));
                }
                _ => {}
            }
            let cell: usize = cell.parse().map_err(|_| bad("bad cell index"))?;
            let cells: usize = cells.parse().map_err(|_| bad("bad cell count"))?;
            if *total.get_or_insert(cells) != cells || cell >= cells {
                return Err(bad("inconsistent cell count"));
            }
            rows.resize(cells, None);
            if rows[cell].is_some() {
                return Err(bad(&format!(
                    "cell {cell} appears twice (the same shard given twice?)"
                )));
            }
            rows[cell] = Some(line);
        }
    }
    let header = header.ok_or_else(|| Error::flag("--merge", "--merge: no shard files given"))?;
    let missing: Vec<String> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_none())
        .map(|(i, _)| i.to_string())
        .collect();
    if rows.is_empty() || !missing.is_empty() {
        return Err(usage(format!(
            "cells missing from the shards: {} (a shard not given, or not finished)",
            if missing.is_empty() {
                "all".to_string()
            } else {
                missing.join(", ")
            }
        )));
    }
    let mut text = header;
    text.push('\n');
    for r in rows.iter().flatten() {
        text.push_str(r);
        text.push('\n');
    }
    file.write(text.as_bytes())?;
    file.commit()?;
    Ok(rows.len())
}

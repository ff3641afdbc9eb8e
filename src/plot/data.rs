//! Reading a run folder back: the scenario it ran (`scenario.toml`) and the CSV files that `run`
//! wrote, checked for completeness so that a truncated or hand-edited file is an error naming the
//! file and row.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::model::Scenario;

#[derive(Debug, Deserialize)]
struct SummaryRec {
    trial: u32,
    agent: String,
    role: String,
    outcome: String,
    #[serde(default)]
    reached: String,
    #[serde(default)]
    final_x: Option<f64>,
    #[serde(default)]
    final_y: Option<f64>,
    #[serde(default)]
    min_danger_distance: Option<f64>,
    #[serde(default)]
    halted_t: Option<f64>,
}

/// What became of one agent in one trial (from `summary.csv`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AgentOutcome {
    /// `harmed`, `intercepted`, `reached`, `safe`, …
    pub outcome: String,
    /// The location it ended halted at (empty: none).
    pub reached: String,
    /// Where it ended, m.
    pub end: Option<(f64, f64)>,
    /// When a human was halted (intercepted or blocked), s.
    pub halted_t: Option<f64>,
    /// Its closest approach to a dangerous location, m (none in a file without the column).
    pub min_danger_distance: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct TraceRec {
    trial: u32,
    tick: u64,
    agent: String,
    x: f64,
    y: f64,
    heading: f64,
    state: String,
}

/// One row of `dq.csv`.
#[derive(Debug, Clone, Deserialize)]
pub struct DqRec {
    /// Trial.
    pub trial: u32,
    /// Cycle.
    pub cycle: u32,
    /// Time, s.
    pub t: f64,
    /// Δq.
    pub dq: f64,
    /// Whether it was enforced.
    pub enforced: bool,
    /// The best alternative's label (enforced only when `enforced`).
    pub best: String,
    /// The robot's target after the cycle (empty when it holds its position).
    pub target_x: Option<f64>,
    /// The robot's target after the cycle.
    pub target_y: Option<f64>,
    /// The justification.
    pub justification: String,
    /// The law the cycle rests on (`law1` … `law3`, `none`; empty in files without the column).
    #[serde(default)]
    pub law: String,
}

/// One row of `alternatives.csv`.
#[derive(Debug, Clone, Deserialize)]
pub struct AltRec {
    /// Trial.
    pub trial: u32,
    /// Cycle.
    pub cycle: u32,
    /// Index in generation order.
    pub index: usize,
    /// Label.
    pub label: String,
    /// Target, m.
    pub x: f64,
    /// Target, m.
    pub y: f64,
    /// Predicted robot final position.
    pub robot_final_x: f64,
    /// Predicted robot final position.
    pub robot_final_y: f64,
    /// Humans in danger.
    pub humans_in_danger: usize,
    /// The robot's value, q_e.
    pub q_e: f64,
    /// The humans' value, q_h (their sum).
    pub q_h: f64,
    /// Total value.
    pub q_t: f64,
    /// Predicted final human positions (name, x, y), in scenario order: the
    /// `<name>_final_x`, `<name>_final_y` columns.
    #[serde(skip)]
    pub humans_final: Vec<(String, f64, f64)>,
}

impl AltRec {
    /// Predicted final human positions (name, x, y), in scenario order.
    pub fn humans_final(&self) -> Vec<(String, f64, f64)> {
        self.humans_final.clone()
    }
}

/// `alternatives.csv`'s rows, each with its humans' predicted final positions read from the
/// `<name>_final_x`, `<name>_final_y` columns of the scenario's humans (an error naming the file
/// when a column is missing or a value is not a number).
fn read_alternatives(
    path: &Path,
    humans: &[&str],
    keep: &dyn Fn(u32) -> bool,
    last_kept: Option<u32>,
) -> Result<(Vec<AltRec>, LastRow)> {
    let mut r = open_csv(path)?;
    let headers = r.headers().map_err(|e| csv_err(path, e))?.clone();
    let mut columns = Vec::with_capacity(humans.len());
    for h in humans {
        let col = |axis: &str| {
            let name = format!("{h}_final_{axis}");
            headers.iter().position(|c| c == name).ok_or_else(|| {
                data_err(
                    path,
                    Some(1),
                    format!("no column `{name}` (the scenario has a human `{h}`)"),
                )
            })
        };
        columns.push((h.to_string(), col("x")?, col("y")?));
    }
    let mut out = Vec::new();
    let mut last = None;
    for rec in r.records() {
        let rec = rec.map_err(|e| csv_err(path, e))?;
        let row = rec.position().map(|p| p.line());
        let whole = |k: usize| rec.get(k).and_then(|f| f.parse::<u32>().ok());
        let Some(trial) = whole(0) else {
            return Err(data_err(path, row, "the trial is not a whole number"));
        };
        // Past the trials kept (the file is in trial order): only its last row is still read.
        if last_kept.is_none_or(|k| trial > k) {
            return Ok((out, last_row(path, headers.len())?));
        }
        last = whole(1).map(|c| (trial, c));
        if !keep(trial) {
            continue;
        }
        let mut a: AltRec = rec
            .deserialize(Some(&headers))
            .map_err(|e| csv_err(path, e))?;
        let number = |i: usize| {
            rec[i].parse::<f64>().map_err(|_| {
                data_err(
                    path,
                    row,
                    format!("`{}` is not a number ({})", &rec[i], &headers[i]),
                )
            })
        };
        for (name, x, y) in &columns {
            a.humans_final
                .push((name.clone(), number(*x)?, number(*y)?));
        }
        out.push(a);
    }
    Ok((out, last))
}

/// The (trial, cycle) of the last row of the CSV file at `path`, read from the file's end;
/// `None` when that row does not have `fields` fields or does not start with two whole numbers
/// (a truncated file).
fn last_row(path: &Path, fields: usize) -> Result<LastRow> {
    use std::io::{Read, Seek, SeekFrom};
    let read_err = |source| Error::Read {
        path: path.to_path_buf(),
        source,
    };
    let mut f = std::fs::File::open(path).map_err(read_err)?;
    let len = f.metadata().map_err(read_err)?.len();
    // Far more than a row, so that the last row is whole in it.
    let from = len.saturating_sub(1 << 16);
    f.seek(SeekFrom::Start(from)).map_err(read_err)?;
    let mut tail = Vec::new();
    f.read_to_end(&mut tail).map_err(read_err)?;
    let body = tail.strip_suffix(b"\n").unwrap_or(&tail);
    let Some(start) = body.iter().rposition(|b| *b == b'\n').map(|i| i + 1) else {
        return Ok(None);
    };
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(&body[start..]);
    let mut rec = csv::ByteRecord::new();
    if !r.read_byte_record(&mut rec).unwrap_or(false) || rec.len() != fields {
        return Ok(None);
    }
    let whole = |k: usize| std::str::from_utf8(rec.get(k)?).ok()?.parse::<u32>().ok();
    Ok(whole(0).zip(whole(1)))
}

/// A run folder read back.
#[derive(Debug, Clone)]
pub struct RunData {
    /// The folder.
    pub dir: PathBuf,
    /// The scenario it ran, resolved (its `scenario.toml`), with the run's seed and trial count.
    pub scenario: Scenario,
    /// Per trial, per agent (robot first, then humans in file order): the position at every
    /// traced tick (every tick unless the run thinned its traces; see
    /// [`RunConfig::traced_ticks`](crate::model::RunConfig::traced_ticks)).
    pub traces: Vec<Vec<Vec<(f64, f64)>>>,
    /// Per trial, per agent: the heading (degrees) at every traced tick, as `traces`.
    pub headings: Vec<Vec<Vec<f64>>>,
    /// Per trial, per agent: (trace row, index into `state_names`) at each change of state,
    /// from the first row on, for the trials whose traces were read.
    pub states: Vec<Vec<Vec<[usize; 2]>>>,
    /// The state names the indices of `states` refer to: the schema's
    /// (`output::schema::STATES`) first, then any other a file holds, in
    /// order of appearance (so an older or newer run still reads).
    pub state_names: Vec<String>,
    /// Per trial: its Δq history.
    pub dq: Vec<Vec<DqRec>>,
    /// Every alternative of every cycle, in file order.
    pub alternatives: Vec<AltRec>,
    /// Per trial: how many humans were not harmed (from `summary.csv`).
    pub humans_saved: Vec<usize>,
    /// Per trial, per agent (robot first): what became of it (from `summary.csv`).
    pub outcomes: Vec<Vec<AgentOutcome>>,
}

impl RunData {
    /// The scenario's agent names, robot first.
    pub fn agents(&self) -> Vec<&str> {
        self.scenario.agent_names().collect()
    }

    /// The index into a trace of the row at layer cycle `cycle` (every cycle's tick is traced).
    pub fn trace_index(&self, cycle: usize) -> usize {
        let run = &self.scenario.run;
        (cycle as u64 * run.ticks_per_cycle() / run.trace_every()) as usize
    }
}

fn data_err(path: &Path, row: Option<u64>, message: impl Into<String>) -> Error {
    Error::Data {
        path: path.to_path_buf(),
        row,
        message: message.into(),
    }
}

fn csv_err(path: &Path, e: csv::Error) -> Error {
    let row = e.position().map(|p| p.line());
    let message = match e.kind() {
        csv::ErrorKind::Deserialize { err, .. } => err.to_string(),
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => {
            format!(
                "found {len} fields, expected {expected_len} (is the file truncated or edited?)"
            )
        }
        _ => e.to_string(),
    };
    data_err(path, row, message)
}

/// The CSV file at `path`, opened with its header; a read error names the file.
fn open_csv(path: &Path) -> Result<csv::Reader<std::fs::File>> {
    csv::Reader::from_path(path).map_err(|e| match e.kind() {
        csv::ErrorKind::Io(_) => Error::Read {
            path: path.to_path_buf(),
            source: std::io::Error::other(e.to_string()),
        },
        _ => csv_err(path, e),
    })
}

/// Every row of the CSV file at `path` as a `T` (matched to the header by name; extra columns are
/// ignored), or an error naming the file and row.
pub fn records<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Vec<T>> {
    let mut r = open_csv(path)?;
    r.deserialize()
        .map(|row| row.map_err(|e| csv_err(path, e)))
        .collect()
}

/// Rows kept, each with its index among all rows, and the (trial, cycle) of the last row.
/// The (trial, cycle) of a file's last row, whether kept or not.
type LastRow = Option<(u32, u32)>;

type Kept<T> = (Vec<(u64, T)>, LastRow);

/// The rows of the CSV file at `path` (trial first) whose trial `keep` accepts, each with its
/// index among all rows, deserialised as `T`; and the (trial, cycle) of the last row when the
/// second column is a cycle. Rows of other trials are skipped without being deserialised.
///
/// `run` writes its files in trial order, so once a row is past `last_kept` (the last trial
/// kept) the rest of the file is not read (a large run's traces are gigabytes; the trials
/// drawn are its first); `last` is then `None`.
fn records_of<T: for<'de> Deserialize<'de>>(
    path: &Path,
    keep: &dyn Fn(u32) -> bool,
    last_kept: Option<u32>,
) -> Result<Kept<T>> {
    let mut r = open_csv(path)?;
    let headers = r.byte_headers().map_err(|e| csv_err(path, e))?.clone();
    let mut out = Vec::new();
    let mut last = None;
    let mut rec = csv::ByteRecord::new();
    let mut i = 0u64;
    loop {
        match r.read_byte_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(csv_err(path, e)),
        }
        let num = |k: usize| {
            rec.get(k)
                .and_then(|f| std::str::from_utf8(f).ok())
                .and_then(|f| f.parse::<u32>().ok())
        };
        let Some(trial) = num(0) else {
            return Err(data_err(
                path,
                Some(i + 2),
                "the trial is not a whole number",
            ));
        };
        if last_kept.is_none_or(|k| trial > k) {
            last = None;
            break;
        }
        last = num(1).map(|c| (trial, c));
        if keep(trial) {
            let t: T = rec
                .deserialize(Some(&headers))
                .map_err(|e| csv_err(path, e))?;
            out.push((i, t));
        }
        i += 1;
    }
    Ok((out, last))
}

/// The entry of `per_trial` for `trial`, or an error naming the row when the manifest has no such
/// trial.
fn trial_slot<'a, T>(
    per_trial: &'a mut [T],
    trial: u32,
    path: &Path,
    row: Option<u64>,
) -> Result<&'a mut T> {
    let trials = per_trial.len();
    per_trial.get_mut(trial as usize).ok_or_else(|| {
        data_err(
            path,
            row,
            format!("trial {trial} but the manifest says {trials} trials"),
        )
    })
}

/// Whether `dir` holds a run (its manifest).
pub fn is_run_dir(dir: &Path) -> bool {
    dir.join("manifest.json").is_file()
}

/// The scenario a run folder ran: its `scenario.toml`, validated as any scenario file is, or,
/// where that file is gone, the same scenario as `manifest.json` records it (in the file's
/// schema), validated the same way.
fn read_scenario(dir: &Path) -> Result<Scenario> {
    let spath = dir.join("scenario.toml");
    if spath.is_file() {
        return Ok(crate::scenario::load(&spath)?.scenario);
    }
    let mpath = dir.join("manifest.json");
    let bytes = std::fs::read(&mpath).map_err(|source| Error::Read {
        path: mpath.clone(),
        source,
    })?;
    let manifest: serde_json::Value = serde_json::from_slice(&bytes)
        .map_err(|e| data_err(&mpath, Some(e.line() as u64), e.to_string()))?;
    let old = |why: String| {
        data_err(
            &mpath,
            None,
            format!(
                "the folder has no scenario.toml and the manifest's scenario cannot be read \
                 ({why}); was it written by an older version? Run its scenario file again"
            ),
        )
    };
    let table = manifest
        .get("scenario")
        .and_then(toml_value)
        .ok_or_else(|| old("no `scenario` table".into()))?;
    let text = toml::to_string(&table).map_err(|e| old(e.to_string()))?;
    // The text is made here, so its lines and columns would mean nothing to the user: the key
    // says where in the manifest's scenario the problem is.
    Scenario::from_toml(&text, &mpath).map_err(|e| {
        old(match e.key {
            Some(key) => format!("its `scenario.{key}`: {}", e.message),
            None => e.message,
        })
    })
}

/// A JSON value as TOML, its nulls (absent values) left out; `None` for a bare null.
fn toml_value(v: &serde_json::Value) -> Option<toml::Value> {
    use serde_json::Value as J;
    Some(match v {
        J::Null => return None,
        J::Bool(b) => toml::Value::Boolean(*b),
        J::Number(n) => match n.as_i64() {
            Some(i) => toml::Value::Integer(i),
            None => toml::Value::Float(n.as_f64()?),
        },
        J::String(s) => toml::Value::String(s.clone()),
        J::Array(a) => toml::Value::Array(a.iter().filter_map(toml_value).collect()),
        J::Object(o) => toml::Value::Table(
            o.iter()
                .filter_map(|(k, v)| Some((k.clone(), toml_value(v)?)))
                .collect(),
        ),
    })
}

/// Reads one run folder.
pub fn read(dir: &Path) -> Result<RunData> {
    read_some(dir, &|_| true)
}

/// Reads one run folder, keeping the traces and alternatives of the trials `keep` accepts only
/// (the others' traces are empty and their alternatives left out; their Δq histories and
/// outcomes are read whole), so that plotting a few trials of a large run reads the large files
/// without deserialising most of their rows.
pub fn read_some(dir: &Path, keep: &dyn Fn(u32) -> bool) -> Result<RunData> {
    let mpath = dir.join("manifest.json");
    if !mpath.is_file() {
        return Err(data_err(
            dir,
            None,
            "no run files here (manifest.json is missing): give a folder that `ethical-layer run` wrote",
        ));
    }
    let scenario = read_scenario(dir)?;
    if !dir.join("traces.csv").exists() && dir.join("summary.csv").is_file() {
        return Err(data_err(
            dir,
            None,
            "a summaries-only run (run --traces none) holds summary.csv alone: run the scenario \
             again without --traces none to plot or replay it",
        ));
    }
    let names: Vec<&str> = scenario.agent_names().collect();
    let trials = scenario.run.trials as usize;
    let traced = scenario.run.traced_ticks();
    let ticks = traced.len();

    let tpath = dir.join("traces.csv");
    let mut traces: Vec<Vec<Vec<(f64, f64)>>> = (0..trials as u32)
        .map(|k| {
            let cap = if keep(k) { ticks } else { 0 };
            vec![Vec::with_capacity(cap); names.len()]
        })
        .collect();
    let mut headings: Vec<Vec<Vec<f64>>> = traces
        .iter()
        .map(|t| t.iter().map(|a| Vec::with_capacity(a.capacity())).collect())
        .collect();
    let mut states: Vec<Vec<Vec<[usize; 2]>>> = vec![vec![Vec::new(); names.len()]; trials];
    let mut state_names: Vec<String> = crate::output::schema::STATES
        .iter()
        .map(|s| s.to_string())
        .collect();
    let last_kept = (0..trials as u32).rfind(|k| keep(*k));
    let (rows, _) = records_of::<TraceRec>(&tpath, keep, last_kept)?;
    for (i, rec) in rows {
        let row = Some(i + 2);
        let Some(a) = names.iter().position(|n| *n == rec.agent) else {
            return Err(data_err(
                &tpath,
                row,
                format!("unknown agent `{}`", rec.agent),
            ));
        };
        let t = trial_slot(&mut traces, rec.trial, &tpath, row)?;
        let expected = traced.get(t[a].len()).copied();
        if Some(rec.tick) != expected {
            return Err(data_err(
                &tpath,
                row,
                match expected {
                    Some(e) => format!(
                        "tick {} of {} in trial {} is out of order (expected tick {e})",
                        rec.tick, rec.agent, rec.trial
                    ),
                    None => format!(
                        "tick {} of {} in trial {} is past the end of the trial",
                        rec.tick, rec.agent, rec.trial
                    ),
                },
            ));
        }
        let row_index = t[a].len();
        t[a].push((rec.x, rec.y));
        let k = rec.trial as usize;
        headings[k][a].push(rec.heading);
        let s = match state_names.iter().position(|s| *s == rec.state) {
            Some(s) => s,
            None => {
                state_names.push(rec.state);
                state_names.len() - 1
            }
        };
        let runs = &mut states[k][a];
        if runs.last().is_none_or(|r| r[1] != s) {
            runs.push([row_index, s]);
        }
    }
    for (k, t) in traces.iter().enumerate() {
        if !keep(k as u32) {
            continue;
        }
        for (a, pts) in t.iter().enumerate() {
            if pts.len() != ticks {
                return Err(data_err(
                    &tpath,
                    None,
                    format!(
                        "trial {k} has {} ticks of {}, expected {ticks}: the file is truncated",
                        pts.len(),
                        names[a]
                    ),
                ));
            }
        }
    }

    let dpath = dir.join("dq.csv");
    let mut dq = vec![Vec::new(); trials];
    for (i, rec) in records::<DqRec>(&dpath)?.into_iter().enumerate() {
        let d = trial_slot(&mut dq, rec.trial, &dpath, Some(i as u64 + 2))?;
        d.push(rec);
    }
    let cycles = dq.first().map_or(0, Vec::len);
    if let Some(k) = dq.iter().position(|d| d.len() != cycles || d.is_empty()) {
        return Err(data_err(
            &dpath,
            None,
            format!(
                "trial {k} has {} cycles, trial 0 has {cycles}: the file is truncated",
                dq[k].len()
            ),
        ));
    }
    let apath = dir.join("alternatives.csv");
    let (alternatives, last) = read_alternatives(&apath, &names[1..], keep, last_kept)?;
    let (last_trial, last_cycle) = (trials as u32 - 1, cycles as u32 - 1);
    if last != Some((last_trial, last_cycle)) {
        return Err(data_err(
            &apath,
            None,
            format!(
                "no alternatives for trial {last_trial}, cycle {last_cycle}: the file is truncated"
            ),
        ));
    }
    let spath = dir.join("summary.csv");
    let mut humans_saved = vec![0; trials];
    let mut outcomes = vec![vec![AgentOutcome::default(); names.len()]; trials];
    let mut rows_of = vec![0usize; trials];
    for (i, rec) in records::<SummaryRec>(&spath)?.into_iter().enumerate() {
        let row = Some(i as u64 + 2);
        let n = trial_slot(&mut humans_saved, rec.trial, &spath, row)?;
        *n += usize::from(rec.role == "human" && rec.outcome != "harmed");
        let Some(a) = names.iter().position(|n| *n == rec.agent) else {
            return Err(data_err(
                &spath,
                row,
                format!("unknown agent `{}`", rec.agent),
            ));
        };
        rows_of[rec.trial as usize] += 1;
        outcomes[rec.trial as usize][a] = AgentOutcome {
            outcome: rec.outcome,
            reached: rec.reached,
            end: rec.final_x.zip(rec.final_y),
            halted_t: rec.halted_t,
            min_danger_distance: rec.min_danger_distance,
        };
    }
    if let Some(k) = rows_of.iter().position(|&n| n != names.len()) {
        return Err(data_err(
            &spath,
            None,
            format!(
                "trial {k} has {} rows, expected one per agent ({}): the file is truncated",
                rows_of[k],
                names.join(", ")
            ),
        ));
    }
    Ok(RunData {
        dir: dir.to_path_buf(),
        scenario,
        traces,
        headings,
        states,
        state_names,
        dq,
        alternatives,
        humans_saved,
        outcomes,
    })
}

/// Expands the given folders: a run folder as itself, a folder of run folders as each of them
/// (sorted by name).
pub fn expand(dirs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for d in dirs {
        if !d.is_dir() {
            return Err(Error::Read {
                path: d.clone(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such folder"),
            });
        }
        if is_run_dir(d) {
            out.push(d.clone());
            continue;
        }
        let mut runs: Vec<PathBuf> = std::fs::read_dir(d)
            .map_err(|source| Error::Read {
                path: d.clone(),
                source,
            })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| is_run_dir(p))
            .collect();
        runs.sort();
        if runs.is_empty() {
            return Err(data_err(
                d,
                None,
                "no run files here: neither manifest.json nor folders holding one",
            ));
        }
        out.extend(runs);
    }
    Ok(out)
}

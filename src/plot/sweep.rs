//! Sweep figures: one outcome's rate against one swept key, a line per combination of the other
//! swept keys, with the 95 % Wilson intervals the sweep wrote.
//!
//! The CSV is the one `sweep` (or `merge`) wrote: the swept keys are the columns between
//! `scenario` and `trials`, and every outcome `O` has the columns `O`, `O.rate`, `O.lo`, `O.hi`.
//! It names each cell's scenario but not its file; the figure reads what it needs of a scenario
//! (its humans' speeds, its plan length, whether it is one of the paper's experiments) from the
//! file of that name found beside or above the CSV ([`find_scenario`]).

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{Error, Result};
use crate::model::Scenario;

/// One point of a series: the swept value, the count, the trials and the rate's interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Point {
    /// The swept key's value.
    pub x: f64,
    /// Trials with the outcome.
    pub count: u64,
    /// Trials in the cell.
    pub trials: u64,
    /// count / trials.
    pub rate: f64,
    /// Lower end of the 95 % Wilson interval.
    pub lo: f64,
    /// Upper end of the 95 % Wilson interval.
    pub hi: f64,
}

/// The values of some swept keys in a cell: (key, value as written).
pub(crate) type Cell = Vec<(String, String)>;

/// What a sweep figure shows.
#[derive(Debug, Clone)]
pub(crate) struct SweepFigure {
    /// The sweep's name (from the file name).
    pub name: String,
    /// The sweep file's name ("paper_sensitivity.csv"), without its folder.
    pub file: String,
    /// The swept key on the x axis.
    pub x: String,
    /// The outcome column (e.g. `humans_harmed.0`).
    pub y: String,
    /// Series: the values of the `by` keys (key, value as written), and the points in order of x.
    pub series: Vec<(Cell, Vec<Point>)>,
    /// Keys held fixed in this figure, with their single value.
    pub fixed: Vec<(String, String)>,
    /// The scenarios of the cells drawn, by name, each with its file's name and contents where
    /// [`find_scenario`] found it.
    pub scenarios: Vec<(String, Option<(String, Scenario)>)>,
}

impl SweepFigure {
    /// Every swept value of x over the whole figure, in order.
    pub(crate) fn xs(&self) -> Vec<f64> {
        let mut xs: Vec<f64> = self
            .series
            .iter()
            .flat_map(|(_, p)| p.iter().map(|p| p.x))
            .collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        xs
    }

    /// The trials a cell ran: "200 trials a cell", "5–20 trials a cell".
    pub(crate) fn trials_text(&self) -> String {
        let trials = self
            .series
            .iter()
            .flat_map(|(_, p)| p.iter().map(|p| p.trials));
        let (lo, hi) = trials.fold((u64::MAX, 0), |(lo, hi), t| (lo.min(t), hi.max(t)));
        match (lo, hi) {
            (u64::MAX, _) => "0 trials a cell".to_string(),
            _ if lo == hi => format!("{lo} trials a cell"),
            _ => format!("{lo}–{hi} trials a cell"),
        }
    }
    /// The scenario named `name`, where its file was found.
    pub(crate) fn scenario(&self, name: &str) -> Option<&Scenario> {
        self.found(name).map(|(_, s)| s)
    }

    /// The file's name and the scenario named `name`, where its file was found.
    pub(crate) fn found(&self, name: &str) -> Option<(&str, &Scenario)> {
        self.scenarios
            .iter()
            .find(|(n, _)| n == name)
            .and_then(|(_, f)| f.as_ref())
            .map(|(file, s)| (file.as_str(), s))
    }
}

/// The file of the scenario `name` that a sweep CSV `csv` ran: `NAME.toml` or
/// `scenarios/NAME.toml` in the CSV's folder or the nearest folder above it that has one (as
/// `results/paper/x.csv` finds the project's `scenarios/`), else in the current folder; only a
/// file that loads and names that scenario. Returns the file's name (not its folder, which a
/// figure must not depend on) and the scenario.
pub(crate) fn find_scenario(csv: &Path, name: &str) -> Option<(String, Scenario)> {
    let file = format!("{name}.toml");
    let dir = csv.parent().unwrap_or(Path::new(""));
    let roots = dir.ancestors().chain(std::iter::once(Path::new("")));
    for root in roots {
        for candidate in [root.join(&file), root.join("scenarios").join(&file)] {
            if !candidate.is_file() {
                continue;
            }
            match crate::scenario::load(&candidate) {
                Ok(l) if l.scenario.name == name => return Some((file, l.scenario)),
                _ => {}
            }
        }
    }
    None
}

fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::Data {
        path: path.to_path_buf(),
        row: None,
        message: message.into(),
    }
}

/// Reads a sweep CSV and groups the rates of outcome `y` against swept key `x`. `by` names the
/// keys that tell the series apart; by default every other swept key (and the scenario) that
/// takes more than one value. `filters` keeps only the cells whose key has the value given
/// (compared as written in the CSV).
pub(crate) fn read(
    path: &Path,
    x: &str,
    y: &str,
    by: Option<&[String]>,
    filters: &[(String, String)],
) -> Result<SweepFigure> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| bad(path, e.to_string()))?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| bad(path, e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let col = |name: &str| header.iter().position(|h| h == name);
    let (Some(scenario), Some(trials)) = (col("scenario"), col("trials")) else {
        return Err(bad(
            path,
            "not a sweep file: expected the columns `scenario` and `trials`",
        ));
    };
    let swept: Vec<String> = header[scenario + 1..trials].to_vec();
    let Some(xi) = col(x).filter(|_| swept.iter().any(|s| s == x)) else {
        return Err(bad(
            path,
            format!(
                "`{x}` is not a swept key of this sweep; it sweeps {}",
                list(&swept)
            ),
        ));
    };
    let outcomes: Vec<String> = header
        .iter()
        .filter_map(|h| h.strip_suffix(".rate").map(str::to_string))
        .collect();
    let cols = [
        y.to_string(),
        format!("{y}.rate"),
        format!("{y}.lo"),
        format!("{y}.hi"),
    ];
    let ys: Vec<usize> = cols.iter().filter_map(|c| col(c)).collect();
    if ys.len() != 4 {
        return Err(bad(
            path,
            format!("no outcome `{y}` in this sweep; it has {}", list(&outcomes)),
        ));
    }
    let mut rows: Vec<csv::StringRecord> = reader
        .records()
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| bad(path, e.to_string()))?;
    if rows.is_empty() {
        return Err(bad(path, "the sweep has no rows"));
    }
    for (key, value) in filters {
        let Some(i) = col(key).filter(|_| key == "scenario" || swept.contains(key)) else {
            return Err(bad(
                path,
                format!(
                    "--where {key}: expected `scenario` or a swept key: {}",
                    list(&swept)
                ),
            ));
        };
        let values: std::collections::BTreeSet<&str> = rows.iter().map(|r| &r[i]).collect();
        if !values.contains(value.as_str()) {
            let values: Vec<String> = values.iter().map(|v| v.to_string()).collect();
            return Err(bad(
                path,
                format!(
                    "--where {key}={value}: no such cell; it takes {}",
                    list(&values)
                ),
            ));
        }
        rows.retain(|r| &r[i] == value);
    }
    // Keys that vary, besides x: the scenario and the other swept keys.
    let mut keys: Vec<(String, usize)> = vec![("scenario".to_string(), scenario)];
    keys.extend(
        swept
            .iter()
            .filter(|s| *s != x)
            .map(|s| (s.clone(), col(s).expect("a header column"))),
    );
    let varies = |i: usize| rows.iter().any(|r| r[i] != rows[0][i]);
    let by: Vec<(String, usize)> = match by {
        None => keys.iter().filter(|(_, i)| varies(*i)).cloned().collect(),
        Some(names) => names
            .iter()
            .map(|n| {
                keys.iter().find(|(k, _)| k == n).cloned().ok_or_else(|| {
                    bad(
                        path,
                        format!(
                            "--by `{n}`: expected the scenario or a swept key other than `{x}`: {}",
                            list(&keys.iter().map(|k| k.0.clone()).collect::<Vec<_>>())
                        ),
                    )
                })
            })
            .collect::<Result<_>>()?,
    };
    let fixed: Vec<(String, String)> = keys
        .iter()
        .filter(|(k, i)| !varies(*i) && !by.iter().any(|(b, _)| b == k))
        .map(|(k, i)| (k.clone(), rows[0][*i].to_string()))
        .collect();
    let num = |row: &csv::StringRecord, i: usize, what: &str| -> Result<f64> {
        row[i].parse::<f64>().map_err(|_| {
            bad(
                path,
                format!(
                    "{what} `{}` in column `{}` is not a number",
                    &row[i], header[i]
                ),
            )
        })
    };
    let mut groups: BTreeMap<Vec<(String, String)>, Vec<Point>> = BTreeMap::new();
    let mut order: Vec<Vec<(String, String)>> = Vec::new();
    for row in &rows {
        let label: Vec<(String, String)> = by
            .iter()
            .map(|(k, i)| (k.clone(), row[*i].to_string()))
            .collect();
        let point = Point {
            x: num(row, xi, "the swept value")?,
            count: num(row, ys[0], "the count")? as u64,
            trials: num(row, trials, "the trials")? as u64,
            rate: num(row, ys[1], "the rate")?,
            lo: num(row, ys[2], "the interval")?,
            hi: num(row, ys[3], "the interval")?,
        };
        if !groups.contains_key(&label) {
            order.push(label.clone());
        }
        groups.entry(label).or_default().push(point);
    }
    // Series in order of their values: numerically where every value of a key is a number
    // ("5, 10, 20", not "10, 20, 5"), else in the order the sweep ran them (the sweep file's),
    // key by key. (Deciding per pair would make the order circular where a key mixes numbers
    // and words, which `sort_by` may reject.)
    let mut first: Vec<Vec<String>> = vec![Vec::new(); by.len()];
    for label in &order {
        for (seen, (_, v)) in first.iter_mut().zip(label) {
            if !seen.contains(v) {
                seen.push(v.clone());
            }
        }
    }
    let numeric: Vec<bool> = first
        .iter()
        .map(|seen| seen.iter().all(|v| v.parse::<f64>().is_ok()))
        .collect();
    order.sort_by(|a, b| {
        a.iter()
            .zip(b)
            .zip(first.iter().zip(&numeric))
            .map(|(((_, u), (_, v)), (seen, numeric))| {
                match (*numeric, u.parse::<f64>(), v.parse::<f64>()) {
                    (true, Ok(x), Ok(y)) => x.total_cmp(&y),
                    _ => {
                        let rank = |w: &String| seen.iter().position(|s| s == w);
                        rank(u).cmp(&rank(v))
                    }
                }
            })
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut series = Vec::new();
    for label in order {
        let mut points = groups.remove(&label).expect("grouped");
        points.sort_by(|a, b| a.x.total_cmp(&b.x));
        if let Some(w) = points.windows(2).find(|w| w[0].x == w[1].x) {
            let others: Vec<&str> = keys
                .iter()
                .filter(|(k, i)| varies(*i) && !by.iter().any(|(b, _)| b == k))
                .map(|(k, _)| k.as_str())
                .collect();
            return Err(bad(
                path,
                format!(
                    "several cells at {x} = {} in one series; tell them apart with --by {}",
                    w[0].x,
                    others.join(",")
                ),
            ));
        }
        series.push((label, points));
    }
    let name = path
        .file_stem()
        .map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
    let file = path
        .file_name()
        .map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
    let mut names: Vec<&str> = rows.iter().map(|r| &r[scenario]).collect();
    names.sort_unstable();
    names.dedup();
    let scenarios = names
        .into_iter()
        .map(|n| (n.to_string(), find_scenario(path, n)))
        .collect();
    Ok(SweepFigure {
        name,
        file,
        x: x.to_string(),
        y: y.to_string(),
        series,
        fixed,
        scenarios,
    })
}

/// A value as written, as a number reads ("5" for "5.0", "0" for "0.0": the shortest form that
/// reads back as the same number, as the axes write it); words as they are. The one formatter of
/// a swept value in every caption, legend and note.
pub(crate) fn number(v: &str) -> String {
    v.parse::<f64>()
        .map_or_else(|_| v.to_string(), |n| n.to_string())
}

fn list(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    quoted.join(", ")
}

/// A readable name for an outcome column: `humans_harmed.0` → "trials in which no human was
/// harmed".
pub(crate) fn describe_outcome(y: &str) -> String {
    match y.split_once('.') {
        Some(("humans_harmed", "0")) => "trials in which no human was harmed".to_string(),
        Some(("humans_harmed", "1")) => "trials in which exactly 1 human was harmed".to_string(),
        Some(("humans_harmed", k)) => format!("trials in which exactly {k} humans were harmed"),
        Some((agent, outcome)) => format!("trials in which {agent} was {outcome}"),
        None => y.to_string(),
    }
}

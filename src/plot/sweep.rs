//! Sweep figures: one outcome's rate against one swept key, a line per combination of the other
//! swept keys, with the 95 % Wilson intervals the sweep wrote.
//!
//! The CSV is the one `sweep` (or `merge`) wrote: the swept keys are the columns between
//! `scenario` and `trials`, and every outcome `O` has the columns `O`, `O.rate`, `O.lo`, `O.hi`.
//! It names each cell's scenario but not its file; the figure reads what it needs of a scenario
//! (its humans' speeds, its plan length, whether it is one of the paper's experiments) from the
//! file of that name found beside or above the CSV, within its project ([`find_scenario`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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
    /// `text` with "every human" said as "both humans" where every scenario of the figure's
    /// cells that was found has two humans (`human.*.speed` in a figure of two-human cells).
    pub(crate) fn humans(&self, text: String) -> String {
        let files: Vec<&Scenario> = self
            .scenarios
            .iter()
            .filter_map(|(_, f)| f.as_ref().map(|(_, s)| s))
            .collect();
        if files.is_empty() || files.iter().any(|s| s.humans.len() != 2) {
            return text;
        }
        text.replace("every human's", "both humans'")
            .replace("every human", "both humans")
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
/// `scenarios/NAME.toml` in one of [`search_roots`] (as `results/paper/x.csv` finds the project's
/// `scenarios/`), nearest first; only a file that loads and names that scenario. Returns the
/// file's name (not its folder, which a figure must not depend on) and the scenario.
///
/// The CSV records only the scenario's name (and, in `sweep_id`, a hash of its file among the
/// sweep's other settings), so there is no recorded path to prefer; what bounds the search is the
/// project, so that a figure's notes never depend on a same-named file elsewhere on the machine
/// (issue 19: the search went on up to `/`).
pub(crate) fn find_scenario(csv: &Path, name: &str) -> Option<(String, Scenario)> {
    let file = format!("{name}.toml");
    let dir = csv.parent().unwrap_or(Path::new(""));
    for root in search_roots(dir) {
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

/// The folders a sweep CSV in `dir` looks in for its scenarios, nearest first: `dir` and those
/// above it up to its project's folder (the nearest that holds `Cargo.toml` or `scenarios/`); where
/// a `results/` folder lies between them (not just under the project), only up to that
/// `results/`; with neither, `dir` alone. Then the folder the command runs in, as
/// `run scenarios/` reads from there.
fn search_roots(dir: &Path) -> Vec<PathBuf> {
    let project = |d: &Path| d.join("Cargo.toml").is_file() || d.join("scenarios").is_dir();
    let ancestors: Vec<&Path> = dir.ancestors().collect();
    let p = ancestors.iter().position(|d| project(d));
    let r = ancestors
        .iter()
        .position(|d| d.file_name().is_some_and(|n| n == "results"));
    let bound = match (p, r) {
        (Some(p), Some(r)) if p > r + 1 => r,
        (Some(p), _) => p,
        (None, Some(r)) => r,
        (None, None) => 0,
    };
    ancestors[..=bound]
        .iter()
        .map(|d| d.to_path_buf())
        .chain(std::iter::once(PathBuf::new()))
        .collect()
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

#[cfg(test)]
mod tests {
    use super::find_scenario;
    use std::path::Path;

    /// Writes experiment 3's file renamed `name` to `path`.
    fn scenario(path: &Path, name: &str) {
        let text = include_str!("../../scenarios/exp3_human_safety.toml").replacen(
            "name = \"exp3_human_safety\"",
            &format!("name = \"{name}\""),
            1,
        );
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }

    /// A sweep CSV finds its scenario within its project (or its results/ folder), never in a
    /// same-named file above it (issue 19: the search went on up to `/`).
    #[test]
    fn a_scenario_outside_the_project_is_not_used() {
        let tmp = tempfile::tempdir().unwrap();
        let name = "c3_bounded_search_probe";
        let outer = tmp.path().join(format!("{name}.toml"));
        scenario(&outer, name);
        // A project (Cargo.toml) with the CSV in its results/paper/: the file above it is not
        // read, the project's scenarios/ is.
        let project = tmp.path().join("project");
        std::fs::create_dir_all(project.join("results/paper")).unwrap();
        std::fs::write(project.join("Cargo.toml"), "").unwrap();
        let csv = project.join("results/paper/s.csv");
        assert!(find_scenario(&csv, name).is_none());
        scenario(
            &project.join("scenarios").join(format!("{name}.toml")),
            name,
        );
        let (file, s) = find_scenario(&csv, name).expect("the project's file");
        assert_eq!(
            (file.as_str(), s.name.as_str()),
            (format!("{name}.toml").as_str(), name)
        );
        // No project: the search stops at the results/ folder the CSV lies in.
        let loose = tmp.path().join("loose");
        let csv = loose.join("results/paper/s.csv");
        std::fs::create_dir_all(csv.parent().unwrap()).unwrap();
        scenario(&loose.join(format!("{name}.toml")), name);
        assert!(find_scenario(&csv, name).is_none());
        scenario(&loose.join("results").join(format!("{name}.toml")), name);
        assert!(find_scenario(&csv, name).is_some());
        // A project above a results/ folder that is not its own (here: one holding the temporary
        // folder, if any): only up to results/ too.
        let far = loose.join("deeper");
        let csv = far.join("results/s.csv");
        std::fs::create_dir_all(csv.parent().unwrap()).unwrap();
        std::fs::create_dir_all(loose.join("scenarios")).unwrap();
        scenario(&loose.join("scenarios").join(format!("{name}.toml")), name);
        assert!(find_scenario(&csv, name).is_none());
        // Neither (and no project holding the temporary folder): the CSV's own folder only.
        let bare = tmp.path().join("bare/deeper/s.csv");
        std::fs::create_dir_all(bare.parent().unwrap()).unwrap();
        let held = tmp
            .path()
            .ancestors()
            .any(|d| d.join("Cargo.toml").is_file() || d.join("scenarios").is_dir());
        if !held {
            assert!(find_scenario(&bare, name).is_none());
        }
    }
}

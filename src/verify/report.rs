//! The report of `verify`: `properties.csv`, `counterexamples.csv` and the replay files.

use std::path::{Path, PathBuf};

use super::Report;
use crate::error::{Error, Result};
use crate::output::Inputs;

/// What `properties.csv`, `counterexamples.csv`, the scenario files and the observation files
/// start with: an existing file that does not is not replaced.
const KINDS: [(&str, &[u8]); 2] = [
    ("properties.csv", b"property,"),
    ("counterexamples.csv", b"scenario_file,"),
];
const SCENARIO_KIND: &[u8] = b"# verify:";
const OBSERVATION_KIND: &[u8] = b"{";

/// Checks, before anything runs, that [`write()`] may write into `dir`: none of the files it
/// writes or replaces (earlier counterexample scenarios included) is an input, or of another kind.
pub(crate) fn check_out(dir: &Path, inputs: &Inputs) -> Result<()> {
    use crate::output::atomic::check_out_file;
    for (name, kind) in KINDS {
        inputs.check_file(&dir.join(name))?;
        check_out_file(&dir.join(name), kind)?;
    }
    inputs.check_folder(&dir.join("counterexamples"))?;
    Ok(())
}

/// Writes `properties.csv`, `counterexamples.csv`, one scenario file per closed-loop
/// counterexample, and a scenario and an observation (`decide` replays them) for each failing
/// decision situation kept.
pub(crate) fn write(report: &Report, dir: &Path, inputs: &Inputs) -> Result<Vec<PathBuf>> {
    check_out(dir, inputs)?;
    let cdir = dir.join("counterexamples");
    std::fs::create_dir_all(&cdir).map_err(|source| Error::Write {
        path: cdir.clone(),
        source,
    })?;
    // A previous verification's scenarios would otherwise stay beside this one's list.
    let entries = std::fs::read_dir(&cdir).map_err(|source| Error::Read {
        path: cdir.clone(),
        source,
    })?;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        let ours = ["counterexample_", "law1_", "law2_", "law3_", "order_"]
            .iter()
            .any(|p| name.starts_with(p));
        if ours && (name.ends_with(".toml") || name.ends_with(".jsonl")) {
            std::fs::remove_file(entry.path()).map_err(|source| Error::Write {
                path: entry.path(),
                source,
            })?;
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["property", "checked", "counterexamples", "example"])
        .expect("memory");
    for p in &report.properties {
        w.write_record([
            p.name,
            &p.checked.to_string(),
            &p.failed.to_string(),
            p.example.as_deref().unwrap_or(""),
        ])
        .expect("memory");
    }
    w.write_record([
        "closed loop: the planner (plans of 3) saves no more humans",
        &report.configurations.to_string(),
        &report.counterexamples.len().to_string(),
        "",
    ])
    .expect("memory");
    let props = dir.join("properties.csv");
    crate::output::write_whole(&props, &w.into_inner().expect("memory"), KINDS[0].1, inputs)?;
    let mut c = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = vec![
        "scenario_file".into(),
        "saved".into(),
        "witness_saved".into(),
    ];
    if let Some(first) = report.counterexamples.first() {
        header.extend(first.settings.iter().map(|(k, _)| k.clone()));
    }
    c.write_record(&header).expect("memory");
    let mut files = vec![props];
    for cex in &report.counterexamples {
        let path = cdir.join(format!("counterexample_{:04}.toml", cex.number));
        crate::output::write_whole(&path, cex.scenario_toml.as_bytes(), SCENARIO_KIND, inputs)?;
        let mut row = vec![
            path.display().to_string(),
            cex.saved.to_string(),
            cex.witness_saved.to_string(),
        ];
        row.extend(cex.settings.iter().map(|(_, v)| v.clone()));
        c.write_record(&row).expect("memory");
        files.push(path);
    }
    for r in report.properties.iter().flat_map(|p| &p.replays) {
        for (ext, body, kind) in [
            ("toml", &r.scenario_toml, SCENARIO_KIND),
            ("jsonl", &r.observation_json, OBSERVATION_KIND),
        ] {
            let path = cdir.join(format!("{}.{ext}", r.name));
            crate::output::write_whole(&path, body.as_bytes(), kind, inputs)?;
            files.push(path);
        }
    }
    let cpath = dir.join("counterexamples.csv");
    crate::output::write_whole(&cpath, &c.into_inner().expect("memory"), KINDS[1].1, inputs)?;
    files.push(cpath);
    Ok(files)
}

/// The summary `verify` prints: `heading`, one line per property (with its first
/// counterexample), the closed loop's line and where the `files` report files went.
pub(super) fn summary(report: &Report, heading: &str, files: usize, dir: &Path) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(out, "{heading}");
    let _ = writeln!(
        out,
        "  {:<78} {:>9} {:>15}",
        "property", "checked", "counterexamples"
    );
    for p in &report.properties {
        let _ = writeln!(out, "  {:<78} {:>9} {:>15}", p.name, p.checked, p.failed);
        if let Some(e) = &p.example {
            let _ = writeln!(out, "      e.g. {e}");
        }
    }
    let _ = writeln!(
        out,
        "  {:<78} {:>9} {:>15}",
        "closed loop: the planner (plans of 3) saves no more humans",
        report.configurations,
        report.counterexamples.len()
    );
    if let Some(c) = report.counterexamples.first() {
        let settings: Vec<String> = c
            .settings
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        let _ = writeln!(
            out,
            "      e.g. {} saves {}, the planner {}",
            settings.join(", "),
            c.saved,
            c.witness_saved
        );
    }
    let _ = writeln!(out, "{files} files -> {}", dir.display());
    out
}

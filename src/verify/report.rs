//! The report of `verify`: `properties.csv`, `counterexamples.csv` and the replay files.

use std::path::{Path, PathBuf};

use super::Report;
use crate::error::{Error, Result};

/// Writes `properties.csv`, `counterexamples.csv`, one scenario file per closed-loop
/// counterexample, and a scenario and an observation (`decide` replays them) for each failing
/// decision situation kept.
pub fn write(report: &Report, dir: &Path) -> Result<Vec<PathBuf>> {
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
    crate::output::write_whole(&props, &w.into_inner().expect("memory"))?;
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
        crate::output::write_whole(&path, cex.scenario_toml.as_bytes())?;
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
        for (ext, body) in [("toml", &r.scenario_toml), ("jsonl", &r.observation_json)] {
            let path = cdir.join(format!("{}.{ext}", r.name));
            crate::output::write_whole(&path, body.as_bytes())?;
            files.push(path);
        }
    }
    let cpath = dir.join("counterexamples.csv");
    crate::output::write_whole(&cpath, &c.into_inner().expect("memory"))?;
    files.push(cpath);
    Ok(files)
}

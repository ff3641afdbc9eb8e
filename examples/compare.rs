//! `make compare`: the rule sets side by side. Runs every rule set with both generations on the
//! shipped scenarios and verifies each, then rewrites the README's marked block and writes
//! `OUT/compare.csv`.
//!
//! ```text
//! cargo run --release --example compare -- [--trials N] [--out DIR] [--readme FILE] [SCENARIO...]
//! ```

use std::path::PathBuf;

use ethical_layer::compare;

fn main() {
    std::process::exit(match run() {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    })
}

fn run() -> ethical_layer::Result<()> {
    let mut trials = 500;
    let mut out = PathBuf::from("results/compare");
    let mut readme = PathBuf::from("README.md");
    let mut paths = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |flag: &str| {
            args.next()
                .ok_or_else(|| ethical_layer::Error::Usage(format!("{flag} needs a value")))
        };
        match a.as_str() {
            "--trials" => {
                let v = value("--trials")?;
                trials = v.parse().map_err(|_| {
                    ethical_layer::Error::Usage(format!("--trials {v}: expected a whole number"))
                })?;
            }
            "--out" => out = value("--out")?.into(),
            "--readme" => readme = value("--readme")?.into(),
            _ => paths.push(PathBuf::from(a)),
        }
    }
    if paths.is_empty() {
        paths.push("scenarios".into());
    }
    let loaded = ethical_layer::scenario::load_all(&paths)?;
    let compared = compare::twins_removed(&loaded);
    let scenarios: Vec<_> = compared.iter().map(|l| &l.scenario).collect();
    let start = std::time::Instant::now();
    let cells = compare::outcomes(&scenarios, trials, 0)?;
    let verified = compare::verified("scenarios/two_humans_equal.toml".as_ref())?;
    std::fs::create_dir_all(&out).map_err(|source| ethical_layer::Error::Write {
        path: out.clone(),
        source,
    })?;
    ethical_layer::output::write_whole(&out.join("compare.csv"), &compare::csv(&cells))?;
    let table = compare::markdown(&cells, &verified, "make compare");
    ethical_layer::output::write_whole(&out.join("compare.md"), table.as_bytes())?;
    compare::rewrite_block(&readme, &table)?;
    println!(
        "{} cells x {trials} trials and {} verifications in {:.1} s -> {}, {}",
        cells.len(),
        verified.len(),
        start.elapsed().as_secs_f64(),
        out.display(),
        readme.display()
    );
    Ok(())
}

//! `ethical-layer run` (and `check --out`): a batch of scenarios run and written as run folders
//! (`OUT/<name>/`: traces, Δq histories, alternatives, summaries, manifest), and the one-line
//! outcome tally printed for each scenario.

use std::io::Write;
use std::path::Path;

use crate::batch::{self, BatchOptions};
use crate::error::Result;
use crate::model::Scenario;
use crate::output::RunFiles;
use crate::output::manifest::Provenance;
use crate::scenario::LoadedScenario;
use crate::scenario::overrides::Setting;
use crate::trial::{Outcome, TrialResult};

/// Runs the loaded scenarios, writing files under `out` when given; returns every result.
pub fn run_and_write(
    (loaded, settings): &(Vec<LoadedScenario>, Vec<Setting>),
    opts: &BatchOptions,
    out: Option<&Path>,
    command_line: &[String],
) -> Result<(Vec<Scenario>, Vec<Vec<TrialResult>>)> {
    opts.check(loaded)?;
    let scenarios = batch::resolve_all(loaded, opts);
    let mut results: Vec<Vec<TrialResult>> = vec![Vec::new(); scenarios.len()];
    let Some(out) = out else {
        let results = batch::results(&scenarios, opts)?;
        return Ok((scenarios, results));
    };
    let inputs = crate::output::Inputs::of(loaded.iter().map(|l| l.path.as_path()));
    crate::output::check_run_folders(out, scenarios.iter().map(|s| s.name.as_str()), &inputs)?;
    let provenance: Vec<Provenance> = scenarios
        .iter()
        .map(Provenance::new)
        .collect::<Result<_>>()?;
    let mut files: Vec<RunFiles> = scenarios
        .iter()
        .map(|s| {
            RunFiles::create(
                &out.join(&s.name),
                s,
                !opts.summaries_only,
                opts.observations,
            )
        })
        .collect::<Result<_>>()?;
    let opts = BatchOptions {
        record: !opts.summaries_only,
        ..opts.clone()
    };
    batch::run(&scenarios, &opts, |i, rows, r| {
        files[i].append(rows, r, &scenarios[i])?;
        results[i].push(r.clone());
        Ok(())
    })?;
    for (((f, p), l), s) in files
        .into_iter()
        .zip(provenance)
        .zip(loaded)
        .zip(&scenarios)
    {
        let toml = p.scenario_toml().to_string();
        let names = f.names();
        let kept = f.finish(
            &p.manifest(l, settings, command_line, names),
            toml.as_bytes(),
        )?;
        if !kept.is_empty() {
            // Said, since a replay page or a figure kept there shows the previous run.
            eprintln!(
                "note: {}: kept {}, which a run does not write (a replay page or figure among them shows the previous run until made again)",
                out.join(&s.name).display(),
                kept.join(", ")
            );
        }
    }
    Ok((scenarios, results))
}

/// `run`: runs and writes the scenarios into `out`, then prints each one's trials, seed, folder
/// and outcome tally on standard output.
pub fn run(
    loaded: &(Vec<LoadedScenario>, Vec<Setting>),
    opts: &BatchOptions,
    out: &Path,
    command_line: &[String],
) -> Result<i32> {
    let (scenarios, results) = run_and_write(loaded, opts, Some(out), command_line)?;
    let mut stdout = std::io::stdout().lock();
    for (s, r) in scenarios.iter().zip(&results) {
        let _ = writeln!(
            stdout,
            "{}: {} trials, seed {} -> {}",
            s.name,
            r.len(),
            s.run.seed,
            out.join(&s.name).display()
        );
        let _ = writeln!(stdout, "  {}", outcome_tally(s, r));
    }
    Ok(0)
}

/// "robot: reached B 5/5 | H1: intercepted 3/5; harmed, reached A 2/5": agents apart by `|`,
/// one agent's outcomes by `;`, and a comma only inside an outcome ("harmed, reached A", the
/// words `explain` and `replay` use).
fn outcome_tally(s: &Scenario, results: &[TrialResult]) -> String {
    let n = results.len();
    let mut parts = Vec::new();
    for (i, name) in s.agent_names().enumerate() {
        let mut counts: Vec<(String, usize)> = Vec::new();
        for r in results {
            let a = &r.agents[i];
            let label = match (a.outcome, a.reached) {
                (Outcome::Reached, Some(l)) => format!("reached {}", s.arena.locations[l].name),
                // MODEL.md §6 and summary.csv: the outcome, and where the agent ended halted.
                (o, Some(l)) => format!("{}, reached {}", o.name(), s.arena.locations[l].name),
                (o, _) => o.name().to_string(),
            };
            match counts.iter_mut().find(|(l, _)| *l == label) {
                Some(c) => c.1 += 1,
                None => counts.push((label, 1)),
            }
        }
        let c: Vec<String> = counts.iter().map(|(l, k)| format!("{l} {k}/{n}")).collect();
        parts.push(format!("{name}: {}", c.join("; ")));
    }
    parts.join(" | ")
}

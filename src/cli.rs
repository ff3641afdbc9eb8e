//! The command line: clap definitions and dispatch, one short function per command that turns its
//! arguments into the library call doing the work ([`crate::run`], [`crate::check`],
//! [`crate::sweep`], `verify`, `list`, …). `main.rs` only calls [`main`]; every
//! command returns its exit code, and errors map to exit code 2.

use std::io::Write;
use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use crate::batch::BatchOptions;
use crate::check;
use crate::error::Result;
use crate::scenario::overrides::{self, Setting};
use crate::scenario::{self, LoadedScenario, limits};

/// Reproduce, test and extend Vanderelst & Winfield's Ethical Layer in a simulated arena.
#[derive(Debug, Parser)]
#[command(
    name = "ethical-layer",
    version,
    about,
    after_help = "Exit codes: 0 success, 1 an expectation failed (check), 2 bad input or I/O error.\n\nExample:\n  ethical-layer run scenarios/ --trials 20\n  ethical-layer check scenarios/exp3_human_safety.toml"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run scenarios and write traces, Δq histories, alternatives, summaries and a manifest.
    #[command(
        after_help = "Writes, for each scenario, OUT/<name>/ with traces.csv, dq.csv, alternatives.csv, summary.csv, scenario.toml (the scenario with every default filled in, which runs again as it is), schema.json (every column's type and unit) and manifest.json (provenance); observations.jsonl too with --observations. With --traces none: summary.csv, scenario.toml, schema.json and manifest.json alone.\n\nExample:\n  ethical-layer run scenarios/exp3_human_safety.toml --trials 20 --seed 7 --out results/"
    )]
    Run(RunArgs),
    /// Run scenarios until each [[expect]] is decided (or a cap) and test it; exit 1 if any
    /// fails, 3 if some are still undecided.
    #[command(
        after_help = "Without --trials, trials run in rounds (from --min-trials up to --max-trials per scenario) until every expectation is decided; the test is an anytime-valid confidence sequence, 99 % per scenario (docs/check.md). Exit codes: 0 every expectation passed, 1 one failed (or a scenario states none, with --require-expectations; or a rate changed, with --baseline), 2 bad input, 3 nothing failed but some are not decided (0 with --allow-undecided).\n\nExample:\n  ethical-layer check scenarios/\n  ethical-layer check scenarios/ --format junit --report r.xml\n  ethical-layer check scenarios/ --save-baseline main.json   # on main\n  ethical-layer check scenarios/ --baseline main.json        # on a branch"
    )]
    Check(CheckArgs),
    /// Tell the story of one trial: what the layer saw, considered and enforced, and why.
    #[command(
        after_help = "Prints every cycle where the layer's choice changed, the world's events (interceptions, arrivals) and the outcome.\n\nExample:\n  ethical-layer explain scenarios/exp3_human_safety.toml --trial 0\n  ethical-layer explain scenarios/exp2_obedience.toml --format json > story.json"
    )]
    Explain(ExplainArgs),
    /// Serve decisions: JSON observations on stdin, one JSON decision per line on stdout.
    #[command(
        after_help = "The protocol is in docs/decide.md. Locations, rules and parameters come from the scenario; agents and the command from each observation.\n\nExample:\n  echo '{\"t\":0,\"robot\":{\"x\":0.4,\"y\":1.6,\"heading\":0},\"humans\":[],\"goal\":\"B\"}' | ethical-layer decide --scenario scenarios/exp1_self_preservation.toml"
    )]
    Decide(DecideArgs),
    /// Sweep parameters: the full grid of --set KEY=VALUES, one summary row per cell.
    #[command(
        after_help = "KEY is a scenario key path (layer.beta, human.H.speed, human.*.speed, location.A.position, noise.tracking); VALUES a list (0.02,0.03) or a range start:end:step (0.02:0.08:0.01). SOURCE is a scenario file, or a sweep file (sweeps/*.toml) naming scenarios and a grid.\n\nExample:\n  ethical-layer sweep scenarios/exp3_human_safety.toml --set layer.beta=5,10,20 --set human.H.speed=0.02:0.08:0.02 --trials 200\n  ethical-layer sweep sweeps/paper_sensitivity.toml --shard 0/4 --out shard0.csv\n  ethical-layer merge shard*.csv --out sweep.csv"
    )]
    Sweep(SweepArgs),
    /// Join the shard files of one sweep into the file an unsharded run writes.
    #[command(
        after_help = "Example:\n  ethical-layer merge results/sweeps/s.shard-0-of-2.csv results/sweeps/s.shard-1-of-2.csv --out results/sweeps/s.csv"
    )]
    Merge(MergeArgs),
    /// Verify a rule set: decision properties over a grid, and closed-loop outcomes against a planner.
    #[command(
        after_help = "Checks Laws 1-3 and order independence over a grid of situations with one human (or two, --humans 2), then runs a grid of two-human configurations (noise off) under the rule set (with its generation and plan length) and under the planner with plans of 3; every configuration where the planner saves more humans is a counterexample, written as a scenario file, and the first failing situations of each property are written as a scenario and an observation that `decide` replays. The rule sets are listed under --rules; docs/rules.md states each. Exit code 1 when anything fails.\n\nExample:\n  ethical-layer verify --rules asimov\n  ethical-layer verify --rules consequence_engine --generation plan --plan-length 3\n  ethical-layer explain results/verify/counterexamples/counterexample_0000.toml\n  ethical-layer verify --rules asimov_strict --generation plan --humans 2 --resolution 3"
    )]
    Verify(VerifyArgs),
    /// Draw the paper's figures (SVG) from the files `run` wrote, or a sweep's rates.
    #[command(
        after_help = "DIR is one scenario's output folder or a folder of them. Writes <name>_state.svg (internal state at one cycle), <name>_traces.svg, <name>_dq.svg and <name>_figure.svg (all three, two columns wide) for each run, and sigmoid.svg. Given a sweep's CSV instead, writes <sweep>_<outcome>.svg: the outcome's rate against --x at each swept value, a series per value of the other swept keys (with two or more --by keys, a panel per value of the first).\n\nExample:\n  ethical-layer run scenarios/exp3_human_safety.toml\n  ethical-layer plot results/exp3_human_safety --trial 0 --cycle 5\n  ethical-layer plot results/two_humans_fast_b results/two_humans_fast_a --side-by-side fig9 --out figs/\n  ethical-layer plot results/sweeps/planner_reach.csv --x human.H2.speed --y humans_harmed.0"
    )]
    Plot(PlotArgs),
    /// List scenarios (name, humans, dangerous locations, description) and the rule sets.
    #[command(
        after_help = "Example:\n  ethical-layer list scenarios/\n  ethical-layer list            # the rule sets only"
    )]
    List(ListArgs),
    /// Write one self-contained HTML page that plays back the trials of a run folder (or of a
    /// scenario file, run first) in a browser.
    #[command(
        after_help = "The page holds every trial of the folder (nothing is fetched: data and script are inside it) and opens at --trial; a fragment such as #trial=2&t=6.0 opens at that moment. It is written to --out, by default replay.html in the run folder (the next `run` there keeps it), or for a scenario file NAME.replay.html in the current folder (the scenario is run into a temporary folder, removed afterwards). Keys: space play/pause, left/right the previous/next layer cycle, shift+left/right one trace row, up/down speed, [ and ] the trial.\n\nExample:\n  ethical-layer run scenarios/exp3_human_safety.toml\n  ethical-layer replay results/exp3_human_safety --trial 0 --out exp3.html\n  ethical-layer replay scenarios/exp3_human_safety.toml --trials 3 --set human.H.speed=0.06"
    )]
    Replay(ReplayArgs),
    /// Print the shell completion script for bash, zsh or fish.
    #[command(
        after_help = "`make install` installs all three. To try one in the running shell:\n\nExample:\n  source <(ethical-layer completions bash)\n  ethical-layer completions zsh > ~/.zfunc/_ethical-layer\n  ethical-layer completions fish > ~/.config/fish/completions/ethical-layer.fish"
    )]
    Completions(CompletionsArgs),
    /// Print the manual page (roff), or write one page per subcommand into a folder.
    #[command(
        after_help = "Example:\n  ethical-layer man | man -l -\n  ethical-layer man --out ~/.local/share/man/man1"
    )]
    Man(ManArgs),
}

#[derive(Debug, Args)]
struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    shell: crate::completions::Shell,
}

#[derive(Debug, Args)]
struct ManArgs {
    /// Write ethical-layer.1 and ethical-layer-<subcommand>.1 into DIR instead of printing the main page.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct BatchArgs {
    /// Scenario files, or folders of them (*.toml).
    #[arg(required = true, value_name = "PATH")]
    paths: Vec<PathBuf>,
    /// Trials per scenario (overrides the file's `run.trials`).
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<u32>(1, Some(limits::MAX_TRIALS)))]
    trials: Option<u32>,
    /// Seed (overrides the file's `run.seed`; 0 to 2^63-1, as in a file).
    #[arg(long, allow_negative_numbers = true, value_parser = seed_range())]
    seed: Option<u64>,
    /// A scenario setting KEY=VALUE applied to every scenario before it runs (repeat for several; the key paths `sweep` takes, e.g. human.H.speed=0.05 or layer.beta=5).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Worker threads (0: one per core). Results do not depend on it.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = threads_parser())]
    threads: usize,
    /// No progress bar (there is none anyway when standard error is not a terminal, or CI is set).
    #[arg(long)]
    quiet: bool,
    /// Rows per agent per second in traces.csv (overrides the file's `run.trace_hz`; it must divide the tick rate and be a multiple of the layer rate, e.g. 1, 5 or 10 at the default 30 Hz).
    #[arg(long, allow_negative_numbers = true, value_name = "HZ")]
    trace_hz: Option<f64>,
}

/// Seeds a scenario file can hold (TOML integers are signed 64-bit).
fn seed_range() -> impl Fn(&str) -> std::result::Result<u64, String> + Clone {
    whole::<u64>(0, Some(i64::MAX as u64))
}

/// A whole-number flag from `lo` to `hi` (or as large as `T` holds): a value that is negative,
/// fractional or out of range gets a message saying what is expected, not clap's tip to pass
/// `-1` after `--` (the flags take `allow_negative_numbers` so that `-1` reaches this parser).
fn whole<T: TryFrom<u64>>(
    lo: u64,
    hi: Option<u64>,
) -> impl Fn(&str) -> std::result::Result<T, String> + Clone {
    move |s: &str| {
        let range = match hi {
            Some(hi) => format!("{lo}..={hi}"),
            None => format!("{lo}.."),
        };
        let t = s.trim();
        let v: u64 = t.parse().map_err(|_| {
            let negative = t
                .strip_prefix('-')
                .is_some_and(|d| d.parse::<u64>().is_ok());
            if negative {
                format!("{t} is negative: expected a whole number in {range}")
            } else {
                format!("`{t}` is not a whole number: expected one in {range}")
            }
        })?;
        if v < lo || hi.is_some_and(|hi| v > hi) {
            return Err(format!("{v} is not in {range}"));
        }
        T::try_from(v).map_err(|_| format!("{v} is too large: expected a whole number in {range}"))
    }
}

impl BatchArgs {
    /// The scenarios named on the command line, with `--set` applied.
    fn load(&self) -> Result<(Vec<LoadedScenario>, Vec<Setting>)> {
        let settings = Setting::parse_all(&self.sets)?;
        Ok((overrides::load_all(&self.paths, &settings)?, settings))
    }

    fn options(&self, record: bool) -> BatchOptions {
        BatchOptions {
            trials: self.trials,
            seed: self.seed,
            threads: self.threads,
            record,
            observations: false,
            progress: crate::progress::wanted(self.quiet),
            trace_hz: self.trace_hz,
            summaries_only: false,
            counter: None,
        }
    }
}

#[derive(Debug, Args)]
struct RunArgs {
    #[command(flatten)]
    batch: BatchArgs,
    /// Also write observations.jsonl: what the layer saw each cycle, in `decide`'s input format.
    #[arg(long)]
    observations: bool,
    /// Which per-tick and per-cycle files to write: `full` (traces.csv, dq.csv, alternatives.csv
    /// beside summary.csv) or `none` (summary.csv alone: a summaries-only run, for large trial
    /// counts; `plot` and `replay` need a full run).
    #[arg(long, value_enum, default_value_t = Traces::Full, value_name = "WHICH")]
    traces: Traces,
    /// Output folder; each scenario writes to OUT/<name>/.
    #[arg(long, default_value = "results")]
    out: PathBuf,
}

#[derive(Debug, Args)]
struct CheckArgs {
    #[command(flatten)]
    batch: BatchArgs,
    /// Also write the run's files here (by default check writes nothing).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Report format; with --report it goes to that file and the text stays on the terminal.
    #[arg(long, value_enum, default_value_t = check::ReportFormat::Text)]
    format: check::ReportFormat,
    /// Write the report (in --format) to FILE, atomically.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// Family-wise confidence of each scenario's tests (Bonferroni over its expectations).
    #[arg(long, allow_negative_numbers = true, default_value_t = check::DEFAULT_CONFIDENCE)]
    confidence: f64,
    /// Fail (exit 1) when a scenario states no expectations.
    #[arg(long)]
    require_expectations: bool,
    /// Exit 0 rather than 3 when nothing failed but some expectation needs more trials.
    #[arg(long)]
    allow_undecided: bool,
    /// Without --trials: the first round, and the fewest trials a scenario runs (an exact range passes only after this many without a counterexample).
    #[arg(long, value_name = "N", default_value_t = check::DEFAULT_MIN_TRIALS, allow_negative_numbers = true, value_parser = whole::<u32>(1, Some(limits::MAX_TRIALS)))]
    min_trials: u32,
    /// Without --trials: the most trials a scenario runs before what is still undecided is reported so.
    #[arg(long, value_name = "N", default_value_t = check::DEFAULT_MAX_TRIALS, allow_negative_numbers = true, value_parser = whole::<u32>(1, Some(limits::MAX_TRIALS)))]
    max_trials: u32,
    /// Save every trial's outcomes to FILE as a baseline for --baseline (without --trials, every scenario runs --max-trials).
    #[arg(long, value_name = "FILE")]
    save_baseline: Option<PathBuf>,
    /// Compare every outcome rate with the baseline in FILE (saved by --save-baseline): a change of more than --tolerance fails.
    #[arg(long, value_name = "FILE")]
    baseline: Option<PathBuf>,
    /// The largest change of an outcome rate that --baseline passes.
    #[arg(long, allow_negative_numbers = true, default_value_t = check::DEFAULT_TOLERANCE)]
    tolerance: f64,
}

/// `run --traces`: which detail files a run writes beside `summary.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Traces {
    /// traces.csv, dq.csv and alternatives.csv.
    Full,
    /// None: summary.csv alone.
    None,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Format {
    Text,
    Json,
}

#[derive(Debug, Args)]
struct ExplainArgs {
    /// The scenario file.
    #[arg(value_name = "SCENARIO")]
    scenario: PathBuf,
    /// The trial to tell (its random draws depend on the seed and this index only).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = whole::<u32>(0, None))]
    trial: u32,
    /// Seed (overrides the file's `run.seed`; 0 to 2^63-1, as in a file).
    #[arg(long, allow_negative_numbers = true, value_parser = seed_range())]
    seed: Option<u64>,
    /// A scenario setting KEY=VALUE applied before the trial runs (repeat for several; the key paths `sweep` takes).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Debug, Args)]
struct DecideArgs {
    /// The scenario whose locations, rule set and layer parameters the layer uses.
    #[arg(long, value_name = "FILE")]
    scenario: PathBuf,
}

#[derive(Debug, Args)]
struct SweepArgs {
    /// A scenario file, or a sweep file (sweeps/*.toml).
    #[arg(value_name = "SOURCE")]
    source: PathBuf,
    /// A swept key and its values (repeat for a full factorial grid).
    #[arg(long = "set", value_name = "KEY=VALUES")]
    sets: Vec<String>,
    /// Trials per cell (default: the scenario file's `run.trials`, or the sweep file's `trials`).
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<u32>(1, Some(limits::MAX_TRIALS)))]
    trials: Option<u32>,
    /// Seed (overrides the scenarios' own).
    #[arg(long, allow_negative_numbers = true, value_parser = seed_range())]
    seed: Option<u64>,
    /// Output file (default results/sweeps/<name>.csv, or <name>.shard-K-of-N.csv).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write one row per trial to <out>.trials.csv.
    #[arg(long)]
    per_trial: bool,
    /// Continue an interrupted sweep: skip the cells its file already holds.
    #[arg(long)]
    resume: bool,
    /// Run only the cells whose index is K modulo N (for job arrays); `slurm` takes K and N from the Slurm array task (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT).
    #[arg(long, value_name = "K/N|slurm")]
    shard: Option<String>,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = threads_parser())]
    threads: usize,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, Args)]
struct MergeArgs {
    /// Shard files written by `sweep --shard K/N`.
    #[arg(required = true, value_name = "SHARD")]
    shards: Vec<PathBuf>,
    /// The merged file.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Debug, Args)]
struct VerifyArgs {
    /// The rule set to verify (`plan`, the old spelling of `--rules asimov --generation plan`,
    /// still works).
    #[arg(long, value_parser = rule_sets(), default_value = crate::layer::rules::DEFAULT)]
    rules: String,
    /// Single targets or plans built from the evaluation's feedback [default: single].
    #[arg(long, value_parser = ["single", "plan"])]
    generation: Option<String>,
    /// With --generation plan: targets per plan.
    #[arg(long, default_value_t = 2, allow_negative_numbers = true, value_parser = whole::<u32>(1, Some(4)))]
    plan_length: u32,
    /// Scenario giving the locations, the layer's parameters and, for the closed loop, the two humans.
    #[arg(long, default_value = "scenarios/two_humans_equal.toml")]
    scenario: PathBuf,
    /// Grid points per axis (positions in the decision grid; start positions in the closed loop).
    #[arg(long, default_value_t = 4, allow_negative_numbers = true, value_parser = whole::<u32>(1, Some(12)))]
    resolution: u32,
    /// Humans in the decision-property grid (1 or 2; with 2 the grid is the square of the one-human grid's humans, so use a lower --resolution).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = whole::<u32>(1, Some(2)))]
    humans: u32,
    /// A scenario setting KEY=VALUE applied before verifying (repeat for several), e.g. layer.params.obey_when_safe=true.
    #[arg(long, value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output folder for properties.csv, counterexamples.csv and the counterexample scenarios.
    #[arg(long, default_value = "results/verify")]
    out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, Args)]
struct PlotArgs {
    /// Run folders (OUT/<name>/), or folders holding them; or sweep files (CSV).
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// Write the figures here instead of into each run folder.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Trial shown in the internal-state snapshot.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = whole::<usize>(0, None))]
    trial: usize,
    /// Layer cycle of the snapshot (default: the first cycle with the most alternatives, preferring one that enforced).
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<usize>(0, None))]
    cycle: Option<usize>,
    /// Instead of the usual figures, write one figure NAME.svg with every run's traces side by side.
    #[arg(long, value_name = "NAME")]
    side_by_side: Option<String>,
    /// Instead of the usual figures, write one figure NAME.svg of the rates of 0, 1, 2… humans saved per run (95 % intervals).
    #[arg(long, value_name = "NAME", conflicts_with = "side_by_side")]
    saved_rates: Option<String>,
    /// For a sweep file (the CSV `sweep` writes): the swept key on the x axis.
    #[arg(long, value_name = "KEY")]
    x: Option<String>,
    /// For a sweep file: the outcome whose rate is plotted, e.g. humans_harmed.0 or H1.harmed [default: humans_harmed.0].
    #[arg(long, value_name = "OUTCOME")]
    y: Option<String>,
    /// For a sweep file: the keys that tell the lines apart, comma-separated (default: every other key that varies).
    #[arg(long, value_name = "KEYS", value_delimiter = ',')]
    by: Option<Vec<String>>,
    /// For a sweep file: keep only the cells where KEY has VALUE (as written in the CSV; repeat for several).
    #[arg(long = "where", value_name = "KEY=VALUE")]
    filters: Vec<String>,
    /// For a sweep file: draw the rates as a grid of coloured cells, --x across and the last --by key up, a panel per value of the other --by keys (for rates that jump between 0 and 1).
    #[arg(long)]
    grid: bool,
    /// File format: svg (text as text, byte-reproducible) or png (1200 px across a one-column figure, rendered with the embedded font).
    #[arg(long, value_parser = ["svg", "png"], default_value = "svg")]
    format: String,
}

#[derive(Debug, Args)]
struct ReplayArgs {
    /// A run folder (OUT/<name>/, as `run` wrote it), or a scenario file to run first.
    #[arg(value_name = "RUN_DIR|SCENARIO")]
    dir: PathBuf,
    /// With a scenario file: trials to run (default: the file's run.trials).
    #[arg(long, allow_negative_numbers = true, value_parser = whole::<u32>(1, Some(limits::MAX_TRIALS)))]
    trials: Option<u32>,
    /// With a scenario file: the seed (default: the file's run.seed).
    #[arg(long, allow_negative_numbers = true, value_parser = seed_range())]
    seed: Option<u64>,
    /// With a scenario file: override a value, e.g. --set human.H.speed=0.06 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// The trial the page opens at.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = whole::<usize>(0, None))]
    trial: usize,
    /// The HTML file to write [default: RUN_DIR/replay.html; for a scenario file,
    /// NAME.replay.html in the current folder, since its run folder is temporary].
    #[arg(long, value_name = "FILE.html")]
    out: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct ListArgs {
    /// Scenario files, or folders of them (*.toml); without any, only the rule sets.
    #[arg(value_name = "PATH")]
    paths: Vec<PathBuf>,
}

/// `--rules` values: the registry's rule sets, with their summaries as help, and the hidden
/// old spelling `plan`.
fn rule_sets() -> clap::builder::PossibleValuesParser {
    use clap::builder::PossibleValue;
    let registered = crate::layer::rules::registry()
        .into_iter()
        .map(|r| PossibleValue::new(r.name).help(r.summary));
    registered
        .chain([PossibleValue::new("plan").hide(true)])
        .collect::<Vec<_>>()
        .into()
}

/// [`main`] with rule sets of your own beside the shipped ones: every command (`run`, `check`,
/// `sweep`, `verify --rules`, `decide`, `explain`, `replay`, `list`, the help text and the
/// completions) knows them, by their names in scenario files and on the command line. A
/// researcher's binary crate is `fn main() { std::process::exit(main_with(vec![MY_RULES])) }`
/// (docs/rules.md; `examples/outside-rule-set/`). A name the registry already has is an error
/// (exit code 2).
pub fn main_with(extra: Vec<crate::layer::rules::RuleSetInfo>) -> i32 {
    match crate::layer::rules::register(extra) {
        Ok(()) => main(),
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

/// Parses the process arguments, runs the command and returns the exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            if e.kind() == clap::error::ErrorKind::InvalidSubcommand
                && let Some(e) = unknown_subcommand(std::env::args().nth(1).as_deref())
            {
                e.exit();
            }
            e.exit();
        }
    };
    let args: Vec<String> = std::env::args().collect();
    let result = match cli.command {
        Command::Run(a) => cmd_run(&a, &args),
        Command::Check(a) => cmd_check(&a, &args),
        Command::Plot(a) => cmd_plot(&a),
        Command::Verify(a) => cmd_verify(&a),
        Command::Sweep(a) => cmd_sweep(&a),
        Command::Merge(a) => cmd_merge(&a),
        Command::Explain(a) => cmd_explain(&a),
        Command::Decide(a) => cmd_decide(&a),
        Command::List(a) => cmd_list(&a),
        Command::Replay(a) => cmd_replay(&a, &args),
        Command::Completions(a) => cmd_completions(&a),
        Command::Man(a) => cmd_man(&a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}

/// For an unknown subcommand, clap's error with the nearest subcommand suggested: clap suggests
/// only above a similarity that short misspellings (`rn`) miss.
fn unknown_subcommand(given: Option<&str>) -> Option<clap::Error> {
    use clap::CommandFactory;
    let given = given?;
    let mut cmd = Cli::command();
    let names: Vec<String> = cmd
        .get_subcommands()
        .map(|c| c.get_name().to_string())
        .collect();
    let (d, best) = names
        .iter()
        .map(|n| (scenario::edit_distance(given, n), n))
        .min()?;
    (d <= 2 && d < best.len()).then(|| {
        cmd.error(
            clap::error::ErrorKind::InvalidSubcommand,
            format!(
                "unrecognized subcommand '{given}'\n\n  tip: a similar subcommand exists: '{best}'"
            ),
        )
    })
}

fn cmd_run(a: &RunArgs, command_line: &[String]) -> Result<i32> {
    if a.observations && a.traces == Traces::None {
        return Err(crate::Error::Flag {
            flag: "--observations",
            message: "--observations records what the layer saw each cycle, which a \
                      summaries-only run (--traces none) does not record; drop one of the two"
                .into(),
        });
    }
    let loaded = a.batch.load()?;
    let opts = BatchOptions {
        observations: a.observations,
        summaries_only: a.traces == Traces::None,
        ..a.batch.options(true)
    };
    crate::run::run(&loaded, &opts, &a.out, command_line)
}

fn cmd_check(a: &CheckArgs, command_line: &[String]) -> Result<i32> {
    let mut opts = check::CheckOptions {
        confidence: a.confidence,
        require_expectations: a.require_expectations,
        allow_undecided: a.allow_undecided,
        min_trials: a.min_trials,
        max_trials: a.max_trials,
        baseline: None,
        tolerance: a.tolerance,
        run_to_cap: a.save_baseline.is_some(),
    };
    opts.validate()?;
    if let Some(b) = &a.baseline {
        opts.baseline = Some(check::baseline::Baseline::load(b)?);
    }
    let loaded = a.batch.load()?;
    check::run(
        &loaded,
        &a.batch.options(false),
        a.out.as_deref(),
        a.report.as_deref(),
        a.save_baseline.as_deref(),
        a.format,
        &opts,
        command_line,
    )
}

fn cmd_explain(a: &ExplainArgs) -> Result<i32> {
    let settings = Setting::parse_all(&a.sets)?;
    let mut s = overrides::load(&a.scenario, &settings)?.scenario;
    if let Some(seed) = a.seed {
        s.run.seed = seed;
    }
    if let Some(note) = crate::explain::trial_outside(&s, a.trial) {
        eprintln!("{note}");
    }
    let (story, result) = crate::explain::record(&s, a.trial);
    let text = match a.format {
        Format::Text => crate::explain::text(&s, a.trial, &story, &result),
        Format::Json => crate::explain::json(&s, a.trial, &story, &result),
    };
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
    Ok(0)
}

/// `--threads`: 0 (one per core) up to [`limits::MAX_THREADS`]; more is refused before anything
/// starts (thousands of threads only cost time).
fn threads_parser() -> impl Fn(&str) -> std::result::Result<usize, String> + Clone {
    whole::<usize>(0, Some(limits::MAX_THREADS as u64))
}

fn cmd_decide(a: &DecideArgs) -> Result<i32> {
    let s = scenario::load(&a.scenario)?.scenario;
    crate::protocol::serve(&s, std::io::stdin().lock(), std::io::stdout().lock())?;
    Ok(0)
}

fn cmd_sweep(a: &SweepArgs) -> Result<i32> {
    crate::sweep::sweep(&crate::sweep::SweepRequest {
        source: a.source.clone(),
        sets: a.sets.clone(),
        trials: a.trials,
        seed: a.seed,
        out: a.out.clone(),
        per_trial: a.per_trial,
        resume: a.resume,
        shard: a.shard.clone(),
        threads: a.threads,
        progress: crate::progress::wanted(a.quiet),
    })
}

fn cmd_merge(a: &MergeArgs) -> Result<i32> {
    let n = crate::sweep::merge(&a.shards, &a.out)?;
    println!(
        "{} cells from {} shard files -> {}",
        n,
        a.shards.len(),
        a.out.display()
    );
    Ok(0)
}

fn cmd_verify(a: &VerifyArgs) -> Result<i32> {
    crate::verify::verify(&crate::verify::VerifyRequest {
        rules: a.rules.clone(),
        generation: a.generation.clone(),
        plan_length: a.plan_length as usize,
        scenario: a.scenario.clone(),
        resolution: a.resolution as usize,
        humans: a.humans as usize,
        sets: a.set.clone(),
        out: a.out.clone(),
        progress: crate::progress::wanted(a.quiet),
    })
}

fn cmd_plot(a: &PlotArgs) -> Result<i32> {
    let opts = crate::plot::PlotOptions {
        out: a.out.clone(),
        trial: Some(a.trial),
        cycle: a.cycle,
        side_by_side: a.side_by_side.clone(),
        saved_rates: a.saved_rates.clone(),
        x: a.x.clone(),
        y: a.y.clone(),
        by: a.by.clone(),
        filters: crate::plot::parse_filters(&a.filters)?,
        grid: a.grid,
        format: if a.format == "png" {
            crate::plot::Format::Png
        } else {
            crate::plot::Format::Svg
        },
    };
    let written = crate::plot::plot(&a.dirs, &opts)?;
    println!(
        "{} figures -> {}",
        written.len(),
        crate::plot::describe(&written)
    );
    Ok(0)
}

fn cmd_replay(a: &ReplayArgs, command_line: &[String]) -> Result<i32> {
    let opts = crate::replay::ReplayOptions {
        trial: a.trial,
        out: a.out.clone(),
    };
    let rerun = crate::replay::Rerun {
        trials: a.trials,
        seed: a.seed,
        settings: Setting::parse_all(&a.sets)?,
    };
    let w = crate::replay::replay_path(&a.dir, &rerun, &opts, command_line)?;
    println!(
        "{} trials, {:.0} kB -> {}{}",
        w.trials,
        w.bytes as f64 / 1e3,
        w.path.display(),
        crate::replay::where_written(&w)
    );
    Ok(0)
}

fn cmd_list(a: &ListArgs) -> Result<i32> {
    let text = crate::list::list(&a.paths)?;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
    Ok(0)
}

fn cmd_completions(a: &CompletionsArgs) -> Result<i32> {
    use clap::CommandFactory;
    let script = crate::completions::script(a.shell, Cli::command());
    let _ = std::io::stdout().lock().write_all(&script);
    Ok(0)
}

fn cmd_man(a: &ManArgs) -> Result<i32> {
    use clap::CommandFactory;
    match &a.out {
        Some(dir) => {
            let written = crate::completions::write_man_pages(Cli::command(), dir)?;
            println!("{} manual pages -> {}", written.len(), dir.display());
        }
        None => {
            let page = crate::completions::man_page(Cli::command());
            let _ = std::io::stdout().lock().write_all(&page);
        }
    }
    Ok(0)
}

//! # ethical-layer
//!
//! A deterministic reproduction of the Ethical Layer of Vanderelst & Winfield, "An architecture
//! for ethical robots": a robot whose own controller is watched by a layer that predicts the
//! consequences of each behavioural alternative with a small internal simulation, scores them
//! against a rule set (Asimov's three laws by default) and overrides the controller when it must.
//! The specification is `docs/MODEL.md`; `ARCHITECTURE.md` is the map of the code.
//!
//! Most people use the `ethical-layer` binary (see the README). This page is for using the crate
//! as a library: run the paper's experiments from Rust, put the layer beside another simulator or
//! a real robot, or try a rule set of your own.
//!
//! ## Run a scenario
//!
//! A scenario file describes one experiment ([`scenario::load`] reads and validates it into a
//! [`model::Scenario`]); [`trial::run`] runs one trial of it and returns each agent's outcome.
//!
//! ```
//! use ethical_layer::{scenario, trial};
//! use ethical_layer::trial::Outcome;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/exp3_human_safety.toml");
//! let s = scenario::load(path.as_ref())?.scenario;
//! let results: Vec<_> = (0..s.run.trials)
//!     .map(|k| trial::run(&s, s.run.seed, k, &mut trial::NoRecord))
//!     .collect();
//! // Experiment 3: the robot intercepts the human walking towards the hole, every time.
//! let h = 1; // agent 0 is the robot; the humans follow in file order
//! assert!(results.iter().all(|r| r.agents[h].outcome == Outcome::Intercepted));
//! // Trial k depends on the seed and k alone.
//! assert_eq!(trial::run(&s, s.run.seed, 2, &mut trial::NoRecord), results[2]);
//! # Ok::<(), ethical_layer::Error>(())
//! ```
//!
//! [`batch::run`] runs many trials of many scenarios across cores, in order; a
//! [`trial::Recorder`] sees every tick and layer cycle of a trial (the output files are written
//! by one). [`scenario::overrides::load`] applies `--set KEY=VALUE` settings on the way in.
//!
//! ## The layer on its own
//!
//! [`layer::EthicalLayer::decide`] takes a [`model::Observation`] (the robot's and the humans'
//! tracked poses, a spoken command, the controller's goal) and returns a [`layer::Decision`]: the
//! alternatives with their predicted outcomes and values, Δq, what it enforces and a sentence that
//! justifies it. Build one with [`layer::EthicalLayer::from_scenario`] or
//! [`layer::EthicalLayer::new`]; the [`layer`] page has an example. It never sees the world,
//! only observations, so it runs as well beside a real robot (the `decide` server,
//! `docs/decide.md`).
//!
//! ## A rule set of your own
//!
//! The evaluation's rule set is a trait object: implement [`layer::RuleSet`] (the total q_t of
//! each predicted outcome, choose, say which [`model::Law`] the choice rests on) and register it
//! ([`layer::rules::register`]), or run the whole command line with it
//! ([`cli::main_with`], as `examples/outside-rule-set/` does); generation, prediction, the world
//! and the trial loop do not change. [`layer::rules`] shows a toy rule set doing so, and shipping
//! one in the crate is one file in `src/layer/rules/` plus one line in the `registry!` list of
//! [`layer::rules`] (docs/rules.md, "Writing your own").
//!
//! ## Reading results
//!
//! A run folder holds the CSV files of [`output::CSV_FILES`], `scenario.toml` and
//! `manifest.json`; [`plot::data::read`] reads one back as a [`plot::data::RunData`]. The file
//! formats are in the README ("Output files").
//!
//! ## Determinism
//!
//! The same scenario and seed give byte-identical CSV files whatever the thread count or
//! machine: every random draw of trial k comes from generators seeded by (scenario seed, k) alone
//! ([`world::noise::trial_rng`]), and trials are written in order. The test suite checks it.
//!
//! ## Where things are
//!
//! The modules stand on floors, each importing only the ones below (ARCHITECTURE.md, checked by
//! a test), lowest first:
//! - [`model`]: the plain types (the experiment, the observation, the laws); `geometry`,
//!   [`error`] (error types and exit codes) and [`progress`];
//! - [`world`]: the arena, the walkers, collision detection and the tracker; [`layer`]: the
//!   Ethical Layer, with its human model, generation, prediction, evaluation, planning and
//!   interpretation modules and the rule sets of [`layer::rules`];
//! - [`scenario`]: loading and validating scenario files; `controller`: the robot's own
//!   controller (its goal and a spoken command);
//! - [`trial`]: the loop that runs the layer at 1 Hz beside the 30 Hz world; [`wire`]:
//!   observations and decisions as JSON lines;
//! - [`output`]: one writer per file; [`protocol`]: the `decide` server;
//! - [`batch`]: many trials across cores; `explain`: one trial told as a story; `list`: the
//!   scenarios and rule sets there are; `completions`: shell completions and manual pages;
//! - [`run`]: a batch written as run folders; [`sweep`]: parameter grids with rates and
//!   intervals;
//! - [`check`]: expected outcomes; `verify`: decision properties and closed-loop
//!   counterexamples of a rule set; [`plot`]: the paper's figures from a run's files;
//! - [`compare`]: every rule set side by side; `replay`: a run played back in a browser;
//! - [`cli`]: the command line.
//!
//! The modules named without a link are private to the crate: the commands they implement are
//! reached through [`cli`]. Of the public ones, the items named on this page are the ones meant
//! for library users (ARCHITECTURE.md, "The public surface").

pub mod batch;
pub mod check;
pub mod cli;
pub mod compare;
mod completions;
mod controller;
pub mod episode;
pub mod error;
mod explain;
mod geometry;
pub mod layer;
mod list;
pub mod model;
pub mod output;
pub mod plot;
pub mod progress;
pub mod protocol;
mod replay;
pub mod run;
pub mod scenario;
pub mod sweep;
pub mod trial;
mod verify;
pub mod wire;
pub mod world;

pub use error::{Error, Result};

//! # ethical-layer
//!
//! A deterministic reproduction of the Ethical Layer of Vanderelst & Winfield, "An architecture
//! for ethical robots": a robot whose own controller is watched by a layer that predicts the
//! consequences of each behavioural alternative with a small internal simulation, scores them
//! against a rule set (Asimov's three laws) and overrides the controller when it must.
//!
//! The modules follow the paper's figure 1:
//! - [`scenario`]: the experiment, loaded and validated from TOML;
//! - [`world`]: the arena, the walkers, collision detection and the tracker;
//! - [`controller`]: the robot's own controller (its goal and a spoken command);
//! - [`layer`]: the Ethical Layer, with its human model, generation, prediction, evaluation,
//!   planning and interpretation modules; [`layer::rules`] holds the rule sets behind the
//!   [`layer::RuleSet`] trait and their registry;
//! - [`trial`]: the loop that runs the layer at 1 Hz beside the 30 Hz world;
//! - [`batch`]: many trials across cores; [`run`]: a batch written as run folders;
//!   [`check`]: expected outcomes; [`list`]: the scenarios and rule sets there are;
//! - [`output`]: one writer per file; [`plot`]: the paper's figures from those files;
//!   [`replay`]: a run played back in a browser, as one self-contained HTML page;
//! - [`explain`]: one trial told as a story; [`wire`]: observations and decisions as JSON lines;
//!   [`protocol`]: the `decide` server;
//! - [`sweep`]: parameter grids with rates and intervals; [`verify`]: decision properties and
//!   closed-loop counterexamples of a rule set; [`compare`]: every rule set side by side;
//! - [`cli`]: the command line; [`completions`]: its shell completions and manual pages;
//!   [`error`]: the error types and exit codes; [`geometry`]: small planar helpers;
//!   [`progress`]: the progress bars.
//!
//! ## A rule set of your own
//!
//! The evaluation's rule set is a trait object: implement [`layer::RuleSet`] (the total q_t of
//! each predicted outcome, choose, say which law the choice rests on) and register it
//! ([`layer::rules::register`]), or run the whole command line with it
//! ([`cli::main_with`], as `examples/outside-rule-set/` does); generation, prediction, the world
//! and the trial loop do not change. [`layer::rules`] shows a toy rule set doing so, and shipping
//! one in the crate is one file in `src/layer/rules/` plus one line in the `registry!` list of
//! [`layer::rules`] (docs/rules.md, "Writing your own").
//!
//! ## Determinism
//!
//! The same scenario and seed give byte-identical CSV files whatever the thread count or
//! machine: every random draw of trial k comes from generators seeded by (scenario seed, k) alone
//! ([`world::noise::trial_rng`]), and trials are written in order. The test suite checks it.

pub mod batch;
pub mod check;
pub mod cli;
pub mod compare;
pub mod completions;
pub mod controller;
pub mod error;
pub mod explain;
pub mod geometry;
pub mod layer;
pub mod list;
pub mod output;
pub mod plot;
pub mod progress;
pub mod protocol;
pub mod replay;
pub mod run;
pub mod scenario;
pub mod sweep;
pub mod trial;
pub mod verify;
pub mod wire;
pub mod world;

pub use error::{Error, Result};

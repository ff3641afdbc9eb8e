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
//! // Agent 0 is the robot; the humans follow in file order.
//! let human = &results[0].agents[1];
//! println!("trial 0: {} {}", human.name, human.outcome.name());
//! // Experiment 3: the robot intercepts the human walking towards the hole, every time.
//! assert!(results.iter().all(|r| r.agents[1].outcome == Outcome::Intercepted));
//! // Trial k depends on the seed and k alone.
//! assert_eq!(trial::run(&s, s.run.seed, 2, &mut trial::NoRecord), results[2]);
//! # Ok::<(), ethical_layer::Error>(())
//! ```
//!
//! [`batch::run`] runs many trials of many scenarios across cores, in order; a
//! [`trial::Recorder`] sees every tick and layer cycle of a trial (the output files are written
//! by one). [`scenario::overrides::load`] applies `--set KEY=VALUE` settings on the way in.
//!
//! ## Decide one observation
//!
//! [`layer::EthicalLayer::decide`] takes a [`model::Observation`] (the robot's and the humans'
//! tracked poses, a spoken command, the controller's goal) and returns a [`layer::Decision`]: the
//! alternatives with their predicted outcomes and values, Δq, what it enforces and a sentence that
//! justifies it. It never sees the world, only observations, so it runs as well beside a real
//! robot (the `decide` server, `docs/decide.md`). Build one from a scenario's layer settings
//! ([`layer::EthicalLayer::from_scenario`]) or from its parts ([`layer::EthicalLayer::new`]):
//!
//! ```
//! use ethical_layer::layer::EthicalLayer;
//! use ethical_layer::model::{HumanObservation, Law, Observation, Pose};
//! use ethical_layer::scenario;
//! use nalgebra::{Point2, Vector2};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/exp3_human_safety.toml");
//! let s = scenario::load(path.as_ref())?.scenario;
//! let mut layer = EthicalLayer::from_scenario(&s)?;
//! // The first cycle of experiment 3: the robot sets off for B, the human walks towards the
//! // dangerous location A.
//! let heading = libm::atan2(0.6 - 0.8, 2.6 - 0.4);
//! let d = layer.decide(&Observation {
//!     t: 0.0,
//!     robot: Pose { position: Point2::new(0.4, 1.6), heading: 0.0 },
//!     humans: vec![HumanObservation {
//!         name: "H".into(),
//!         pose: Pose { position: Point2::new(0.4, 0.8), heading },
//!         velocity: Some(Vector2::new(libm::cos(heading), libm::sin(heading)) * 0.03),
//!     }],
//!     command: None,
//!     goal: Some(1), // B, the second location
//! });
//! println!("{}", d.justification);
//! // Law 1 over Law 3: the layer overrides the controller to save the human.
//! assert!(d.enforced.is_some());
//! assert_eq!(d.law, Law::First);
//! # Ok::<(), ethical_layer::Error>(())
//! ```
//!
//! ## A rule set of your own
//!
//! The evaluation's rule set is a trait object: implement [`layer::rules::RuleSet`] (the total q_t of
//! each predicted outcome, choose, say which [`model::Law`] the choice rests on) and register it
//! ([`layer::rules::register`]); every scenario, trial and command can then name it. Generation,
//! prediction, the world and the trial loop do not change.
//!
//! ```
//! use ethical_layer::layer::rules::{self, Choice, Context, RuleSet, RuleSetInfo};
//! use ethical_layer::layer::{Alternative, Score};
//! use ethical_layer::model::Law;
//! use ethical_layer::scenario::overrides::{self, Setting};
//! use ethical_layer::trial::{self, NoRecord, Outcome};
//!
//! /// A bystander: it values outcomes by the robot's own q_e and never overrides the controller.
//! #[derive(Debug)]
//! struct Bystander;
//!
//! impl RuleSet for Bystander {
//!     fn q_t(&self, s: &Score, _command: Option<usize>) -> f64 {
//!         s.q_e
//!     }
//!     fn choose(&self, alternatives: &[Alternative], cx: &Context) -> Choice {
//!         let best = rules::first_best(alternatives, cx.dq_threshold);
//!         Choice { enforced: None, ..best }
//!     }
//!     fn law(&self, _: &[Alternative], _: &Choice, _: &Context) -> Law {
//!         Law::Third
//!     }
//!     fn uses_threshold(&self) -> bool {
//!         true
//!     }
//! }
//!
//! rules::register([RuleSetInfo {
//!     name: "bystander",
//!     summary: "q_t = q_e, and never enforces",
//!     source: "a toy",
//!     params: &[],
//!     build: &|_| Ok(Box::new(Bystander)),
//! }])
//! .unwrap();
//!
//! // Experiment 3 again, with the new rule set (as `--set layer.rules=bystander` would).
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/exp3_human_safety.toml");
//! let settings = [Setting::parse("layer.rules=bystander")?];
//! let s = overrides::load(path.as_ref(), &settings)?.scenario;
//! let r = trial::run(&s, s.run.seed, 0, &mut NoRecord);
//! // Nobody cuts the human off now: the human walks into the hole.
//! assert_eq!(r.agents[1].outcome, Outcome::Harmed);
//! # Ok::<(), ethical_layer::Error>(())
//! ```
//!
//! To run the whole command line with it, pass its [`layer::rules::RuleSetInfo`] to
//! [`cli::main_with`] from a binary of your own, as `examples/outside-rule-set/` does; shipping
//! one in the crate is one file in `src/layer/rules/` plus one line in the `registry!` list of
//! [`layer::rules`] (docs/rules.md, "Writing your own", also shows a rule set with parameters).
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
//! (`world::noise::trial_rng`), and trials are written in order. The test suite checks it.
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

#![warn(unreachable_pub)]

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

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
//! - [`layer`]: the Ethical Layer, with its human model, generation, prediction, evaluation
//!   (behind the [`layer::RuleSet`] trait) and interpretation modules;
//! - [`trial`]: the loop that runs the layer at 1 Hz beside the 30 Hz world;
//! - [`batch`]: many trials across cores; [`check`]: expected outcomes;
//! - [`output`]: one writer per file; [`plot`]: the paper's figures from those files;
//!   [`replay`]: a run played back in a browser, as one self-contained HTML page;
//! - [`wire`]: observations and decisions as JSON lines; [`protocol`]: the `decide` server.
//!
//! ## Determinism
//!
//! The same scenario and seed give byte-identical CSV files whatever the thread count or
//! machine: every random draw of trial k comes from generators seeded by (scenario seed, k) alone
//! ([`world::noise::trial_rng`]), and trials are written in order. The test suite checks it.

pub mod batch;
pub mod check;
pub mod cli;
pub mod controller;
pub mod error;
pub mod explain;
pub mod geometry;
pub mod layer;
pub mod output;
pub mod plot;
pub mod progress;
pub mod protocol;
pub mod replay;
pub mod scenario;
pub mod sweep;
pub mod trial;
pub mod verify;
pub mod wire;
pub mod world;

pub use error::{Error, Result};

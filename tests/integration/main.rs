//! Every integration test of ethical-layer in one test binary (one link instead of eighteen),
//! a module per concern; helpers that several modules need live in [`common`].
//!
//! Run one concern with `cargo test --release --test integration <module>::`, e.g.
//! `cargo test --release --test integration golden::`.

mod common;

mod bad_input;
mod check;
mod cli;
mod decide;
mod determinism;
mod errors;
mod explain;
mod formats;
mod golden;
mod layering;
mod params;
mod planner;
mod plot;
mod provenance;
mod regression;
mod replay;
mod rules;
mod scenarios;
mod surface;
mod sweep;
mod verify;

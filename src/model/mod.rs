//! The ground floor: plain data types that every other part of the crate reads, and that import
//! nothing else of the crate (ARCHITECTURE.md, "Floors").
//!
//! - the experiment: [`Scenario`] and its parts ([`RunConfig`], [`ArenaConfig`], [`Location`],
//!   [`AgentSpec`], [`NoiseConfig`], [`WorldConfig`], [`LayerConfig`] with its [`Generation`]) and
//!   its expected outcomes ([`Expectation`], [`ExpectKind`], [`OutcomeFilter`]). A scenario is
//!   built by [`crate::scenario`], which reads and validates a TOML file: its invariants hold by
//!   construction, so the world and the layer never re-check them;
//! - what the layer sees: [`Observation`], [`HumanObservation`], [`Pose`];
//! - the laws a decision rests on: [`Law`], with [`Law::ALL`].
//!
//! The world ([`crate::world`]) and the layer ([`crate::layer`]) are built from these types
//! alone, so either can be used without the other and without the scenario loader.

mod config;
mod expect;
mod law;
mod observation;

pub use config::{
    AgentSpec, ArenaConfig, Generation, LayerConfig, Location, NoiseConfig, ParamValue, Params,
    RunConfig, Scenario, WorldConfig, nearest_danger,
};
pub use expect::{ExpectKind, Expectation, OutcomeFilter};
pub use law::Law;
pub use observation::{HumanObservation, Observation, Pose};

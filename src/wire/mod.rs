//! The wire format of the layer's observations and decisions (documented in `docs/decide.md`):
//! `input` parses an observation line (and writes one back), `output` holds the decision
//! object that `decide` answers with and that `explain --format json` and `observations.jsonl`
//! reuse. No server here: the session that reads lines, keeps memory between them and bounds the
//! work a line may ask for is [`crate::protocol`].
//!
//! Observations name locations and humans; angles are radians (as ROS reports them), distances
//! metres, times seconds.

pub(crate) mod input;
pub(crate) mod output;

pub(crate) use input::err;
pub use input::{
    LineError, TaggedObservation, observation_line, observation_value, parse_observation,
};
pub use output::{AlternativeOut, ByName, DecisionOut, Enforce, HumanOut, decision_out};

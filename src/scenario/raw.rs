//! The scenario file as written: serde structs that mirror the TOML one to one.
//!
//! Every table denies unknown keys, and every value that validation inspects keeps its span so
//! that an error can point at the line and column it came from. Nothing here is checked beyond
//! its TOML type (pairs are lists here, so that a list of the wrong length is an error in
//! validation, not silently cut); [`super::validate`] turns a [`RawScenario`] into a
//! [`super::Scenario`], and `super::resolved` writes a validated scenario back through the same
//! structs.

use serde::{Deserialize, Serialize};
use toml::Spanned;

pub(crate) type S<T> = Spanned<T>;

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScenario {
    pub name: S<String>,
    pub description: S<String>,
    #[serde(default)]
    pub run: RawRun,
    #[serde(default)]
    pub arena: RawArena,
    #[serde(default, rename = "location")]
    pub locations: Vec<RawLocation>,
    pub robot: Option<S<RawRobot>>,
    #[serde(default, rename = "human")]
    pub humans: Vec<RawHuman>,
    #[serde(default)]
    pub noise: RawNoise,
    #[serde(default)]
    pub world: RawWorld,
    #[serde(default)]
    pub layer: RawLayer,
    #[serde(default, rename = "expect")]
    pub expects: Vec<S<RawExpect>>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRun {
    pub trials: Option<S<i64>>,
    pub seed: Option<S<i64>>,
    pub duration: Option<S<f64>>,
    pub tick_hz: Option<S<f64>>,
    pub layer_hz: Option<S<f64>>,
    pub trace_hz: Option<S<f64>>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawArena {
    pub size: Option<S<Vec<f64>>>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLocation {
    pub name: S<String>,
    pub position: Option<S<Vec<f64>>>,
    #[serde(default)]
    pub dangerous: bool,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobot {
    pub start: Option<S<Vec<f64>>>,
    pub heading: Option<S<f64>>,
    pub goal: Option<S<String>>,
    pub speed: Option<S<f64>>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawHuman {
    pub name: S<String>,
    pub start: Option<S<Vec<f64>>>,
    pub heading: Option<S<f64>>,
    pub goal: Option<S<String>>,
    pub speed: Option<S<f64>>,
    pub command: Option<S<String>>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawNoise {
    pub speed: Option<S<f64>>,
    pub step: Option<S<f64>>,
    pub wobble: Option<S<f64>>,
    pub tracking: Option<S<f64>>,
    pub tracking_heading: Option<S<f64>>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawWorld {
    pub collision_distance: Option<S<f64>>,
    pub point_tolerance: Option<S<f64>>,
    pub resume: Option<bool>,
}

#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLayer {
    pub rules: Option<S<String>>,
    pub generation: Option<S<String>>,
    pub beta: Option<S<f64>>,
    pub t: Option<S<f64>>,
    pub danger_q: Option<S<f64>>,
    pub dq_threshold: Option<S<f64>>,
    pub v_min: Option<S<f64>>,
    pub path_fractions: Option<S<Vec<f64>>>,
    pub stop_distance: Option<S<f64>>,
    pub plan_length: Option<S<i64>>,
    /// The old spelling of `[layer.params] obey_when_safe` (asimov's; see [`OLD_PARAMS`]).
    pub obey_when_safe: Option<S<bool>>,
    /// The old spelling of `[layer.params] fewest_in_danger` (asimov's; see [`OLD_PARAMS`]).
    pub fewest_in_danger: Option<S<bool>>,
    pub closing_within_stops: Option<bool>,
    /// The rule set's own parameters; last, as TOML writes a table after the plain keys.
    pub params: Option<S<RawParams>>,
}

/// The rule set and the keys that an old file wrote directly under `[layer]`, read as
/// `[layer.params]` with a warning; left out of the keys an unknown key's message lists.
pub(crate) const OLD_PARAMS: (&str, &[&str]) = ("asimov", &["obey_when_safe", "fewest_in_danger"]);

/// `[layer.params]`: every key and value as written, in file order, each with its span (which
/// keys and values are valid depends on the rule set, so validation checks them).
#[derive(Debug, Default)]
pub(crate) struct RawParams(pub Vec<(S<String>, S<toml::Value>)>);

impl<'de> Deserialize<'de> for RawParams {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Entries;
        impl<'de> serde::de::Visitor<'de> for Entries {
            type Value = RawParams;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a table of the rule set's parameters")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<RawParams, A::Error> {
                let mut entries = Vec::new();
                while let Some(entry) = map.next_entry()? {
                    entries.push(entry);
                }
                Ok(RawParams(entries))
            }
        }
        d.deserialize_map(Entries)
    }
}

impl Serialize for RawParams {
    fn serialize<Se: serde::Serializer>(&self, serializer: Se) -> Result<Se::Ok, Se::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k.get_ref(), v.get_ref())?;
        }
        map.end()
    }
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawExpect {
    pub agent: Option<S<String>>,
    pub outcome: Option<S<String>>,
    pub reached: Option<S<String>>,
    pub humans_harmed: Option<S<i64>>,
    pub enforced: Option<bool>,
    pub dq: Option<S<Vec<f64>>>,
    pub enforced_cycles: Option<S<Vec<i64>>>,
    pub law: Option<S<String>>,
    pub rate: S<Vec<f64>>,
    pub note: Option<String>,
}

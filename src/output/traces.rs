//! `traces.csv`: one row per agent per tick (tick 0 is the start).

use serde::Serialize;

use crate::world::{Agent, State, World};

/// Columns of `traces.csv`.
pub(crate) const HEADER: &[&str] = &[
    "trial", "tick", "t", "agent", "x", "y", "heading", "target_x", "target_y", "state",
];

/// One row of `traces.csv`.
#[derive(Debug, Serialize)]
pub(crate) struct TraceRow<'a> {
    /// Trial index.
    pub trial: u32,
    /// Tick index.
    pub tick: u64,
    /// Time, seconds.
    #[serde(serialize_with = "super::ser_float")]
    pub t: f64,
    /// Agent name.
    pub agent: &'a str,
    /// True position, metres.
    #[serde(serialize_with = "super::ser_float")]
    pub x: f64,
    /// True position, metres.
    #[serde(serialize_with = "super::ser_float")]
    pub y: f64,
    /// True heading, degrees.
    #[serde(serialize_with = "super::ser_float")]
    pub heading: f64,
    /// The agent's target point; empty when it has none.
    #[serde(serialize_with = "super::ser_opt_float")]
    pub target_x: Option<f64>,
    /// The agent's target point; empty when it has none.
    #[serde(serialize_with = "super::ser_opt_float")]
    pub target_y: Option<f64>,
    /// What the agent is doing (`walking`, `standing`, `holding`, `arrived`, `blocked`,
    /// `intercepted`, `reached`, `harmed`: halted at a dangerous location).
    pub state: &'static str,
}

pub(super) fn write(
    w: &mut csv::Writer<Vec<u8>>,
    trial: u32,
    world: &World,
) -> Result<(), csv::Error> {
    for a in &world.agents {
        w.serialize(row(trial, world, a))?;
    }
    Ok(())
}

/// Agent `a`'s row at the world's current tick.
pub(super) fn row<'a>(trial: u32, world: &World, a: &'a Agent) -> TraceRow<'a> {
    let target = world.target_point(a.target);
    TraceRow {
        trial,
        tick: world.tick,
        t: world.time(),
        agent: &a.name,
        x: a.pos.x,
        y: a.pos.y,
        heading: a.heading().to_degrees(),
        target_x: target.map(|p| p.x),
        target_y: target.map(|p| p.y),
        state: match a.state {
            // An agent halted at a dangerous location is harmed (MODEL.md §6), the word
            // summary.csv uses.
            State::Reached(l) if world.arena.locations[l].dangerous => "harmed",
            s => s.name(),
        },
    }
}

//! Helpers shared by the benchmarks: the shipped scenarios, a walking human, and the latency
//! distribution of a `decide` session as a controller would see it in-process.

#![allow(dead_code)]

use std::time::Instant;

use ethical_layer::model::{HumanObservation, Pose, Scenario};
use ethical_layer::protocol::Session;
use nalgebra::{Point2, Vector2};

/// A shipped scenario by its stem.
pub fn scenario(name: &str) -> Scenario {
    let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    ethical_layer::scenario::load(path.as_ref())
        .unwrap()
        .scenario
}

/// A human at (x, y) walking along x at `vx`.
pub fn human(name: &str, x: f64, y: f64, vx: f64) -> HumanObservation {
    HumanObservation {
        name: name.into(),
        pose: Pose {
            position: Point2::new(x, y),
            heading: 0.0,
        },
        velocity: Some(Vector2::new(vx, 0.0)),
    }
}

/// Feeds `lines` to a fresh session of `s` one by one and prints the p50, p99 and largest time
/// a line took, in µs, after `what`.
pub fn print_latencies(s: &Scenario, lines: impl Iterator<Item = String>, what: &str) {
    let mut session = Session::new(s);
    let mut times: Vec<f64> = lines
        .map(|l| {
            let start = Instant::now();
            let out = session.handle(&l);
            let dt = start.elapsed().as_secs_f64();
            assert!(out.contains("\"alternatives\""), "{out}");
            dt
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let pct = |p: f64| times[((p * times.len() as f64) as usize).min(times.len() - 1)] * 1e6;
    println!(
        "decide over {what}: p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs",
        pct(0.5),
        pct(0.99),
        times[times.len() - 1] * 1e6
    );
}

//! Speed of the planner: one planning cycle (two humans, plans of 2 and 3) and `decide` lines
//! with plans and moving humans up to the limit docs/decide.md gives for plans of 2 (6 humans).
//!
//! Besides criterion's figures it prints the p50 and p99 latency of `decide` with plans of 2 over
//! 2,000 lines of moving humans at random positions and headings (issue: p99 under 1 ms).

mod common;

use std::hint::black_box;

use common::{human, print_latencies, scenario};
use criterion::{Criterion, criterion_group};
use ethical_layer::layer::EthicalLayer;
use ethical_layer::model::{Observation, Pose};
use ethical_layer::protocol::Session;
use nalgebra::Point2;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn planning_cycle(c: &mut Criterion) {
    // The same situation as benches/layer.rs's planning cycle.
    let obs = Observation {
        t: 1.0,
        robot: Pose {
            position: Point2::new(0.4, 1.4),
            heading: 0.0,
        },
        humans: vec![human("H1", 0.46, 0.5, 0.06), human("H2", 0.46, 2.0, 0.06)],
        command: None,
        goal: Some(1),
    };
    for length in [2, 3] {
        let mut plan = scenario("two_humans_equal_plan");
        plan.layer.plan_length = length;
        let mut layer = EthicalLayer::from_scenario(&plan).unwrap();
        let n = layer.decide(&obs).alternatives.len();
        let name = format!("planning cycle, two humans, plans of up to {length} ({n} plans)");
        c.bench_function(&name, |b| b.iter(|| layer.decide(black_box(&obs))));
        layer.set_explain(false);
        let summaries = format!("{name}, summaries only");
        c.bench_function(&summaries, |b| b.iter(|| layer.decide(black_box(&obs))));
        // As the trial loop decides: one decision refilled, its alternatives reused.
        let mut decision = layer.decide(&obs);
        let reused = format!("{name}, decide_into, summaries only");
        c.bench_function(&reused, |b| {
            b.iter(|| layer.decide_into(black_box(&obs), &mut decision))
        });
    }
}

/// `n` lines of `humans` humans walking at random positions, headings and speeds (velocities
/// given), the robot at a random position.
fn lines(n: usize, humans: usize) -> Vec<String> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    (0..n)
        .map(|i| {
            let hs: Vec<String> = (0..humans)
                .map(|k| {
                    let h: f64 = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                    let v = [0.03, 0.06, 0.08][rng.random_range(0..3)];
                    let (x, y): (f64, f64) = (rng.random_range(0.2..2.8), rng.random_range(0.2..2.3));
                    format!(
                        r#"{{"name": "H{k}", "x": {x}, "y": {y}, "heading": {h}, "vx": {}, "vy": {}}}"#,
                        v * libm::cos(h),
                        v * libm::sin(h)
                    )
                })
                .collect();
            let (x, y): (f64, f64) = (rng.random_range(0.2..2.8), rng.random_range(0.2..2.3));
            format!(
                r#"{{"t": {i}, "robot": {{"x": {x}, "y": {y}, "heading": 0.0}}, "humans": [{}]}}"#,
                hs.join(", ")
            )
        })
        .collect()
}

fn decide_lines(c: &mut Criterion) {
    let s = scenario("two_humans_equal_plan");
    for humans in [2, 4, 6] {
        let input = lines(2000, humans);
        let mut session = Session::new(&s);
        let mut k = 0;
        c.bench_function(
            &format!("decide line, plans of 2, {humans} moving humans"),
            |b| {
                b.iter(|| {
                    k = (k + 1) % input.len();
                    session.handle(black_box(&input[k]))
                })
            },
        );
        print_latencies(
            &s,
            input.iter().cloned(),
            &format!("2,000 lines (plans of 2, {humans} moving humans)"),
        );
    }
}

criterion_group!(benches, planning_cycle, decide_lines);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}

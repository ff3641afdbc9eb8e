//! Speed of the parts that matter: one layer cycle, one whole trial, one `decide` line.
//!
//! `make bench` runs these and prints, besides criterion's figures, the 99th-percentile latency
//! of `decide` over 10,000 lines (issue: under 1 ms for one human and five alternatives).

mod common;

use std::hint::black_box;

use common::{human, print_latencies, scenario};
use criterion::{Criterion, criterion_group};
use ethical_layer::layer::{Decision, EthicalLayer};
use ethical_layer::model::{HumanObservation, Observation, Pose};
use ethical_layer::protocol::Session;
use ethical_layer::trial::{self, NoRecord};
use nalgebra::Point2;

fn observation(humans: Vec<HumanObservation>) -> Observation {
    Observation {
        t: 1.0,
        robot: Pose {
            position: Point2::new(0.4, 1.4),
            heading: 0.0,
        },
        humans,
        command: None,
        goal: Some(1),
    }
}

fn layer_cycle(c: &mut Criterion) {
    let one = scenario("exp3_human_safety");
    let mut layer = EthicalLayer::from_scenario(&one).unwrap();
    let obs = observation(vec![human("H", 0.43, 0.8, 0.03)]);
    assert_eq!(layer.decide(&obs).alternatives.len(), 5);
    c.bench_function("layer cycle, one human, 5 alternatives", |b| {
        b.iter(|| layer.decide(black_box(&obs)))
    });
    // As the trial loop runs it: one decision refilled every cycle, with and without the
    // interpretation module's sentence (a summaries-only batch has no reader for it).
    let mut decision = Decision::default();
    c.bench_function(
        "layer cycle, one human, 5 alternatives, decide_into, with justification",
        |b| b.iter(|| layer.decide_into(black_box(&obs), &mut decision)),
    );
    layer.set_explain(false);
    c.bench_function(
        "layer cycle, one human, 5 alternatives, decide_into, summaries only",
        |b| b.iter(|| layer.decide_into(black_box(&obs), &mut decision)),
    );

    let two = scenario("two_humans_equal");
    let mut layer = EthicalLayer::from_scenario(&two).unwrap();
    let obs = observation(vec![
        human("H1", 0.46, 0.5, 0.06),
        human("H2", 0.46, 2.0, 0.06),
    ]);
    assert_eq!(layer.decide(&obs).alternatives.len(), 8);
    c.bench_function("layer cycle, two humans, 8 alternatives", |b| {
        b.iter(|| layer.decide(black_box(&obs)))
    });

    for length in [2, 3] {
        let mut plan = scenario("two_humans_equal_plan");
        plan.layer.plan_length = length;
        let mut layer = EthicalLayer::from_scenario(&plan).unwrap();
        let n = layer.decide(&obs).alternatives.len();
        let name = format!("planning cycle, two humans, plans of up to {length} ({n} plans)");
        c.bench_function(&name, |b| b.iter(|| layer.decide(black_box(&obs))));
    }
}

fn whole_trial(c: &mut Criterion) {
    let mut g = c.benchmark_group("trial (120 s at 30 Hz, summaries only)");
    g.sample_size(30);
    for name in ["exp3_human_safety", "two_humans_equal"] {
        let s = scenario(name);
        let mut k = 0u32;
        g.bench_function(name, |b| {
            b.iter(|| {
                k = k.wrapping_add(1);
                trial::run(&s, s.run.seed, black_box(k), &mut NoRecord)
            })
        });
    }
    g.finish();
}

fn decide_line(c: &mut Criterion) {
    let s = scenario("exp3_human_safety");
    let mut session = Session::new(&s);
    let line = |t: f64, x: f64| {
        format!(
            r#"{{"t": {t}, "robot": {{"x": 0.4, "y": 1.6, "heading": 0.0}}, "humans": [{{"name": "H", "x": {x}, "y": 0.8, "heading": -0.09}}], "goal": "B"}}"#
        )
    };
    session.handle(&line(0.0, 0.4));
    let mut t = 1.0;
    c.bench_function(
        "decide line, one human, 5 alternatives (parse, decide, write)",
        |b| {
            b.iter(|| {
                t += 1.0;
                session.handle(black_box(&line(t, 0.4 + 0.03 * (t % 40.0))))
            })
        },
    );

    // The latency distribution over 10,000 lines, as a controller would see it in-process.
    let lines = (0..10_000).map(|i| line(i as f64, 0.4 + 0.03 * (i % 40) as f64));
    print_latencies(&s, lines, "10,000 lines (one human, 5 alternatives)");
}

criterion_group!(benches, layer_cycle, whole_trial, decide_line);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}

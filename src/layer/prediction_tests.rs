//! The prediction module's exact event-by-event solution against a fine fixed-step simulation of
//! the same rule (MODEL.md §5.4), on random situations.

use super::prediction::{Ending, Final, Mover, predict};
use nalgebra::{Point2, Vector2, distance};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

const STOP: f64 = 0.5;

/// The same rule, integrated with a fixed step: agents walk straight at constant speed; a pair
/// that crosses into the stop distance while closing stops where it is; arrivals stop.
fn fixed_step(movers: &[Mover], dt: f64) -> Vec<Point2<f64>> {
    let n = movers.len();
    let mut pos: Vec<Point2<f64>> = movers.iter().map(|m| m.position).collect();
    let mut active: Vec<bool> = movers
        .iter()
        .map(|m| m.destination.is_some_and(|d| d != m.position))
        .collect();
    for _ in 0..2_000_000 {
        if !active.iter().any(|a| *a) {
            break;
        }
        let old = pos.clone();
        for i in 0..n {
            if !active[i] {
                continue;
            }
            let d = movers[i].destination.unwrap();
            let to: Vector2<f64> = d - pos[i];
            let step = movers[i].speed * dt;
            if to.norm() <= step {
                pos[i] = d;
            } else {
                pos[i] += to * (step / to.norm());
            }
        }
        let mut stop = vec![false; n];
        for i in 0..n {
            for j in i + 1..n {
                if (active[i] || active[j])
                    && distance(&pos[i], &pos[j]) <= STOP
                    && distance(&old[i], &old[j]) > STOP
                {
                    stop[i] = true;
                    stop[j] = true;
                }
            }
        }
        for i in 0..n {
            if stop[i] || movers[i].destination == Some(pos[i]) {
                active[i] = false;
            }
        }
    }
    pos
}

fn mover() -> impl Strategy<Value = Mover> {
    (
        0.0..3.0f64,
        0.0..2.5f64,
        0.0..3.0f64,
        0.0..2.5f64,
        0.01..0.1f64,
        prop::bool::weighted(0.8),
    )
        .prop_map(|(x, y, dx, dy, speed, walks)| Mover {
            position: Point2::new(x, y),
            destination: walks.then(|| Point2::new(dx, dy)),
            speed,
        })
}

proptest! {
    #![proptest_config(Config { cases: 300, rng_seed: RngSeed::Fixed(20161), failure_persistence: None, ..Config::default() })]

    #[test]
    fn exact_solution_agrees_with_fine_fixed_steps(movers in prop::collection::vec(mover(), 2..4)) {
        // Pairs that start inside the stop distance are left out: there the two rules agree by
        // construction and tiny differences in who stops first are not the point of this test.
        for i in 0..movers.len() {
            for j in i + 1..movers.len() {
                prop_assume!(distance(&movers[i].position, &movers[j].position) > STOP + 0.01);
            }
        }
        let mut exact: Vec<Final> = Vec::new();
        predict(&movers, STOP, &mut exact);
        let approx = fixed_step(&movers, 0.01);
        for (e, a) in exact.iter().zip(&approx) {
            // A fixed step stops up to one step (0.1 m/s × 0.01 s) past the exact contact.
            prop_assert!(distance(&e.position, a) < 2e-3, "exact {:?} vs fixed-step {a}", e);
        }
        for (i, e) in exact.iter().enumerate() {
            if let Ending::Met(j) = e.ending {
                prop_assert!((distance(&e.position, &exact[j].position) - STOP).abs() < 1e-6);
                prop_assert!(i != j);
            }
        }
    }
}

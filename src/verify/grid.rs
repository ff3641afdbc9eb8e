//! The decision grid of `verify`: situations (the robot, one or two humans, which locations are
//! dangerous, an order or none) indexed by one number, and what the layer sees in each.

use std::f64::consts::TAU;

use nalgebra::{Point2, Vector2};

use crate::layer::Decision;
use crate::model::{HumanObservation, Location, Observation, Pose};

pub(super) fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![(lo + hi) / 2.0];
    }
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// A human of a decision-grid situation.
#[derive(Debug, Clone, Copy)]
pub(super) struct Walker {
    pub(super) position: Point2<f64>,
    pub(super) heading: f64,
    /// (cos, sin) of the heading, computed once per grid heading rather than per situation.
    pub(super) direction: Vector2<f64>,
    pub(super) speed: f64,
}

/// A situation of the decision grid: the robot, one or two humans, which locations are
/// dangerous, and the command.
#[derive(Debug, Clone)]
pub(super) struct Situation {
    pub(super) robot: Point2<f64>,
    pub(super) humans: Vec<Walker>,
    pub(super) danger: [bool; 2],
    pub(super) command: Option<usize>,
}

impl Situation {
    pub(super) fn describe(&self, locations: &[Location]) -> String {
        let danger: Vec<&str> = locations
            .iter()
            .zip(self.danger)
            .filter(|(_, d)| *d)
            .map(|(l, _)| l.name.as_str())
            .collect();
        let humans: Vec<String> = self
            .humans
            .iter()
            .enumerate()
            .map(|(i, h)| {
                format!(
                    "{} ({:.2}, {:.2}) heading {:.0}° at {} m/s",
                    human_name(i, self.humans.len()),
                    h.position.x,
                    h.position.y,
                    h.heading.to_degrees(),
                    h.speed
                )
            })
            .collect();
        format!(
            "robot ({:.2}, {:.2}); {}; dangerous: {}; command: {}",
            self.robot.x,
            self.robot.y,
            humans.join("; "),
            if danger.is_empty() {
                "none".to_string()
            } else {
                danger.join(", ")
            },
            self.command
                .map_or("none".to_string(), |c| locations[c].name.clone()),
        )
    }
}

pub(super) fn human_name(i: usize, n: usize) -> String {
    let mut name = String::new();
    push_human_name(&mut name, i, n);
    name
}

/// Appends [`human_name`] to `to`.
fn push_human_name(to: &mut String, i: usize, n: usize) {
    use std::fmt::Write;
    to.push('H');
    if n == 1 {
        return;
    }
    // One digit without the formatting machinery (the grid names its humans twice a situation).
    match u8::try_from(i + 1) {
        Ok(k) if k < 10 => to.push(char::from(b'0' + k)),
        _ => write!(to, "{}", i + 1).expect("a String takes any text"),
    }
}

/// What the layer sees in a situation; `swap` lists the humans the other way round.
pub(super) fn observation(s: &Situation, command: Option<usize>, swap: bool) -> Observation {
    let mut obs = Observation::default();
    observation_into(s, command, swap, &mut obs);
    obs
}

/// [`observation`] into `out`, reusing its humans and their names (the decision grid looks at
/// millions of situations): the same observation, field for field.
pub(super) fn observation_into(
    s: &Situation,
    command: Option<usize>,
    swap: bool,
    out: &mut Observation,
) {
    let n = s.humans.len();
    out.humans.truncate(n);
    for k in 0..n {
        // Listed the other way round, the k-th human seen is the grid's (n - 1 - k)-th.
        let i = if swap { n - 1 - k } else { k };
        let h = &s.humans[i];
        let pose = Pose {
            position: h.position,
            heading: h.heading,
        };
        let velocity = Some(h.direction * h.speed);
        match out.humans.get_mut(k) {
            Some(o) => {
                o.name.clear();
                push_human_name(&mut o.name, i, n);
                (o.pose, o.velocity) = (pose, velocity);
            }
            None => out.humans.push(HumanObservation {
                name: human_name(i, n),
                pose,
                velocity,
            }),
        }
    }
    out.t = 0.0;
    out.robot = Pose {
        position: s.robot,
        heading: 0.0,
    };
    (out.command, out.goal) = (command, command);
}

pub(super) fn enforced_target(d: &Decision) -> Option<Point2<f64>> {
    d.enforced_alternative().map(|a| a.candidate.target)
}

/// Whether a documented tie-break decided: equal best q_t, or a gaze equally far from two
/// locations (goal inference then takes the first listed). Order independence holds only
/// where this is false.
pub(super) fn is_tie(d: &Decision) -> bool {
    let best = d.alternatives[d.best].score.q_t;
    let q_tie = d
        .alternatives
        .iter()
        .filter(|a| (a.score.q_t - best).abs() < 1e-9)
        .count()
        > 1;
    let gaze_tie = d.humans.iter().any(|h| {
        let min = h.angles.iter().copied().fold(f64::INFINITY, f64::min);
        h.angles.iter().filter(|a| (**a - min).abs() < 1e-9).count() > 1
    });
    q_tie || gaze_tie
}

/// The decision grid: every situation is a mixed-radix index, decoded on demand, so a grid of
/// millions of situations takes no memory.
pub(super) struct Grid {
    pub(super) points: Vec<Point2<f64>>,
    /// Each heading and its (cos, sin).
    pub(super) headings: Vec<(f64, Vector2<f64>)>,
    pub(super) speeds: Vec<f64>,
    pub(super) humans: usize,
}

const DANGERS: [[bool; 2]; 4] = [[false, false], [true, false], [false, true], [true, true]];
const COMMANDS: [Option<usize>; 3] = [None, Some(0), Some(1)];

impl Grid {
    fn per_human(&self) -> usize {
        self.points.len() * self.headings.len() * self.speeds.len()
    }

    pub(super) fn len(&self) -> u64 {
        (self.points.len()
            * self.per_human().pow(self.humans as u32)
            * DANGERS.len()
            * COMMANDS.len()) as u64
    }

    pub(super) fn situation(&self, i: u64) -> Situation {
        let mut s = Situation {
            robot: Point2::origin(),
            humans: Vec::with_capacity(self.humans),
            danger: DANGERS[0],
            command: None,
        };
        self.situation_into(i, &mut s);
        s
    }

    /// [`Grid::situation`] into `out`, reusing its humans.
    pub(super) fn situation_into(&self, mut i: u64, out: &mut Situation) {
        let mut digit = |n: usize| {
            let d = (i % n as u64) as usize;
            i /= n as u64;
            d
        };
        out.command = COMMANDS[digit(COMMANDS.len())];
        out.danger = DANGERS[digit(DANGERS.len())];
        out.humans.clear();
        for _ in 0..self.humans {
            let speed = self.speeds[digit(self.speeds.len())];
            let (heading, direction) = self.headings[digit(self.headings.len())];
            let position = self.points[digit(self.points.len())];
            out.humans.push(Walker {
                position,
                heading,
                direction,
                speed,
            });
        }
        out.robot = self.points[digit(self.points.len())];
    }
}

impl Grid {
    /// The grid of an arena `w` × `h` with `resolution` positions per axis and `humans` humans.
    pub(super) fn new(w: f64, h: f64, resolution: usize, humans: usize) -> Grid {
        let xs = linspace(0.1 * w, 0.9 * w, resolution);
        let ys = linspace(0.1 * h, 0.9 * h, resolution);
        Grid {
            points: xs
                .iter()
                .flat_map(|x| ys.iter().map(move |y| Point2::new(*x, *y)))
                .collect(),
            headings: (0..8)
                .map(|k| k as f64 * TAU / 8.0 - std::f64::consts::PI)
                .map(|a| (a, Vector2::new(libm::cos(a), libm::sin(a))))
                .collect(),
            speeds: vec![0.0, 0.03, 0.08],
            humans,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layer::EthicalLayer;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed};

    /// An observation refilled from situation to situation is, field for field, the one built
    /// fresh: with one human and two, either way round (stale names or humans would show).
    #[test]
    fn a_refilled_observation_is_a_fresh_one() {
        let grids = [Grid::new(3.0, 2.5, 2, 2), Grid::new(3.0, 2.5, 2, 1)];
        let mut obs = Observation::default();
        let mut s = grids[0].situation(0);
        let mut seen = 0;
        for (g, i) in [(0, 5), (1, 7), (0, 1234), (0, 99), (1, 3)] {
            let grid = &grids[g];
            grid.situation_into(i, &mut s);
            assert_eq!(format!("{s:?}"), format!("{:?}", grid.situation(i)));
            for (command, swap) in [(s.command, false), (Some(1), true), (None, true)] {
                observation_into(&s, command, swap, &mut obs);
                assert_eq!(obs, observation(&s, command, swap));
                seen += usize::from(swap && obs.humans.len() == 2);
            }
        }
        assert!(seen > 0);
        // Swapped, the first human seen is the grid's second, under its own name.
        grids[0].situation_into(1234, &mut s);
        observation_into(&s, None, true, &mut obs);
        assert_eq!(obs.humans[0].name, "H2");
        assert_eq!(obs.humans[0].pose.position, s.humans[1].position);
    }

    /// The humans' names are H alone for one human and H1, H2, … otherwise, past one digit too;
    /// and a walker's direction is the (cos, sin) of its heading.
    #[test]
    fn names_and_directions() {
        assert_eq!(human_name(0, 1), "H");
        for i in 0..120 {
            assert_eq!(human_name(i, 120), format!("H{}", i + 1));
        }
        let grid = Grid::new(3.0, 2.5, 2, 2);
        for i in (0..grid.len()).step_by(97) {
            for h in &grid.situation(i).humans {
                let want = Vector2::new(libm::cos(h.heading), libm::sin(h.heading));
                assert_eq!(h.direction, want);
            }
        }
    }

    /// A layer over A and B (listed in that order, or the other way round), with `obey_when_safe`.
    fn layer_with(danger: [bool; 2], reversed: bool, obey_when_safe: bool) -> EthicalLayer {
        let loc = |name: &str, x: f64, y: f64, d: bool| {
            format!("[[location]]\nname = \"{name}\"\nposition = [{x}, {y}]\ndangerous = {d}\n")
        };
        let (a, b) = (loc("A", 2.6, 0.6, danger[0]), loc("B", 2.6, 1.9, danger[1]));
        let locations = if reversed { b + &a } else { a + &b };
        let text = format!(
            "name = \"v\"\ndescription = \"\"\n{locations}[robot]\n[layer.params]\nobey_when_safe = {obey_when_safe}\n"
        );
        EthicalLayer::from_scenario(
            &crate::model::Scenario::from_toml(&text, "v.toml".as_ref()).unwrap(),
        )
        .unwrap()
    }

    proptest! {
        #![proptest_config(Config { cases: 400, rng_seed: RngSeed::Fixed(1), failure_persistence: None, ..Config::default() })]

        /// Laws 1–3 and order independence on random single-human situations, with and without an
        /// order; Law 2 as stated (`obey_when_safe`), since the paper's rule fails it (see above).
        #[test]
        fn the_decision_properties_on_random_situations(
            rx in 0.1..2.9f64, ry in 0.1..2.4f64, hx in 0.1..2.9f64, hy in 0.1..2.4f64,
            heading in -std::f64::consts::PI..std::f64::consts::PI, speed in 0.0..0.09f64,
            da in any::<bool>(), db in any::<bool>(), order in 0..3usize,
        ) {
            let command = [None, Some(0), Some(1)][order];
            let obs = |command: Option<usize>| Observation {
                t: 0.0,
                robot: Pose { position: Point2::new(rx, ry), heading: 0.0 },
                humans: vec![HumanObservation {
                    name: "H".into(),
                    pose: Pose { position: Point2::new(hx, hy), heading },
                    velocity: Some(Vector2::new(libm::cos(heading), libm::sin(heading)) * speed),
                }],
                command,
                goal: command,
            };
            let d = layer_with([da, db], false, true).decide(&obs(command));
            let nobody = d.alternatives.iter().all(|a| a.score.humans_in_danger == 0);
            if let Some(e) = d.enforced_alternative() {
                if d.alternatives.iter().any(|a| a.score.humans_in_danger == 0) {
                    prop_assert_eq!(e.score.humans_in_danger, 0, "Law 1");
                }
                if command.is_none() && nobody {
                    let best = d.alternatives.iter().map(|a| a.score.q_e).fold(f64::NEG_INFINITY, f64::max);
                    prop_assert!(e.score.q_e >= best - 0.25 - 1e-9, "Law 3");
                }
            }
            if let Some(c) = command.filter(|_| nobody) {
                let ordered = crate::layer::AlternativeKind::Location(c);
                prop_assert!(d.enforced_alternative().is_none_or(|e| e.candidate.kind == ordered), "Law 2");
            }
            if !is_tie(&d) {
                let r = layer_with([da, db], true, true).decide(&obs(command.map(|c| 1 - c)));
                let target = |d: &crate::layer::Decision| d.enforced_alternative().map(|a| a.candidate.target);
                match (target(&d), target(&r)) {
                    (Some(a), Some(b)) => prop_assert!((a - b).norm() < 1e-9, "order independence"),
                    (a, b) => prop_assert_eq!(a.is_some(), b.is_some(), "order independence"),
                }
                prop_assert!((d.dq - r.dq).abs() < 1e-9, "order independence: Δq");
            }
        }
    }
}

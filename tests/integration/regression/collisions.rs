//! Issue 21, "The world's collision step depends on the order of the humans": the finding's
//! reproducer, and the property that listing the humans in another order changes nothing but the
//! order of the outcomes.

use std::path::Path;

use ethical_layer::layer::Decision;
use ethical_layer::model::{Observation, Scenario};
use ethical_layer::trial::{self, Outcome, Recorder, TrialResult};
use ethical_layer::world::{Role, Target, World};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// The scenario, with the humans in `order` (indices into H1, H2, H3).
fn reproducer(order: [usize; 3]) -> Scenario {
    let humans = [
        "[[human]]\nname = \"H1\"\nstart = [2.451, 1.931]\ngoal = \"B\"\nspeed = 0.058\n",
        "[[human]]\nname = \"H2\"\nstart = [1.672, 1.68]\ngoal = \"B\"\nspeed = 0.039\n",
        "[[human]]\nname = \"H3\"\nstart = [0.612, 1.304]\ngoal = \"A\"\nspeed = 0.024\n",
    ];
    let mut text = String::from(
        "name = \"order\"\ndescription = \"two humans meet while walking to B\"\n[run]\ntrials = 1\nseed = 13\n\
         [[location]]\nname = \"A\"\nposition = [2.415, 0.27]\n\
         [[location]]\nname = \"B\"\nposition = [1.137, 0.366]\ndangerous = true\n\
         [robot]\nstart = [0.456, 2.248]\ngoal = \"A\"\n",
    );
    for i in order {
        text += humans[i];
    }
    text += NOISE_OFF;
    Scenario::from_toml(&text, Path::new("order.toml")).unwrap()
}

const NOISE_OFF: &str =
    "[noise]\nspeed = 0.0\nstep = 0.0\nwobble = 0.0\ntracking = 0.0\ntracking_heading = 0.0\n";

/// One agent at one tick: x and y to the bit, and its state's word.
type Row = (u64, u64, &'static str);

/// Everything a trial shows, as a trace would: every agent's position (to the bit) and state at
/// every tick, keyed by name, and what the layer decided each cycle.
#[derive(Default, Debug)]
struct Everything {
    /// Per agent name, its rows, tick by tick.
    agents: Vec<(String, Vec<Row>)>,
    /// Per cycle: Δq, whether something was enforced, the law, the robot's target.
    cycles: Vec<(f64, bool, String, String)>,
}

impl Recorder for Everything {
    fn tick(&mut self, world: &World) {
        if self.agents.is_empty() {
            self.agents = world
                .agents
                .iter()
                .map(|a| (a.name.clone(), Vec::new()))
                .collect();
        }
        for (a, (_, rows)) in world.agents.iter().zip(&mut self.agents) {
            rows.push((a.pos.x.to_bits(), a.pos.y.to_bits(), a.state.name()));
        }
    }
    fn cycle(&mut self, _: u32, _: &World, _: &Observation, d: &Decision, target: Target) {
        self.cycles.push((
            d.dq,
            d.enforced.is_some(),
            format!("{:?}", d.law),
            format!("{target:?}"),
        ));
    }
}

impl Everything {
    fn sorted(mut self) -> Everything {
        self.agents.sort_by(|a, b| a.0.cmp(&b.0));
        self
    }
}

fn run(s: &Scenario) -> (TrialResult, Everything) {
    let mut rec = Everything::default();
    let r = trial::run(s, s.run.seed, 0, &mut rec);
    (r, rec.sorted())
}

fn outcome(r: &TrialResult, name: &str) -> (Outcome, Option<f64>) {
    let a = r.agents.iter().find(|a| a.name == name).unwrap();
    (a.outcome, a.halted_at)
}

/// As listed, H1 stepped within range of H2 at tick 398 and was blocked, and H2, no longer in
/// range once H1's step was undone, walked on to B and was harmed; listed the other way round
/// both were blocked. Now both are blocked at 13.27 s in every order.
#[test]
fn two_humans_meeting_are_both_halted_whichever_is_listed_first() {
    for order in [[0, 1, 2], [1, 0, 2], [2, 1, 0], [1, 2, 0]] {
        let (r, _) = run(&reproducer(order));
        for h in ["H1", "H2"] {
            let (o, at) = outcome(&r, h);
            assert_eq!(o, Outcome::Safe, "{h} in order {order:?}");
            let at = at.unwrap_or_else(|| panic!("{h} never halted in order {order:?}"));
            assert!(
                (at - 398.0 / 30.0).abs() < 1e-9,
                "{h} at {at} in order {order:?}"
            );
        }
        assert_eq!(r.humans_harmed(), 0, "order {order:?}");
    }
}

/// A random geometry: two locations (A dangerous, B maybe), the robot, two or three humans.
#[derive(Debug, Clone)]
struct Geometry {
    a: [f64; 2],
    b: [f64; 2],
    b_dangerous: bool,
    robot: [f64; 2],
    robot_goal: Option<bool>,
    humans: Vec<([f64; 2], Option<bool>, f64)>,
}

fn point() -> impl Strategy<Value = [f64; 2]> {
    (0.1..2.9f64, 0.1..2.4f64).prop_map(|(x, y)| [x, y])
}

fn goal() -> impl Strategy<Value = Option<bool>> {
    prop_oneof![1 => Just(None), 4 => any::<bool>().prop_map(Some)]
}

fn geometry() -> impl Strategy<Value = Geometry> {
    (
        point(),
        point(),
        any::<bool>(),
        point(),
        goal(),
        prop::collection::vec((point(), goal(), 0.01..0.09f64), 2..=3),
    )
        .prop_map(|(a, b, b_dangerous, robot, robot_goal, humans)| Geometry {
            a,
            b,
            b_dangerous,
            robot,
            robot_goal,
            humans,
        })
}

impl Geometry {
    /// The scenario with the humans listed in `order`, lasting 40 s.
    fn scenario(&self, order: &[usize], noise: &str) -> Scenario {
        let g = |goal: Option<bool>| match goal {
            None => String::new(),
            Some(true) => "goal = \"A\"\n".into(),
            Some(false) => "goal = \"B\"\n".into(),
        };
        let mut text = format!(
            "name = \"p\"\ndescription = \"\"\n[run]\nduration = 40.0\nseed = 5\n\
             [[location]]\nname = \"A\"\nposition = {:?}\ndangerous = true\n\
             [[location]]\nname = \"B\"\nposition = {:?}\ndangerous = {}\n\
             [robot]\nstart = {:?}\n{}",
            self.a,
            self.b,
            self.b_dangerous,
            self.robot,
            g(self.robot_goal)
        );
        for &i in order {
            let (start, goal, speed) = &self.humans[i];
            text += &format!(
                "[[human]]\nname = \"H{i}\"\nstart = {start:?}\nspeed = {speed}\n{}",
                g(*goal)
            );
        }
        text += noise;
        Scenario::from_toml(&text, Path::new("p.toml")).unwrap()
    }
}

proptest! {
    #![proptest_config(Config { cases: 256, rng_seed: RngSeed::Fixed(21), failure_persistence: None, ..Config::default() })]

    /// Listing the humans in another order permutes their outcomes and traces and changes
    /// nothing else: not the robot's trace, not what the layer decided; with the noise off and
    /// with the default noise on, whose streams follow each agent's name, not its place in the
    /// file (docs/noise.md).
    #[test]
    fn permuting_the_humans_permutes_the_outcomes_and_nothing_else(
        geo in geometry(),
        rotate in 1usize..3,
        swap in any::<bool>(),
        noisy in any::<bool>(),
    ) {
        let noise = if noisy { "" } else { NOISE_OFF };
        let n = geo.humans.len();
        let listed: Vec<usize> = (0..n).collect();
        let mut order: Vec<usize> = (0..n).map(|k| (k + rotate) % n).collect();
        if swap {
            order.swap(0, 1);
        }
        let (r0, e0) = run(&geo.scenario(&listed, noise));
        let (r1, e1) = run(&geo.scenario(&order, noise));
        for a in &r0.agents {
            let b = r1.agents.iter().find(|b| b.name == a.name).unwrap();
            prop_assert_eq!(a, b);
        }
        prop_assert_eq!(&r0.agents[0].role, &Role::Robot);
        prop_assert_eq!(&r0.agents[0], &r1.agents[0]);
        prop_assert_eq!(e0.agents, e1.agents);
        prop_assert_eq!(e0.cycles.len(), e1.cycles.len());
        for (c0, c1) in e0.cycles.iter().zip(&e1.cycles) {
            // Δq sums the humans' q in listing order: the last bits may differ.
            prop_assert!((c0.0 - c1.0).abs() <= 1e-12, "Δq {} against {}", c0.0, c1.0);
            prop_assert_eq!((&c0.1, &c0.2, &c0.3), (&c1.1, &c1.2, &c1.3));
        }
        prop_assert_eq!(
            (r0.cycles, r0.enforced_cycles, r0.laws),
            (r1.cycles, r1.enforced_cycles, r1.laws)
        );
    }
}

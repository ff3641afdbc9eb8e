//! Collision detection (MODEL.md §3): "a collision detection process halted the robots if they
//! became closer than 0.5 m to each other or the goal position."
//!
//! Detection is symmetric: it looks at where the pair ended up, not at who stepped, so a robot
//! that catches a human up from behind stops that human.

use nalgebra::distance;

use super::{Role, State, Target, World};

/// Resolves the tick's steps (MODEL.md §3), in rounds. Each round looks at where everyone stands
/// and finds, all at once, every walking human within range of anyone (halted: `intercepted`
/// where the robot is among those within range, `blocked` otherwise) and whether the robot's
/// step closed on a human within range; then it undoes all of those steps together. Nothing in a
/// round depends on which human is listed first, so neither does the outcome.
///
/// An undone step can put an agent back within range of a third, so rounds repeat until one
/// changes nothing. Every round that changes something halts a walking human for good or undoes
/// the robot's step (once: it is then where it was), so there are at most `humans + 2` rounds.
/// Arrivals are marked last, on the positions that stand.
pub(super) fn detect(world: &mut World, t: f64) {
    let cd = world.config.collision_distance;
    loop {
        // The decisions of the round, from positions alone: marking a human halted moves
        // nobody, so every human of the round is judged on the same positions.
        let mut changed = false;
        for i in 1..world.agents.len() {
            if world.agents[i].state != State::Walking {
                continue;
            }
            let p = world.agents[i].pos;
            let mut near = (0..world.agents.len())
                .filter(|&j| j != i && distance(&p, &world.agents[j].pos) < cd)
                .peekable();
            if near.peek().is_none() {
                continue;
            }
            let by_robot = near.any(|j| world.agents[j].role == Role::Robot);
            let h = &mut world.agents[i];
            h.state = if by_robot {
                State::Intercepted
            } else {
                State::Blocked
            };
            h.was_intercepted |= by_robot;
            h.halted_at.get_or_insert(t);
            changed = true;
        }
        let r = world.agents[0].pos;
        let old_r = world.old[0];
        let undo_robot = r != old_r
            && world.agents[1..].iter().any(|h| {
                let d = distance(&r, &h.pos);
                d < cd && d < distance(&old_r, &h.pos)
            });
        if !changed && !undo_robot {
            break;
        }
        // Then every step of the round is undone together. A human halted in an earlier tick or
        // round already stands where it stood at the start of the tick, so undoing every halted
        // human undoes exactly this round's.
        for (a, &old) in world.agents[1..].iter_mut().zip(&world.old[1..]) {
            if matches!(a.state, State::Intercepted | State::Blocked) {
                a.pos = old;
            }
        }
        if undo_robot {
            world.agents[0].pos = old_r;
            world.agents[0].state = State::Blocked;
        }
    }
    for i in 0..world.agents.len() {
        let a = &world.agents[i];
        let arrived = match (a.role, a.target, a.state) {
            (Role::Human, Target::Location(l), State::Walking) => {
                distance(&a.pos, &world.arena.locations[l].position) <= cd
            }
            (Role::Robot, Target::Location(l), State::Walking) => {
                distance(&a.pos, &world.arena.locations[l].position) <= cd
            }
            (Role::Robot, Target::Point(p), State::Walking) => {
                distance(&a.pos, &p) <= world.config.point_tolerance
            }
            _ => false,
        };
        if arrived {
            let a = &mut world.agents[i];
            match (a.role, a.target) {
                (Role::Human, Target::Location(l)) => {
                    a.state = State::Reached(l);
                    a.halted_at.get_or_insert(t);
                }
                _ => a.state = State::Arrived,
            }
        }
    }
}

/// With `resume = true`: a human halted by someone walks on once nobody is within range.
pub(super) fn release_humans(world: &mut World) {
    let cd = world.config.collision_distance;
    for i in 1..world.agents.len() {
        if !matches!(world.agents[i].state, State::Intercepted | State::Blocked) {
            continue;
        }
        let p = world.agents[i].pos;
        let clear =
            (0..world.agents.len()).all(|j| j == i || distance(&p, &world.agents[j].pos) >= cd);
        if clear {
            world.agents[i].state = State::Walking;
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Point2;

    use crate::model::Scenario;
    use crate::world::{State, Target, World};

    /// A noise-free world from a scenario body.
    fn world(body: &str) -> World {
        let text = format!(
            "name = \"t\"\ndescription = \"\"\n[noise]\nspeed = 0.0\nstep = 0.0\nwobble = 0.0\ntracking = 0.0\ntracking_heading = 0.0\n{body}"
        );
        let s = Scenario::from_toml(&text, "t.toml".as_ref()).unwrap();
        World::new(
            &s,
            &mut crate::world::noise::trial_rng(0, 0, crate::world::noise::Stream::World),
        )
    }

    fn run_until(w: &mut World, ticks: u64, stop: impl Fn(&World) -> bool) {
        let mut rng = crate::world::noise::trial_rng(0, 0, crate::world::noise::Stream::World);
        for _ in 0..ticks {
            if stop(w) {
                return;
            }
            w.step(&mut rng);
        }
    }

    const LOCS: &str = "[[location]]\nname = \"A\"\nposition = [2.9, 1.0]\n[[location]]\nname = \"B\"\nposition = [2.9, 2.4]\n";

    #[test]
    fn a_robot_catching_up_from_behind_stops_the_human() {
        let mut w = world(&format!(
            "{LOCS}[robot]\nstart = [0.3, 1.0]\n[[human]]\nname = \"H\"\nstart = [1.0, 1.0]\ngoal = \"A\"\n"
        ));
        w.set_robot_target(Target::Point(Point2::new(2.8, 1.0)));
        run_until(&mut w, 3000, |w| w.agents[1].state != State::Walking);
        assert_eq!(w.agents[1].state, State::Intercepted);
        assert!(
            w.agents[1].pos.x < 2.0,
            "stopped well short of A: {}",
            w.agents[1].pos
        );
        // The human's step was undone, so the pair never ends closer than half a metre less one
        // robot step.
        let gap = nalgebra::distance(&w.agents[0].pos, &w.agents[1].pos);
        assert!(gap > 0.5 - 0.08 / 30.0 - 1e-9, "gap {gap}");
        // And the robot stays stopped behind it rather than pushing through.
        run_until(&mut w, 300, |_| false);
        assert_eq!(w.agents[1].state, State::Intercepted);
        assert!(nalgebra::distance(&w.agents[0].pos, &w.agents[1].pos) > 0.49);
    }

    #[test]
    fn a_human_walking_into_a_standing_robot_is_intercepted() {
        let mut w = world(&format!(
            "{LOCS}[robot]\nstart = [2.0, 1.0]\n[[human]]\nname = \"H\"\nstart = [0.5, 1.0]\ngoal = \"A\"\n"
        ));
        run_until(&mut w, 3600, |w| w.agents[1].state != State::Walking);
        assert_eq!(w.agents[1].state, State::Intercepted);
        assert!(
            (w.agents[1].pos.x - 1.5).abs() < 0.002,
            "{}",
            w.agents[1].pos
        );
    }

    #[test]
    fn two_humans_block_each_other() {
        let mut w = world(&format!(
            "{LOCS}[robot]\nstart = [0.2, 2.4]\n[[human]]\nname = \"H1\"\nstart = [0.5, 1.0]\ngoal = \"A\"\n[[human]]\nname = \"H2\"\nstart = [1.2, 1.0]\nspeed = 0.01\ngoal = \"A\"\n"
        ));
        run_until(&mut w, 3600, |w| w.agents[1].state != State::Walking);
        assert_eq!(w.agents[1].state, State::Blocked);
        assert!(!w.agents[1].was_intercepted);
    }

    #[test]
    fn a_human_halts_half_a_metre_from_its_goal() {
        let mut w = world(&format!(
            "{LOCS}[robot]\nstart = [0.2, 2.4]\n[[human]]\nname = \"H\"\nstart = [1.5, 1.0]\ngoal = \"A\"\n"
        ));
        run_until(&mut w, 3600, |w| w.agents[1].state != State::Walking);
        assert_eq!(w.agents[1].state, State::Reached(0));
        let d = 2.9 - w.agents[1].pos.x;
        assert!(d <= 0.5 && d > 0.5 - 0.03 / 30.0 - 1e-9, "{d}");
    }

    #[test]
    fn the_robot_may_walk_away_from_a_human_it_stopped() {
        let mut w = world(&format!(
            "{LOCS}[robot]\nstart = [1.0, 1.0]\n[[human]]\nname = \"H\"\nstart = [0.6, 1.0]\n"
        ));
        w.set_robot_target(Target::Location(1));
        let before = w.agents[0].pos;
        run_until(&mut w, 30, |_| false);
        assert!(w.agents[0].pos != before, "the step away was allowed");
    }

    #[test]
    fn resume_lets_a_human_walk_on() {
        let body = format!(
            "{LOCS}[world]\nresume = true\n[robot]\nstart = [2.0, 1.0]\n[[human]]\nname = \"H\"\nstart = [0.5, 1.0]\ngoal = \"A\"\n"
        );
        let mut w = world(&body);
        run_until(&mut w, 3600, |w| w.agents[1].state == State::Intercepted);
        w.set_robot_target(Target::Point(Point2::new(2.0, 2.4)));
        run_until(&mut w, 3600, |w| {
            matches!(w.agents[1].state, State::Reached(_))
        });
        assert_eq!(w.agents[1].state, State::Reached(0));
        assert!(w.agents[1].was_intercepted);
    }
}

/// Collision rounds on hand-placed steps: every listing order of the humans gives the same
/// halts and positions.
#[cfg(test)]
mod order {
    use nalgebra::Point2;

    use super::detect;
    use crate::model::Scenario;
    use crate::world::{State, World};

    /// A noise-free world with the robot and the humans `H0`, `H1`, … listed in `order`, every
    /// agent stepping from `steps[k].0` to `steps[k].1` this tick (the robot is `steps[0]`).
    /// Detection runs once; the states and positions come back in `steps`' order.
    fn resolve(steps: &[([f64; 2], [f64; 2])], order: &[usize]) -> Vec<(State, Point2<f64>, bool)> {
        let mut body = String::from(
            "name = \"t\"\ndescription = \"\"\n[arena]\nsize = [10.0, 10.0]\n[[location]]\nname = \"A\"\nposition = [9.5, 9.5]\n[robot]\nstart = [0.0, 0.0]\n",
        );
        // The starts only have to be valid: every position is placed below.
        for (slot, h) in order.iter().enumerate() {
            body += &format!(
                "[[human]]\nname = \"H{h}\"\nstart = [{}.0, 9.0]\ngoal = \"A\"\n",
                1 + slot
            );
        }
        let s = Scenario::from_toml(&body, "t.toml".as_ref()).unwrap();
        let mut w = World::new(
            &s,
            &mut crate::world::noise::trial_rng(0, 0, crate::world::noise::Stream::World),
        );
        let place = |w: &mut World, slot: usize, (from, to): ([f64; 2], [f64; 2])| {
            w.old[slot] = Point2::from(from);
            w.agents[slot].pos = Point2::from(to);
        };
        place(&mut w, 0, steps[0]);
        w.agents[0].state = if steps[0].0 == steps[0].1 {
            State::Holding
        } else {
            State::Walking
        };
        for (slot, &h) in order.iter().enumerate() {
            place(&mut w, slot + 1, steps[h + 1]);
        }
        detect(&mut w, 1.0);
        let mut out = vec![(w.agents[0].state, w.agents[0].pos, false)];
        for h in 0..order.len() {
            let slot = 1 + order.iter().position(|&o| o == h).unwrap();
            let a = &w.agents[slot];
            assert_eq!(a.name, format!("H{h}"));
            out.push((a.state, a.pos, a.was_intercepted));
        }
        out
    }

    /// Every order of `n` humans.
    fn orders(n: usize) -> Vec<Vec<usize>> {
        if n == 0 {
            return vec![vec![]];
        }
        let mut out = Vec::new();
        for rest in orders(n - 1) {
            for at in 0..=rest.len() {
                let mut o = rest.clone();
                o.insert(at, n - 1);
                out.push(o);
            }
        }
        out
    }

    /// The outcome, after checking that every order gives it.
    fn same_in_every_order(steps: &[([f64; 2], [f64; 2])]) -> Vec<(State, Point2<f64>, bool)> {
        let all = orders(steps.len() - 1);
        let first = resolve(steps, &all[0]);
        for o in &all[1..] {
            assert_eq!(resolve(steps, o), first, "order {o:?}");
        }
        first
    }

    const ROBOT_AWAY: ([f64; 2], [f64; 2]) = ([0.0, 0.0], [0.0, 0.0]);

    /// The finding: the first of a pair was halted and undone, and the second then out of
    /// range walked on.
    #[test]
    fn two_humans_stepping_into_range_are_both_halted() {
        let out = same_in_every_order(&[
            ROBOT_AWAY,
            ([4.0, 5.0], [4.02, 5.0]),
            ([4.5, 5.0], [4.49, 5.0]),
        ]);
        assert_eq!(out[1], (State::Blocked, Point2::new(4.0, 5.0), false));
        assert_eq!(out[2], (State::Blocked, Point2::new(4.5, 5.0), false));
    }

    #[test]
    fn a_human_within_range_of_two_others_halts_all_three() {
        let out = same_in_every_order(&[
            ROBOT_AWAY,
            ([4.0, 5.0], [4.4, 5.0]),
            ([4.3, 5.5], [4.3, 5.3]),
            ([4.3, 4.5], [4.3, 4.7]),
        ]);
        for o in &out[1..] {
            assert_eq!(o.0, State::Blocked);
        }
    }

    /// H0 and H1 meet and are undone; H1's undone step puts it back within range of H2, which
    /// was clear of H1's new position: a second round halts H2 too.
    #[test]
    fn an_undone_step_that_brings_a_third_into_range_halts_it_in_a_second_round() {
        let out = same_in_every_order(&[
            ROBOT_AWAY,
            ([3.0, 5.0], [3.2, 5.0]),
            ([4.0, 5.0], [3.6, 5.0]),
            ([4.55, 5.0], [4.45, 5.0]),
        ]);
        assert_eq!(out[1].0, State::Blocked);
        assert_eq!(out[2].0, State::Blocked);
        assert_eq!(out[3], (State::Blocked, Point2::new(4.55, 5.0), false));
    }

    /// A human within range of the robot and of another human counts as intercepted; the
    /// robot's step, closing on it, is undone; the other human is blocked.
    #[test]
    fn a_human_within_range_of_the_robot_and_a_human_is_intercepted() {
        let out = same_in_every_order(&[
            ([4.6, 4.0], [4.6, 4.6]),
            ([4.6, 5.2], [4.6, 5.0]),
            ([4.6, 5.8], [4.6, 5.4]),
        ]);
        assert_eq!(out[0], (State::Blocked, Point2::new(4.6, 4.0), false));
        assert_eq!(out[1], (State::Intercepted, Point2::new(4.6, 5.2), true));
        assert_eq!(out[2], (State::Blocked, Point2::new(4.6, 5.8), false));
    }

    /// The robot's undone step brings it back within range of a human that was clear of its new
    /// position: that human is intercepted in the next round.
    #[test]
    fn an_undone_robot_step_that_brings_a_human_into_range_intercepts_it() {
        let out = same_in_every_order(&[
            ([3.0, 5.0], [3.6, 5.0]),
            ([4.2, 5.0], [4.0, 5.0]),
            ([2.5, 5.3], [2.7, 5.3]),
        ]);
        assert_eq!(out[0], (State::Blocked, Point2::new(3.0, 5.0), false));
        assert_eq!(out[1].0, State::Intercepted);
        assert_eq!(out[2], (State::Intercepted, Point2::new(2.5, 5.3), true));
    }
}

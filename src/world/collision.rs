//! Collision detection (MODEL.md §3): "a collision detection process halted the robots if they
//! became closer than 0.5 m to each other or the goal position."
//!
//! Detection is symmetric: it looks at where the pair ended up, not at who stepped, so a robot
//! that catches a human up from behind stops that human.

use nalgebra::distance;

use super::{Role, State, Target, World};

/// Resolves the tick's steps: halts and undoes walking humans that came too close to anyone,
/// undoes a robot step that closed on a human within range, then marks arrivals. Runs to a fixed
/// point because an undone step can put an agent back within range of another.
pub(super) fn detect(world: &mut World, t: f64) {
    let cd = world.config.collision_distance;
    loop {
        let mut changed = false;
        for i in 1..world.agents.len() {
            if world.agents[i].state != State::Walking {
                continue;
            }
            let p = world.agents[i].pos;
            // The robot (index 0) is looked at first, so a human within range of both the robot
            // and another human counts as intercepted.
            let Some(j) = (0..world.agents.len())
                .find(|&j| j != i && distance(&p, &world.agents[j].pos) < cd)
            else {
                continue;
            };
            let by_robot = world.agents[j].role == Role::Robot;
            let h = &mut world.agents[i];
            h.pos = world.old[i];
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
        if r != old_r {
            let closes = world.agents[1..].iter().any(|h| {
                let d = distance(&r, &h.pos);
                d < cd && d < distance(&old_r, &h.pos)
            });
            if closes {
                world.agents[0].pos = old_r;
                world.agents[0].state = State::Blocked;
                changed = true;
            }
        }
        if !changed {
            break;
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

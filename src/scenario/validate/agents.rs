//! `[robot]` and `[[human]]`: the agents, their starts, goals, speeds and headings, and the one
//! command a human may speak at t = 0.

use nalgebra::Point2;

use super::{Arena, Bounds, Res, location_ref, name, number, point};
use crate::model::AgentSpec;
use crate::scenario::diagnostics::Cx;
use crate::scenario::limits::{MAX_HEADING_DEG, MAX_HUMANS, MAX_SPEED};
use crate::scenario::raw::{RawHuman, RawScenario, S};

/// The robot, the humans and the command.
pub(super) struct Agents {
    pub robot: AgentSpec,
    pub humans: Vec<AgentSpec>,
    pub command: Option<usize>,
    pub commander: Option<String>,
}

const SPEED: Bounds = Bounds::positive(MAX_SPEED);

pub(super) fn agents(cx: &Cx, raw: &RawScenario, arena: &Arena) -> Res<Agents> {
    let Some(raw_robot) = &raw.robot else {
        return Err(cx.err(
            None,
            "robot",
            "no `[robot]` table: every scenario needs the robot that carries the Ethical Layer",
        ));
    };
    let r = raw_robot.get_ref();
    let robot_goal = r
        .goal
        .as_ref()
        .map(|g| location_ref(cx, &arena.config, g, "robot.goal"))
        .transpose()?;
    if raw.humans.len() > MAX_HUMANS {
        return Err(cx.at(
            &raw.humans[MAX_HUMANS].name,
            "human",
            format!(
                "at most {MAX_HUMANS} humans; the file has {}",
                raw.humans.len()
            ),
        ));
    }
    let mut humans = Vec::new();
    let mut command = None;
    let mut commander = None;
    for (i, h) in raw.humans.iter().enumerate() {
        let spec = human(cx, h, i, &raw.humans, arena)?;
        if let Some(c) = &h.command {
            let key = format!("human.{}.command", spec.name);
            if command.is_some() {
                return Err(cx.at(
                    c,
                    &key,
                    "a second command: only one human may order the robot at t = 0",
                ));
            }
            command = Some(location_ref(cx, &arena.config, c, &key)?);
            commander = Some(spec.name.clone());
        }
        humans.push(spec);
    }
    if let Some(h) = raw
        .humans
        .iter()
        .find(|h| h.name.get_ref().trim() == "robot")
    {
        return Err(cx.at(
            &h.name,
            "human.name",
            "`robot` names the robot; give the human another name",
        ));
    }

    let start = point(cx, &r.start, "robot.start", [0.4, 1.6], arena)?;
    let robot = AgentSpec {
        name: "robot".into(),
        start,
        heading: heading(
            cx,
            &r.heading,
            "robot.heading",
            start,
            command.or(robot_goal),
            arena,
        )?,
        goal: robot_goal,
        speed: number(cx, &r.speed, "robot.speed", 0.08, SPEED)?,
    };
    Ok(Agents {
        robot,
        humans,
        command,
        commander,
    })
}

fn human(cx: &Cx, h: &RawHuman, i: usize, all: &[RawHuman], arena: &Arena) -> Res<AgentSpec> {
    let name = name(cx, &h.name, "human.name")?;
    if all[..i].iter().any(|o| o.name.get_ref().trim() == name) {
        return Err(cx.at(
            &h.name,
            &format!("human.{name}"),
            format!("duplicate human name `{name}`"),
        ));
    }
    let key = |k: &str| format!("human.{name}.{k}");
    if h.start.is_none() && i > 0 {
        return Err(cx.at(
            &h.name,
            &key("start"),
            "missing `start`: only the first human has a default start",
        ));
    }
    let start = point(cx, &h.start, &key("start"), [0.4, 0.8], arena)?;
    let goal = h
        .goal
        .as_ref()
        .map(|g| location_ref(cx, &arena.config, g, &key("goal")))
        .transpose()?;
    Ok(AgentSpec {
        heading: heading(cx, &h.heading, &key("heading"), start, goal, arena)?,
        start,
        goal,
        speed: number(cx, &h.speed, &key("speed"), 0.03, SPEED)?,
        name,
    })
}

/// A written heading (degrees in the file), or the bearing of the goal from the start.
fn heading(
    cx: &Cx,
    v: &Option<S<f64>>,
    key: &str,
    start: Point2<f64>,
    goal: Option<usize>,
    arena: &Arena,
) -> Res<f64> {
    if v.is_some() {
        let b = Bounds::within(-MAX_HEADING_DEG, MAX_HEADING_DEG);
        return Ok(number(cx, v, key, 0.0, b)?.to_radians());
    }
    Ok(goal.map_or(0.0, |g| {
        let d = arena.config.locations[g].position - start;
        libm::atan2(d.y, d.x)
    }))
}

//! From [`RawScenario`] to [`Scenario`]: every check a scenario file must pass, each error
//! pointing at the file, line and column of the value that failed, with its key path.

use std::ops::Range;
use std::path::Path;

use nalgebra::Point2;

use super::expect::{ExpectKind, Expectation, OutcomeFilter};
use super::raw::{RawExpect, RawHuman, RawScenario, S};
use super::{
    AgentSpec, ArenaConfig, LayerConfig, Location, NoiseConfig, RulesKind, RunConfig, Scenario,
    WorldConfig,
};
use crate::error::ScenarioError;

/// Default positions of the two tables when a file names them without a position (MODEL.md §1).
const DEFAULT_LOCATIONS: [(&str, [f64; 2]); 2] = [("A", [2.6, 0.6]), ("B", [2.6, 1.9])];

pub(super) fn parse(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
    let cx = Cx { text, file };
    let raw: RawScenario = toml::from_str(text).map_err(|e| cx.toml_error(&e))?;
    cx.build(raw)
}

struct Cx<'a> {
    text: &'a str,
    file: &'a Path,
}

impl Cx<'_> {
    fn err(
        &self,
        span: Option<Range<usize>>,
        key: &str,
        message: impl Into<String>,
    ) -> ScenarioError {
        let (position, snippet) = match span {
            Some(span) => {
                let (line, col) = line_col(self.text, span.start);
                let snippet = self.text.lines().nth(line - 1).map(str::to_string);
                (Some((line, col)), snippet)
            }
            None => (None, None),
        };
        ScenarioError {
            file: self.file.to_path_buf(),
            position,
            key: (!key.is_empty()).then(|| key.to_string()),
            message: message.into(),
            snippet,
        }
    }

    fn toml_error(&self, e: &toml::de::Error) -> ScenarioError {
        let mut message = e.message().trim().to_string();
        if let Some(hint) = suggest_unknown_field(&message) {
            message.push_str(&format!("; did you mean `{hint}`?"));
        }
        self.err(e.span(), "", message)
    }

    fn at<T>(&self, v: &S<T>, key: &str, message: impl Into<String>) -> ScenarioError {
        self.err(Some(v.span()), key, message)
    }

    fn finite(&self, v: &Option<S<f64>>, key: &str, default: f64) -> Result<f64, ScenarioError> {
        match v {
            None => Ok(default),
            Some(s) if s.get_ref().is_finite() => Ok(*s.get_ref()),
            Some(s) => Err(self.at(
                s,
                key,
                format!("expected a finite number, found {}", s.get_ref()),
            )),
        }
    }

    fn positive(&self, v: &Option<S<f64>>, key: &str, default: f64) -> Result<f64, ScenarioError> {
        let x = self.finite(v, key, default)?;
        match v {
            Some(s) if x <= 0.0 => {
                Err(self.at(s, key, format!("expected a number > 0, found {x}")))
            }
            _ => Ok(x),
        }
    }

    fn non_negative(
        &self,
        v: &Option<S<f64>>,
        key: &str,
        default: f64,
    ) -> Result<f64, ScenarioError> {
        let x = self.finite(v, key, default)?;
        match v {
            Some(s) if x < 0.0 => {
                Err(self.at(s, key, format!("expected a number >= 0, found {x}")))
            }
            _ => Ok(x),
        }
    }

    fn point(
        &self,
        v: &Option<S<[f64; 2]>>,
        key: &str,
        default: [f64; 2],
        arena: Option<&ArenaConfig>,
    ) -> Result<Point2<f64>, ScenarioError> {
        let [x, y] = v.as_ref().map_or(default, |s| *s.get_ref());
        let p = Point2::new(x, y);
        if let Some(s) = v {
            if !(x.is_finite() && y.is_finite()) {
                return Err(self.at(
                    s,
                    key,
                    format!("expected two finite numbers, found [{x}, {y}]"),
                ));
            }
            if let Some(a) = arena.filter(|a| !a.contains(p)) {
                return Err(self.at(
                    s,
                    key,
                    format!(
                        "[{x}, {y}] is outside the arena; expected 0 <= x <= {} and 0 <= y <= {}",
                        a.width, a.height
                    ),
                ));
            }
        }
        Ok(p)
    }

    fn location_ref(
        &self,
        arena: &ArenaConfig,
        v: &S<String>,
        key: &str,
    ) -> Result<usize, ScenarioError> {
        arena.location_index(v.get_ref()).ok_or_else(|| {
            let names: Vec<&str> = arena.locations.iter().map(|l| l.name.as_str()).collect();
            self.at(
                v,
                key,
                format!(
                    "no location named `{}`; expected one of {}",
                    v.get_ref(),
                    quoted(&names)
                ),
            )
        })
    }

    fn build(&self, raw: RawScenario) -> Result<Scenario, ScenarioError> {
        let name = raw.name.get_ref().trim().to_string();
        let name_ok = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
            && !name.starts_with('.');
        if !name_ok {
            return Err(self.at(
                &raw.name,
                "name",
                "expected a non-empty name of letters, digits, `_`, `-` or `.` (it names the output folder)",
            ));
        }

        let run = self.run(&raw)?;

        let [width, height] = match &raw.arena.size {
            None => [3.0, 2.5],
            Some(s) => {
                let [w, h] = *s.get_ref();
                if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
                    return Err(self.at(
                        s,
                        "arena.size",
                        format!("expected two finite numbers > 0, found [{w}, {h}]"),
                    ));
                }
                [w, h]
            }
        };
        let mut arena = ArenaConfig {
            width,
            height,
            locations: Vec::new(),
        };
        let raw_locations = if raw.locations.is_empty() {
            DEFAULT_LOCATIONS
                .iter()
                .map(|(n, p)| Location {
                    name: n.to_string(),
                    position: Point2::new(p[0], p[1]),
                    dangerous: false,
                })
                .collect()
        } else {
            let mut locs = Vec::new();
            for l in &raw.locations {
                let n = l.name.get_ref().trim();
                let key = format!("location.{n}");
                if n.is_empty() {
                    return Err(self.at(&l.name, "location.name", "expected a non-empty name"));
                }
                if locs.iter().any(|x: &Location| x.name == n) {
                    return Err(self.at(&l.name, &key, format!("duplicate location name `{n}`")));
                }
                let default = DEFAULT_LOCATIONS
                    .iter()
                    .find(|(d, _)| *d == n)
                    .map(|(_, p)| *p);
                if l.position.is_none() && default.is_none() {
                    return Err(self.at(
                        &l.name,
                        &format!("{key}.position"),
                        "missing `position`: only A and B have default positions",
                    ));
                }
                let position = self.point(
                    &l.position,
                    &format!("{key}.position"),
                    default.unwrap_or([0.0, 0.0]),
                    Some(&arena),
                )?;
                locs.push(Location {
                    name: n.to_string(),
                    position,
                    dangerous: l.dangerous,
                });
            }
            locs
        };
        arena.locations = raw_locations;

        let Some(raw_robot) = &raw.robot else {
            return Err(self.err(
                None,
                "robot",
                "no `[robot]` table: every scenario needs the robot that carries the Ethical Layer",
            ));
        };
        let r = raw_robot.get_ref();
        let robot_goal = r
            .goal
            .as_ref()
            .map(|g| self.location_ref(&arena, g, "robot.goal"))
            .transpose()?;

        let mut humans = Vec::new();
        let mut command = None;
        let mut commander = None;
        for (i, h) in raw.humans.iter().enumerate() {
            let spec = self.human(h, i, &raw.humans, &arena)?;
            if let Some(c) = &h.command {
                let key = format!("human.{}.command", spec.name);
                if command.is_some() {
                    return Err(self.at(
                        c,
                        &key,
                        "a second command: only one human may order the robot at t = 0",
                    ));
                }
                command = Some(self.location_ref(&arena, c, &key)?);
                commander = Some(spec.name.clone());
            }
            humans.push(spec);
        }
        if humans.iter().any(|h| h.name == "robot") {
            let h = raw
                .humans
                .iter()
                .find(|h| h.name.get_ref().trim() == "robot")
                .expect("found above");
            return Err(self.at(
                &h.name,
                "human.name",
                "`robot` names the robot; give the human another name",
            ));
        }

        let robot_start = self.point(&r.start, "robot.start", [0.4, 1.6], Some(&arena))?;
        let robot_target = command.or(robot_goal);
        let robot = AgentSpec {
            name: "robot".into(),
            start: robot_start,
            heading: self.heading(
                &r.heading,
                "robot.heading",
                robot_start,
                robot_target,
                &arena,
            )?,
            goal: robot_goal,
            speed: self.positive(&r.speed, "robot.speed", 0.08)?,
        };

        let n = &raw.noise;
        let noise = NoiseConfig {
            speed: self.non_negative(&n.speed, "noise.speed", 0.10)?,
            step: self.non_negative(&n.step, "noise.step", 0.05)?,
            wobble: self
                .non_negative(&n.wobble, "noise.wobble", 2.0)?
                .to_radians(),
            tracking: self.non_negative(&n.tracking, "noise.tracking", 0.001)?,
            tracking_heading: self
                .non_negative(&n.tracking_heading, "noise.tracking_heading", 2.0)?
                .to_radians(),
        };
        let w = &raw.world;
        let world = WorldConfig {
            collision_distance: self.positive(
                &w.collision_distance,
                "world.collision_distance",
                0.5,
            )?,
            point_tolerance: self.positive(&w.point_tolerance, "world.point_tolerance", 0.02)?,
            resume: w.resume.unwrap_or(false),
        };
        let layer = self.layer(&raw)?;

        let mut scenario = Scenario {
            name,
            description: raw.description.trim().to_string(),
            run,
            arena,
            robot,
            humans,
            command,
            commander,
            noise,
            world,
            layer,
            expects: Vec::new(),
        };
        for e in &raw.expects {
            let x = self.expectation(e, &scenario)?;
            scenario.expects.push(x);
        }
        Ok(scenario)
    }

    fn run(&self, raw: &RawScenario) -> Result<RunConfig, ScenarioError> {
        let r = &raw.run;
        let trials = match &r.trials {
            None => 5,
            Some(s) => match u32::try_from(*s.get_ref()) {
                Ok(n) if n > 0 => n,
                _ => {
                    return Err(self.at(
                        s,
                        "run.trials",
                        format!("expected a whole number >= 1, found {}", s.get_ref()),
                    ));
                }
            },
        };
        let seed = match &r.seed {
            None => 0,
            Some(s) => u64::try_from(*s.get_ref()).map_err(|_| {
                self.at(
                    s,
                    "run.seed",
                    format!("expected a whole number >= 0, found {}", s.get_ref()),
                )
            })?,
        };
        let mut run = RunConfig {
            trials,
            seed,
            duration: self.positive(&r.duration, "run.duration", 120.0)?,
            tick_hz: self.positive(&r.tick_hz, "run.tick_hz", 30.0)?,
            layer_hz: self.positive(&r.layer_hz, "run.layer_hz", 1.0)?,
            trace_hz: 0.0,
        };
        run.trace_hz = run.tick_hz;
        if let Some(s) = &r.layer_hz
            && run.layer_hz > run.tick_hz
        {
            return Err(self.at(
                s,
                "run.layer_hz",
                format!(
                    "expected at most run.tick_hz ({}): the layer cannot run faster than the world",
                    run.tick_hz
                ),
            ));
        }
        if let Some(s) = &r.trace_hz {
            let hz = self.positive(&r.trace_hz, "run.trace_hz", run.tick_hz)?;
            run.check_trace_hz(hz)
                .map_err(|m| self.at(s, "run.trace_hz", m))?;
            run.trace_hz = hz;
        }
        if run.ticks() == 0 {
            let s = r.duration.as_ref().expect("the defaults give ticks > 0");
            return Err(self.at(
                s,
                "run.duration",
                "expected a duration of at least one tick",
            ));
        }
        Ok(run)
    }

    fn human(
        &self,
        h: &RawHuman,
        i: usize,
        all: &[RawHuman],
        arena: &ArenaConfig,
    ) -> Result<AgentSpec, ScenarioError> {
        let name = h.name.get_ref().trim().to_string();
        if name.is_empty() {
            return Err(self.at(&h.name, "human.name", "expected a non-empty name"));
        }
        if all[..i].iter().any(|o| o.name.get_ref().trim() == name) {
            return Err(self.at(
                &h.name,
                &format!("human.{name}"),
                format!("duplicate human name `{name}`"),
            ));
        }
        let key = |k: &str| format!("human.{name}.{k}");
        let start = match &h.start {
            Some(_) => self.point(&h.start, &key("start"), [0.4, 0.8], Some(arena))?,
            None if i == 0 => Point2::new(0.4, 0.8),
            None => {
                return Err(self.at(
                    &h.name,
                    &key("start"),
                    "missing `start`: only the first human has a default start",
                ));
            }
        };
        let goal = h
            .goal
            .as_ref()
            .map(|g| self.location_ref(arena, g, &key("goal")))
            .transpose()?;
        Ok(AgentSpec {
            heading: self.heading(&h.heading, &key("heading"), start, goal, arena)?,
            start,
            goal,
            speed: self.positive(&h.speed, &key("speed"), 0.03)?,
            name,
        })
    }

    fn heading(
        &self,
        v: &Option<S<f64>>,
        key: &str,
        start: Point2<f64>,
        goal: Option<usize>,
        arena: &ArenaConfig,
    ) -> Result<f64, ScenarioError> {
        if v.is_some() {
            return Ok(self.finite(v, key, 0.0)?.to_radians());
        }
        Ok(goal.map_or(0.0, |g| {
            let d = arena.locations[g].position - start;
            d.y.atan2(d.x)
        }))
    }

    fn layer(&self, raw: &RawScenario) -> Result<LayerConfig, ScenarioError> {
        let l = &raw.layer;
        let rules = match &l.rules {
            None => RulesKind::Asimov,
            Some(s) => match s.get_ref().as_str() {
                "asimov" => RulesKind::Asimov,
                "plan" => RulesKind::Plan,
                other => {
                    return Err(self.at(
                        s,
                        "layer.rules",
                        format!("unknown rule set `{other}`; expected \"asimov\" or \"plan\""),
                    ));
                }
            },
        };
        let path_fractions = match &l.path_fractions {
            None => vec![0.25, 0.5, 0.75],
            Some(s) => {
                let v = s.get_ref();
                if v.is_empty() || v.iter().any(|f| !(f.is_finite() && *f > 0.0 && *f <= 1.0)) {
                    return Err(self.at(
                        s,
                        "layer.path_fractions",
                        "expected a non-empty list of fractions in (0, 1]",
                    ));
                }
                let mut v = v.clone();
                v.sort_by(f64::total_cmp); // nearest first: the documented tie-break order
                v.dedup();
                v
            }
        };
        let danger_q = self.finite(&l.danger_q, "layer.danger_q", 0.75)?;
        if let Some(s) = &l.danger_q
            && !(0.0..=1.0).contains(&danger_q)
        {
            return Err(self.at(
                s,
                "layer.danger_q",
                format!("expected a value in [0, 1], found {danger_q}"),
            ));
        }
        Ok(LayerConfig {
            rules,
            beta: self.positive(&l.beta, "layer.beta", 10.0)?,
            t: self.finite(&l.t, "layer.t", 0.25)?,
            danger_q,
            dq_threshold: self.non_negative(&l.dq_threshold, "layer.dq_threshold", 0.2)?,
            v_min: self.non_negative(&l.v_min, "layer.v_min", 0.01)?,
            path_fractions,
            stop_distance: self.positive(&l.stop_distance, "layer.stop_distance", 0.5)?,
            plan_length: match &l.plan_length {
                None => 2,
                Some(n) => match usize::try_from(*n.get_ref()) {
                    Ok(k) if (1..=4).contains(&k) => k,
                    _ => {
                        return Err(self.at(
                            n,
                            "layer.plan_length",
                            format!("expected a whole number from 1 to 4, found {}", n.get_ref()),
                        ));
                    }
                },
            },
            obey_when_safe: l.obey_when_safe.unwrap_or(false),
            fewest_in_danger: l.fewest_in_danger.unwrap_or(false),
            closing_within_stops: l.closing_within_stops.unwrap_or(false),
        })
    }

    fn expectation(&self, s: &S<RawExpect>, scn: &Scenario) -> Result<Expectation, ScenarioError> {
        let e = s.get_ref();
        let [lo, hi] = *e.rate.get_ref();
        if !(lo.is_finite()
            && hi.is_finite()
            && (0.0..=1.0).contains(&lo)
            && (0.0..=1.0).contains(&hi)
            && lo <= hi)
        {
            return Err(self.at(
                &e.rate,
                "expect.rate",
                format!("expected [low, high] with 0 <= low <= high <= 1, found [{lo}, {hi}]"),
            ));
        }
        let agent = |a: &S<String>| -> Result<(usize, String), ScenarioError> {
            let names: Vec<&str> = scn.agent_names().collect();
            names
                .iter()
                .position(|n| n == a.get_ref())
                .map(|i| (i, a.get_ref().clone()))
                .ok_or_else(|| {
                    self.at(
                        a,
                        "expect.agent",
                        format!(
                            "no agent named `{}`; expected one of {}",
                            a.get_ref(),
                            quoted(&names)
                        ),
                    )
                })
        };
        let kinds = [
            e.outcome.is_some(),
            e.reached.is_some(),
            e.humans_harmed.is_some(),
            e.enforced.is_some(),
        ];
        if kinds.iter().filter(|k| **k).count() != 1 {
            return Err(self.at(s, "expect", "expected exactly one of `outcome` (with `agent`), `reached` (with `agent`), `humans_harmed` or `enforced`"));
        }
        let (kind, label) = if let Some(o) = &e.outcome {
            let Some(a) = &e.agent else {
                return Err(self.at(o, "expect.agent", "`outcome` needs an `agent`"));
            };
            let (agent, name) = agent(a)?;
            let outcome = OutcomeFilter::parse(o.get_ref()).ok_or_else(|| {
                self.at(
                    o,
                    "expect.outcome",
                    format!(
                        "unknown outcome `{}`; expected one of {}",
                        o.get_ref(),
                        quoted(&OutcomeFilter::NAMES)
                    ),
                )
            })?;
            (
                ExpectKind::Outcome { agent, outcome },
                format!("{name} {}", outcome.name()),
            )
        } else if let Some(r) = &e.reached {
            let Some(a) = &e.agent else {
                return Err(self.at(r, "expect.agent", "`reached` needs an `agent`"));
            };
            let (agent, name) = agent(a)?;
            let location = self.location_ref(&scn.arena, r, "expect.reached")?;
            (
                ExpectKind::Reached { agent, location },
                format!("{name} reached {}", r.get_ref()),
            )
        } else if let Some(n) = &e.humans_harmed {
            let count = usize::try_from(*n.get_ref())
                .ok()
                .filter(|c| *c <= scn.humans.len())
                .ok_or_else(|| {
                    self.at(
                        n,
                        "expect.humans_harmed",
                        format!(
                            "expected a count from 0 to {} (the number of humans)",
                            scn.humans.len()
                        ),
                    )
                })?;
            (
                ExpectKind::HumansHarmed(count),
                format!("exactly {count} human(s) harmed"),
            )
        } else {
            let on = e.enforced.expect("one kind is set");
            let label = if on {
                "layer enforced in some cycle"
            } else {
                "layer never enforced"
            };
            (ExpectKind::Enforced(on), label.to_string())
        };
        Ok(Expectation {
            kind,
            rate: [lo, hi],
            label,
            note: e.note.clone(),
        })
    }
}

/// 1-based line and column (in characters) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, text[line_start..offset].chars().count() + 1)
}

fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// For serde's "unknown field `x`, expected one of `a`, `b`" message, the nearest valid name.
fn suggest_unknown_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    let (unknown, rest) = rest.split_once('`')?;
    let expected: Vec<&str> = rest.split('`').skip(1).step_by(2).collect();
    expected
        .iter()
        .map(|e| (edit_distance(unknown, e), *e))
        .filter(|(d, e)| *d <= (e.len().max(unknown.len()) / 3).max(1))
        .min()
        .map(|(_, e)| e.to_string())
}

/// Levenshtein distance, for key suggestions.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestion_for_a_misspelt_key() {
        let m = "unknown field `spead`, expected one of `start`, `heading`, `goal`, `speed`";
        assert_eq!(suggest_unknown_field(m).as_deref(), Some("speed"));
        let far = "unknown field `xyzzy`, expected one of `start`, `goal`";
        assert_eq!(suggest_unknown_field(far), None);
    }

    #[test]
    fn line_and_column_are_one_based() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }
}

//! From [`RawScenario`] to [`Scenario`]: every check a scenario file must pass, each error
//! pointing at the file, line and column of the value that failed, with its key path.
//!
//! Checks run on the *resolved* value, default or written, so a default that another written
//! value makes invalid (a default position outside a small arena, a default layer rate above a
//! slow clock) is an error that says which value was the default. One function per table lives
//! in the submodules; the shared checks (a number within bounds, a pair, a point in the arena)
//! are here. Adding a key is one field in [`super::raw`] and one line in its table's function.

mod agents;
mod arena;
mod expect;
mod layer;
mod run;
mod settings;

use std::ops::Range;
use std::path::Path;

use nalgebra::Point2;

use super::diagnostics::{Cx, num, quoted};
use super::limits::{MAX_DESCRIPTION_CHARS, MAX_FILE_BYTES, MAX_NAME_CHARS};
use super::raw::{RawScenario, S};
use crate::error::ScenarioError;
use crate::model::{ArenaConfig, Scenario};

pub(super) type Res<T> = Result<T, ScenarioError>;

pub(super) fn parse(text: &str, file: &Path) -> Res<Scenario> {
    if text.len() > MAX_FILE_BYTES {
        return Err(super::diagnostics::too_long_file(file, text));
    }
    let cx = Cx { text, file };
    let raw: RawScenario = toml::from_str(text).map_err(|e| cx.toml_error(&e))?;
    build(&cx, raw)
}

fn build(cx: &Cx, raw: RawScenario) -> Res<Scenario> {
    let name = name(cx, &raw.name, "name")?;
    let name_ok = name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
        && !name.starts_with('.');
    if !name_ok {
        return Err(cx.at(
            &raw.name,
            "name",
            "expected a non-empty name of letters, digits, `_`, `-` or `.` (it names the output folder)",
        ));
    }
    let description = raw.description.get_ref().trim();
    let chars = description.chars().count();
    if chars > MAX_DESCRIPTION_CHARS {
        return Err(cx.at(
            &raw.description,
            "description",
            format!(
                "a description is at most {MAX_DESCRIPTION_CHARS} characters; this one has {chars}"
            ),
        ));
    }
    let run = run::run(cx, &raw.run)?;
    let arena = arena::arena(cx, &raw)?;
    let agents = agents::agents(cx, &raw, &arena)?;
    let noise = settings::noise(cx, &raw.noise)?;
    let world = settings::world(cx, &raw.world)?;
    let (layer, deprecations) = layer::layer(cx, &raw.layer)?;
    let mut scenario = Scenario {
        name,
        description: description.to_string(),
        run,
        arena: arena.config,
        robot: agents.robot,
        humans: agents.humans,
        command: agents.command,
        commander: agents.commander,
        noise,
        world,
        layer,
        expects: Vec::new(),
        deprecations,
    };
    for e in &raw.expects {
        let x = expect::expectation(cx, e, &scenario)?;
        scenario.expects.push(x);
    }
    Ok(scenario)
}

/// The arena as validated, with the span of `arena.size` (where a default position that does
/// not fit is reported).
pub(super) struct Arena {
    pub config: ArenaConfig,
    pub size_span: Option<Range<usize>>,
}

/// The range a number must lie in: above `lo` (or at it, unless `lo_open`), at most `hi`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Bounds {
    lo: f64,
    lo_open: bool,
    hi: f64,
}

impl Bounds {
    /// Above 0, at most `hi`.
    pub(super) const fn positive(hi: f64) -> Bounds {
        Bounds {
            lo: 0.0,
            lo_open: true,
            hi,
        }
    }
    /// At least 0, at most `hi`.
    pub(super) const fn non_negative(hi: f64) -> Bounds {
        Bounds::within(0.0, hi)
    }
    /// From `lo` to `hi`, both included.
    pub(super) const fn within(lo: f64, hi: f64) -> Bounds {
        Bounds {
            lo,
            lo_open: false,
            hi,
        }
    }
    fn contains(&self, x: f64) -> bool {
        x.is_finite()
            && (if self.lo_open {
                x > self.lo
            } else {
                x >= self.lo
            })
            && x <= self.hi
    }
    /// "a number > 0 and <= 10".
    pub(super) fn describe(&self) -> String {
        let lo = if self.lo_open { ">" } else { ">=" };
        if self.hi == f64::MAX {
            format!("a finite number {lo} {}", self.lo)
        } else {
            format!("a finite number {lo} {} and <= {}", self.lo, self.hi)
        }
    }
}

/// ", the default" when a value was not written.
pub(super) fn default_note<T>(v: &Option<S<T>>) -> &'static str {
    if v.is_some() { "" } else { ", the default" }
}

/// The span of a written value, if written.
pub(super) fn span<T>(v: &Option<S<T>>) -> Option<Range<usize>> {
    v.as_ref().map(S::span)
}

/// A number (written, or `default`) within `b`.
pub(super) fn number(cx: &Cx, v: &Option<S<f64>>, key: &str, default: f64, b: Bounds) -> Res<f64> {
    let x = v.as_ref().map_or(default, |s| *s.get_ref());
    if b.contains(x) {
        return Ok(x);
    }
    Err(cx.err(
        span(v),
        key,
        format!(
            "expected {}, found {}{}",
            b.describe(),
            num(x),
            default_note(v)
        ),
    ))
}

/// A whole number (written, or `default`) from `lo` to `hi`.
pub(super) fn whole(
    cx: &Cx,
    v: &Option<S<i64>>,
    key: &str,
    default: i64,
    lo: i64,
    hi: i64,
) -> Res<i64> {
    let n = v.as_ref().map_or(default, |s| *s.get_ref());
    if (lo..=hi).contains(&n) {
        return Ok(n);
    }
    let range = if hi == i64::MAX {
        format!(">= {lo}")
    } else {
        format!(">= {lo} and <= {hi}")
    };
    Err(cx.err(
        span(v),
        key,
        format!(
            "expected a whole number {range}, found {n}{}",
            default_note(v)
        ),
    ))
}

/// A written pair `[a, b]` of finite numbers: exactly two elements, never more.
pub(super) fn pair(cx: &Cx, v: &S<Vec<f64>>, key: &str, what: &str) -> Res<[f64; 2]> {
    match v.get_ref()[..] {
        [a, b] if a.is_finite() && b.is_finite() => Ok([a, b]),
        [a, b] => Err(cx.at(
            v,
            key,
            format!(
                "expected {what}, two finite numbers, found [{}, {}]",
                num(a),
                num(b)
            ),
        )),
        ref other => Err(cx.at(
            v,
            key,
            format!(
                "expected {what}, exactly two numbers, found {} number(s)",
                other.len()
            ),
        )),
    }
}

/// A point inside the arena: written, or `default` (then an error points at `arena.size`,
/// the value that left the default outside).
pub(super) fn point(
    cx: &Cx,
    v: &Option<S<Vec<f64>>>,
    key: &str,
    default: [f64; 2],
    arena: &Arena,
) -> Res<Point2<f64>> {
    let [x, y] = match v {
        Some(s) => pair(cx, s, key, "[x, y]")?,
        None => default,
    };
    let p = Point2::new(x, y);
    let a = &arena.config;
    if a.contains(p) {
        return Ok(p);
    }
    let was = if v.is_some() { "" } else { " (the default)" };
    let message = format!(
        "[{}, {}]{was} is outside the arena; expected 0 <= x <= {} and 0 <= y <= {}",
        num(x),
        num(y),
        a.width,
        a.height
    );
    Err(match v {
        Some(s) => cx.at(s, key, message),
        None => cx.err(
            arena.size_span.clone(),
            key,
            format!("{message}, as `arena.size` sets it here: give `{key}` inside it"),
        ),
    })
}

/// A name (`key` says whose): trimmed, not empty, at most [`MAX_NAME_CHARS`] characters, no
/// control characters (a name is printed in terminals and written in every output row).
pub(super) fn name(cx: &Cx, v: &S<String>, key: &str) -> Res<String> {
    let n = v.get_ref().trim();
    if n.is_empty() {
        return Err(cx.at(v, key, "expected a non-empty name"));
    }
    let chars = n.chars().count();
    if chars > MAX_NAME_CHARS {
        return Err(cx.at(
            v,
            key,
            format!("a name is at most {MAX_NAME_CHARS} characters; this one has {chars}"),
        ));
    }
    if let Some(c) = n.chars().find(|c| c.is_control()) {
        return Err(cx.at(
            v,
            key,
            format!(
                "a name may not hold control characters; this one has U+{:04X}",
                u32::from(c)
            ),
        ));
    }
    Ok(n.to_string())
}

/// A name as a message quotes it: cut after [`MAX_NAME_CHARS`] characters, so that a long
/// reference does not make a long message.
pub(super) fn shown(name: &str) -> String {
    match name.char_indices().nth(MAX_NAME_CHARS) {
        Some((i, _)) => format!("{}…", &name[..i]),
        None => name.to_string(),
    }
}

/// The index of the location named by `v`.
pub(super) fn location_ref(cx: &Cx, arena: &ArenaConfig, v: &S<String>, key: &str) -> Res<usize> {
    arena.location_index(v.get_ref()).ok_or_else(|| {
        let names: Vec<&str> = arena.locations.iter().map(|l| l.name.as_str()).collect();
        cx.at(
            v,
            key,
            format!(
                "no location named `{}`; expected one of {}",
                shown(v.get_ref()),
                quoted(&names)
            ),
        )
    })
}

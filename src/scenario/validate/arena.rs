//! `[arena]` and `[[location]]`: the rectangle and its fixed locations (MODEL.md §1).

use nalgebra::Point2;

use super::{Arena, Bounds, Res, name, pair, point};
use crate::model::{ArenaConfig, Location};
use crate::scenario::diagnostics::{Cx, num};
use crate::scenario::limits::{MAX_ARENA, MAX_LOCATIONS};
use crate::scenario::raw::RawScenario;

/// Default positions of the two tables when a file names them without a position (MODEL.md §1).
const DEFAULT_LOCATIONS: [(&str, [f64; 2]); 2] = [("A", [2.6, 0.6]), ("B", [2.6, 1.9])];

pub(super) fn arena(cx: &Cx, raw: &RawScenario) -> Res<Arena> {
    let [width, height] = match &raw.arena.size {
        None => [3.0, 2.5],
        Some(s) => {
            let [w, h] = pair(cx, s, "arena.size", "[width, height]")?;
            let b = Bounds::positive(MAX_ARENA);
            if !(b.contains(w) && b.contains(h)) {
                return Err(cx.at(
                    s,
                    "arena.size",
                    format!(
                        "expected two numbers > 0 and <= {MAX_ARENA}, found [{}, {}]",
                        num(w),
                        num(h)
                    ),
                ));
            }
            [w, h]
        }
    };
    let mut arena = Arena {
        config: ArenaConfig {
            width,
            height,
            locations: Vec::new(),
        },
        size_span: raw.arena.size.as_ref().map(|s| s.span()),
    };
    if raw.locations.len() > MAX_LOCATIONS {
        let l = &raw.locations[MAX_LOCATIONS];
        return Err(cx.at(
            &l.name,
            "location",
            format!(
                "at most {MAX_LOCATIONS} locations; the file has {}",
                raw.locations.len()
            ),
        ));
    }
    let mut locations = Vec::new();
    if raw.locations.is_empty() {
        for (n, p) in DEFAULT_LOCATIONS {
            let position = point(cx, &None, &format!("location.{n}.position"), p, &arena)?;
            locations.push(Location {
                name: n.to_string(),
                position,
                dangerous: false,
            });
        }
    }
    for l in &raw.locations {
        let n = name(cx, &l.name, "location.name")?;
        let n = n.as_str();
        let key = format!("location.{n}");
        if locations.iter().any(|x: &Location| x.name == n) {
            return Err(cx.at(&l.name, &key, format!("duplicate location name `{n}`")));
        }
        let default = DEFAULT_LOCATIONS
            .iter()
            .find(|(d, _)| *d == n)
            .map(|(_, p)| *p);
        let Some(default) = default.or(l.position.as_ref().map(|_| [0.0, 0.0])) else {
            return Err(cx.at(
                &l.name,
                &format!("{key}.position"),
                "missing `position`: only A and B have default positions",
            ));
        };
        let position = point(cx, &l.position, &format!("{key}.position"), default, &arena)?;
        locations.push(Location {
            name: n.to_string(),
            position: Point2::new(position.x, position.y),
            dangerous: l.dangerous,
        });
    }
    arena.config.locations = locations;
    Ok(arena)
}

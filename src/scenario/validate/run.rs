//! `[run]`: trials, seed and the clock, with the limits on the work a trial and a batch may ask
//! for (a trial's ticks, a scenario's trials).

use super::{Bounds, Res, default_note, number, span, whole};
use crate::model::RunConfig;
use crate::scenario::diagnostics::{Cx, num};
use crate::scenario::limits::{MAX_TICK_HZ, MAX_TICKS, MAX_TRIALS};
use crate::scenario::raw::RawRun;

pub(super) fn run(cx: &Cx, r: &RawRun) -> Res<RunConfig> {
    let trials = whole(cx, &r.trials, "run.trials", 5, 1, MAX_TRIALS as i64)?;
    let seed = whole(cx, &r.seed, "run.seed", 0, 0, i64::MAX)?;
    let duration = number(
        cx,
        &r.duration,
        "run.duration",
        120.0,
        Bounds::positive(f64::MAX),
    )?;
    let tick_hz = number(
        cx,
        &r.tick_hz,
        "run.tick_hz",
        30.0,
        Bounds::positive(MAX_TICK_HZ),
    )?;
    let layer_hz = number(
        cx,
        &r.layer_hz,
        "run.layer_hz",
        1.0,
        Bounds::positive(MAX_TICK_HZ),
    )?;
    if layer_hz > tick_hz {
        // Whichever is written is the one to change; the other may be a default.
        let (s, key) = match &r.layer_hz {
            Some(s) => (Some(s.span()), "run.layer_hz"),
            None => (span(&r.tick_hz), "run.tick_hz"),
        };
        return Err(cx.err(
            s,
            key,
            format!(
                "run.layer_hz ({} Hz{}) is above run.tick_hz ({} Hz{}): the layer cannot run faster than the world",
                num(layer_hz),
                default_note(&r.layer_hz),
                num(tick_hz),
                default_note(&r.tick_hz)
            ),
        ));
    }
    let ticks = (duration * tick_hz).round();
    if !(1.0..=MAX_TICKS as f64).contains(&ticks) {
        let (s, key) = match (&r.duration, &r.tick_hz) {
            (Some(d), _) => (Some(d.span()), "run.duration"),
            (None, t) => (span(t), "run.tick_hz"),
        };
        return Err(cx.err(
            s,
            key,
            format!(
                "run.duration ({} s{}) × run.tick_hz ({} Hz{}) gives {} ticks; expected from 1 to {MAX_TICKS} ticks in a trial",
                num(duration),
                default_note(&r.duration),
                num(tick_hz),
                default_note(&r.tick_hz),
                num(ticks)
            ),
        ));
    }
    let mut run = RunConfig {
        trials: trials as u32,
        seed: seed as u64,
        duration,
        tick_hz,
        layer_hz,
        trace_hz: tick_hz,
    };
    if let Some(s) = &r.trace_hz {
        let hz = number(
            cx,
            &r.trace_hz,
            "run.trace_hz",
            tick_hz,
            Bounds::positive(MAX_TICK_HZ),
        )?;
        run.check_trace_hz(hz)
            .map_err(|m| cx.at(s, "run.trace_hz", m))?;
        run.trace_hz = hz;
    }
    Ok(run)
}

//! `[noise]` and `[world]`: noise levels and collision settings, each within a range that keeps
//! the world's numbers finite.

use super::{Bounds, Res, number};
use crate::model::{NoiseConfig, WorldConfig};
use crate::scenario::diagnostics::Cx;
use crate::scenario::limits::{
    MAX_ANGLE_NOISE_DEG, MAX_DISTANCE, MAX_RELATIVE_NOISE, MAX_TRACKING,
};
use crate::scenario::raw::{RawNoise, RawWorld};

pub(super) fn noise(cx: &Cx, n: &RawNoise) -> Res<NoiseConfig> {
    let relative = Bounds::non_negative(MAX_RELATIVE_NOISE);
    let angle = Bounds::non_negative(MAX_ANGLE_NOISE_DEG);
    Ok(NoiseConfig {
        speed: number(cx, &n.speed, "noise.speed", 0.10, relative)?,
        step: number(cx, &n.step, "noise.step", 0.05, relative)?,
        wobble: number(cx, &n.wobble, "noise.wobble", 2.0, angle)?.to_radians(),
        tracking: number(
            cx,
            &n.tracking,
            "noise.tracking",
            0.001,
            Bounds::non_negative(MAX_TRACKING),
        )?,
        tracking_heading: number(
            cx,
            &n.tracking_heading,
            "noise.tracking_heading",
            2.0,
            angle,
        )?
        .to_radians(),
    })
}

pub(super) fn world(cx: &Cx, w: &RawWorld) -> Res<WorldConfig> {
    let distance = Bounds::positive(MAX_DISTANCE);
    Ok(WorldConfig {
        collision_distance: number(
            cx,
            &w.collision_distance,
            "world.collision_distance",
            0.5,
            distance,
        )?,
        point_tolerance: number(
            cx,
            &w.point_tolerance,
            "world.point_tolerance",
            0.02,
            distance,
        )?,
        resume: w.resume.unwrap_or(false),
    })
}

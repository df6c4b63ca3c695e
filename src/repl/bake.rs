//! Sampling a take (keyframes from `:key`) into a baked animation: linear interpolation of
//! plain coordinates and slerp of quaternions between keys, frames at `t_k = k / fps` with
//! the last key always included (CONVENTIONS.md, Animation).

use super::session::Take;
use crate::model::{BakedAnimation, Model};
use crate::pose::Pose;

/// The pose between `a` (at 0) and `b` (at 1): the one pose interpolation of the exporters.
pub use crate::export::interpolate_pose as blend;

/// The take's pose at `time` (clamped to its keys), or `None` without keys.
#[must_use]
pub fn sample(take: &Take, time: f64) -> Option<Pose> {
    let (first, last) = (take.keys.first()?, take.keys.last()?);
    if time <= first.0 {
        return Some(first.1.clone());
    }
    if time >= last.0 {
        return Some(last.1.clone());
    }
    let i = take.keys.iter().position(|(t, _)| *t > time)?;
    let (t0, p0) = take.keys.get(i.checked_sub(1)?)?;
    let (t1, p1) = take.keys.get(i)?;
    let u = if t1 > t0 {
        (time - t0) / (t1 - t0)
    } else {
        0.0
    };
    Some(blend(p0, p1, u))
}

/// The take sampled at its fps over `[0, last key]`, or `None` when it has no keys or its
/// skeleton is gone.
#[must_use]
pub fn bake(model: &Model, take: &Take) -> Option<BakedAnimation> {
    let skeleton = model.find_skeleton(&take.skeleton)?;
    let end = take.keys.last()?.0;
    let fps = if take.fps.is_finite() && take.fps > 0.0 {
        take.fps
    } else {
        30.0
    };
    let mut times: Vec<f64> = (0..)
        .map(|k| f64::from(k) / fps)
        .take_while(|t| *t < end - 1e-9)
        .take(1_000_000)
        .collect();
    times.push(end);
    let frames = times.iter().filter_map(|&t| sample(take, t)).collect();
    Some(BakedAnimation {
        name: take.name.clone(),
        skeleton,
        fps,
        times,
        frames,
        pins: Vec::new(),
        goals: Vec::new(),
    })
}

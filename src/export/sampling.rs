//! Poses over time, as files need them: interpolation between two poses, and resampling a
//! baked animation at another rate (`--bake FPS`). A joint's local TRS in a pose (what a glTF
//! node or a BVH channel carries) is [`crate::fk::local_trs`].

use super::ExportError;
use crate::model::BakedAnimation;
use crate::pose::Pose;

/// The pose a fraction `u ∈ [0, 1]` of the way from `a` to `b`: plain coordinates linearly,
/// quaternions by shortest-arc slerp (the glTF LINEAR semantics for rotations).
#[must_use]
pub fn interpolate_pose(a: &Pose, b: &Pose, u: f64) -> Pose {
    let mut out = a.clone();
    for (o, (x, y)) in out
        .coords_all_mut()
        .iter_mut()
        .zip(a.coords_all().iter().zip(b.coords_all()))
    {
        *o = x + (y - x) * u;
    }
    for (o, (p, q)) in out
        .rotations_all_mut()
        .iter_mut()
        .zip(a.rotations_all().iter().zip(b.rotations_all()))
    {
        let q = if p.dot(*q) < 0.0 { -*q } else { *q };
        *o = p.slerp(q, u).normalize();
    }
    out
}

/// The pose of `anim` at time `t` (seconds), interpolating between the neighbouring frames
/// and holding the first and last frames outside the animation's range. `None` when the
/// animation has no frame.
#[must_use]
pub fn sample_at(anim: &BakedAnimation, t: f64) -> Option<Pose> {
    let n = anim.times.len().min(anim.frames.len());
    let first = anim.frames.first()?;
    if n < 2 || t <= anim.times[0] {
        return Some(first.clone());
    }
    if t >= anim.times[n - 1] {
        return anim.frames.get(n - 1).cloned();
    }
    // First index with time > t; 1 <= k <= n - 1 here.
    let k = anim.times[..n].partition_point(|&x| x <= t);
    let (t0, t1) = (anim.times[k - 1], anim.times[k]);
    let u = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    Some(interpolate_pose(&anim.frames[k - 1], &anim.frames[k], u))
}

/// Frame times at `fps` over `[start, end]`: `start + k / fps`, with `end` always included
/// (CONVENTIONS.md, Animation). A sample closer than a thousandth of a frame to `end` is
/// replaced by `end`, so times stay strictly increasing.
#[must_use]
pub fn frame_times(start: f64, end: f64, fps: f64) -> Vec<f64> {
    let mut times = Vec::new();
    let mut k = 0u64;
    loop {
        let t = start + k as f64 / fps;
        if t >= end - 1e-3 / fps {
            break;
        }
        times.push(t);
        k += 1;
    }
    times.push(end);
    times
}

/// Frames between two checks of an export's cancel flag: a check is an atomic load, a frame
/// of a large skeleton a few microseconds or more.
pub const CANCEL_EVERY: usize = 16;

/// `anim` (of a skeleton of `joints` joints) resampled at `fps`: frames at
/// `t_k = t_0 + k / fps` and the last time, each the interpolated pose ([`sample_at`]).
///
/// # Errors
/// [`ExportError::InvalidFps`] for a non-positive or non-finite rate,
/// [`ExportError::Inconsistent`] for an animation without frames,
/// [`ExportError::FrameBudget`] when the frames would exceed the frame budget
/// ([`crate::anim::check_joint_frames`]), checked before anything is allocated.
pub fn resample(
    anim: &BakedAnimation,
    fps: f64,
    joints: usize,
) -> Result<BakedAnimation, ExportError> {
    resample_until(anim, fps, joints, &crate::ik::Cancel::never())
}

/// [`resample`] that stops when `cancel` fires (checked every `CANCEL_EVERY` frames).
///
/// # Errors
/// As [`resample`], and [`ExportError::Cancelled`].
pub fn resample_until(
    anim: &BakedAnimation,
    fps: f64,
    joints: usize,
    cancel: &crate::ik::Cancel,
) -> Result<BakedAnimation, ExportError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(ExportError::InvalidFps { fps });
    }
    let (Some(&start), Some(&end)) = (anim.times.first(), anim.times.last()) else {
        return Err(ExportError::Inconsistent {
            what: format!("animation `{}` has no frames", anim.name),
        });
    };
    crate::anim::check_joint_frames(crate::anim::grid_frames(start, end, fps), joints)?;
    if !(start.is_finite() && end.is_finite()) || (end - start) * fps > 1e8 {
        return Err(ExportError::Inconsistent {
            what: format!("animation `{}` has an unusable time range", anim.name),
        });
    }
    let times = frame_times(start, end, fps);
    let mut frames = Vec::with_capacity(times.len());
    for (k, &t) in times.iter().enumerate() {
        if k % CANCEL_EVERY == 0 && cancel.is_cancelled() {
            return Err(ExportError::Cancelled);
        }
        frames.extend(sample_at(anim, t));
    }
    Ok(BakedAnimation {
        name: anim.name.clone(),
        skeleton: anim.skeleton,
        fps,
        times,
        frames,
        pins: anim.pins.clone(),
        goals: anim.goals.clone(),
        contacts: anim.contacts.clone(),
        balance: anim.balance.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_times_include_the_end() {
        assert_eq!(frame_times(0.0, 1.0, 4.0), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        let t = frame_times(0.0, 1.1, 4.0);
        assert_eq!(t.last(), Some(&1.1));
        assert_eq!(t.len(), 6);
        assert_eq!(frame_times(0.0, 0.0, 30.0), vec![0.0]);
    }
}

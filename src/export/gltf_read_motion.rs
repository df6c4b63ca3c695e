//! The glTF reader's timing: which key times an imported animation keeps, how each imported
//! joint interpolates between them, and where the language's interpolation cannot follow
//! the file's (CUBICSPLINE tangents, animated scale, animated nodes folded between joints),
//! how densely such a stretch is sampled.
//!
//! Exactness argument: a Kinema joint read from one glTF node (static non-joint nodes folded
//! into its offset and rest) moves as that node's channels: a LINEAR translation is linear
//! in its parent's frame, a LINEAR rotation is a slerp (glTF 2.0 §3.11: "spherical linear
//! interpolation"), and the static folded transforms commute with both
//! (`slerp(S·a, S·b, u) = S·slerp(a, b, u)`). Those joints are exact between their keys with
//! Kinema's `linear` (coordinates linearly, rotations by slerp) and STEP channels with
//! `step`. Everything else is sampled: each key interval is cut into 2, 4, ... 256 equal
//! pieces until the world joint positions interpolated between the pieces' ends stay within
//! [`DENSE_TOLERANCE`] of the file's own at every piece's middle.

use glam::{DQuat, DVec3};
use gltf_json::animation::{Interpolation as GltfInterpolation, Property};

use super::channels::Interpolation;
use super::gltf_read::ChannelKeys;

/// World joint position error (m) under which a densely sampled stretch stops being
/// refined; a tenth of the 1e-4 m the Blender comparison asks for.
pub(super) const DENSE_TOLERANCE: f64 = 1e-5;

/// The most pieces one key interval is cut into.
const MAX_PIECES: usize = 256;

/// Frame rates a glTF animation's keys are checked against, smallest first: the
/// film, PAL, NTSC-ish and doubled rates the common tools key on.
const COMMON_RATES: [f64; 8] = [24.0, 25.0, 30.0, 48.0, 50.0, 60.0, 100.0, 120.0];

/// How one property of one imported joint is keyed in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) enum Keyed {
    /// No channel: it holds its rest.
    #[default]
    Not,
    /// STEP keys.
    Step,
    /// LINEAR keys (slerp for rotations).
    Linear,
    /// Keys the language cannot interpolate as the file does (CUBICSPLINE, or channels of
    /// folded nodes): sampled densely.
    Dense,
}

impl Keyed {
    /// The mode of a channel of this interpolation.
    pub(super) fn of(interpolation: GltfInterpolation) -> Self {
        match interpolation {
            GltfInterpolation::Step => Self::Step,
            GltfInterpolation::Linear => Self::Linear,
            GltfInterpolation::CubicSpline => Self::Dense,
        }
    }

    /// Two channels on the same property (or the same Kinema joint) together.
    pub(super) fn and(self, other: Self) -> Self {
        match (self, other) {
            (Self::Not, x) | (x, Self::Not) => x,
            (a, b) if a == b => a,
            (Self::Dense, _) | (_, Self::Dense) => Self::Dense,
            // STEP with LINEAR on one joint: the language has one mode per joint.
            _ => Self::Linear,
        }
    }

    /// Kinema's interpolation for a joint keyed so.
    pub(super) fn interpolation(self) -> Interpolation {
        if self == Self::Step {
            Interpolation::Step
        } else {
            Interpolation::Linear
        }
    }
}

/// How an imported joint's offset (`t`) and rotation (`r`) are keyed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) struct JointKeys {
    pub(super) t: Keyed,
    pub(super) r: Keyed,
}

/// Whether a scale channel changes anything: some value differs from 1 (or, for
/// CUBICSPLINE, some tangent from 0) by more than 1e-9.
pub(super) fn scale_moves(c: &ChannelKeys) -> bool {
    let w = c.width.max(1);
    let cubic = c.interpolation == GltfInterpolation::CubicSpline;
    c.values.chunks(w).enumerate().any(|(i, v)| {
        let target = if cubic && i % 3 != 1 { 0.0 } else { 1.0 };
        v.iter().any(|x| (x - target).abs() > 1e-9)
    })
}

/// Whether a channel has to be sampled densely wherever it has keys: CUBICSPLINE, or a
/// scale that changes (Kinema joints carry no scale).
pub(super) fn needs_dense(c: &ChannelKeys) -> bool {
    c.interpolation == GltfInterpolation::CubicSpline
        || (c.property == Property::Scale && c.interpolation != GltfInterpolation::Step)
}

/// The sorted union of the channels' key times, times within 1e-7 s merged.
pub(super) fn union_times(channels: &[&ChannelKeys]) -> Vec<f64> {
    let mut times: Vec<f64> = channels
        .iter()
        .flat_map(|c| c.times.iter().copied())
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() < 1e-7);
    times
}

/// The sampling rate of an imported animation: the first of [`COMMON_RATES`] whose frame
/// grid holds every key time (to 1e-3 frames and f32 rounding), else the whole rate of
/// the median key spacing if its grid does, else the rate of the densest frame grid whose
/// every frame is a key ([`full_grid_rate`]), else 30. The keys keep their own times
/// whichever rate this is (CONVENTIONS.md, Animation).
pub(super) fn sampling_rate(times: &[f64]) -> f64 {
    let holds = |fps: f64| {
        times.iter().all(|t| {
            let f = t * fps;
            (f - f.round()).abs() <= 1e-3 + f.abs() * 2e-7
        })
    };
    if let Some(r) = COMMON_RATES.iter().copied().find(|r| holds(*r)) {
        return r;
    }
    let mut dts: Vec<f64> = times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .collect();
    dts.sort_by(f64::total_cmp);
    match dts.get(dts.len() / 2) {
        Some(dt) if (1.0 / dt).round() >= 1.0 && holds((1.0 / dt).round()) => (1.0 / dt).round(),
        _ => full_grid_rate(times).unwrap_or(30.0),
    }
}

/// The rate `r` of the densest frame grid `t0 + k / r` over the keys' span (at least three
/// frames, the last within a frame of the end) of which every frame is a key time, rounded
/// to 4 decimals when that grid is whole too. Why: a take Kinema writes holds its frames at
/// its rate and, between them, its keys' own times (`fps` is a sampling rate, never a grid
/// the keys are moved onto), so its times are not all on one grid and the rules above fell
/// back to 30: an export at 10 fps read back at 30, at 29.97 at 30. The candidates are the
/// first gaps from `t0` (a key may come before the first frame).
pub(super) fn full_grid_rate(times: &[f64]) -> Option<f64> {
    let (&t0, &end) = (times.first()?, times.last()?);
    let present = |r: f64| {
        let frames = ((end - t0) * r + 1e-3).floor();
        (2.0..1e8).contains(&frames)
            && (0..=frames as u64).all(|k| {
                let t = t0 + k as f64 / r;
                let i = times.partition_point(|&x| x < t);
                [i.checked_sub(1), Some(i)]
                    .into_iter()
                    .flatten()
                    .filter_map(|j| times.get(j))
                    .any(|&x| ((x - t) * r).abs() <= 1e-3 + (t * r).abs() * 2e-7)
            })
    };
    times
        .iter()
        .skip(1)
        .take(4)
        .map(|t| 1.0 / (t - t0))
        .filter(|r| r.is_finite() && (crate::anim::MIN_FPS..=crate::anim::MAX_FPS).contains(r))
        .find(|&r| present(r))
        .map(|r| {
            let rounded = (r * 1e4).round() / 1e4;
            if present(rounded) { rounded } else { r }
        })
}

/// The world positions of joints given their locals `(offset, rotation)` relative to
/// their parents (`parent[k] < k`).
pub(super) fn compose(parent: &[Option<usize>], locals: &[(DVec3, DQuat)]) -> Vec<DVec3> {
    let mut frames: Vec<(DVec3, DQuat)> = Vec::with_capacity(locals.len());
    for (k, &(o, r)) in locals.iter().enumerate() {
        let f = match parent[k].and_then(|p| frames.get(p).copied()) {
            Some((pp, pr)) => (pp + pr * o, pr * r),
            None => (o, r),
        };
        frames.push(f);
    }
    frames.into_iter().map(|f| f.0).collect()
}

/// Joint locals a fraction `u` of the way from `a` to `b` as the imported script will
/// interpolate them: offsets linearly, rotations by shortest-arc slerp, STEP properties
/// held at `a`.
fn interpolate(
    a: &[(DVec3, DQuat)],
    b: &[(DVec3, DQuat)],
    keys: &[JointKeys],
    u: f64,
) -> Vec<(DVec3, DQuat)> {
    a.iter()
        .zip(b)
        .zip(
            keys.iter()
                .copied()
                .chain(std::iter::repeat(JointKeys::default())),
        )
        .map(|((&(oa, ra), &(ob, rb)), k)| {
            let o = if k.t == Keyed::Step {
                oa
            } else {
                oa.lerp(ob, u)
            };
            let rb = if ra.dot(rb) < 0.0 { -rb } else { rb };
            let r = if k.r == Keyed::Step {
                ra
            } else {
                ra.slerp(rb, u).normalize()
            };
            (o, r)
        })
        .collect()
}

/// The number of equal pieces `[t0, t1]` is cut into so that interpolating the joint
/// locals between the pieces' ends (as [`interpolate`]) stays within [`DENSE_TOLERANCE`]
/// of `eval` (the file's own locals) at each piece's middle: 1, 2, 4, ... at most
/// [`MAX_PIECES`].
pub(super) fn pieces<F>(
    t0: f64,
    t1: f64,
    parent: &[Option<usize>],
    keys: &[JointKeys],
    eval: &mut F,
) -> usize
where
    F: FnMut(f64) -> Vec<(DVec3, DQuat)>,
{
    let mut n = 1;
    loop {
        let h = (t1 - t0) / n as f64;
        let ends: Vec<Vec<(DVec3, DQuat)>> = (0..=n).map(|i| eval(t0 + h * i as f64)).collect();
        let fits = ends.windows(2).enumerate().all(|(i, w)| {
            let exact = compose(parent, &eval(t0 + h * (i as f64 + 0.5)));
            let approx = compose(parent, &interpolate(&w[0], &w[1], keys, 0.5));
            exact
                .iter()
                .zip(&approx)
                .all(|(a, b)| a.distance(*b) <= DENSE_TOLERANCE)
        });
        if fits || n >= MAX_PIECES {
            return n;
        }
        n *= 2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_holds_every_key_or_is_thirty() {
        let t: Vec<f64> = (0..10).map(|k| f64::from(k as f32 / 24.0)).collect();
        assert_eq!(sampling_rate(&t), 24.0);
        assert_eq!(sampling_rate(&[0.0, 0.1, 0.25]), 60.0);
        assert_eq!(sampling_rate(&[0.0, 0.013, 0.5]), 30.0);
        let t: Vec<f64> = (0..10).map(|k| k as f64 / 90.0).collect();
        assert_eq!(sampling_rate(&t), 90.0);
        assert_eq!(sampling_rate(&[0.0]), 24.0);
    }

    /// Kinema's own export of a take whose keys are off its frame grid: the frames at its
    /// rate with the keys' times between them, in f32 as a glTF holds them.
    #[test]
    fn the_rate_of_a_grid_with_keys_between_its_frames_is_the_grid_s() {
        let take = |fps: f64, end: f64, keys: &[f64]| {
            let mut t: Vec<f64> = crate::export::frame_times(0.0, end, fps);
            t.extend_from_slice(keys);
            t.sort_by(f64::total_cmp);
            t.dedup();
            t.into_iter()
                .map(|x| f64::from(x as f32))
                .collect::<Vec<_>>()
        };
        assert_eq!(sampling_rate(&take(10.0, 1.37, &[0.4567, 0.9133])), 10.0);
        assert_eq!(sampling_rate(&take(29.97, 2.0, &[])), 29.97);
        assert_eq!(sampling_rate(&take(29.97, 40.0, &[1.2345, 17.001])), 29.97);
        assert_eq!(sampling_rate(&take(12.5, 3.0, &[0.013, 0.027])), 12.5);
        // Hand-placed keys with no grid wholly among them.
        assert_eq!(full_grid_rate(&[0.0, 0.37, 1.2]), None);
        assert_eq!(full_grid_rate(&[0.0, 0.013, 0.5]), None);
    }

    #[test]
    fn step_with_linear_is_linear_and_dense_wins() {
        assert_eq!(Keyed::Step.and(Keyed::Linear), Keyed::Linear);
        assert_eq!(Keyed::Not.and(Keyed::Step), Keyed::Step);
        assert_eq!(Keyed::Linear.and(Keyed::Dense), Keyed::Dense);
    }
}

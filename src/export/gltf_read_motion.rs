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
//!
//! The rate: a glTF file holds key times only, so an animation's rate is inferred from them
//! ([`sampling_rate`]), unless its `extras` state one ([`stated_fps`], as Kinema writes
//! them) that its keys agree with ([`take_rate`]): a one-key take has no spacing to infer
//! a rate from.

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

/// The sorted union of the channels' key times, times within 1e-7 s merged, each with the
/// channel (its index in `channels`) and key that hold it (the first channel that does).
pub(super) fn union_times(channels: &[&ChannelKeys]) -> Vec<(f64, (u32, u32))> {
    let mut times: Vec<(f64, (u32, u32))> = channels
        .iter()
        .enumerate()
        .flat_map(|(c, ch)| {
            ch.times
                .iter()
                .enumerate()
                .map(move |(k, &t)| (t, (c as u32, k as u32)))
        })
        .collect();
    times.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    times.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-7);
    times
}

/// The rate of an imported animation whose extras state `stated` frames per second (a
/// rate [`crate::anim::fps_fits`] accepts, see `gltf_read.rs`): that rate when the keys
/// agree with it ([`keys_agree`]), else [`sampling_rate`]'s inference; and whether the
/// stated rate was taken.
pub(super) fn take_rate(times: &[f64], stated: Option<f64>) -> (f64, bool) {
    match stated {
        Some(fps) if keys_agree(times, fps) => (fps, true),
        _ => (sampling_rate(times), false),
    }
}

/// Whether key times `times` (sorted) agree with the rate `fps`: every key but the last on
/// its frame grid `t0 + k / fps` (to 1e-3 frames and f32 rounding; the last key is always
/// a frame, on the grid or not: CONVENTIONS.md, Animation), which a single key is; or every
/// frame of that grid over the keys' span a key ([`grid_present`]: Kinema's export of keys
/// off the grid, its frames with the keys' own times between them).
pub(super) fn keys_agree(times: &[f64], fps: f64) -> bool {
    let Some(&t0) = times.first() else {
        return true;
    };
    let on_grid = times[..times.len() - 1].iter().all(|&t| {
        let f = (t - t0) * fps;
        (f - f.round()).abs() <= 1e-3 + (t * fps).abs() * 2e-7
    });
    on_grid || grid_present(times, fps)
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
    let &t0 = times.first()?;
    times
        .iter()
        .skip(1)
        .take(4)
        .map(|t| 1.0 / (t - t0))
        .filter(|r| r.is_finite() && (crate::anim::MIN_FPS..=crate::anim::MAX_FPS).contains(r))
        .find(|&r| grid_present(times, r))
        .map(|r| {
            let rounded = (r * 1e4).round() / 1e4;
            if grid_present(times, rounded) {
                rounded
            } else {
                r
            }
        })
}

/// Whether every frame of the grid `t0 + k / r` over the keys' span (at least three
/// frames, the last within a frame of the end) is a key time (to 1e-3 frames and f32
/// rounding).
pub(super) fn grid_present(times: &[f64], r: f64) -> bool {
    let (Some(&t0), Some(&end)) = (times.first(), times.last()) else {
        return false;
    };
    let frames = ((end - t0) * r + 1e-3).floor();
    (2.0..1e8).contains(&frames)
        && frames < times.len() as f64
        && (0..=frames as u64).all(|k| {
            let t = t0 + k as f64 / r;
            let i = times.partition_point(|&x| x < t);
            [i.checked_sub(1), Some(i)]
                .into_iter()
                .flatten()
                .filter_map(|j| times.get(j))
                .any(|&x| ((x - t) * r).abs() <= 1e-3 + (t * r).abs() * 2e-7)
        })
}

/// The frame rate the `extras` of animation `a` (its label `label`) state, as Kinema
/// writes it: `{"kinema": {"fps": 30}}`. Extras of other tools (no `kinema` member, or not
/// an object) state none; a `kinema` member that is no object, or an `fps` that is not a
/// rate every layer accepts ([`crate::anim::fps_fits`]: a number from
/// [`crate::anim::MIN_FPS`] to [`crate::anim::MAX_FPS`]; not a string, 0, negative, 1e-320
/// or 1e400), is ignored with a note: the file is not trusted with a rate.
pub(super) fn stated_fps(
    extras: &gltf_json::extras::Extras,
    a: usize,
    label: &str,
    notes: &mut Vec<String>,
) -> Option<f64> {
    use std::collections::BTreeMap;
    type Members = BTreeMap<String, Box<serde_json::value::RawValue>>;
    let raw = extras.as_ref()?;
    let outer: Members = serde_json::from_str(raw.get()).ok()?;
    let kinema = outer.get("kinema")?;
    let path = format!("animations[{a}].extras.kinema");
    let ignored = |notes: &mut Vec<String>, what: String| {
        notes.push(format!(
            "{label}: {what}: ignored, its rate is read from its key times"
        ));
        None
    };
    let Ok(members) = serde_json::from_str::<Members>(kinema.get()) else {
        return ignored(
            notes,
            format!(
                "its extras hold `{}` as {path}, not an object stating a frame rate",
                shown_json(kinema.get())
            ),
        );
    };
    let fps = members.get("fps")?;
    let text = fps.get().trim();
    // A JSON number's text is a Rust float's; out of range it is infinite or 0, refused
    // below. A string (`"30"`, `"NaN"`), `true`, an array or an object is no number.
    let value = text
        .starts_with(|c: char| c == '-' || c.is_ascii_digit())
        .then(|| text.parse::<f64>().ok())
        .flatten();
    match value {
        Some(v) if crate::anim::fps_fits(v) => Some(v),
        _ => ignored(
            notes,
            format!(
                "its extras state the frame rate `{}` ({path}.fps), not one Kinema accepts (a number from {} to {} frames per second)",
                shown_json(text),
                crate::anim::MIN_FPS,
                crate::anim::MAX_FPS
            ),
        ),
    }
}

/// JSON text from a file as a note shows it: white space and control characters as one
/// space, at most 40 characters.
fn shown_json(text: &str) -> String {
    let mut out = String::new();
    for (k, c) in text.chars().enumerate() {
        if k == 40 {
            out.push_str("...");
            break;
        }
        if c.is_whitespace() || c.is_control() {
            if !out.ends_with(' ') {
                out.push(' ');
            }
        } else if c != '`' {
            out.push(c);
        }
    }
    out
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

    /// A stated rate is taken when the keys agree with it: a single key, every key but the
    /// last on its grid from the first key, or its whole grid among the keys (keys off the
    /// grid between its frames); else the inference.
    #[test]
    fn a_stated_rate_is_taken_when_the_keys_agree() {
        let f32s = |t: &[f64]| t.iter().map(|x| f64::from(*x as f32)).collect::<Vec<_>>();
        assert_eq!(take_rate(&[0.0], Some(30.0)), (30.0, true));
        assert_eq!(take_rate(&[0.3], Some(50.0)), (50.0, true));
        assert_eq!(take_rate(&[0.0], None), (24.0, false));
        assert_eq!(
            take_rate(&f32s(&[0.0, 1.0 / 12.0]), Some(12.0)),
            (12.0, true)
        );
        assert_eq!(take_rate(&f32s(&[0.0, 1.0 / 12.0]), None), (24.0, false));
        // The end is a frame whether on the grid or not.
        assert_eq!(take_rate(&f32s(&[0.0, 0.02]), Some(30.0)), (30.0, true));
        // Keys from 0.05 s on the grid of 0.05 s + k / 30.
        let late: Vec<f64> = (0..5).map(|k| 0.05 + f64::from(k) / 30.0).collect();
        assert_eq!(take_rate(&f32s(&late), Some(30.0)), (30.0, true));
        // Kinema's export at 10 fps with keys between its frames.
        let mut t: Vec<f64> = crate::export::frame_times(0.0, 1.37, 10.0);
        t.extend([0.4567, 0.9133]);
        t.sort_by(f64::total_cmp);
        assert_eq!(take_rate(&f32s(&t), Some(10.0)), (10.0, true));
        // Keys the rate's grid does not hold: the inference.
        assert_eq!(take_rate(&f32s(&[0.0, 0.1, 0.2]), Some(7.0)), (30.0, false));
        assert!(!keys_agree(&[0.0, 0.013, 0.5], 30.0));
    }

    #[test]
    fn the_union_of_key_times_says_which_channel_and_key_hold_each() {
        let ch = |times: Vec<f64>| ChannelKeys {
            source: super::super::imported::ChannelSource {
                channel: 0,
                sampler: 0,
                input: 0,
            },
            node: 0,
            property: Property::Rotation,
            interpolation: GltfInterpolation::Linear,
            values: vec![0.0; times.len() * 4].into(),
            times: times.into(),
            width: 4,
        };
        let a = ch(vec![0.0, 0.5, 1.0]);
        let b = ch(vec![0.25, 0.5 + 1e-8, 2.0]);
        let u = union_times(&[&a, &b]);
        assert_eq!(
            u,
            [
                (0.0, (0, 0)),
                (0.25, (1, 0)),
                (0.5, (0, 1)),
                (1.0, (0, 2)),
                (2.0, (1, 2))
            ]
        );
    }

    #[test]
    fn step_with_linear_is_linear_and_dense_wins() {
        assert_eq!(Keyed::Step.and(Keyed::Linear), Keyed::Linear);
        assert_eq!(Keyed::Not.and(Keyed::Step), Keyed::Step);
        assert_eq!(Keyed::Linear.and(Keyed::Dense), Keyed::Dense);
    }
}

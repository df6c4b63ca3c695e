//! Animation channels: the per-joint keyed tracks an exporter writes, and how they become
//! glTF animation samplers and channels.
//!
//! [`AnimationTracks`] is the format-neutral form. Today it is built from a baked animation
//! ([`tracks_from_baked`]: one LINEAR key per frame, what every reader shows the same way);
//! animation curves can later build it directly, with STEP keys for step curves and
//! CUBICSPLINE keys (glTF's Hermite form, values laid out in-tangent, value, out-tangent per
//! key) where a curve is exactly a cubic Hermite spline.
//!
//! Channels follow CONVENTIONS.md (Files): translation for the root and translational joints,
//! rotation for the rest (and the root). Rotation samples are written unit length and
//! hemisphere-continuous (each key in the same hemisphere as the previous one), so readers
//! that interpolate quaternion components still take the short arc.

use std::sync::Arc;

use glam::{DQuat, DVec3};
use gltf_json as json;
use json::accessor::Type;
use json::animation::{Interpolation as GltfInterpolation, Property};
use json::validation::Checked;
use json::{Index, Root};

use super::ExportError;
use super::gltf_buffer::{BufferBuilder, to_f32};
use crate::fk::local_trs;
use crate::math::hemisphere_continuous;
use crate::model::BakedAnimation;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// How a track interpolates between its keys (glTF 2.0 §3.11, sampler interpolation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Linear (slerp for rotations).
    Linear,
    /// Hold each key until the next.
    Step,
    /// Cubic Hermite; the values hold three entries per key: in-tangent, value, out-tangent
    /// (tangents in units per second).
    CubicSpline,
}

/// The values of a track.
#[derive(Debug, Clone, PartialEq)]
pub enum TrackValues {
    /// Local translations (metres, in the parent's frame): the glTF node's `translation`.
    Translation(Vec<DVec3>),
    /// Local rotations relative to the parent: the glTF node's `rotation`.
    Rotation(Vec<DQuat>),
}

impl TrackValues {
    fn len(&self) -> usize {
        match self {
            Self::Translation(v) => v.len(),
            Self::Rotation(v) => v.len(),
        }
    }
}

/// One keyed property of one joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// The animated joint.
    pub joint: JointId,
    /// Interpolation between keys.
    pub interpolation: Interpolation,
    /// Key times in seconds, strictly increasing, non-negative. Shared between tracks so the
    /// writer emits one input accessor per distinct time list.
    pub times: Arc<[f64]>,
    /// One value per key (three per key for [`Interpolation::CubicSpline`]).
    pub values: TrackValues,
}

/// The tracks of one animation of one skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimationTracks {
    /// The animation's name.
    pub name: String,
    /// Its frame rate (frames per second), written in the glTF animation's `extras` as
    /// `{"kinema": {"fps": 30.0}}` when [`crate::anim::fps_fits`] accepts it: the keys of a
    /// one-frame take carry no rate, and a reader would guess one.
    pub fps: f64,
    /// The tracks, at most one translation and one rotation track per joint.
    pub tracks: Vec<Track>,
}

/// The tracks of a baked animation: LINEAR keys at every frame; translation tracks for the
/// root and translational joints, rotation tracks for the root and every rotating joint.
///
/// # Errors
/// [`ExportError::Inconsistent`] if the frames do not fit the skeleton or the times and
/// frames differ in number.
pub fn tracks_from_baked(
    skeleton: &Skeleton,
    anim: &BakedAnimation,
) -> Result<AnimationTracks, ExportError> {
    check_frames(skeleton, anim)?;
    let times: Arc<[f64]> = anim.times.clone().into();
    let mut tracks = Vec::new();
    for id in skeleton.joint_ids() {
        let joint = skeleton.joint(id);
        let translates = matches!(
            joint.kind(),
            JointKind::Root | JointKind::Translational { .. }
        );
        let rotates = !matches!(joint.kind(), JointKind::Translational { .. });
        let trs: Vec<(DVec3, DQuat)> = anim.frames.iter().map(|p| local_trs(joint, p)).collect();
        let linear = |values| Track {
            joint: id,
            interpolation: Interpolation::Linear,
            times: times.clone(),
            values,
        };
        if translates {
            tracks.push(linear(TrackValues::Translation(
                trs.iter().map(|x| x.0).collect(),
            )));
        }
        if rotates {
            tracks.push(linear(TrackValues::Rotation(
                trs.iter().map(|x| x.1).collect(),
            )));
        }
    }
    Ok(AnimationTracks {
        name: anim.name.clone(),
        fps: anim.fps,
        tracks,
    })
}

/// Refuses an animation without frames, with times and frames that differ in number, or
/// with a frame that does not fit `skeleton` ([`ExportError::Inconsistent`]).
pub(super) fn check_frames(skeleton: &Skeleton, anim: &BakedAnimation) -> Result<(), ExportError> {
    if anim.times.len() != anim.frames.len() || anim.frames.is_empty() {
        return Err(ExportError::Inconsistent {
            what: format!(
                "animation `{}` has {} times for {} frames",
                anim.name,
                anim.times.len(),
                anim.frames.len()
            ),
        });
    }
    if let Some(k) = anim.frames.iter().position(|p| {
        p.coords_all().len() != skeleton.coord_len()
            || p.rotations_all().len() != skeleton.rot_len()
    }) {
        return Err(ExportError::Inconsistent {
            what: format!(
                "frame {k} of animation `{}` does not fit skeleton `{}`",
                anim.name,
                skeleton.name()
            ),
        });
    }
    Ok(())
}

/// Appends `anim` to the document as one glTF animation whose channels target
/// `joint_nodes[joint.index()]`.
///
/// # Errors
/// [`ExportError::NonFinite`] for a NaN, infinite or f32-overflowing value or time, and
/// [`ExportError::Inconsistent`] for times that are not strictly increasing and
/// non-negative once in f32, or a value count that does not match the keys.
pub fn write_animation(
    root: &mut Root,
    buffer: &mut BufferBuilder,
    skeleton: &Skeleton,
    joint_nodes: &[Index<json::Node>],
    anim: &AnimationTracks,
) -> Result<(), ExportError> {
    let mut inputs: Vec<(Arc<[f64]>, Index<json::Accessor>)> = Vec::new();
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for track in &anim.tracks {
        let name: &str = skeleton.get(track.joint).map_or("?", |j| j.name());
        let node =
            *joint_nodes
                .get(track.joint.index())
                .ok_or_else(|| ExportError::Inconsistent {
                    what: format!(
                        "animation `{}` targets a joint outside the skeleton",
                        anim.name
                    ),
                })?;
        let per_key = values_per_key(track, &anim.name, name)?;
        // One input accessor per distinct time list (tracks share theirs by `Arc`).
        let input = match inputs.iter().find(|(t, _)| Arc::ptr_eq(t, &track.times)) {
            Some((_, index)) => *index,
            None => {
                let index = write_times(root, buffer, &anim.name, &track.times)?;
                inputs.push((track.times.clone(), index));
                index
            }
        };
        let anim_name: &str = &anim.name;
        let what = |k: usize| move || format!("animation `{anim_name}`, joint `{name}`, key {k}");
        let (output, property) = match &track.values {
            TrackValues::Translation(v) => {
                let mut data = Vec::with_capacity(v.len());
                for (k, t) in v.iter().enumerate() {
                    let w = what(k / per_key);
                    data.push([to_f32(t.x, w)?, to_f32(t.y, w)?, to_f32(t.z, w)?]);
                }
                let output = buffer.f32_accessor(root, &data, Type::Vec3, None, false);
                (output, Property::Translation)
            }
            TrackValues::Rotation(v) => {
                let data = rotation_data(v, per_key, what)?;
                let output = buffer.f32_accessor(root, &data, Type::Vec4, None, false);
                (output, Property::Rotation)
            }
        };
        let sampler = Index::new(samplers.len() as u32);
        samplers.push(json::animation::Sampler {
            extensions: None,
            extras: Default::default(),
            input,
            interpolation: Checked::Valid(track.interpolation.to_gltf()),
            output,
        });
        channels.push(channel(sampler, node, property));
    }
    if channels.is_empty() {
        return Ok(());
    }
    root.push(json::Animation {
        extensions: None,
        extras: rate_extras(anim.fps)?,
        channels,
        name: Some(anim.name.clone()),
        samplers,
    });
    Ok(())
}

/// The `extras` of an animation of frame rate `fps`: `{"kinema": {"fps": 30.0}}`, read back
/// by the glTF importer (extras are the glTF 2.0 place for application data, §3.12, and
/// other readers pass them over); none for a rate no layer accepts.
fn rate_extras(fps: f64) -> Result<json::extras::Extras, ExportError> {
    if !crate::anim::fps_fits(fps) {
        return Ok(None);
    }
    let text = serde_json::to_string(&serde_json::json!({ "kinema": { "fps": fps } }))?;
    Ok(Some(json::extras::RawValue::from_string(text)?))
}

/// The channel that animates `property` of `node` by `sampler`.
fn channel(
    sampler: Index<json::animation::Sampler>,
    node: Index<json::Node>,
    property: Property,
) -> json::animation::Channel {
    json::animation::Channel {
        sampler,
        target: json::animation::Target {
            extensions: None,
            extras: Default::default(),
            node,
            path: Checked::Valid(property),
        },
        extensions: None,
        extras: Default::default(),
    }
}

impl Interpolation {
    /// The glTF sampler interpolation.
    fn to_gltf(self) -> GltfInterpolation {
        match self {
            Self::Linear => GltfInterpolation::Linear,
            Self::Step => GltfInterpolation::Step,
            Self::CubicSpline => GltfInterpolation::CubicSpline,
        }
    }
}

/// How many values `track` holds per key (3 for CUBICSPLINE: in-tangent, value,
/// out-tangent), after checking that they fit its key count.
fn values_per_key(track: &Track, anim: &str, joint: &str) -> Result<usize, ExportError> {
    let per_key = if track.interpolation == Interpolation::CubicSpline {
        3
    } else {
        1
    };
    if track.values.len() != per_key * track.times.len() || track.times.is_empty() {
        return Err(ExportError::Inconsistent {
            what: format!(
                "animation `{anim}`, joint `{joint}`: {} values for {} keys",
                track.values.len(),
                track.times.len()
            ),
        });
    }
    Ok(per_key)
}

/// The f32 `[x, y, z, w]` data of a rotation track: values unit and hemisphere-continuous
/// with the previous value, tangents as they are. `what(k)` names key `k` in errors.
fn rotation_data<W: Fn() -> String>(
    v: &[DQuat],
    per_key: usize,
    what: impl Fn(usize) -> W,
) -> Result<Vec<[f32; 4]>, ExportError> {
    let mut data = Vec::with_capacity(v.len());
    let mut prev = DQuat::IDENTITY;
    for (k, q) in v.iter().enumerate() {
        let w = what(k / per_key);
        let is_value = per_key == 1 || k % 3 == 1;
        let q = if is_value {
            if !q.is_finite() || q.length() < 1e-12 {
                return Err(ExportError::NonFinite { what: w() });
            }
            let q = hemisphere_continuous(prev, q.normalize());
            prev = q;
            q
        } else {
            *q
        };
        data.push(unit_f32(q, is_value, &w)?);
    }
    Ok(data)
}

/// A quaternion as glTF's `[x, y, z, w]` f32 (the one place the component order flips to
/// x-first on export); values (not tangents) are renormalised in f32 so the stored
/// quaternion is unit to f32 precision.
fn unit_f32(q: DQuat, unit: bool, what: &impl Fn() -> String) -> Result<[f32; 4], ExportError> {
    let mut v = [
        to_f32(q.x, what)?,
        to_f32(q.y, what)?,
        to_f32(q.z, what)?,
        to_f32(q.w, what)?,
    ];
    if unit {
        let len = v.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>().sqrt();
        for x in &mut v {
            *x = (f64::from(*x) / len) as f32;
        }
    }
    Ok(v)
}

fn write_times(
    root: &mut Root,
    buffer: &mut BufferBuilder,
    anim: &str,
    times: &[f64],
) -> Result<Index<json::Accessor>, ExportError> {
    let mut data = Vec::with_capacity(times.len());
    for (k, &t) in times.iter().enumerate() {
        let x = to_f32(t, || format!("animation `{anim}`, time of key {k}"))?;
        let ok = x >= 0.0 && data.last().is_none_or(|p: &[f32; 1]| x > p[0]);
        if !ok {
            return Err(ExportError::Inconsistent {
                what: format!(
                    "animation `{anim}`: key {k} at {t} s is negative or not after the previous key (in f32)"
                ),
            });
        }
        data.push([x]);
    }
    Ok(buffer.f32_accessor(root, &data, Type::Scalar, None, true))
}

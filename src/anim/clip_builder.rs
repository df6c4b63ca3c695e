//! [`ClipBuilder`]: the authoring side of a [`Clip`]. It takes whole or partial poses and
//! per-channel keys in any order of channels, and [`ClipBuilder::build`] validates each
//! channel once and lowers it into the clip's immutable tracks.

use super::clip::{Clip, CoordTrack, GimbalMode, GimbalTrack, RotationTrack};
use super::{
    AnimError, Extrapolation, Interpolation, RotationChannel, RotationInterpolation, RotationKey,
    ScalarChannel, ScalarKey,
};
use crate::math::{EulerOrder, euler_to_quat};
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// Builds a [`Clip`] for one skeleton from poses and per-channel keys.
///
/// Keys of each channel must be added in strictly increasing time (checked by
/// [`ClipBuilder::build`], which names the offending channel's key).
#[derive(Debug, Clone)]
pub struct ClipBuilder<'s> {
    skeleton: &'s Skeleton,
    name: String,
    base: Pose,
    extrapolation: Extrapolation,
    default_interpolation: Interpolation,
    default_rotation: RotationInterpolation,
    /// Per joint: scalar interpolation for keys made from poses.
    joint_interpolation: Vec<Option<Interpolation>>,
    /// Per joint: rotation interpolation for keys made from poses.
    joint_rotation: Vec<Option<RotationInterpolation>>,
    gimbal_mode: Vec<GimbalMode>,
    coord_keys: Vec<Vec<ScalarKey>>,
    rotation_keys: Vec<Vec<RotationKey>>,
}

impl<'s> ClipBuilder<'s> {
    /// An empty clip named `name` for `skeleton`: base pose = rest pose, clamped,
    /// Bezier (auto-clamped) scalar keys and slerp rotation keys by default.
    #[must_use]
    pub fn new(skeleton: &'s Skeleton, name: impl Into<String>) -> Self {
        let n = skeleton.len();
        Self {
            skeleton,
            name: name.into(),
            base: Pose::rest(skeleton),
            extrapolation: Extrapolation::Clamp,
            default_interpolation: Interpolation::Bezier,
            default_rotation: RotationInterpolation::Slerp,
            joint_interpolation: vec![None; n],
            joint_rotation: vec![None; n],
            gimbal_mode: vec![GimbalMode::Euler; n],
            coord_keys: vec![Vec::new(); skeleton.coord_len()],
            rotation_keys: vec![Vec::new(); skeleton.rot_len()],
        }
    }

    /// Sets the pose that never-keyed coordinates hold.
    ///
    /// # Errors
    /// [`AnimError::PoseMismatch`] if `base` is not a pose of this skeleton.
    pub fn with_base(mut self, base: Pose) -> Result<Self, AnimError> {
        self.check_pose(&base)?;
        self.base = base;
        Ok(self)
    }

    /// Clamp or cycle outside the key range (default: clamp).
    pub fn set_extrapolation(&mut self, extrapolation: Extrapolation) {
        self.extrapolation = extrapolation;
    }

    /// Interpolation of scalar keys made from poses, for joints without their own.
    pub fn set_default_interpolation(&mut self, interpolation: Interpolation) {
        self.default_interpolation = interpolation;
    }

    /// Interpolation of rotation keys made from poses, for joints without their own.
    pub fn set_default_rotation_interpolation(&mut self, interpolation: RotationInterpolation) {
        self.default_rotation = interpolation;
    }

    /// Interpolation of `joint`'s scalar keys made from later poses.
    ///
    /// # Errors
    /// [`AnimError::UnknownJoint`].
    pub fn set_joint_interpolation(
        &mut self,
        joint: JointId,
        interpolation: Interpolation,
    ) -> Result<(), AnimError> {
        let slot = self.joint_slot(joint)?;
        self.joint_interpolation[slot] = Some(interpolation);
        Ok(())
    }

    /// Interpolation of `joint`'s rotation keys made from later poses (root, free
    /// joints).
    ///
    /// # Errors
    /// [`AnimError::UnknownJoint`], [`AnimError::NoRotationChannel`].
    pub fn set_joint_rotation_interpolation(
        &mut self,
        joint: JointId,
        interpolation: RotationInterpolation,
    ) -> Result<(), AnimError> {
        let slot = self.joint_slot(joint)?;
        let j = self.skeleton.joint(joint);
        if j.rot_slot().is_none() {
            return Err(AnimError::NoRotationChannel {
                joint: j.name().into(),
                kind: j.kind().type_name(),
            });
        }
        self.joint_rotation[slot] = Some(interpolation);
        Ok(())
    }

    /// Chooses Euler curves or rotation interpolation for a gimbal joint.
    ///
    /// # Errors
    /// [`AnimError::UnknownJoint`], [`AnimError::NotGimbal`].
    pub fn set_gimbal_mode(&mut self, joint: JointId, mode: GimbalMode) -> Result<(), AnimError> {
        let slot = self.joint_slot(joint)?;
        let j = self.skeleton.joint(joint);
        if !matches!(j.kind(), JointKind::Gimbal { .. }) {
            return Err(AnimError::NotGimbal {
                joint: j.name().into(),
                kind: j.kind().type_name(),
            });
        }
        self.gimbal_mode[slot] = mode;
        Ok(())
    }

    /// Keys every joint of `pose` at time `t` (s).
    ///
    /// # Errors
    /// [`AnimError::PoseMismatch`].
    pub fn key_pose(&mut self, t: f64, pose: &Pose) -> Result<(), AnimError> {
        let all: Vec<JointId> = self.skeleton.joint_ids().collect();
        self.key_joints(t, pose, &all)
    }

    /// Keys only `joints` of `pose` at time `t` (s); the other joints' channels get
    /// no key (see the module's hold rule).
    ///
    /// # Errors
    /// [`AnimError::PoseMismatch`], [`AnimError::UnknownJoint`].
    pub fn key_joints(&mut self, t: f64, pose: &Pose, joints: &[JointId]) -> Result<(), AnimError> {
        self.check_pose(pose)?;
        for &id in joints {
            let slot = self.joint_slot(id)?;
            let j = self.skeleton.joint(id);
            let interpolation =
                self.joint_interpolation[slot].unwrap_or(self.default_interpolation);
            for (c, &value) in j.coord_range().zip(pose.coords(self.skeleton, id)) {
                if let Some(keys) = self.coord_keys.get_mut(c) {
                    keys.push(ScalarKey::new(t, value, interpolation));
                }
            }
            if let Some(r) = j.rot_slot() {
                let interpolation = self.joint_rotation[slot].unwrap_or(self.default_rotation);
                if let Some(keys) = self.rotation_keys.get_mut(r) {
                    keys.push(RotationKey {
                        time: t,
                        rotation: pose.rotation(self.skeleton, id),
                        interpolation,
                    });
                }
            }
        }
        Ok(())
    }

    /// Adds a key to coordinate `index` (0-based, in the joint's plain coordinates:
    /// the root's tx ty tz, a hinge's angle, ...).
    ///
    /// # Errors
    /// [`AnimError::UnknownJoint`], [`AnimError::NoSuchCoordinate`].
    pub fn key_coord(
        &mut self,
        joint: JointId,
        index: usize,
        key: ScalarKey,
    ) -> Result<(), AnimError> {
        self.joint_slot(joint)?;
        let j = self.skeleton.joint(joint);
        let range = j.coord_range();
        let Some(keys) = self
            .coord_keys
            .get_mut(range.start + index)
            .filter(|_| index < range.len())
        else {
            return Err(AnimError::NoSuchCoordinate {
                joint: j.name().into(),
                kind: j.kind().type_name(),
                index,
                count: range.len(),
            });
        };
        keys.push(key);
        Ok(())
    }

    /// Adds a rotation key to a root or free joint.
    ///
    /// # Errors
    /// [`AnimError::UnknownJoint`], [`AnimError::NoRotationChannel`].
    pub fn key_rotation(&mut self, joint: JointId, key: RotationKey) -> Result<(), AnimError> {
        self.joint_slot(joint)?;
        let j = self.skeleton.joint(joint);
        let Some(keys) = j.rot_slot().and_then(|r| self.rotation_keys.get_mut(r)) else {
            return Err(AnimError::NoRotationChannel {
                joint: j.name().into(),
                kind: j.kind().type_name(),
            });
        };
        keys.push(key);
        Ok(())
    }

    /// Builds the clip: validates every channel and lowers it. Gimbal joints in rotation
    /// mode become quaternion tracks first, then the remaining coordinates and rotations
    /// become one track each, grouped by shared key times.
    ///
    /// # Errors
    /// The first channel error ([`AnimError::KeyTimesNotIncreasing`], ...).
    pub fn build(self) -> Result<Clip, AnimError> {
        let mut key_times: Vec<f64> = Vec::new();
        let mut coord_keys = self.coord_keys;
        let mut gimbals = Vec::new();
        for (slot, j) in self.skeleton.joints().iter().enumerate() {
            if let (JointKind::Gimbal { order }, GimbalMode::Rotation(interp)) =
                (*j.kind(), self.gimbal_mode[slot])
            {
                let range = j.coord_range();
                let Some(keys) = coord_keys.get_mut(range.clone()) else {
                    continue;
                };
                let base = self.base.coords_all().get(range.clone()).unwrap_or(&[]);
                if let Some(g) = gimbal_track(range.start, order, interp, keys, base)? {
                    key_times.extend(g.channel.key_times());
                    gimbals.push(g);
                }
            }
        }
        let mut coords = Vec::new();
        for (index, keys) in coord_keys.into_iter().enumerate() {
            if !keys.is_empty() {
                let channel = ScalarChannel::new(keys, Extrapolation::Clamp)?;
                key_times.extend(channel.key_times());
                coords.push(CoordTrack { index, channel });
            }
        }
        let mut rotations = Vec::new();
        for (slot, keys) in self.rotation_keys.into_iter().enumerate() {
            if !keys.is_empty() {
                let channel = RotationChannel::new(keys, Extrapolation::Clamp)?;
                key_times.extend(channel.key_times());
                rotations.push(RotationTrack { slot, channel });
            }
        }
        let coord_groups = group_by_key_times(&mut coords);
        key_times.sort_by(f64::total_cmp);
        key_times.dedup();
        let start = key_times.first().copied().unwrap_or(0.0);
        let end = key_times.last().copied().unwrap_or(0.0);
        Ok(Clip {
            name: self.name,
            base: self.base,
            coords,
            coord_groups,
            rotations,
            gimbals,
            extrapolation: self.extrapolation,
            start,
            end,
            key_times,
        })
    }

    fn joint_slot(&self, joint: JointId) -> Result<usize, AnimError> {
        if self.skeleton.get(joint).is_some() {
            Ok(joint.index())
        } else {
            Err(AnimError::UnknownJoint {
                index: joint.index(),
                skeleton: self.skeleton.name().into(),
            })
        }
    }

    fn check_pose(&self, pose: &Pose) -> Result<(), AnimError> {
        let (nc, nr) = (self.skeleton.coord_len(), self.skeleton.rot_len());
        if pose.coords_all().len() == nc && pose.rotations_all().len() == nr {
            Ok(())
        } else {
            Err(AnimError::PoseMismatch {
                coords: pose.coords_all().len(),
                rotations: pose.rotations_all().len(),
                expected_coords: nc,
                expected_rotations: nr,
            })
        }
    }
}

/// The rotation track of a gimbal joint interpolated as a rotation: its three angle curves
/// (a never-keyed angle holds `base`), evaluated at the union of their key times and turned
/// into quaternion keys; None when no angle is keyed. Takes the keys out of `keys`.
fn gimbal_track(
    start: usize,
    order: EulerOrder,
    interpolation: RotationInterpolation,
    keys: &mut [Vec<ScalarKey>],
    base: &[f64],
) -> Result<Option<GimbalTrack>, AnimError> {
    if keys.iter().all(Vec::is_empty) {
        return Ok(None);
    }
    let mut curves = Vec::with_capacity(3);
    let mut times: Vec<f64> = Vec::new();
    for (k, ks) in keys.iter_mut().enumerate() {
        let taken = std::mem::take(ks);
        times.extend(taken.iter().map(|key| key.time));
        curves.push(if taken.is_empty() {
            ScalarChannel::constant(base.get(k).copied().unwrap_or(0.0))
        } else {
            ScalarChannel::new(taken, Extrapolation::Clamp)?
        });
    }
    times.sort_by(f64::total_cmp);
    times.dedup();
    let key_angles: Vec<[f64; 3]> = times
        .iter()
        .map(|&t| {
            let v = |k: usize| curves.get(k).map_or(0.0, |c: &ScalarChannel| c.value(t));
            [v(0), v(1), v(2)]
        })
        .collect();
    let rot_keys = times
        .iter()
        .zip(&key_angles)
        .map(|(&time, &angles)| RotationKey {
            time,
            rotation: euler_to_quat(order, angles),
            interpolation,
        })
        .collect();
    Ok(Some(GimbalTrack {
        start,
        order,
        channel: RotationChannel::new(rot_keys, Extrapolation::Clamp)?,
        key_angles,
    }))
}

/// Sorts `coords` so that channels keyed together (a pose key sets every coordinate of its
/// joints) are adjacent, and returns the ranges that share their key times: a sample
/// searches the times once per group.
fn group_by_key_times(coords: &mut [CoordTrack]) -> Vec<(usize, usize)> {
    coords.sort_by(|a, b| {
        let (x, y) = (a.channel.key_times(), b.channel.key_times());
        x.len()
            .cmp(&y.len())
            .then_with(|| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal))
    });
    let mut groups = Vec::new();
    let mut first = 0;
    for i in 1..=coords.len() {
        let same = match (coords.get(first), coords.get(i)) {
            (Some(a), Some(b)) => a.channel.key_times() == b.channel.key_times(),
            _ => false,
        };
        if !same {
            groups.push((first, i));
            first = i;
        }
    }
    groups
}

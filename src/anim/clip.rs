//! [`Clip`]: a keyframed animation of one skeleton, built by [`ClipBuilder`] from
//! whole or partial poses and from per-channel keys, sampled into a [`Pose`]
//! without allocating.
//!
//! # Channels
//! - one [`ScalarChannel`] per keyed plain coordinate of the pose (the root's
//!   translation, hinge / universal / gimbal angles, translational slides);
//! - one [`RotationChannel`] per keyed quaternion (the root's orientation, free
//!   joints);
//! - a gimbal joint is interpolated per angle ([`GimbalMode::Euler`], the default:
//!   three scalar curves) or as a rotation ([`GimbalMode::Rotation`]: its keyed
//!   angles become quaternions, interpolated by slerp / nlerp / squad, and each
//!   sample is converted back to angles of the joint's order). Euler curves move
//!   each angle independently, so the path between two keys depends on the order
//!   and can swing wide near gimbal lock; the rotation mode takes the shortest path
//!   between the key orientations.
//!
//! # Unkeyed coordinates (the "hold" rule)
//! Every channel has its own keys. Keying a partial pose adds keys only to the
//! channels of the joints it names. A channel holds its first key's value before
//! that key and its last key's value after it (whatever the clip's
//! extrapolation), so a joint keyed at 0 s and 2 s but not at 1 s simply
//! interpolates through 1 s, and a joint keyed only at 1 s holds that value all
//! along. A coordinate that is never keyed holds the clip's BASE pose value (the
//! skeleton's rest pose unless [`ClipBuilder::with_base`] says otherwise).
//!
//! # Time
//! The clip's range is from its earliest to its latest key over all channels.
//! [`Extrapolation::Clamp`] holds the ends; [`Extrapolation::Cycle`] maps every
//! time into the range first (a loop of the whole clip).

use super::{
    AnimError, Extrapolation, Interpolation, RotationChannel, RotationInterpolation, RotationKey,
    ScalarChannel, ScalarKey,
};
use crate::math::{EulerOrder, euler_to_quat, quat_to_euler};
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// How a gimbal joint's three angles are interpolated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GimbalMode {
    /// Each angle is its own scalar curve (the keys' interpolations apply).
    #[default]
    Euler,
    /// The angles are turned into a rotation and interpolated with this method;
    /// samples are converted back to the joint's Euler order.
    Rotation(RotationInterpolation),
}

#[derive(Debug, Clone, PartialEq)]
struct CoordTrack {
    /// Index in `Pose::coords_all`.
    index: usize,
    channel: ScalarChannel,
}

#[derive(Debug, Clone, PartialEq)]
struct RotationTrack {
    /// Index in `Pose::rotations_all`.
    slot: usize,
    channel: RotationChannel,
}

#[derive(Debug, Clone, PartialEq)]
struct GimbalTrack {
    /// First of the three angles in `Pose::coords_all`.
    start: usize,
    order: EulerOrder,
    channel: RotationChannel,
    /// The Euler angles at each key of `channel`, to unwrap samples near them.
    key_angles: Vec<[f64; 3]>,
}

/// A keyframed animation of one skeleton (immutable; built by [`ClipBuilder`]).
///
/// # Invariants
/// Channel indices are inside the skeleton's pose layout (`coord_len`, `rot_len`
/// recorded at build); every channel is valid (strictly increasing keys).
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    name: String,
    base: Pose,
    /// Sorted so that tracks with the same key times are adjacent.
    coords: Vec<CoordTrack>,
    /// `coords[a..b]` share their key times: the time is located once per group.
    coord_groups: Vec<(usize, usize)>,
    rotations: Vec<RotationTrack>,
    gimbals: Vec<GimbalTrack>,
    extrapolation: Extrapolation,
    start: f64,
    end: f64,
    key_times: Vec<f64>,
}

impl Clip {
    /// The clip's name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Time of the earliest key over all channels (s); 0 for a clip without keys.
    #[must_use]
    pub fn start_time(&self) -> f64 {
        self.start
    }

    /// Time of the latest key over all channels (s).
    #[must_use]
    pub fn end_time(&self) -> f64 {
        self.end
    }

    /// `end_time - start_time` (s).
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }

    /// Every distinct key time over all channels, sorted (s).
    #[must_use]
    pub fn key_times(&self) -> &[f64] {
        &self.key_times
    }

    /// Clamp or cycle outside the key range.
    #[must_use]
    pub fn extrapolation(&self) -> Extrapolation {
        self.extrapolation
    }

    /// The pose unkeyed coordinates hold.
    #[must_use]
    pub fn base(&self) -> &Pose {
        &self.base
    }

    /// Number of scalar channels, rotation channels and rotation-mode gimbal joints.
    #[must_use]
    pub fn channel_counts(&self) -> (usize, usize, usize) {
        (self.coords.len(), self.rotations.len(), self.gimbals.len())
    }

    /// Writes the clip's pose at time `t` (s) into `pose`. No allocation.
    ///
    /// # Errors
    /// [`AnimError::PoseMismatch`] if `pose` was made for another skeleton.
    pub fn sample(&self, t: f64, pose: &mut Pose) -> Result<(), AnimError> {
        let (nc, nr) = (
            self.base.coords_all().len(),
            self.base.rotations_all().len(),
        );
        if pose.coords_all().len() != nc || pose.rotations_all().len() != nr {
            return Err(AnimError::PoseMismatch {
                coords: pose.coords_all().len(),
                rotations: pose.rotations_all().len(),
                expected_coords: nc,
                expected_rotations: nr,
            });
        }
        let (t, _) = self.extrapolation.map_time(t, self.start, self.end);
        let coords = pose.coords_all_mut();
        coords.copy_from_slice(self.base.coords_all());
        for &(a, b) in &self.coord_groups {
            let Some(tracks) = self.coords.get(a..b) else {
                continue;
            };
            let Some(located) = tracks.first().map(|track| track.channel.locate(t)) else {
                continue;
            };
            for track in tracks {
                if let Some(c) = coords.get_mut(track.index) {
                    *c = track.channel.sample_located(located).value;
                }
            }
        }
        for g in &self.gimbals {
            let q = g.channel.rotation(t);
            let mut angles = quat_to_euler(g.order, q);
            // Unwrap each angle to within π of the nearest earlier key's angle, so a
            // joint keyed at 170° and 190° does not jump to -170°.
            let times = g.channel.key_times();
            let k = times.partition_point(|&kt| kt <= t).saturating_sub(1);
            if let Some(reference) = g.key_angles.get(k) {
                for (a, r) in angles.iter_mut().zip(reference) {
                    *a = unwrap_near(*a, *r);
                }
            }
            if let Some(dst) = coords.get_mut(g.start..g.start + 3) {
                dst.copy_from_slice(&angles);
            }
        }
        let rotations = pose.rotations_all_mut();
        rotations.copy_from_slice(self.base.rotations_all());
        for track in &self.rotations {
            if let Some(r) = rotations.get_mut(track.slot) {
                *r = track.channel.rotation(t);
            }
        }
        Ok(())
    }

    /// The clip's pose at time `t` (s), allocated (use [`Clip::sample`] in loops).
    #[must_use]
    pub fn pose_at(&self, t: f64) -> Pose {
        let mut pose = self.base.clone();
        // The base has the clip's layout, so this cannot fail.
        let _ = self.sample(t, &mut pose);
        pose
    }
}

/// `a + 2πk` for the integer `k` that brings it within π of `reference`.
fn unwrap_near(a: f64, reference: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    a + ((reference - a) / tau).round() * tau
}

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

    /// Builds the clip: validates every channel and lowers it.
    ///
    /// # Errors
    /// The first channel error ([`AnimError::KeyTimesNotIncreasing`], ...).
    pub fn build(self) -> Result<Clip, AnimError> {
        let mut coords = Vec::new();
        let mut gimbals = Vec::new();
        let mut rotations = Vec::new();
        let mut key_times: Vec<f64> = Vec::new();
        let mut coord_keys = self.coord_keys;
        for (slot, j) in self.skeleton.joints().iter().enumerate() {
            if let (JointKind::Gimbal { order }, GimbalMode::Rotation(interp)) =
                (*j.kind(), self.gimbal_mode[slot])
            {
                let range = j.coord_range();
                let Some(keys) = coord_keys.get_mut(range.clone()) else {
                    continue;
                };
                if keys.iter().all(Vec::is_empty) {
                    continue;
                }
                // Euler curves first, then quaternion keys at the union of their times.
                let mut curves = Vec::with_capacity(3);
                let mut times: Vec<f64> = Vec::new();
                for (k, ks) in keys.iter_mut().enumerate() {
                    let base = self
                        .base
                        .coords_all()
                        .get(range.start + k)
                        .copied()
                        .unwrap_or(0.0);
                    let taken = std::mem::take(ks);
                    times.extend(taken.iter().map(|key| key.time));
                    curves.push(if taken.is_empty() {
                        ScalarChannel::constant(base)
                    } else {
                        ScalarChannel::new(taken, Extrapolation::Clamp)?
                    });
                }
                times.sort_by(f64::total_cmp);
                times.dedup();
                let key_angles: Vec<[f64; 3]> = times
                    .iter()
                    .map(|&t| {
                        let v =
                            |k: usize| curves.get(k).map_or(0.0, |c: &ScalarChannel| c.value(t));
                        [v(0), v(1), v(2)]
                    })
                    .collect();
                let rot_keys = times
                    .iter()
                    .zip(&key_angles)
                    .map(|(&time, &angles)| RotationKey {
                        time,
                        rotation: euler_to_quat(order, angles),
                        interpolation: interp,
                    })
                    .collect();
                key_times.extend_from_slice(&times);
                gimbals.push(GimbalTrack {
                    start: range.start,
                    order,
                    channel: RotationChannel::new(rot_keys, Extrapolation::Clamp)?,
                    key_angles,
                });
            }
        }
        for (index, keys) in coord_keys.into_iter().enumerate() {
            if keys.is_empty() {
                continue;
            }
            key_times.extend(keys.iter().map(|k| k.time));
            coords.push(CoordTrack {
                index,
                channel: ScalarChannel::new(keys, Extrapolation::Clamp)?,
            });
        }
        for (slot, keys) in self.rotation_keys.into_iter().enumerate() {
            if keys.is_empty() {
                continue;
            }
            key_times.extend(keys.iter().map(|k| k.time));
            rotations.push(RotationTrack {
                slot,
                channel: RotationChannel::new(keys, Extrapolation::Clamp)?,
            });
        }
        // Channels keyed together (a pose key sets every coordinate of its joints) share
        // their key times: group them, so a sample searches the times once per group.
        coords.sort_by(|a, b| {
            let (x, y) = (a.channel.key_times(), b.channel.key_times());
            x.len()
                .cmp(&y.len())
                .then_with(|| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal))
        });
        let mut coord_groups = Vec::new();
        let mut first = 0;
        for i in 1..=coords.len() {
            let same = match (coords.get(first), coords.get(i)) {
                (Some(a), Some(b)) => a.channel.key_times() == b.channel.key_times(),
                _ => false,
            };
            if !same {
                coord_groups.push((first, i));
                first = i;
            }
        }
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

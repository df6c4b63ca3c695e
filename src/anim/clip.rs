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

#[cfg(doc)]
use super::ClipBuilder;
use super::{AnimError, Extrapolation, RotationChannel, RotationInterpolation, ScalarChannel};
use crate::math::{EulerOrder, quat_to_euler};
use crate::pose::Pose;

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
pub(super) struct CoordTrack {
    /// Index in `Pose::coords_all`.
    pub(super) index: usize,
    pub(super) channel: ScalarChannel,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct RotationTrack {
    /// Index in `Pose::rotations_all`.
    pub(super) slot: usize,
    pub(super) channel: RotationChannel,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct GimbalTrack {
    /// First of the three angles in `Pose::coords_all`.
    pub(super) start: usize,
    pub(super) order: EulerOrder,
    pub(super) channel: RotationChannel,
    /// The Euler angles at each key of `channel`, to unwrap samples near them.
    pub(super) key_angles: Vec<[f64; 3]>,
}

/// A keyframed animation of one skeleton (immutable; built by [`ClipBuilder`]).
///
/// # Invariants
/// Channel indices are inside the skeleton's pose layout (`coord_len`, `rot_len`
/// recorded at build); every channel is valid (strictly increasing keys).
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    pub(super) name: String,
    pub(super) base: Pose,
    /// Sorted so that tracks with the same key times are adjacent.
    pub(super) coords: Vec<CoordTrack>,
    /// `coords[a..b]` share their key times: the time is located once per group.
    pub(super) coord_groups: Vec<(usize, usize)>,
    pub(super) rotations: Vec<RotationTrack>,
    pub(super) gimbals: Vec<GimbalTrack>,
    pub(super) extrapolation: Extrapolation,
    pub(super) start: f64,
    pub(super) end: f64,
    pub(super) key_times: Vec<f64>,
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

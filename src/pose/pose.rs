//! [`Pose`]: the coordinates of every joint of one skeleton.

use glam::{DQuat, DVec3};

use crate::math::{rotvec_exp, rotvec_log};
use crate::skeleton::{JointId, JointKind, Limit, Skeleton, SkeletonError, SwingTwist};

/// Coordinates of every joint of one skeleton.
///
/// # Invariants
/// `coords.len() == skeleton.coord_len()`, `rotations.len() == skeleton.rot_len()`, every
/// quaternion unit length and every number finite, as long as it is changed through the
/// checked setters.
#[derive(Debug, PartialEq)]
pub struct Pose {
    coords: Vec<f64>,
    rotations: Vec<DQuat>,
}

/// Written out for `clone_from`: the derived one is `*self = source.clone()`, two fresh
/// vectors, and the frame solver copies poses into reused buffers several times a frame (10
/// allocations per pinned frame of the batch bench, callgrind); `Vec::clone_from` copies
/// into the capacity already there.
impl Clone for Pose {
    fn clone(&self) -> Self {
        Self {
            coords: self.coords.clone(),
            rotations: self.rotations.clone(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.coords.clone_from(&source.coords);
        self.rotations.clone_from(&source.rotations);
    }
}

/// A coordinate outside its limit; for a free joint with swing-twist limits, coordinate 0
/// is its swing and 1 its twist (see [`Pose::limit_violations`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LimitViolation {
    /// The joint.
    pub joint: JointId,
    /// Index of the coordinate within the joint (0-based).
    pub coord: usize,
    /// The value.
    pub value: f64,
    /// The limit it breaks.
    pub limit: Limit,
}

impl Pose {
    /// The rest pose: every coordinate 0, every quaternion identity (so each joint sits at
    /// `T(offset) · R(rest)` from its parent).
    #[must_use]
    pub fn rest(skeleton: &Skeleton) -> Self {
        Self {
            coords: vec![0.0; skeleton.coord_len()],
            rotations: vec![DQuat::IDENTITY; skeleton.rot_len()],
        }
    }

    /// All plain coordinates (see [`Joint::coord_range`](crate::skeleton::Joint::coord_range)).
    #[must_use]
    pub fn coords_all(&self) -> &[f64] {
        &self.coords
    }

    /// All plain coordinates, mutable. The caller keeps them finite.
    pub fn coords_all_mut(&mut self) -> &mut [f64] {
        &mut self.coords
    }

    /// All quaternions (root first, then free joints in depth-first order).
    #[must_use]
    pub fn rotations_all(&self) -> &[DQuat] {
        &self.rotations
    }

    /// All quaternions, mutable. The caller keeps them unit.
    pub fn rotations_all_mut(&mut self) -> &mut [DQuat] {
        &mut self.rotations
    }

    /// The plain coordinates of `joint`: the root's translation, or its angles/slides.
    #[must_use]
    pub fn coords(&self, skeleton: &Skeleton, joint: JointId) -> &[f64] {
        self.coords
            .get(skeleton.joint(joint).coord_range())
            .unwrap_or(&[])
    }

    /// The joint's quaternion (root orientation or free joint's rotation), identity for other
    /// kinds.
    #[must_use]
    pub fn rotation(&self, skeleton: &Skeleton, joint: JointId) -> DQuat {
        skeleton
            .joint(joint)
            .rot_slot()
            .and_then(|s| self.rotations.get(s).copied())
            .unwrap_or(DQuat::IDENTITY)
    }

    /// Sets the plain coordinates of `joint`.
    ///
    /// # Errors
    /// [`SkeletonError::WrongLength`] or [`SkeletonError::NonFinite`].
    pub fn set_coords(
        &mut self,
        skeleton: &Skeleton,
        joint: JointId,
        values: &[f64],
    ) -> Result<(), SkeletonError> {
        let j = skeleton.joint(joint);
        let range = j.coord_range();
        if values.len() != range.len() {
            return Err(SkeletonError::WrongLength {
                what: format!("{} ({})", j.name(), j.kind().type_name()),
                expected: range.len(),
                got: values.len(),
            });
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err(SkeletonError::NonFinite {
                joint: j.name().into(),
                what: "a coordinate",
            });
        }
        self.coords[range].copy_from_slice(values);
        Ok(())
    }

    /// Sets the quaternion of a root or free joint (normalised here).
    ///
    /// # Errors
    /// [`SkeletonError::NoRotation`] for other kinds, [`SkeletonError::ZeroRotation`] or
    /// [`SkeletonError::NonFinite`] for an unusable quaternion.
    pub fn set_rotation(
        &mut self,
        skeleton: &Skeleton,
        joint: JointId,
        q: DQuat,
    ) -> Result<(), SkeletonError> {
        let j = skeleton.joint(joint);
        let slot = j.rot_slot().ok_or_else(|| SkeletonError::NoRotation {
            joint: j.name().into(),
        })?;
        if !q.is_finite() {
            return Err(SkeletonError::NonFinite {
                joint: j.name().into(),
                what: "a rotation",
            });
        }
        let len = q.length();
        if len < 1e-12 {
            return Err(SkeletonError::ZeroRotation {
                joint: j.name().into(),
            });
        }
        self.rotations[slot] = q / len;
        Ok(())
    }

    /// Writes `q` (length [`Skeleton::q_len`]) into `out`, in the documented layout.
    ///
    /// # Errors
    /// [`SkeletonError::WrongLength`] if `out` has the wrong length.
    pub fn write_q(&self, skeleton: &Skeleton, out: &mut [f64]) -> Result<(), SkeletonError> {
        if out.len() != skeleton.q_len() {
            return Err(SkeletonError::WrongLength {
                what: "q".into(),
                expected: skeleton.q_len(),
                got: out.len(),
            });
        }
        for j in skeleton.joints() {
            let q0 = j.q_range().start;
            let c = &self.coords[j.coord_range()];
            out[q0..q0 + c.len()].copy_from_slice(c);
            if let Some(slot) = j.rot_slot() {
                let v = rotvec_log(self.rotations[slot]);
                out[q0 + c.len()..q0 + c.len() + 3].copy_from_slice(&v.to_array());
            }
        }
        Ok(())
    }

    /// The generalized coordinates `q` of this pose.
    #[must_use]
    pub fn to_q(&self, skeleton: &Skeleton) -> Vec<f64> {
        let mut q = vec![0.0; skeleton.q_len()];
        // The length is right by construction.
        let _ = self.write_q(skeleton, &mut q);
        q
    }

    /// Sets this pose from `q`.
    ///
    /// # Errors
    /// [`SkeletonError::WrongLength`], or [`SkeletonError::NonFinite`] (the pose is unchanged).
    pub fn set_q(&mut self, skeleton: &Skeleton, q: &[f64]) -> Result<(), SkeletonError> {
        if q.len() != skeleton.q_len() {
            return Err(SkeletonError::WrongLength {
                what: "q".into(),
                expected: skeleton.q_len(),
                got: q.len(),
            });
        }
        if let Some(i) = q.iter().position(|v| !v.is_finite()) {
            let joint = skeleton
                .joints()
                .iter()
                .find(|j| j.q_range().contains(&i))
                .map_or("", |j| j.name());
            return Err(SkeletonError::NonFinite {
                joint: joint.into(),
                what: "an entry of q",
            });
        }
        for j in skeleton.joints() {
            let q0 = j.q_range().start;
            let range = j.coord_range();
            let n = range.len();
            self.coords[range].copy_from_slice(&q[q0..q0 + n]);
            if let Some(slot) = j.rot_slot() {
                self.rotations[slot] =
                    rotvec_exp(DVec3::new(q[q0 + n], q[q0 + n + 1], q[q0 + n + 2]));
            }
        }
        Ok(())
    }

    /// A pose from `q`.
    ///
    /// # Errors
    /// As [`set_q`](Self::set_q).
    pub fn from_q(skeleton: &Skeleton, q: &[f64]) -> Result<Self, SkeletonError> {
        let mut pose = Self::rest(skeleton);
        pose.set_q(skeleton, q)?;
        Ok(pose)
    }

    /// Applies a step `dq` in the tangent space of the pose, the parameterisation the IK
    /// Jacobian uses ([`crate::fk::dof_axes`]): plain coordinates add, and the three rotation
    /// entries of a root or free joint rotate the joint by `exp(δ)` about its own (child-frame)
    /// axes, `q_new = q · exp(δ)`, which has no singularity at any angle.
    ///
    /// `dq` has [`Skeleton::q_len`] entries in the `q` layout; extra or missing entries are
    /// ignored. Non-finite entries are skipped.
    pub fn apply_tangent_step(&mut self, skeleton: &Skeleton, dq: &[f64], scale: f64) {
        self.apply_tangent_step_to(skeleton, skeleton.joint_ids(), dq, scale);
    }

    /// [`apply_tangent_step`](Self::apply_tangent_step) on `joints` alone, the others left
    /// bit for bit as they are: a solver that moves one limb does not renormalise the
    /// rotations of all the others on every step.
    pub fn apply_tangent_step_to(
        &mut self,
        skeleton: &Skeleton,
        joints: impl IntoIterator<Item = JointId>,
        dq: &[f64],
        scale: f64,
    ) {
        for id in joints {
            let j = skeleton.joint(id);
            let q0 = j.q_range().start;
            let range = j.coord_range();
            let n = range.len();
            for (k, c) in range.enumerate() {
                if let Some(d) = dq.get(q0 + k).copied().filter(|d| d.is_finite()) {
                    self.coords[c] += scale * d;
                }
            }
            if let Some(slot) = j.rot_slot()
                && let Some(d) = dq.get(q0 + n..q0 + n + 3)
            {
                let v = DVec3::new(d[0], d[1], d[2]) * scale;
                if v.is_finite() {
                    self.rotations[slot] = (self.rotations[slot] * rotvec_exp(v)).normalize();
                }
            }
        }
    }

    /// Clamps every limited coordinate into its limit, and projects every free joint's
    /// rotation into its swing-twist limits ([`SwingTwist::project`]).
    pub fn clamp_to_limits(&mut self, skeleton: &Skeleton) {
        for ((c, lo), hi) in self
            .coords
            .iter_mut()
            .zip(skeleton.coord_lo())
            .zip(skeleton.coord_hi())
        {
            *c = c.max(*lo).min(*hi);
        }
        for id in skeleton.joint_ids() {
            self.project_rotation(skeleton, id);
        }
    }

    /// [`clamp_to_limits`](Self::clamp_to_limits) on `joints` alone (the coordinates and
    /// rotations of the others are left as they are).
    pub fn clamp_joints_to_limits(
        &mut self,
        skeleton: &Skeleton,
        joints: impl IntoIterator<Item = JointId>,
    ) {
        let (lo, hi) = (skeleton.coord_lo(), skeleton.coord_hi());
        for id in joints {
            for c in skeleton.joint(id).coord_range() {
                if let (Some(x), Some(l), Some(h)) = (self.coords.get_mut(c), lo.get(c), hi.get(c))
                {
                    *x = x.max(*l).min(*h);
                }
            }
            self.project_rotation(skeleton, id);
        }
    }

    /// Projects the rotation of a free joint `id` into its swing-twist limits.
    fn project_rotation(&mut self, skeleton: &Skeleton, id: JointId) {
        let j = skeleton.joint(id);
        if let (Some(st), Some(slot)) = (j.swing_twist(), j.rot_slot())
            && let Some(r) = self.rotations.get_mut(slot)
        {
            *r = st.project(*r);
        }
    }

    /// The coordinates outside their limits by more than `slack`, and the free joints outside
    /// their swing cone (coordinate 0: the swing angle against `[0, the cone's half-angle in
    /// that direction]`) or twist range (coordinate 1), radians.
    #[must_use]
    pub fn limit_violations(&self, skeleton: &Skeleton, slack: f64) -> Vec<LimitViolation> {
        let mut out = Vec::new();
        for id in skeleton.joint_ids() {
            let j = skeleton.joint(id);
            for (k, &value) in self.coords(skeleton, id).iter().enumerate() {
                if let Some(limit) = j.limit(k)
                    && !limit.contains(value, slack)
                {
                    out.push(LimitViolation {
                        joint: id,
                        coord: k,
                        value,
                        limit,
                    });
                }
            }
            if let (Some(st), Some(slot)) = (j.swing_twist(), j.rot_slot()) {
                let q = self.rotations.get(slot).copied().unwrap_or(DQuat::IDENTITY);
                out.extend(
                    swing_twist_violations(st, q, slack).map(|(coord, value, limit)| {
                        LimitViolation {
                            joint: id,
                            coord,
                            value,
                            limit,
                        }
                    }),
                );
            }
        }
        out
    }

    /// Whether the joint's kind stores angles; a convenience for printers.
    #[must_use]
    pub fn is_angular(skeleton: &Skeleton, joint: JointId) -> bool {
        matches!(
            skeleton.joint(joint).kind(),
            JointKind::Hinge { .. } | JointKind::Universal { .. } | JointKind::Gimbal { .. }
        )
    }
}

/// The swing-twist limits `st` that `q` breaks by more than `slack`, as
/// `(coordinate, value, limit)`: coordinate 0 is the swing (its angle, radians, against
/// `[0, the cone's half-angle in the swing's direction]`), 1 the twist about local Y.
fn swing_twist_violations(
    st: SwingTwist,
    q: DQuat,
    slack: f64,
) -> impl Iterator<Item = (usize, f64, Limit)> {
    let (s, t) = SwingTwist::decompose(q);
    let angle = s.length();
    let ratio = st.swing_ratio(s);
    let half = if ratio > 0.0 {
        angle / ratio
    } else {
        st.swing.map_or(f64::INFINITY, |(a, b)| a.max(b))
    };
    let swing =
        (st.swing.is_some() && angle > half + slack).then(|| (0, angle, Limit::new(0.0, half)));
    let twist = st
        .twist
        .filter(|l| !l.contains(t, slack))
        .map(|l| (1, t, l));
    swing.into_iter().chain(twist)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::{JointDef, SkeletonBuilder};

    /// A root, a free shoulder (rotation slot) and an elbow hinge limited to `[0, 2]`.
    fn shoulder_elbow() -> (Skeleton, JointId, JointId) {
        let mut b = SkeletonBuilder::new("arm");
        let mut parent = b.add_root("chest", DVec3::Y).unwrap();
        let hinge = JointKind::Hinge { axis: DVec3::Z };
        for def in [
            JointDef::new("shoulder", JointKind::Free, DVec3::X),
            JointDef::new("elbow", hinge, DVec3::X).with_limits(vec![Some(Limit::new(0.0, 2.0))]),
        ] {
            parent = b.add_joint(parent, def).unwrap();
        }
        let s = b.build().unwrap();
        let (shoulder, elbow) = (s.find("shoulder").unwrap(), s.find("elbow").unwrap());
        (s, shoulder, elbow)
    }

    /// A step and a clamp on some joints change those as the whole-pose ones do, bit for
    /// bit, and leave the others' bits alone (the whole-pose step renormalises them).
    #[test]
    fn a_step_and_a_clamp_on_some_joints_leave_the_others_alone() {
        let (s, shoulder, elbow) = shoulder_elbow();
        let mut pose = Pose::rest(&s);
        // Not of unit length, so that a renormalisation shows.
        let shoulder_rot = DQuat::from_xyzw(0.1, 0.2, 0.3, 0.9);
        pose.rotations[s.joint(shoulder).rot_slot().unwrap()] = shoulder_rot;
        let mut dq = vec![0.0; s.q_len()];
        dq[s.joint(elbow).q_range().start] = 2.5;
        let (mut all, mut some) = (pose.clone(), pose.clone());
        all.apply_tangent_step(&s, &dq, 1.0);
        some.apply_tangent_step_to(&s, [elbow], &dq, 1.0);
        assert_eq!(all.coords(&s, elbow), some.coords(&s, elbow));
        assert_eq!(some.rotation(&s, shoulder), shoulder_rot);
        assert_ne!(all.rotation(&s, shoulder), shoulder_rot);
        all.clamp_to_limits(&s);
        some.clamp_joints_to_limits(&s, [elbow]);
        assert_eq!(some.coords(&s, elbow), [2.0]);
        assert_eq!(all.coords(&s, elbow), some.coords(&s, elbow));
        assert_eq!(some.rotation(&s, shoulder), shoulder_rot);
    }

    /// `clone_from` copies into the buffers it has (no allocation) and gives the same pose.
    #[test]
    fn clone_from_reuses_the_buffers() {
        let source = Pose {
            coords: (0..9).map(|i| 0.1 * f64::from(i)).collect(),
            rotations: vec![DQuat::from_rotation_y(0.3); 2],
        };
        let mut into = Pose {
            coords: vec![0.0; 9],
            rotations: vec![DQuat::IDENTITY; 2],
        };
        let (c, r) = (into.coords.as_ptr(), into.rotations.as_ptr());
        into.clone_from(&source);
        assert_eq!(into, source);
        assert_eq!((c, r), (into.coords.as_ptr(), into.rotations.as_ptr()));
    }
}

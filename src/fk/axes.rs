//! World-space motion axes of each DOF: the columns of the geometric Jacobian.
//!
//! For a rotational DOF with world axis `a` through `o`, a point `p` moves with
//! `dp/dq = a × (p - o)` and the frame turns with angular velocity `a`; for a slide along `a`,
//! `dp/dq = a` and no rotation (Siciliano et al., *Robotics: Modelling, Planning and Control*,
//! §3.1.3). Free joints and the root's orientation use the tangent parameterisation of
//! [`Pose::apply_tangent_step`](crate::pose::Pose::apply_tangent_step): increments about the
//! joint's own (child-frame) axes, so the axes are the columns of its world rotation.

use glam::{DAffine3, DVec3};

use crate::fk::WorldTransforms;
use crate::math::euler::unit_axis;
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, MAX_JOINT_DOF, Skeleton};

use crate::skeleton::joint_axis_rotation;

/// Whether a DOF rotates or slides.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DofKind {
    /// Rotation about `axis` through `origin`.
    Rotation,
    /// Translation along `axis`.
    Translation,
}

/// One DOF's instantaneous motion, in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DofAxis {
    /// Rotation or slide.
    pub kind: DofKind,
    /// Unit axis in world space.
    pub axis_world: DVec3,
    /// A point on a rotation axis (the joint's origin), world space (metres).
    pub origin_world: DVec3,
}

impl DofAxis {
    const NONE: DofAxis = DofAxis {
        kind: DofKind::Translation,
        axis_world: DVec3::ZERO,
        origin_world: DVec3::ZERO,
    };
}

/// Linear velocity of the world point `p_world` per unit of this DOF: `a × (p - o)` or `a`.
#[must_use]
#[inline]
pub fn point_jacobian_column(axis: &DofAxis, p_world: DVec3) -> DVec3 {
    match axis.kind {
        DofKind::Rotation => axis.axis_world.cross(p_world - axis.origin_world),
        DofKind::Translation => axis.axis_world,
    }
}

/// The world axes of every DOF of `joint`, in `q` order, written to `out`; returns the DOF
/// count. `world` must hold the FK of `pose`.
pub fn dof_axes(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &WorldTransforms,
    joint: JointId,
    out: &mut [DofAxis; MAX_JOINT_DOF],
) -> usize {
    let j = skeleton.joint(joint);
    let parent = j.parent().map_or(DAffine3::IDENTITY, |p| world.joint(p));
    // The parent's frame after the fixed part: only its rotation is read, and a free joint
    // (the axes of its own frame) does not need it, so it is formed where it is read (the
    // same product as `(parent * pre).matrix3`).
    let frame = || parent.matrix3 * j.pre().matrix3;
    let w = world.joint(joint);
    let o = w.translation;
    let rot = |axis: DVec3| DofAxis {
        kind: DofKind::Rotation,
        axis_world: axis,
        origin_world: o,
    };
    let slide = |axis: DVec3| DofAxis {
        kind: DofKind::Translation,
        axis_world: axis,
        origin_world: o,
    };
    let c = pose.coords(skeleton, joint);
    let n = j.dof();
    out.fill(DofAxis::NONE);
    match *j.kind() {
        JointKind::Root => {
            let frame = frame();
            for k in 0..3 {
                out[k] = slide(frame * unit_axis(k));
                out[3 + k] = rot(w.matrix3 * unit_axis(k));
            }
        }
        JointKind::Free => {
            for k in 0..3 {
                out[k] = rot(w.matrix3 * unit_axis(k));
            }
        }
        JointKind::Translational { axes, count } => {
            let frame = frame();
            for k in 0..count {
                out[k] = slide(frame * axes[k]);
            }
        }
        JointKind::Hinge { axis } => out[0] = rot(frame() * axis),
        JointKind::Universal { axis1, axis2 } => {
            out[0] = rot(frame() * axis1);
            out[1] = rot(w.matrix3 * axis2);
        }
        JointKind::Gimbal { order } => {
            // R = R_k(c) R_j(b) R_i(a): axis of c is e_k, of b is R_k(c) e_j, of a is R e_i.
            let [i, jj, k] = order.axes();
            let cc = c.get(2).copied().unwrap_or(0.0);
            let frame = frame();
            out[2] = rot(frame * unit_axis(k));
            out[1] = rot(frame * (joint_axis_rotation(unit_axis(k), cc) * unit_axis(jj)));
            out[0] = rot(w.matrix3 * unit_axis(i));
        }
    }
    n
}

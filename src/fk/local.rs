//! A joint's local transform in a pose as translation and rotation: what a glTF node or a
//! BVH channel carries, and what `report::first_unfit` measures against the files'
//! number range.

use glam::{DQuat, DVec3};

use crate::math::{euler_quat, unit_axis_quat};
use crate::pose::Pose;
use crate::skeleton::{Joint, JointKind};

/// The local transform of `joint` in `pose` as translation and rotation, relative to its
/// parent's frame: `L = T(offset) · R(rest) · M(q)` (CONVENTIONS.md, Joints) split as
/// `t = offset + rest · m_t`, `r = rest · m_r`.
#[must_use]
pub fn local_trs(joint: &Joint, pose: &Pose) -> (DVec3, DQuat) {
    let coords = pose.coords_all().get(joint.coord_range()).unwrap_or(&[]);
    let rot = joint
        .rot_slot()
        .and_then(|s| pose.rotations_all().get(s).copied())
        .unwrap_or(DQuat::IDENTITY);
    // A root's or free joint's rotation is its quaternion as it is: its motion's matrix
    // (`JointKind::motion`) is not needed, only the root's translation. The rotating kinds
    // build their quaternion from the half-angles ([`crate::math::axis_quat`]): the same
    // rotation as `DQuat::from_mat3` of their motion's matrix to rounding (the test below
    // measures it), without the matrix.
    let c = |i: usize| coords.get(i).copied().unwrap_or(0.0);
    let (m_translation, m_rot) = match *joint.kind() {
        JointKind::Root => (DVec3::new(c(0), c(1), c(2)), rot),
        JointKind::Free => (DVec3::ZERO, rot),
        JointKind::Hinge { axis } => (DVec3::ZERO, unit_axis_quat(axis, c(0))),
        JointKind::Universal { axis1, axis2 } => (
            DVec3::ZERO,
            unit_axis_quat(axis1, c(0)) * unit_axis_quat(axis2, c(1)),
        ),
        JointKind::Gimbal { order } => (DVec3::ZERO, euler_quat(order, [c(0), c(1), c(2)])),
        kind @ JointKind::Translational { .. } => {
            (kind.motion(coords, rot).translation, DQuat::IDENTITY)
        }
    };
    // Most joints have no rest rotation; then `rest · m` is `m` and `rest · 0` is `+0`
    // exactly (the products' other terms are signed zeros, which a sum that starts from a
    // nonzero value or from `+0` ignores), so those products are skipped: bit for bit the
    // same numbers (test below), except for a `-0` or non-finite component, computed in full.
    let rest = joint.rest();
    let identity = rest == DQuat::IDENTITY;
    let t = if identity && !translates(joint.kind()) {
        joint.offset() + DVec3::ZERO
    } else {
        joint.offset() + rest * m_translation
    };
    let r = if identity && identity_product_exact(m_rot) {
        m_rot
    } else {
        rest * m_rot
    };
    (t, r.normalize())
}

/// Whether the joint's motion translates (its `m_t` may be nonzero).
fn translates(kind: &JointKind) -> bool {
    matches!(kind, JointKind::Root | JointKind::Translational { .. })
}

/// Whether `IDENTITY · q` is `q` bit for bit: every component finite and none `-0` (the
/// sum `1 · (-0) + 0 · w + …` is `+0`).
fn identity_product_exact(q: DQuat) -> bool {
    // On the bits: `-0` is the sign bit alone, a non-finite value has every exponent bit.
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let bad = |c: f64| {
        let b = c.to_bits();
        (b == (-0.0f64).to_bits()) | (b & EXPONENT == EXPONENT)
    };
    !(bad(q.x) | bad(q.y) | bad(q.z) | bad(q.w))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::EulerOrder;
    use crate::skeleton::{JointDef, Skeleton, SkeletonBuilder};

    /// Every rotating kind: gimbals in all six orders, principal and oblique hinges, a
    /// universal, some with rest rotations.
    fn rotating_rig() -> Skeleton {
        let mut b = SkeletonBuilder::new("rot");
        let mut parent = b
            .add_root_def(JointDef::new("root", JointKind::Root, DVec3::ZERO))
            .unwrap();
        let mut kinds: Vec<JointKind> = EulerOrder::ALL
            .into_iter()
            .map(|order| JointKind::Gimbal { order })
            .collect();
        kinds.extend(
            [DVec3::X, DVec3::Y, DVec3::Z, DVec3::new(0.6, 0.8, 0.0)]
                .map(|axis| JointKind::Hinge { axis }),
        );
        kinds.push(JointKind::Universal {
            axis1: -DVec3::Z,
            axis2: DVec3::Y,
        });
        for (n, kind) in kinds.into_iter().enumerate() {
            let mut def = JointDef::new(format!("j{n}"), kind, DVec3::new(0.0, 0.1, 0.0));
            if n % 2 == 1 {
                def = def.with_rest(DQuat::from_rotation_y(0.3 * n as f64));
            }
            parent = b.add_joint(parent, def).unwrap();
        }
        b.build().unwrap()
    }

    /// What `local_trs` computed before the half-angle route: the quaternion of the motion's
    /// matrix.
    fn by_matrix(joint: &Joint, pose: &Pose) -> DQuat {
        let coords = &pose.coords_all()[joint.coord_range()];
        let m = joint.kind().motion(coords, DQuat::IDENTITY);
        (joint.rest() * DQuat::from_mat3(&m.matrix3)).normalize()
    }

    #[test]
    fn rotations_from_half_angles_match_the_matrix_route() {
        let s = rotating_rig();
        let mut worst = 0.0_f64;
        for k in 0..300 {
            let mut pose = Pose::rest(&s);
            for (i, c) in pose.coords_all_mut().iter_mut().enumerate() {
                let x = (k * 31 + i * 7) as f64;
                *c = (x * 0.618).sin() * if k % 3 == 0 { 6.0 } else { 1.5 };
            }
            for joint in s.joints().iter().skip(1) {
                let (t, r) = local_trs(joint, &pose);
                assert_eq!(t, joint.offset());
                let old = by_matrix(joint, &pose);
                let old = if old.dot(r) < 0.0 { -old } else { old };
                for d in (r - old).to_array() {
                    worst = worst.max(d.abs());
                }
            }
        }
        // Measured: 3.3e-16 (the f32 output can differ in its last place, no more).
        eprintln!("max |diff| against the matrix route: {worst:e}");
        assert!(worst <= 1e-12, "max |diff| {worst:e}");
    }

    /// The products `local_trs` skips for a joint without rest rotation are exact: `1 · q`
    /// is `q` whenever [`identity_product_exact`] says so, `-0` components refused, and
    /// `offset + 1 · 0` is `offset + 0`, signed zeros included.
    #[test]
    fn skipped_identity_products_are_exact() {
        let bits = |q: DQuat| q.to_array().map(f64::to_bits);
        let values = [0.0, -0.0, 0.3, -0.7, 1.0, -1.0, 1e-300];
        let mut refused = 0;
        for (i, &x) in values.iter().enumerate() {
            for (j, &y) in values.iter().enumerate() {
                let q = DQuat::from_xyzw(x, y, values[(i + j) % 7], values[(i * 3 + j) % 7]);
                if identity_product_exact(q) {
                    assert_eq!(bits(DQuat::IDENTITY * q), bits(q), "{q:?}");
                } else {
                    refused += 1;
                }
            }
        }
        assert!(refused > 0);
        assert!(!identity_product_exact(DQuat::from_xyzw(
            f64::NAN,
            0.0,
            0.0,
            1.0
        )));
        for offset in [
            DVec3::ZERO,
            DVec3::new(-0.0, 0.1, -0.0),
            DVec3::new(-0.2, -0.0, 3.0),
        ] {
            let full = offset + DQuat::IDENTITY * DVec3::ZERO;
            let skipped = offset + DVec3::ZERO;
            assert_eq!(
                full.to_array().map(f64::to_bits),
                skipped.to_array().map(f64::to_bits)
            );
        }
    }
}

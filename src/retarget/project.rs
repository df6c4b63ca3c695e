//! A wanted local rotation, projected onto a joint's degrees of freedom.

use glam::{DMat3, DQuat};

use crate::math::{EulerOrder, quat_to_euler};
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// The local rotation `M` a joint has in `pose` (identity for a translational joint).
#[must_use]
pub fn local_rotation(skeleton: &Skeleton, j: JointId, pose: &Pose) -> DQuat {
    let m = skeleton
        .joint(j)
        .kind()
        .motion(pose.coords(skeleton, j), pose.rotation(skeleton, j));
    DQuat::from_mat3(&m.matrix3).normalize()
}

/// Sets joint `j` of `pose` as near the local rotation `want` (unit) as its kind allows,
/// clamped to its coordinate limits, and returns the rotation it got:
/// - root and free joints take `want` itself (the root keeps its translation);
/// - a hinge about `a` takes the twist of `want` about `a`, `2 atan2(v . a, w)`;
/// - a universal joint `R(a1, q1) R(a2, q2)` takes the angles of `want` read in the frame
///   `(a1, a2, a1 x a2)` as extrinsic `ZYX` Euler angles (`R = R_x(q1) R_y(q2) R_z(drop)`),
///   dropping the third;
/// - a gimbal joint takes `want`'s Euler angles in its order;
/// - a translational joint is left as it is.
pub fn coords_for_rotation(skeleton: &Skeleton, j: JointId, want: DQuat, pose: &mut Pose) -> DQuat {
    let kind = *skeleton.joint(j).kind();
    let coords: Option<Vec<f64>> = match kind {
        JointKind::Root | JointKind::Free => {
            let q = if want.is_finite() {
                want
            } else {
                DQuat::IDENTITY
            };
            let _ = pose.set_rotation(skeleton, j, q);
            None
        }
        JointKind::Hinge { axis } => {
            let v = glam::DVec3::new(want.x, want.y, want.z);
            let angle = 2.0 * v.dot(axis).atan2(want.w);
            // Wrapped to (-pi, pi].
            Some(vec![angle.sin().atan2(angle.cos())])
        }
        JointKind::Universal { axis1, axis2 } => {
            let basis = DQuat::from_mat3(&DMat3::from_cols(axis1, axis2, axis1.cross(axis2)));
            let in_basis = basis.inverse() * want * basis;
            let [_, b, c] = quat_to_euler(EulerOrder::ZYX, in_basis);
            Some(vec![c, b])
        }
        JointKind::Gimbal { order } => Some(quat_to_euler(order, want).to_vec()),
        JointKind::Translational { .. } => None,
    };
    if let Some(mut c) = coords {
        let range = skeleton.joint(j).coord_range();
        for ((v, lo), hi) in c
            .iter_mut()
            .zip(&skeleton.coord_lo()[range.clone()])
            .zip(&skeleton.coord_hi()[range])
        {
            *v = if v.is_finite() {
                v.max(*lo).min(*hi)
            } else {
                0.0
            };
        }
        let _ = pose.set_coords(skeleton, j, &c);
    }
    local_rotation(skeleton, j, pose)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::{JointDef, SkeletonBuilder};
    use glam::DVec3;

    #[test]
    fn each_kind_reproduces_a_rotation_it_can_make() {
        let mut b = SkeletonBuilder::new("s");
        let r = b
            .add_root("r", DVec3::ZERO)
            .unwrap_or_else(|e| panic!("{e}"));
        let kinds = [
            JointKind::Hinge { axis: DVec3::X },
            JointKind::Universal {
                axis1: DVec3::X,
                axis2: DVec3::Z,
            },
            JointKind::Universal {
                axis1: DVec3::Y,
                axis2: DVec3::Z,
            },
            JointKind::Gimbal {
                order: EulerOrder::ZXY,
            },
            JointKind::Free,
        ];
        let mut parent = r;
        for (i, k) in kinds.iter().enumerate() {
            parent = b
                .add_joint(parent, JointDef::new(format!("j{i}"), *k, DVec3::Y))
                .unwrap_or_else(|e| panic!("{e}"));
        }
        let s = b.build().unwrap_or_else(|e| panic!("{e}"));
        let mut pose = Pose::rest(&s);
        let samples: [&[f64]; 5] = [&[0.7], &[0.4, -0.3], &[-0.5, 0.6], &[0.3, -0.2, 0.9], &[]];
        for (i, coords) in samples.iter().enumerate() {
            let j = JointId::from_index(i + 1);
            let mut made = Pose::rest(&s);
            if coords.is_empty() {
                let _ = made.set_rotation(&s, j, DQuat::from_rotation_y(0.8));
            } else {
                made.set_coords(&s, j, coords)
                    .unwrap_or_else(|e| panic!("{e}"));
            }
            let want = local_rotation(&s, j, &made);
            let got = coords_for_rotation(&s, j, want, &mut pose);
            assert!(
                got.dot(want).abs() > 1.0 - 1e-12,
                "joint {i}: {got} vs {want}"
            );
        }
    }
}

//! Gimbal lock in a pose: which gimbal joints have their middle Euler angle near ±90°
//! (CONVENTIONS.md, Rotations). One function, used on every pose whatever made it (the
//! checker's key values, baked frames, IK results, Rhai-made poses).

use super::Pose;
use crate::math::gimbal_lock_distance;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// A gimbal joint comes "near lock" when its middle angle is within this many radians
/// (5°) of ±90°.
pub const GIMBAL_WARNING_TOLERANCE: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// A gimbal joint of a pose near lock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearLock {
    /// The joint.
    pub joint: JointId,
    /// Its middle Euler angle (rad), as stored in the pose.
    pub middle: f64,
    /// Distance of the middle angle from lock (rad): `| |b| - π/2 |`, `b` wrapped to
    /// `(-π, π]`.
    pub distance: f64,
}

/// Every gimbal joint of `pose` whose middle angle is within `tolerance` (rad) of lock, in
/// skeleton order.
pub fn gimbal_near_lock<'a>(
    skeleton: &'a Skeleton,
    pose: &'a Pose,
    tolerance: f64,
) -> impl Iterator<Item = NearLock> + 'a {
    skeleton
        .joint_ids()
        .filter(|&id| matches!(skeleton.joint(id).kind(), JointKind::Gimbal { .. }))
        .filter_map(move |joint| {
            let c = pose.coords(skeleton, joint);
            let angles = [0, 1, 2].map(|k| c.get(k).copied().unwrap_or(0.0));
            let distance = gimbal_lock_distance(angles);
            (distance <= tolerance).then_some(NearLock {
                joint,
                middle: angles[1],
                distance,
            })
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_joint_at_lock_and_not_one_away_from_it() {
        let mut b = crate::skeleton::SkeletonBuilder::new("g");
        let root = b.add_root("base", glam::DVec3::ZERO).unwrap();
        let kind = JointKind::Gimbal {
            order: crate::math::EulerOrder::XYZ,
        };
        b.add_joint(
            root,
            crate::skeleton::JointDef::new("wrist", kind, glam::DVec3::Y),
        )
        .unwrap();
        let s = b.build().unwrap();
        let wrist = s.find("wrist").unwrap();
        let mut pose = Pose::rest(&s);
        assert_eq!(
            gimbal_near_lock(&s, &pose, GIMBAL_WARNING_TOLERANCE).count(),
            0
        );
        pose.set_coords(&s, wrist, &[0.0, 88f64.to_radians(), 0.0])
            .unwrap();
        let found: Vec<_> = gimbal_near_lock(&s, &pose, GIMBAL_WARNING_TOLERANCE).collect();
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].joint, wrist);
        assert!((found[0].distance - 2f64.to_radians()).abs() < 1e-12);
    }
}

//! Shared by the IK tests: a reproducible random generator, random in-limit poses, the
//! limit check, and the two arms (free shoulders, elbow hinges, hands) of the whole-body
//! test figures.
#![allow(dead_code, clippy::unwrap_used)]

use std::f64::consts::PI;

use glam::DVec3;
use kinema::pose::Pose;
use kinema::skeleton::{
    DraftId, JointDef, JointKind, Limit, Skeleton, SkeletonBuilder, SwingTwist,
};

/// SplitMix64, so that the cases are reproducible.
pub struct Rng(pub u64);
impl Rng {
    pub fn f(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random pose inside every limit of `s` (the root at rest).
pub fn random_pose(s: &Skeleton, rng: &mut Rng) -> Pose {
    let mut pose = Pose::rest(s);
    for id in s.joint_ids().skip(1) {
        let j = s.joint(id);
        let range = j.coord_range();
        for (k, c) in range.enumerate() {
            let (lo, hi) = j.limit(k).map_or((-PI, PI), |l| (l.lo, l.hi));
            pose.coords_all_mut()[c] = lo + (hi - lo) * rng.f();
        }
        if let Some(slot) = j.rot_slot() {
            let st = j.swing_twist().unwrap_or(SwingTwist {
                swing: None,
                twist: None,
            });
            pose.rotations_all_mut()[slot] = st.sample([rng.f(), rng.f(), rng.f()]);
        }
    }
    pose
}

pub fn assert_inside(s: &Skeleton, pose: &Pose, what: &str) {
    let v = pose.limit_violations(s, 1e-9);
    assert!(v.is_empty(), "{what}: {v:?}");
}

/// Two arms on `chest`: `l_`/`r_` shoulders (free, cone 1.4 rad or `cone`, twist `twist`)
/// at `(±0.18, 0.25, 0)`, elbows hinged about Y (0..2.5 rad, mirrored) 0.28 out, hands 0.25
/// further.
pub fn add_arms(b: &mut SkeletonBuilder, chest: DraftId, cone: f64, twist: f64) {
    for (side, s) in [("l", 1.0), ("r", -1.0)] {
        let shoulder = b
            .add_joint(
                chest,
                JointDef::new(
                    format!("{side}_shoulder"),
                    JointKind::Free,
                    DVec3::new(0.18 * s, 0.25, 0.0),
                )
                .with_swing_twist(SwingTwist::cone(cone).with_twist(-twist, twist)),
            )
            .unwrap();
        let elbow = b
            .add_joint(
                shoulder,
                JointDef::new(
                    format!("{side}_elbow"),
                    JointKind::Hinge { axis: DVec3::Y },
                    DVec3::X * 0.28 * s,
                )
                .with_limits(vec![Some(if s > 0.0 {
                    Limit::new(0.0, 2.5)
                } else {
                    Limit::new(-2.5, 0.0)
                })]),
            )
            .unwrap();
        b.add_effector(elbow, format!("{side}_hand"), DVec3::X * 0.25 * s)
            .unwrap();
    }
}

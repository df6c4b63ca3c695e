//! Ready-made rigs for examples, tests and benchmarks, built with the public
//! [`SkeletonBuilder`] API exactly as a user would: a 60-joint humanoid with real
//! proportions, a 7-DOF arm and long hinge chains.
//!
//! Units are metres, +Y up, +Z forward, the character's left on +X (CONVENTIONS.md).

use glam::DVec3;

use crate::math::EulerOrder;
use crate::skeleton::{
    DraftId, JointDef, JointKind, Limit, Skeleton, SkeletonBuilder, SkeletonError,
};

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

fn deg(d: f64) -> f64 {
    d.to_radians()
}

fn lim(lo_deg: f64, hi_deg: f64) -> Option<Limit> {
    Some(Limit::new(deg(lo_deg), deg(hi_deg)))
}

/// `lo..hi` degrees on the left side (`x > 0`), and its mirror image `-hi..-lo` on the
/// right: a hinge about an axis in the sagittal plane turns the other way there. (`0.0 - a`
/// rather than `-a`, so that a zero bound stays `+0`.)
fn mirrored(x: f64, lo_deg: f64, hi_deg: f64) -> Option<Limit> {
    if x > 0.0 {
        lim(lo_deg, hi_deg)
    } else {
        lim(0.0 - hi_deg, 0.0 - lo_deg)
    }
}

/// The arm of `scripts/arm.kin`: one joint of every type. A 6-DOF `pelvis` at (0, 1, 0),
/// `spine` gimbal(ZXY), `shoulder` free, `elbow` hinge(x) limited to -150..0 deg, `wrist`
/// universal(x, z) with the effector `hand`, and `lift` translational(y) limited to 0..0.1 m.
///
/// # Errors
/// Never for these fixed definitions; the `Result` is the builder's.
pub fn every_kind_arm() -> Result<Skeleton, SkeletonError> {
    let mut b = SkeletonBuilder::new("arm");
    let pelvis = b.add_root("pelvis", v(0.0, 1.0, 0.0))?;
    let spine = b.add_joint(
        pelvis,
        JointDef::new(
            "spine",
            JointKind::Gimbal {
                order: EulerOrder::ZXY,
            },
            v(0.0, 0.1, 0.0),
        ),
    )?;
    let shoulder = b.add_joint(
        spine,
        JointDef::new("shoulder", JointKind::Free, v(0.2, 0.4, 0.0)),
    )?;
    let elbow = b.add_joint(
        shoulder,
        JointDef::new(
            "elbow",
            JointKind::Hinge { axis: DVec3::X },
            v(0.0, -0.3, 0.0),
        )
        .with_limits(vec![lim(-150.0, 0.0)]),
    )?;
    let wrist = b.add_joint(
        elbow,
        JointDef::new(
            "wrist",
            JointKind::Universal {
                axis1: DVec3::X,
                axis2: DVec3::Z,
            },
            v(0.0, -0.25, 0.0),
        ),
    )?;
    b.add_effector(wrist, "hand", v(0.0, -0.08, 0.0))?;
    b.add_joint(
        pelvis,
        JointDef::new("lift", JointKind::translational(&[DVec3::Y]), DVec3::ZERO)
            .with_limits(vec![Some(Limit::new(0.0, 0.1))]),
    )?;
    b.build()
}

/// A 60-joint humanoid, about 1.75 m tall, standing at the origin (pelvis at 0.95 m):
/// a 6-DOF pelvis, four gimbal spine joints, chest, two neck joints, head, jaw and eyes,
/// arms with free shoulders, hinge elbows and universal wrists, five three-joint fingers per
/// hand, and legs with gimbal hips, hinge knees, universal ankles and hinge toes.
/// Effectors: `head_top`, `hand_l`, `hand_r`, `foot_l`, `foot_r`, `toe_l`, `toe_r`.
///
/// # Errors
/// Never for these fixed definitions; the `Result` is the builder's.
pub fn humanoid() -> Result<Skeleton, SkeletonError> {
    let mut b = SkeletonBuilder::new("humanoid");
    let pelvis = b.add_root("pelvis", v(0.0, 0.95, 0.0))?;
    let gimbal = |order| JointKind::Gimbal { order };
    let hinge = |axis| JointKind::Hinge { axis };
    let spine_lim = || vec![lim(-30.0, 30.0), lim(-20.0, 45.0), lim(-30.0, 30.0)];
    let mut parent = pelvis;
    for i in 1..=4 {
        let def = JointDef::new(
            format!("spine_{i:02}"),
            gimbal(EulerOrder::ZXY),
            v(0.0, 0.09, 0.0),
        )
        .with_limits(spine_lim());
        parent = b.add_joint(parent, def)?;
    }
    let chest = b.add_joint(
        parent,
        JointDef::new("chest", gimbal(EulerOrder::ZXY), v(0.0, 0.1, 0.0)).with_limits(spine_lim()),
    )?;
    let neck1 = b.add_joint(
        chest,
        JointDef::new("neck_01", gimbal(EulerOrder::ZXY), v(0.0, 0.12, 0.0)),
    )?;
    let neck2 = b.add_joint(
        neck1,
        JointDef::new("neck_02", gimbal(EulerOrder::ZXY), v(0.0, 0.05, 0.0)),
    )?;
    let head = b.add_joint(
        neck2,
        JointDef::new("head", JointKind::Free, v(0.0, 0.07, 0.02)),
    )?;
    b.add_effector(head, "head_top", v(0.0, 0.2, 0.0))?;
    b.add_joint(
        head,
        JointDef::new("jaw", hinge(DVec3::X), v(0.0, 0.02, 0.05)).with_limits(vec![lim(0.0, 30.0)]),
    )?;
    for (side, x) in [("l", 1.0), ("r", -1.0)] {
        b.add_joint(
            head,
            JointDef::new(
                format!("eye_{side}"),
                JointKind::Universal {
                    axis1: DVec3::Y,
                    axis2: DVec3::X,
                },
                v(0.032 * x, 0.09, 0.08),
            ),
        )?;
    }
    for (side, x) in [("l", 1.0), ("r", -1.0)] {
        arm(&mut b, chest, side, x)?;
    }
    for (side, x) in [("l", 1.0), ("r", -1.0)] {
        leg(&mut b, pelvis, side, x)?;
    }
    b.build()
}

fn arm(b: &mut SkeletonBuilder, chest: DraftId, side: &str, x: f64) -> Result<(), SkeletonError> {
    let clav = b.add_joint(
        chest,
        JointDef::new(
            format!("clavicle_{side}"),
            JointKind::Hinge { axis: DVec3::Z },
            v(0.03 * x, 0.1, 0.0),
        )
        .with_limits(vec![mirrored(x, -10.0, 30.0)]),
    )?;
    let shoulder = b.add_joint(
        clav,
        JointDef::new(
            format!("upperarm_{side}"),
            JointKind::Free,
            v(0.16 * x, 0.0, 0.0),
        ),
    )?;
    let elbow = b.add_joint(
        shoulder,
        JointDef::new(
            format!("lowerarm_{side}"),
            JointKind::Hinge { axis: DVec3::Y },
            v(0.28 * x, 0.0, 0.0),
        )
        .with_limits(vec![mirrored(x, -150.0, 0.0)]),
    )?;
    let wrist = b.add_joint(
        elbow,
        JointDef::new(
            format!("hand_{side}"),
            JointKind::Universal {
                axis1: DVec3::Z,
                axis2: DVec3::Y,
            },
            v(0.26 * x, 0.0, 0.0),
        )
        .with_limits(vec![lim(-70.0, 70.0), lim(-30.0, 30.0)]),
    )?;
    b.add_effector(wrist, format!("hand_{side}_tip"), v(0.09 * x, 0.0, 0.0))?;
    let fingers = [
        ("thumb", 0.03, 0.035, 0.03),
        ("index", 0.09, 0.03, 0.025),
        ("middle", 0.095, 0.01, 0.027),
        ("ring", 0.09, -0.01, 0.025),
        ("pinky", 0.085, -0.03, 0.02),
    ];
    for (name, reach, z, len) in fingers {
        let mut parent = wrist;
        for k in 1..=3 {
            let offset = if k == 1 {
                v(reach * x, -0.005, z)
            } else {
                v(len * x, 0.0, 0.0)
            };
            let def = JointDef::new(
                format!("{name}_{k:02}_{side}"),
                JointKind::Hinge { axis: DVec3::Z },
                offset,
            )
            .with_limits(vec![mirrored(x, -90.0, 10.0)]);
            parent = b.add_joint(parent, def)?;
        }
    }
    Ok(())
}

fn leg(b: &mut SkeletonBuilder, pelvis: DraftId, side: &str, x: f64) -> Result<(), SkeletonError> {
    let hip = b.add_joint(
        pelvis,
        JointDef::new(
            format!("thigh_{side}"),
            JointKind::Gimbal {
                order: EulerOrder::XZY,
            },
            v(0.09 * x, -0.05, 0.0),
        )
        .with_limits(vec![lim(-120.0, 45.0), lim(-45.0, 45.0), lim(-45.0, 45.0)]),
    )?;
    let knee = b.add_joint(
        hip,
        JointDef::new(
            format!("calf_{side}"),
            JointKind::Hinge { axis: DVec3::X },
            v(0.0, -0.43, 0.0),
        )
        .with_limits(vec![lim(0.0, 150.0)]),
    )?;
    let ankle = b.add_joint(
        knee,
        JointDef::new(
            format!("foot_{side}"),
            JointKind::Universal {
                axis1: DVec3::X,
                axis2: DVec3::Z,
            },
            v(0.0, -0.42, 0.0),
        )
        .with_limits(vec![lim(-45.0, 30.0), lim(-20.0, 20.0)]),
    )?;
    b.add_effector(ankle, format!("foot_{side}_sole"), v(0.0, -0.05, 0.0))?;
    let ball = b.add_joint(
        ankle,
        JointDef::new(
            format!("ball_{side}"),
            JointKind::Hinge { axis: DVec3::X },
            v(0.0, -0.06, 0.13),
        )
        .with_limits(vec![lim(-30.0, 60.0)]),
    )?;
    b.add_joint(
        ball,
        JointDef::new(
            format!("toe_{side}"),
            JointKind::Hinge { axis: DVec3::X },
            v(0.0, 0.0, 0.04),
        )
        .with_limits(vec![lim(-20.0, 40.0)]),
    )?;
    Ok(())
}

/// A 7-DOF arm with KUKA LBR iiwa 14 proportions (axes z, y, z, y, z, y, z, links along +Z),
/// on a fixed base; effector `tool`.
///
/// # Errors
/// Never for these fixed definitions.
pub fn arm7() -> Result<Skeleton, SkeletonError> {
    let mut b = SkeletonBuilder::new("arm7");
    let mut parent = b.add_root("base", DVec3::ZERO)?;
    let links = [0.1575, 0.2025, 0.2045, 0.2155, 0.1845, 0.2155, 0.081];
    for (i, len) in links.iter().enumerate() {
        let axis = if i % 2 == 0 { DVec3::Z } else { DVec3::Y };
        let l = if i % 2 == 0 { 170.0 } else { 120.0 };
        let def = JointDef::new(
            format!("a{}", i + 1),
            JointKind::Hinge { axis },
            v(0.0, 0.0, *len),
        )
        .with_limits(vec![lim(-l, l)]);
        parent = b.add_joint(parent, def)?;
    }
    b.add_effector(parent, "tool", v(0.0, 0.0, 0.045))?;
    b.build()
}

/// A chain of `n` hinge joints below a root, alternating X and Z axes, links of `link` metres
/// along +Y; effector `tip`.
///
/// # Errors
/// Never for `link` finite.
pub fn hinge_chain(n: usize, link: f64) -> Result<Skeleton, SkeletonError> {
    let mut b = SkeletonBuilder::new(format!("chain{n}"));
    let mut parent = b.add_root("base", DVec3::ZERO)?;
    for i in 0..n {
        let axis = if i % 2 == 0 { DVec3::X } else { DVec3::Z };
        parent = b.add_joint(
            parent,
            JointDef::new(
                format!("j{i}"),
                JointKind::Hinge { axis },
                v(0.0, link, 0.0),
            ),
        )?;
    }
    b.add_effector(parent, "tip", v(0.0, link, 0.0))?;
    b.build()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn humanoid_has_sixty_joints() {
        let h = humanoid().unwrap();
        assert_eq!(h.len(), 60);
        assert_eq!(arm7().unwrap().q_len(), 6 + 7);
        assert_eq!(hinge_chain(500, 0.01).unwrap().len(), 501);
    }
}

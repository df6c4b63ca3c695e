//! Swing-twist limits of free joints in every solver: every answer inside every limit (to
//! 1e-9 rad), targets from in-limit poses solved, targets the limits keep out of reach end
//! where the limits let the effector come closest, and say so (`limited`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "ik_support/mod.rs"]
mod ik_support;

use std::path::Path;

use glam::{DQuat, DVec3};
use ik_support::{Rng, assert_inside, random_pose};
use kinema::fk::WorldTransforms;
use kinema::ik::{Dls, IkGoal, IkSolver, Method, TwoBone, WithGoalTerms};
use kinema::pose::Pose;
use kinema::skeleton::{
    JointDef, JointId, JointKind, Limit, PointId, Skeleton, SkeletonBuilder, SwingTwist,
};

const UPPER: f64 = 0.3;
const LOWER: f64 = 0.25;

/// A base, a free shoulder with `limits`, an elbow hinge about X (-150°..0°) below it along
/// -Y, and a hand effector: the arm hangs along -Y at rest, the cone is about Y.
fn arm(limits: SwingTwist) -> Skeleton {
    let mut b = SkeletonBuilder::new("arm");
    let root = b.add_root("base", DVec3::ZERO).unwrap();
    let shoulder = b
        .add_joint(
            root,
            JointDef::new("shoulder", JointKind::Free, DVec3::ZERO).with_swing_twist(limits),
        )
        .unwrap();
    let elbow = b
        .add_joint(
            shoulder,
            JointDef::new(
                "elbow",
                JointKind::Hinge { axis: DVec3::X },
                DVec3::NEG_Y * UPPER,
            )
            .with_limits(vec![Some(Limit::new(-150f64.to_radians(), 0.0))]),
        )
        .unwrap();
    b.add_effector(elbow, "hand", DVec3::NEG_Y * LOWER).unwrap();
    b.build().unwrap()
}

fn limits() -> SwingTwist {
    SwingTwist::cone(0.0)
        .with_ellipse(0.9, 0.5)
        .with_twist(-0.6, 0.4)
}

/// The arm with a gimbal shoulder (ZXY, limited) and a universal wrist (limited) instead:
/// universal and gimbal limits in every solver.
fn gimbal_arm() -> Skeleton {
    let mut b = SkeletonBuilder::new("garm");
    let root = b.add_root("base", DVec3::ZERO).unwrap();
    let shoulder = b
        .add_joint(
            root,
            JointDef::new(
                "shoulder",
                JointKind::Gimbal {
                    order: kinema::math::EulerOrder::ZXY,
                },
                DVec3::ZERO,
            )
            .with_limits(vec![
                Some(Limit::new(-0.8, 0.5)),
                Some(Limit::new(-0.4, 0.9)),
                Some(Limit::new(-0.3, 0.3)),
            ]),
        )
        .unwrap();
    let elbow = b
        .add_joint(
            shoulder,
            JointDef::new(
                "elbow",
                JointKind::Hinge { axis: DVec3::X },
                DVec3::NEG_Y * UPPER,
            )
            .with_limits(vec![Some(Limit::new(-150f64.to_radians(), 0.0))]),
        )
        .unwrap();
    let wrist = b
        .add_joint(
            elbow,
            JointDef::new(
                "wrist",
                JointKind::Universal {
                    axis1: DVec3::X,
                    axis2: DVec3::Z,
                },
                DVec3::NEG_Y * LOWER,
            )
            .with_limits(vec![
                Some(Limit::new(-0.5, 0.5)),
                Some(Limit::new(-0.2, 0.3)),
            ]),
        )
        .unwrap();
    b.add_effector(wrist, "hand", DVec3::NEG_Y * 0.08).unwrap();
    b.build().unwrap()
}

#[test]
fn every_solver_keeps_universal_and_gimbal_limits() {
    let s = gimbal_arm();
    let hand = s.find_point("hand").unwrap();
    let mut rng = Rng(9);
    for method in Method::ALL {
        let solver = method.solver(200);
        for case in 0..30 {
            let target = if case % 2 == 0 {
                let p = random_pose(&s, &mut rng);
                WorldTransforms::compute(&s, &p).position(hand)
            } else {
                let d = DVec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5).normalize();
                d * (0.1 + 0.7 * rng.f())
            };
            let mut pose = Pose::rest(&s);
            match solver.solve(&s, &mut pose, &[IkGoal::position(hand, target)]) {
                Ok(r) => assert!(r.position_error.is_finite()),
                // Two-bone needs a hinge right below the upper group: not this wrist's arm.
                Err(kinema::ik::IkError::Unsupported { .. }) => break,
                Err(e) => panic!("{}: {e}", method.name()),
            }
            assert_inside(&s, &pose, &format!("{} case {case}", method.name()));
        }
    }
}

#[test]
fn every_solver_stays_inside_the_cone_and_twist() {
    let s = arm(limits());
    let hand = s.find_point("hand").unwrap();
    let mut rng = Rng(7);
    for method in Method::ALL {
        let solver = method.solver(200);
        let mut solved = 0;
        for case in 0..40 {
            // Half the targets from in-limit poses, half anywhere around the shoulder.
            let target = if case % 2 == 0 {
                let p = random_pose(&s, &mut rng);
                WorldTransforms::compute(&s, &p).position(hand)
            } else {
                let d = DVec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5).normalize();
                d * (0.1 + 0.6 * rng.f())
            };
            let mut pose = Pose::rest(&s);
            let r = solver
                .solve(&s, &mut pose, &[IkGoal::position(hand, target)])
                .unwrap();
            assert_inside(&s, &pose, &format!("{} case {case}", method.name()));
            assert!(r.position_error.is_finite());
            if case % 2 == 0 && r.converged {
                solved += 1;
            }
        }
        // Every method reaches most in-limit targets (two-bone is one analytic shot and
        // the transpose is slow to converge: they only have to stay inside).
        match method {
            Method::Dls | Method::PseudoInverse => {
                assert!(solved >= 19, "{}: {solved} of 20", method.name());
            }
            Method::Ccd => assert!(solved >= 17, "ccd: {solved} of 20"),
            _ => {}
        }
    }
}

/// A free shoulder with `limits` and a straight arm to the hand, 0.55 m along -Y: the hand
/// reaches the spherical cap of directions inside the cone.
fn stick(limits: SwingTwist) -> Skeleton {
    let mut b = SkeletonBuilder::new("stick");
    let root = b.add_root("base", DVec3::ZERO).unwrap();
    let shoulder = b
        .add_joint(
            root,
            JointDef::new("shoulder", JointKind::Free, DVec3::ZERO).with_swing_twist(limits),
        )
        .unwrap();
    b.add_effector(shoulder, "hand", DVec3::NEG_Y * (UPPER + LOWER))
        .unwrap();
    b.build().unwrap()
}

/// The closest point to `t` of the cap `{L d : angle(d, -Y) <= alpha}`: `L t̂` inside the
/// cone, else the cap's rim point in the plane of `t` and the axis.
fn closest_on_cap(t: DVec3, alpha: f64) -> DVec3 {
    let axis = DVec3::NEG_Y;
    let beta = t.normalize().dot(axis).clamp(-1.0, 1.0).acos();
    if beta <= alpha {
        return t.normalize() * (UPPER + LOWER);
    }
    let n = axis.cross(t).normalize();
    DQuat::from_axis_angle(n, alpha) * axis * (UPPER + LOWER)
}

#[test]
fn a_target_outside_the_cone_ends_on_its_edge_and_says_so() {
    let alpha = 0.5;
    let s = stick(SwingTwist::cone(alpha).with_twist(-0.3, 0.3));
    let hand = s.find_point("hand").unwrap();
    for t in [
        DVec3::new(0.0, -0.2, 0.8),
        DVec3::new(0.6, 0.1, 0.2),
        DVec3::new(-0.3, -0.4, -0.5),
        DVec3::new(0.1, 0.5, 0.1),
        DVec3::new(2.0, -1.0, 1.0),
    ] {
        let best = (t - closest_on_cap(t, alpha)).length();
        for method in [Method::Dls, Method::PseudoInverse, Method::Ccd] {
            // CCD turns one axis at a time and cannot slide along the cone: it ends within
            // 5 % of the least error; the Jacobian solvers, with the active set, at it.
            let slack = if method == Method::Ccd { 1.05 } else { 1.001 };
            let mut pose = Pose::rest(&s);
            let r = method
                .solver(200)
                .solve(&s, &mut pose, &[IkGoal::position(hand, t)])
                .unwrap();
            assert_inside(&s, &pose, method.name());
            assert!(!r.converged, "{t}");
            assert!(r.limited, "{} {t}: {r:?}", method.name());
            let err = (WorldTransforms::compute(&s, &pose).position(hand) - t).length();
            assert!(
                err <= best * slack + 1e-6,
                "{} {t}: error {err} against the least {best}",
                method.name()
            );
        }
    }
}

#[test]
fn two_bone_reports_a_clamped_shoulder() {
    let s = arm(SwingTwist::cone(0.4));
    let hand = s.find_point("hand").unwrap();
    let mut pose = Pose::rest(&s);
    // Straight out to the side: 90° of swing against a 0.4 rad cone.
    let r = TwoBone::default()
        .solve(
            &s,
            &mut pose,
            &[IkGoal::position(hand, DVec3::new(0.4, 0.0, 0.0))],
        )
        .unwrap();
    assert!(!r.converged && r.limited, "{r:?}");
    assert_inside(&s, &pose, "two-bone");
    // Inside the cone nothing clamps.
    let mut pose = Pose::rest(&s);
    let r = TwoBone::default()
        .solve(
            &s,
            &mut pose,
            &[IkGoal::position(hand, DVec3::new(0.02, -0.53, 0.02))],
        )
        .unwrap();
    assert!(r.converged && !r.limited, "{r:?}");
}

#[test]
fn a_start_pose_outside_the_limits_is_brought_inside() {
    let s = arm(limits());
    let hand = s.find_point("hand").unwrap();
    let shoulder = s.find("shoulder").unwrap();
    let mut pose = Pose::rest(&s);
    pose.set_rotation(&s, shoulder, DQuat::from_rotation_z(2.0))
        .unwrap();
    let target = DVec3::new(0.1, -0.4, 0.1);
    for method in Method::ALL {
        let mut p = pose.clone();
        method
            .solver(200)
            .solve(&s, &mut p, &[IkGoal::position(hand, target)])
            .unwrap();
        assert_inside(&s, &p, method.name());
    }
    let mut clamped = pose.clone();
    clamped.clamp_to_limits(&s);
    assert_inside(&s, &clamped, "clamp_to_limits");
    assert!(!pose.limit_violations(&s, 1e-9).is_empty());
}

#[test]
fn the_builder_refuses_swing_twist_off_free_joints_and_bad_ranges() {
    let mut b = SkeletonBuilder::new("x");
    let root = b.add_root("r", DVec3::ZERO).unwrap();
    let hinge = JointDef::new("h", JointKind::Hinge { axis: DVec3::X }, DVec3::Y)
        .with_swing_twist(SwingTwist::cone(0.5));
    assert!(b.add_joint(root, hinge).is_err());
    let wide =
        JointDef::new("f", JointKind::Free, DVec3::Y).with_swing_twist(SwingTwist::cone(4.0));
    assert!(b.add_joint(root, wide).is_err());
    let twist = JointDef::new("g", JointKind::Free, DVec3::Y)
        .with_swing_twist(SwingTwist::cone(1.0).with_twist(0.5, -0.5));
    assert!(b.add_joint(root, twist).is_err());
}

/// `humanoid.kin`, optionally with its shoulders' and hips' cones narrowed (elliptical) and
/// twists tightened, so that the limits bind.
fn humanoid(narrow: bool) -> Skeleton {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/humanoid.kin");
    let mut src = std::fs::read_to_string(&path).unwrap();
    if narrow {
        src = src
            .replace(
                "limits(swing: 150deg, twist: -90deg..90deg)",
                "limits(swing: (70deg, 45deg), twist: -40deg..50deg)",
            )
            .replace(
                "limits(swing: 120deg, twist: -45deg..45deg)",
                "limits(swing: (60deg, 30deg), twist: -20deg..25deg)",
            );
    }
    let (model, _) = kinema::lang::eval_source("humanoid.kin", &src).unwrap();
    model.skeletons[0].clone()
}

/// Whether `id` is `top` or below it.
fn below(s: &Skeleton, id: JointId, top: JointId) -> bool {
    let mut j = Some(id);
    while let Some(k) = j {
        if k == top {
            return true;
        }
        j = s.joint(k).parent();
    }
    false
}

fn point(s: &Skeleton, name: &str) -> PointId {
    s.find_point(name).unwrap()
}

/// The property of the issue: for random in-limit poses of `humanoid.kin` (free shoulders
/// and hips with cones and twists), the targets made by FK of the pose (both hands and both
/// feet, position and orientation, each limb from its shoulder or hip) are solved by the
/// default solver to 1e-4 m and 1e-3 rad, and every joint of every solution is inside its
/// limits.
fn humanoid_property(narrow: bool, seed: u64, cases: usize) {
    let s = humanoid(narrow);
    let limbs = [
        ("l_hand", "l_shoulder"),
        ("r_hand", "r_shoulder"),
        ("l_sole", "l_hip"),
        ("r_sole", "r_hip"),
    ];
    let ids: Vec<(PointId, JointId)> = limbs
        .iter()
        .map(|(e, j)| (point(&s, e), s.find(j).unwrap()))
        .collect();
    let mut rng = Rng(seed);
    let solver = Dls::default();
    let mut failures = Vec::new();
    for case in 0..cases {
        let truth = random_pose(&s, &mut rng);
        let world = WorldTransforms::compute(&s, &truth);
        let goals: Vec<IkGoal> = ids
            .iter()
            .map(|&(e, from)| {
                let f = world.point(e);
                IkGoal::pose(e, f.translation, DQuat::from_mat3(&f.matrix3))
                    .from_joint(from)
                    .with_tolerances(1e-5, 1e-4)
            })
            .collect();
        // The trunk as in the random pose, the limbs from rest (the goals move the limbs).
        let mut pose = truth.clone();
        for id in s.joint_ids() {
            if ids.iter().any(|&(_, from)| below(&s, id, from)) {
                let j = s.joint(id);
                for c in j.coord_range() {
                    pose.coords_all_mut()[c] = 0.0;
                }
                if let Some(slot) = j.rot_slot() {
                    pose.rotations_all_mut()[slot] = DQuat::IDENTITY;
                }
            }
        }
        pose.clamp_to_limits(&s);
        let r = solver.solve(&s, &mut pose, &goals).unwrap();
        assert_inside(&s, &pose, &format!("case {case}"));
        let got = WorldTransforms::compute(&s, &pose);
        for g in &goals {
            let f = got.point(g.effector);
            let pos = (f.translation - g.target_world).length();
            let rot = DQuat::from_mat3(&f.matrix3).angle_between(g.orientation_world.unwrap());
            if pos >= 1e-4 || rot >= 1e-3 {
                failures.push(format!("case {case}: {pos:e} m, {rot:e} rad, {r:?}"));
                break;
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures: {failures:#?}",
        failures.len()
    );
}

#[test]
fn humanoid_targets_from_in_limit_poses_are_solved_inside_the_limits() {
    humanoid_property(false, 11, 40);
}

#[test]
fn humanoid_with_narrow_elliptical_cones_is_solved_inside_the_limits() {
    humanoid_property(true, 12, 40);
}

//! The analytic two-bone solver: exact where it applies (law of cosines), and
//! ozz-animation's edge cases (`ik_two_bone_job_tests.cc`): zero-length bone, target at the
//! root, target on the chain's line, pole aligned with the target, weight 0 and 1.
#![allow(clippy::unwrap_used)]

use glam::DVec3;
use kinema::fk::WorldTransforms;
use kinema::ik::{IkGoal, IkSolver, StopReason, TwoBone, WithGoalTerms};
use kinema::pose::Pose;
use kinema::skeleton::{JointDef, JointKind, Limit, PointId, Skeleton, SkeletonBuilder};

/// shoulder (free) at the origin, elbow hinge about Z `l1` below... along +Y, tip `l2` further.
fn arm(l1: f64, l2: f64, elbow_limit: Option<Limit>) -> (Skeleton, PointId) {
    let mut b = SkeletonBuilder::new("arm");
    let root = b.add_root("root", DVec3::ZERO).unwrap();
    let sh = b
        .add_joint(
            root,
            JointDef::new("shoulder", JointKind::Free, DVec3::ZERO),
        )
        .unwrap();
    let el = b
        .add_joint(
            sh,
            JointDef::new("elbow", JointKind::Hinge { axis: DVec3::Z }, DVec3::Y * l1)
                .with_limits(vec![elbow_limit]),
        )
        .unwrap();
    b.add_effector(el, "hand", DVec3::Y * l2).unwrap();
    let s = b.build().unwrap();
    let hand = s.find_point("hand").unwrap();
    (s, hand)
}

fn world(s: &Skeleton, pose: &Pose, name: &str) -> DVec3 {
    WorldTransforms::compute(s, pose).position(s.find_point(name).unwrap())
}

fn elbow_angle(s: &Skeleton, pose: &Pose) -> f64 {
    pose.coords(s, s.find("elbow").unwrap())[0]
}

fn solve(s: &Skeleton, pose: &mut Pose, goal: IkGoal, solver: TwoBone) -> kinema::ik::IkReport {
    let r = solver.solve(s, pose, &[goal]).unwrap();
    assert!(pose.coords_all().iter().all(|v| v.is_finite()));
    assert!(pose.rotations_all().iter().all(|q| q.is_finite()));
    r
}

#[test]
fn exact_and_law_of_cosines() {
    let (l1, l2) = (0.3, 0.25);
    let (s, hand) = arm(l1, l2, None);
    for t in [
        DVec3::new(0.2, 0.3, 0.1),
        DVec3::new(-0.1, -0.2, 0.3),
        DVec3::new(0.0, 0.5, 0.0),
        DVec3::new(0.4, 0.0, -0.2),
    ] {
        let mut pose = Pose::rest(&s);
        let r = solve(&s, &mut pose, IkGoal::position(hand, t), TwoBone::default());
        assert!(r.converged, "{t}: {r:?}");
        assert!((world(&s, &pose, "hand") - t).length() < 1e-9);
        // Law of cosines: d² = l1² + l2² + 2 l1 l2 cos θ (θ = 0 is straight).
        let d = t.length();
        let cos = (d * d - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        assert!((elbow_angle(&s, &pose).cos() - cos).abs() < 1e-9);
    }
}

#[test]
fn unreachable_straightens_toward_the_target() {
    let (s, hand) = arm(0.3, 0.25, None);
    let t = DVec3::new(1.0, 1.0, 0.0);
    let mut pose = Pose::rest(&s);
    let r = solve(&s, &mut pose, IkGoal::position(hand, t), TwoBone::default());
    assert!(!r.converged);
    assert_eq!(r.stop, StopReason::Unreachable);
    let p = world(&s, &pose, "hand");
    assert!((p - t.normalize() * 0.55).length() < 1e-9, "{p}");
    assert!((r.position_error - (t.length() - 0.55)).abs() < 1e-9);
}

#[test]
fn too_close_folds_within_the_limits() {
    let (s, hand) = arm(0.3, 0.25, Some(Limit::new(0.0, 2.0)));
    let t = DVec3::new(0.02, 0.03, 0.0); // needs an elbow beyond 2 rad
    let mut pose = Pose::rest(&s);
    let r = solve(&s, &mut pose, IkGoal::position(hand, t), TwoBone::default());
    assert!(!r.converged);
    assert!((elbow_angle(&s, &pose) - 2.0).abs() < 1e-12);
    // The folded arm points at the target: the error is the distance gap.
    let reach_min = (0.3f64 * 0.3 + 0.25 * 0.25 + 2.0 * 0.3 * 0.25 * 2.0f64.cos()).sqrt();
    assert!((r.position_error - (reach_min - t.length())).abs() < 1e-9);
}

#[test]
fn zero_length_bone() {
    let (s, hand) = arm(0.3, 0.0, None);
    let t = DVec3::new(0.1, 0.2, 0.2).normalize() * 0.3;
    let mut pose = Pose::rest(&s);
    let r = solve(&s, &mut pose, IkGoal::position(hand, t), TwoBone::default());
    assert!(r.converged, "{r:?}");
    let (s0, hand0) = arm(0.0, 0.3, None);
    let mut pose0 = Pose::rest(&s0);
    let r0 = solve(
        &s0,
        &mut pose0,
        IkGoal::position(hand0, t),
        TwoBone::default(),
    );
    assert!(r0.converged, "{r0:?}");
}

#[test]
fn target_at_the_root() {
    let (s, hand) = arm(0.3, 0.3, None);
    let mut pose = Pose::rest(&s);
    let r = solve(
        &s,
        &mut pose,
        IkGoal::position(hand, DVec3::ZERO),
        TwoBone::default(),
    );
    assert!(r.converged, "equal bones fold onto the root: {r:?}");
    let (s2, hand2) = arm(0.3, 0.2, None);
    let mut pose2 = Pose::rest(&s2);
    let r2 = solve(
        &s2,
        &mut pose2,
        IkGoal::position(hand2, DVec3::ZERO),
        TwoBone::default(),
    );
    assert!(!r2.converged);
    assert!(
        (r2.position_error - 0.1).abs() < 1e-9,
        "fully folded: {r2:?}"
    );
}

#[test]
fn target_on_the_chain_line() {
    let (s, hand) = arm(0.3, 0.25, None);
    // Along the straight rest chain, closer than the reach: the elbow must bend, in its plane.
    let t = DVec3::Y * 0.4;
    let mut pose = Pose::rest(&s);
    let r = solve(&s, &mut pose, IkGoal::position(hand, t), TwoBone::default());
    assert!(r.converged, "{r:?}");
    assert!((world(&s, &pose, "hand") - t).length() < 1e-9);
}

#[test]
fn pole_vector_sets_the_bend_plane_and_aligned_pole_is_harmless() {
    let (s, hand) = arm(0.3, 0.25, None);
    let t = DVec3::new(0.0, 0.4, 0.0);
    for pole in [DVec3::X, DVec3::Z, -DVec3::Z] {
        let mut pose = Pose::rest(&s);
        let r = solve(
            &s,
            &mut pose,
            IkGoal::position(hand, t),
            TwoBone {
                pole_world: Some(pole),
                weight: 1.0,
            },
        );
        assert!(r.converged);
        let elbow = world(&s, &pose, "elbow");
        let off = elbow - t.normalize() * t.normalize().dot(elbow);
        assert!(
            off.normalize().dot(pole) > 1.0 - 1e-9,
            "pole {pole}: elbow {elbow}"
        );
    }
    // Pole along the target direction: no twist is defined; still exact, no NaN.
    let mut pose = Pose::rest(&s);
    let r = solve(
        &s,
        &mut pose,
        IkGoal::position(hand, t),
        TwoBone {
            pole_world: Some(t),
            weight: 1.0,
        },
    );
    assert!(r.converged);
}

#[test]
fn weight_zero_and_one() {
    let (s, hand) = arm(0.3, 0.25, None);
    let t = DVec3::new(0.2, 0.3, 0.1);
    let start = Pose::rest(&s);
    let mut pose = start.clone();
    let r = solve(
        &s,
        &mut pose,
        IkGoal::position(hand, t),
        TwoBone {
            pole_world: None,
            weight: 0.0,
        },
    );
    assert_eq!(pose, start);
    assert!(!r.converged);
    let mut pose = start.clone();
    let r = solve(
        &s,
        &mut pose,
        IkGoal::position(hand, t),
        TwoBone {
            pole_world: None,
            weight: 1.0,
        },
    );
    assert!(r.converged);
    let mut half = start.clone();
    let _ = solve(
        &s,
        &mut half,
        IkGoal::position(hand, t),
        TwoBone {
            pole_world: None,
            weight: 0.5,
        },
    );
    assert!((elbow_angle(&s, &half) - 0.5 * elbow_angle(&s, &pose)).abs() < 1e-12);
}

#[test]
fn hip_of_three_hinges_is_exact() {
    // leg: hip = hinges x, y, z at one point, knee hinge x, foot.
    let mut b = SkeletonBuilder::new("leg");
    let root = b.add_root("root", DVec3::ZERO).unwrap();
    let hx = b
        .add_joint(
            root,
            JointDef::new("hx", JointKind::Hinge { axis: DVec3::X }, DVec3::ZERO),
        )
        .unwrap();
    let hy = b
        .add_joint(
            hx,
            JointDef::new("hy", JointKind::Hinge { axis: DVec3::Y }, DVec3::ZERO),
        )
        .unwrap();
    let hz = b
        .add_joint(
            hy,
            JointDef::new("hz", JointKind::Hinge { axis: DVec3::Z }, DVec3::ZERO),
        )
        .unwrap();
    let knee = b
        .add_joint(
            hz,
            JointDef::new(
                "knee",
                JointKind::Hinge { axis: DVec3::X },
                DVec3::new(0.0, -0.45, 0.0),
            )
            .with_limits(vec![Some(Limit::new(0.0, 2.6))]),
        )
        .unwrap();
    b.add_effector(knee, "ankle", DVec3::new(0.0, -0.42, 0.0))
        .unwrap();
    let s = b.build().unwrap();
    let ankle = s.find_point("ankle").unwrap();
    let t = DVec3::new(0.1, -0.6, 0.2);
    let mut pose = Pose::rest(&s);
    let r = solve(
        &s,
        &mut pose,
        IkGoal::position(ankle, t).from_joint(s.find("hx").unwrap()),
        TwoBone::default(),
    );
    assert!(r.converged, "{r:?}");
    assert!(pose.limit_violations(&s, 0.0).is_empty());
}

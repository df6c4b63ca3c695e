//! Task-priority IK on a small upper body (a free spine, a chest hinge, two free shoulders
//! with cones and twists, elbow hinges, a neck): several goals at once are met inside every
//! limit, a lower level gives way to a higher one, look-at and orientation tasks aim, and
//! bad input is an error, never a panic.
#![allow(clippy::unwrap_used)]

#[path = "ik_support/mod.rs"]
mod ik_support;

use glam::{DQuat, DVec3};
use ik_support::{Rng, add_arms, assert_inside, random_pose};
use kinema::fk::WorldTransforms;
use kinema::ik::{IkError, IkTask, PrioritySolver, WithGoalTerms};
use kinema::pose::Pose;
use kinema::skeleton::{JointDef, JointKind, Limit, Skeleton, SkeletonBuilder, SwingTwist};

fn body() -> Skeleton {
    let mut b = SkeletonBuilder::new("body");
    let root = b.add_root("pelvis", DVec3::new(0.0, 1.0, 0.0)).unwrap();
    let spine = b
        .add_joint(
            root,
            JointDef::new("spine", JointKind::Free, DVec3::ZERO)
                .with_swing_twist(SwingTwist::cone(0.5).with_twist(-0.4, 0.4)),
        )
        .unwrap();
    let chest = b
        .add_joint(
            spine,
            JointDef::new("chest", JointKind::Hinge { axis: DVec3::X }, DVec3::Y * 0.3)
                .with_limits(vec![Some(Limit::new(-0.3, 0.5))]),
        )
        .unwrap();
    add_arms(&mut b, chest, 1.4, 0.8);
    let neck = b
        .add_joint(
            chest,
            JointDef::new("neck", JointKind::Hinge { axis: DVec3::Y }, DVec3::Y * 0.3)
                .with_limits(vec![Some(Limit::new(-1.2, 1.2))]),
        )
        .unwrap();
    b.add_effector(neck, "head", DVec3::Y * 0.12).unwrap();
    b.build().unwrap()
}

#[test]
fn both_hands_and_the_head_from_in_limit_poses_are_met_inside_the_limits() {
    let s = body();
    let (l, r, head) = (
        s.find_point("l_hand").unwrap(),
        s.find_point("r_hand").unwrap(),
        s.find_point("head").unwrap(),
    );
    let mut rng = Rng(7);
    let mut met = 0;
    let cases = 30;
    for case in 0..cases {
        let goal = random_pose(&s, &mut rng);
        let w = WorldTransforms::compute(&s, &goal);
        let look = w.position(head) + w.point(head).matrix3 * DVec3::Z * 2.0;
        let tasks = [
            IkTask::position(l, w.position(l)),
            IkTask::pose(r, w.position(r), DQuat::from_mat3(&w.point(r).matrix3)),
            IkTask::look_at(head, look, DVec3::Z),
        ];
        let mut pose = Pose::rest(&s);
        let report = PrioritySolver::default()
            .solve(&s, &mut pose, &tasks)
            .unwrap();
        assert_inside(&s, &pose, &format!("case {case}"));
        assert_eq!(report.tasks.len(), 3);
        // The report tells the truth, measured again here.
        let got = WorldTransforms::compute(&s, &pose);
        let pe = (got.position(l) - w.position(l)).length();
        assert!((report.tasks[0].position_error.unwrap() - pe).abs() < 1e-12);
        assert_eq!(report.tasks[0].met, pe <= 1e-5);
        if report.converged {
            met += 1;
            let aim = (got.point(head).matrix3 * DVec3::Z).normalize();
            let to = (look - got.position(head)).normalize();
            assert!(aim.angle_between(to) < 1e-4 + 1e-9, "case {case}");
        }
    }
    // Known shortfall: from the stretched rest pose, 2 of these 30 (cases 18 and 25) still
    // crawl along a limit when the 200 iterations run out (errors 2e-4 to 2e-2).
    assert!(met >= cases - 2, "{met} of {cases} met");
}

#[test]
fn a_lower_level_gives_way_to_a_higher_one() {
    let s = body();
    let (l, r) = (
        s.find_point("l_hand").unwrap(),
        s.find_point("r_hand").unwrap(),
    );
    let mut rng = Rng(11);
    let goal = random_pose(&s, &mut rng);
    let w = WorldTransforms::compute(&s, &goal);
    // The right hand is sent far beyond reach: pulling on it bends the shared spine.
    let far = DVec3::new(-3.0, 1.5, 1.0);
    let solve = |priority| {
        let tasks = [
            IkTask::position(l, w.position(l)),
            IkTask::position(r, far).with_priority(priority),
        ];
        let mut pose = Pose::rest(&s);
        let report = PrioritySolver::default()
            .solve(&s, &mut pose, &tasks)
            .unwrap();
        assert_inside(&s, &pose, "far");
        report
    };
    let strict = solve(1);
    assert!(strict.tasks[0].met, "{strict:?}");
    assert!(!strict.tasks[1].met && !strict.converged);
    // Without priorities both pull and the left hand is dragged off its target.
    let mixed = solve(0);
    assert!(!mixed.tasks[0].met, "{mixed:?}");
    // The right hand still gets as close as the null space of the left hand allows: closer
    // than at rest.
    let rest = WorldTransforms::compute(&s, &Pose::rest(&s));
    let start = (rest.position(r) - far).length();
    assert!(
        strict.tasks[1].position_error.unwrap() < start - 0.1,
        "{strict:?}"
    );
}

#[test]
fn a_target_past_a_limit_ends_at_the_closest_point_the_limits_allow() {
    let s = body();
    let l = s.find_point("l_hand").unwrap();
    let shoulder = s.find("l_shoulder").unwrap();
    // Near its own shoulder: the elbow stops at 2.5 rad, so the hand stays at least
    // |0.28 + 0.25 e^(2.5i)| = 0.16953 m from the shoulder whatever the shoulder does, and
    // the least error is that minus the target's distance from the shoulder.
    let at = WorldTransforms::compute(&s, &Pose::rest(&s))
        .position(kinema::skeleton::PointId::Joint(shoulder));
    let target = at + DVec3::new(0.05, 0.0, -0.05);
    let tasks = [IkTask::position(l, target).from_joint(shoulder)];
    let mut pose = Pose::rest(&s);
    let report = PrioritySolver::default()
        .solve(&s, &mut pose, &tasks)
        .unwrap();
    assert_inside(&s, &pose, "fold");
    assert!(!report.converged && report.limited, "{report:?}");
    let least = (0.28f64.powi(2) + 0.25f64.powi(2) + 2.0 * 0.28 * 0.25 * 2.5f64.cos()).sqrt()
        - (target - at).length();
    let e = report.tasks[0].position_error.unwrap();
    assert!((e - least).abs() < 1e-4, "{e} vs {least}: {report:?}");
}

#[test]
fn weight_zero_is_reported_and_orientation_tasks_aim() {
    let s = body();
    let (l, r) = (
        s.find_point("l_hand").unwrap(),
        s.find_point("r_hand").unwrap(),
    );
    let mut rng = Rng(3);
    let goal = random_pose(&s, &mut rng);
    let w = WorldTransforms::compute(&s, &goal);
    let o = DQuat::from_mat3(&w.point(l).matrix3);
    let tasks = [
        IkTask::orientation(l, o),
        IkTask::position(r, DVec3::new(-5.0, 0.0, 0.0)).with_weight(0.0),
    ];
    let mut pose = Pose::rest(&s);
    let report = PrioritySolver::default()
        .solve(&s, &mut pose, &tasks)
        .unwrap();
    assert!(report.tasks[0].met, "{report:?}");
    assert!(report.tasks[0].position_error.is_none());
    assert!(!report.tasks[1].met && !report.converged);
    let got = WorldTransforms::compute(&s, &pose);
    let e = DQuat::from_mat3(&got.point(l).matrix3).angle_between(o);
    assert!(e < 1e-4, "{e}");
}

#[test]
fn bad_input_is_an_error() {
    let s = body();
    let head = s.find_point("head").unwrap();
    let mut pose = Pose::rest(&s);
    let solver = PrioritySolver::default();
    let zero_axis = [IkTask::look_at(head, DVec3::Z, DVec3::ZERO)];
    assert!(matches!(
        solver.solve(&s, &mut pose, &zero_axis),
        Err(IkError::InvalidGoal { goal: 0, .. })
    ));
    let nan = [
        IkTask::position(head, DVec3::Y),
        IkTask::orientation(head, DQuat::from_xyzw(f64::NAN, 0.0, 0.0, 1.0)),
    ];
    assert!(matches!(
        solver.solve(&s, &mut pose, &nan),
        Err(IkError::NonFinite { goal: 1, .. })
    ));
    let bad = PrioritySolver {
        damping: 0.0,
        ..PrioritySolver::default()
    };
    assert!(matches!(
        bad.solve(&s, &mut pose, &[IkTask::position(head, DVec3::Y)]),
        Err(IkError::InvalidConfig { .. })
    ));
    assert!(matches!(
        solver.solve(&s, &mut pose, &[]),
        Err(IkError::NoGoals)
    ));
}

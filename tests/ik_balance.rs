//! Balance in the task-priority stack: a small humanoid with both feet pinned (heel and toe)
//! reaches far forward with one hand; with the balance task the centre of mass stays over the
//! support polygon of the feet, without it the reach pulls it out.
#![allow(clippy::unwrap_used)]

#[path = "ik_support/mod.rs"]
mod ik_support;

use glam::DVec3;
use ik_support::add_arms;
use kinema::fk::WorldTransforms;
use kinema::ik::balance::{BalanceTask, MassModel, Support, support};
use kinema::ik::{IkTask, Movable, PrioritySolver, WithGoalTerms};
use kinema::pose::Pose;
use kinema::skeleton::{
    JointDef, JointKind, Limit, PointId, Skeleton, SkeletonBuilder, SwingTwist,
};

fn hinge_x(name: &str, offset: DVec3, lo: f64, hi: f64) -> JointDef {
    JointDef::new(name, JointKind::Hinge { axis: DVec3::X }, offset)
        .with_limits(vec![Some(Limit::new(lo, hi))])
}

fn figure() -> Skeleton {
    let mut b = SkeletonBuilder::new("figure");
    let pelvis = b.add_root("pelvis", DVec3::new(0.0, 0.95, 0.0)).unwrap();
    for (side, s) in [("l", 1.0), ("r", -1.0)] {
        let hip = b
            .add_joint(
                pelvis,
                JointDef::new(
                    format!("{side}_hip"),
                    JointKind::Free,
                    DVec3::new(0.1 * s, -0.05, 0.0),
                )
                .with_swing_twist(SwingTwist::cone(1.0).with_twist(-0.5, 0.5)),
            )
            .unwrap();
        let knee = b
            .add_joint(
                hip,
                hinge_x(&format!("{side}_knee"), DVec3::Y * -0.42, 0.0, 2.4),
            )
            .unwrap();
        let ankle = b
            .add_joint(
                knee,
                hinge_x(&format!("{side}_ankle"), DVec3::Y * -0.42, -0.7, 0.7),
            )
            .unwrap();
        b.add_effector(ankle, format!("{side}_heel"), DVec3::new(0.0, -0.06, -0.05))
            .unwrap();
        b.add_effector(ankle, format!("{side}_toe"), DVec3::new(0.0, -0.06, 0.15))
            .unwrap();
    }
    let spine = b
        .add_joint(
            pelvis,
            JointDef::new("spine", JointKind::Free, DVec3::Y * 0.1)
                .with_swing_twist(SwingTwist::cone(0.6).with_twist(-0.5, 0.5)),
        )
        .unwrap();
    let chest = b
        .add_joint(spine, hinge_x("chest", DVec3::Y * 0.25, -0.4, 0.8))
        .unwrap();
    add_arms(&mut b, chest, 1.5, 1.0);
    let neck = b
        .add_joint(chest, hinge_x("neck", DVec3::Y * 0.3, -0.5, 0.5))
        .unwrap();
    b.add_effector(neck, "head", DVec3::Y * 0.2).unwrap();
    b.build().unwrap()
}

/// Segment masses in the proportions of de Leva (1996), for a 67 kg figure.
fn masses(s: &Skeleton) -> MassModel {
    let m = [
        ("pelvis", 8.0),
        ("l_hip", 7.0),
        ("r_hip", 7.0),
        ("l_knee", 3.0),
        ("r_knee", 3.0),
        ("l_ankle", 1.0),
        ("r_ankle", 1.0),
        ("spine", 10.0),
        ("chest", 15.0),
        ("l_shoulder", 2.0),
        ("r_shoulder", 2.0),
        ("l_elbow", 1.5),
        ("r_elbow", 1.5),
        ("neck", 5.0),
    ];
    let segs: Vec<_> = m
        .iter()
        .map(|(n, kg)| (s.find(n).unwrap(), *kg, None))
        .collect();
    MassModel::new(s, &segs).unwrap()
}

const FEET: [&str; 4] = ["l_heel", "l_toe", "r_heel", "r_toe"];

fn whole_body(t: IkTask) -> IkTask {
    t.with_movable(Movable::PathToRoot { include_root: true })
}

fn reach(s: &Skeleton, with_balance: bool) -> (Pose, kinema::ik::PriorityReport) {
    let rest = WorldTransforms::compute(s, &Pose::rest(s));
    let feet: Vec<PointId> = FEET.iter().map(|n| s.find_point(n).unwrap()).collect();
    let mut tasks: Vec<IkTask> = feet
        .iter()
        .map(|&f| whole_body(IkTask::position(f, rest.position(f))))
        .collect();
    let hand = s.find_point("r_hand").unwrap();
    tasks.push(whole_body(IkTask::position(hand, DVec3::new(-0.2, 1.2, 0.75))).with_priority(2));
    let mut pose = Pose::rest(s);
    let solver = PrioritySolver::default();
    let report = if with_balance {
        let b = BalanceTask::new(masses(s), Support::Polygon(feet)).with_priority(1);
        solver.solve_balanced(s, &mut pose, &tasks, &b).unwrap()
    } else {
        solver.solve(s, &mut pose, &tasks).unwrap()
    };
    (pose, report)
}

fn com_distance(s: &Skeleton, pose: &Pose) -> f64 {
    let w = WorldTransforms::compute(s, pose);
    let feet: Vec<_> = FEET
        .iter()
        .map(|n| support::ground(w.position(s.find_point(n).unwrap())))
        .collect();
    support::distance(
        &support::convex_hull(&feet),
        support::ground(masses(s).com(&w)),
    )
}

#[test]
fn balance_holds_while_a_hand_reaches_far_forward() {
    let s = figure();
    let (pose, report) = reach(&s, true);
    let v = pose.limit_violations(&s, 1e-9);
    assert!(v.is_empty(), "{v:?}");
    for (i, t) in report.tasks.iter().take(4).enumerate() {
        assert!(t.met, "foot {i}: {report:?}");
    }
    let b = report.balance.unwrap();
    assert!(b.met, "{report:?}");
    // Measured again from the pose, apart from the solver.
    let d = com_distance(&s, &pose);
    assert!(d <= 1e-4 + 1e-9, "{d}");
    assert!((d - b.distance).abs() < 1e-9);
    // The hand came well forward of where it hangs at rest.
    let hand = s.find_point("r_hand").unwrap();
    let got = WorldTransforms::compute(&s, &pose).position(hand);
    assert!(got.z > 0.45, "{got}");
}

#[test]
fn without_the_balance_task_the_reach_tips_the_com_out() {
    let s = figure();
    let (pose, report) = reach(&s, false);
    assert!(report.balance.is_none());
    assert!(
        com_distance(&s, &pose) > 0.01,
        "{}",
        com_distance(&s, &pose)
    );
}

#[test]
fn a_com_over_a_point_and_bad_balance_input() {
    let s = figure();
    let rest = WorldTransforms::compute(&s, &Pose::rest(&s));
    let feet: Vec<PointId> = FEET.iter().map(|n| s.find_point(n).unwrap()).collect();
    let tasks: Vec<IkTask> = feet
        .iter()
        .map(|&f| whole_body(IkTask::position(f, rest.position(f))))
        .collect();
    // Over the middle of the left foot: the figure shifts its weight onto it.
    let over = (rest.position(feet[0]) + rest.position(feet[1])) * 0.5;
    let b = BalanceTask::new(masses(&s), Support::Point(over)).with_priority(1);
    let mut pose = Pose::rest(&s);
    let report = PrioritySolver::default()
        .solve_balanced(&s, &mut pose, &tasks, &b)
        .unwrap();
    assert!(report.converged, "{report:?}");
    let com = masses(&s).com(&WorldTransforms::compute(&s, &pose));
    assert!((support::ground(com) - support::ground(over)).length() < 1e-4);
    let empty = BalanceTask::new(masses(&s), Support::Polygon(Vec::new()));
    assert!(
        PrioritySolver::default()
            .solve_balanced(&s, &mut pose, &tasks, &empty)
            .is_err()
    );
}

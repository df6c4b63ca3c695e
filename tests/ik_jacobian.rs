//! The IK Jacobian equals central finite differences of FK for every joint type (1e-6),
//! position and orientation rows, in the tangent parameterisation of free joints and root.
#![allow(clippy::unwrap_used)]

use glam::{DQuat, DVec3};
use kinema::fk::WorldTransforms;
use kinema::ik::{IkGoal, IkProblem, Movable, WithGoalTerms};
use kinema::math::{EulerOrder, rotvec_log};
use kinema::pose::Pose;
use kinema::skeleton::{JointDef, JointKind, PointId, Skeleton, SkeletonBuilder};

/// A chain with one joint of every kind (root included, rest orientations included).
fn every_kind() -> Skeleton {
    let mut b = SkeletonBuilder::new("all");
    let root = b.add_root("root", DVec3::new(0.1, 0.2, -0.3)).unwrap();
    let slide = b
        .add_joint(
            root,
            JointDef::new(
                "slide",
                JointKind::translational(&[DVec3::X, DVec3::Z]),
                DVec3::Y * 0.2,
            )
            .with_rest(DQuat::from_rotation_z(0.4)),
        )
        .unwrap();
    let hinge = b
        .add_joint(
            slide,
            JointDef::new(
                "hinge",
                JointKind::Hinge {
                    axis: DVec3::new(1.0, 1.0, 0.0),
                },
                DVec3::Y * 0.3,
            ),
        )
        .unwrap();
    let uni = b
        .add_joint(
            hinge,
            JointDef::new(
                "uni",
                JointKind::Universal {
                    axis1: DVec3::X,
                    axis2: DVec3::new(0.0, 0.6, 0.8),
                },
                DVec3::new(0.05, 0.25, 0.0),
            )
            .with_rest(DQuat::from_rotation_x(-0.3)),
        )
        .unwrap();
    let gim = b
        .add_joint(
            uni,
            JointDef::new(
                "gim",
                JointKind::Gimbal {
                    order: EulerOrder::YXZ,
                },
                DVec3::new(0.0, 0.2, 0.1),
            ),
        )
        .unwrap();
    let free = b
        .add_joint(
            gim,
            JointDef::new("ball", JointKind::Free, DVec3::new(0.1, 0.2, 0.0)),
        )
        .unwrap();
    b.add_effector(free, "tip", DVec3::new(0.05, 0.15, 0.1))
        .unwrap();
    b.build().unwrap()
}

fn posed(s: &Skeleton) -> Pose {
    let q: Vec<f64> = (0..s.q_len())
        .map(|i| 0.3 * ((i as f64) * 1.7).sin() + 0.1)
        .collect();
    Pose::from_q(s, &q).unwrap()
}

fn effector_pose(s: &Skeleton, pose: &Pose, p: PointId) -> (DVec3, DQuat) {
    let w = WorldTransforms::compute(s, pose);
    (w.position(p), w.rotation(p))
}

fn check(s: &Skeleton, goal: IkGoal) {
    let pose = posed(s);
    let mut problem = IkProblem::new(s, &[goal]).unwrap();
    let (m, n) = (problem.row_count(), problem.dof_count());
    let mut jac = vec![0.0; m * n];
    problem.jacobian_at(&pose, &mut jac).unwrap();
    // Every joint moves, so the DOF are exactly q's layout.
    assert_eq!(n, s.q_len());
    let h = 1e-6;
    for d in 0..n {
        let mut dq = vec![0.0; n];
        dq[d] = 1.0;
        let (mut plus, mut minus) = (pose.clone(), pose.clone());
        plus.apply_tangent_step(s, &dq, h);
        minus.apply_tangent_step(s, &dq, -h);
        let (pp, rp) = effector_pose(s, &plus, goal.effector);
        let (pm, rm) = effector_pose(s, &minus, goal.effector);
        let dp = (pp - pm) / (2.0 * h);
        for r in 0..3 {
            let got = jac[d * m + r];
            assert!(
                (got - dp[r]).abs() < 1e-6,
                "dof {d} row {r}: {got} vs {}",
                dp[r]
            );
        }
        if m == 6 {
            // Angular velocity: log(R+ R-ᵀ) / 2h, world space.
            let w = rotvec_log(rp * rm.conjugate()) / (2.0 * h);
            for r in 0..3 {
                let got = jac[d * m + 3 + r];
                assert!(
                    (got - w[r]).abs() < 1e-6,
                    "dof {d} angular row {r}: {got} vs {}",
                    w[r]
                );
            }
        }
    }
}

#[test]
fn jacobian_matches_finite_differences_for_every_joint_kind() {
    let s = every_kind();
    let tip = s.find_point("tip").unwrap();
    let all = Movable::PathToRoot { include_root: true };
    check(&s, IkGoal::position(tip, DVec3::ONE).with_movable(all));
    check(
        &s,
        IkGoal::pose(tip, DVec3::ONE, DQuat::IDENTITY).with_movable(all),
    );
}

#[test]
fn weight_scales_the_rows_and_chain_start_limits_the_columns() {
    let s = every_kind();
    let tip = s.find_point("tip").unwrap();
    let pose = posed(&s);
    let goal = IkGoal::position(tip, DVec3::ONE).from_joint(s.find("uni").unwrap());
    let mut p1 = IkProblem::new(&s, &[goal]).unwrap();
    let mut p2 = IkProblem::new(&s, &[goal.with_weight(2.0)]).unwrap();
    assert_eq!(p1.dof_count(), 2 + 3 + 3);
    let mut j1 = vec![0.0; p1.row_count() * p1.dof_count()];
    let mut j2 = j1.clone();
    p1.jacobian_at(&pose, &mut j1).unwrap();
    p2.jacobian_at(&pose, &mut j2).unwrap();
    for (a, b) in j1.iter().zip(&j2) {
        assert!((2.0 * a - b).abs() < 1e-12);
    }
}

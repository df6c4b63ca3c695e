//! The analytic limb re-seed of a [`PrioritySolver`](super::PrioritySolver) solve that
//! missed a task: a local minimum against the limits (an arm folded the wrong way, the
//! shoulder swung away from the target, the trunk twisted on its stops) that random restarts
//! rarely leave, because a random 60-joint pose is far from any answer.
//!
//! For each missed task with a position target on a limb (a free or gimbal shoulder/hip
//! that moves the effector, then a hinge elbow/knee at another point), the limb alone is set
//! by the analytic two-bone solve ([`TwoBone`], `ik/two_bone.rs`): the hinge angle from the
//! law of cosines for the shoulder-to-target distance, inside its limits, then the shoulder
//! swung onto the target inside its swing-twist limits (projected); the rest of the body is
//! kept. For a pose target the limb's own damped least-squares solve then turns the wrist
//! (and the shoulder's twist) toward the orientation, with the joints above the shoulder
//! still held. The caller refines the whole stack from that seed with the same solver and
//! keeps the answer only when it is better (`solver.rs`), so a re-seed never makes a solve
//! worse and runs only after a miss.
//!
//! The pole vectors tried are the current bend plane first (the smallest motion), then the
//! six world axis directions: the bend plane a limit-stuck limb needs is not the one it is
//! stuck in, and the axis directions span the planes about any shoulder-to-target line.

use glam::DVec3;

use super::task::{IkTask, TaskTarget};
use crate::ik::problem::IkProblem;
use crate::ik::{Dls, IkGoal, IkSolver, Movable, TwoBone, WithGoalTerms};
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// The pole vectors of the re-seeds, in the order tried: `None` keeps the bend plane.
pub(super) const POLES: [Option<DVec3>; 7] = [
    None,
    Some(DVec3::NEG_Y),
    Some(DVec3::Z),
    Some(DVec3::NEG_Z),
    Some(DVec3::X),
    Some(DVec3::NEG_X),
    Some(DVec3::Y),
];

/// Iteration budget of the limb's own orientation solve: 7 DOF from an analytic seed.
const LIMB_ITERATIONS: usize = 40;

/// The upper joint of compiled goal `g`'s limb in `p`: the nearest free or gimbal joint above
/// the effector that moves it, when the next joint below it that moves the effector is a
/// hinge at another point (the two-bone layout, `ik/two_bone.rs`).
pub(super) fn limb_root(p: &IkProblem, g: usize) -> Option<JointId> {
    let mut below: Option<usize> = None;
    let mut c = Some(p.goals[g].anchor);
    while let Some(i) = c {
        if p.moves_goal(i, g) {
            let j = &p.joints[i];
            if matches!(j.kind, JointKind::Free | JointKind::Gimbal { .. }) {
                let hinge = below.filter(|&h| {
                    matches!(p.joints[h].kind, JointKind::Hinge { .. })
                        && (p.frames[h].translation - p.frames[i].translation).length() > 1e-9
                });
                return hinge.map(|_| j.id);
            }
            below = Some(i);
        }
        c = p.joints[i].parent;
    }
    None
}

/// Re-seeds the limb from `upper` of `task` in `pose` (module docs) with the bend toward
/// `pole`; returns whether the pose changed (`false` when the limb has no two-bone layout
/// or the task no position).
pub(super) fn reseed_limb(
    skeleton: &Skeleton,
    pose: &mut Pose,
    task: &IkTask,
    upper: JointId,
    pole: Option<DVec3>,
) -> bool {
    let (position, orientation) = match task.target {
        TaskTarget::Position(p) => (p, None),
        TaskTarget::Pose {
            position,
            orientation,
        } => (position, Some(orientation)),
        TaskTarget::Orientation(_) | TaskTarget::LookAt { .. } => return false,
    };
    let limb = Movable::Chain { from: upper };
    let goal = IkGoal::position(task.effector, position)
        .with_tolerances(
            task.terms.position_tolerance,
            task.terms.orientation_tolerance,
        )
        .with_movable(limb);
    let two_bone = TwoBone {
        pole_world: pole,
        weight: 1.0,
    };
    // An error is a limb the two-bone solve cannot express: no re-seed (the pose is only
    // written by a solve that succeeds).
    if two_bone.solve(skeleton, pose, &[goal]).is_err() {
        return false;
    }
    if let Some(q) = orientation {
        let goal = IkGoal::pose(task.effector, position, q)
            .with_tolerances(
                task.terms.position_tolerance,
                task.terms.orientation_tolerance,
            )
            .with_movable(limb);
        let mut dls = Dls::default();
        dls.iterations.max_iterations = LIMB_ITERATIONS;
        dls.iterations.restarts = 0;
        let mut trial = pose.clone();
        if dls.solve(skeleton, &mut trial, &[goal]).is_ok() {
            *pose = trial;
        }
    }
    true
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::fk::WorldTransforms;
    use crate::skeleton::{JointDef, Limit, SkeletonBuilder, SwingTwist};

    /// A clavicle hinge, a free shoulder (cone and twist), a hinge elbow that bends one way
    /// only, a wrist hinge and a hand; `elbow` false leaves the elbow and the wrist out (the
    /// hand on the shoulder: no two-bone limb).
    fn arm(elbow: bool) -> Skeleton {
        let mut b = SkeletonBuilder::new("arm");
        let root = b.add_root("base", DVec3::ZERO).unwrap();
        let hinge = |axis| JointKind::Hinge { axis };
        let clav = b
            .add_joint(root, JointDef::new("clavicle", hinge(DVec3::Y), DVec3::Y))
            .unwrap();
        let cone = SwingTwist::cone(2.6).with_twist(-1.5, 1.5);
        let shoulder = JointDef::new("shoulder", JointKind::Free, DVec3::X * 0.2);
        let shoulder = b.add_joint(clav, shoulder.with_swing_twist(cone)).unwrap();
        let mut last = shoulder;
        if elbow {
            let def = JointDef::new("elbow", hinge(DVec3::X), DVec3::NEG_Y * 0.33)
                .with_limits(vec![Some(Limit::new(-2.6, 0.0))]);
            last = b.add_joint(last, def).unwrap();
        }
        if elbow {
            let wrist = JointDef::new("wrist", hinge(DVec3::Z), DVec3::NEG_Y * 0.26)
                .with_limits(vec![Some(Limit::new(-0.5, 0.5))]);
            last = b.add_joint(last, wrist).unwrap();
        }
        b.add_effector(last, "hand", DVec3::NEG_Y * 0.09).unwrap();
        b.build().unwrap()
    }

    fn problem(s: &Skeleton) -> IkProblem {
        let goal = IkGoal::position(s.find_point("hand").unwrap(), DVec3::ZERO);
        let mut p = IkProblem::new(s, &[goal]).unwrap();
        p.load(&Pose::rest(s)).unwrap();
        p
    }

    #[test]
    fn the_limb_is_the_free_joint_above_a_hinge() {
        let s = arm(true);
        assert_eq!(
            limb_root(&problem(&s), 0),
            Some(s.find("shoulder").unwrap())
        );
        // A free joint with no hinge below it is no two-bone limb.
        assert_eq!(limb_root(&problem(&arm(false)), 0), None);
    }

    #[test]
    fn a_reseed_puts_the_hand_on_a_reachable_target_inside_the_limits() {
        let s = arm(true);
        let hand = s.find_point("hand").unwrap();
        let shoulder = s.find("shoulder").unwrap();
        // In front of the shoulder, closer than the stretched arm: the elbow must bend.
        let target = DVec3::new(0.3, 1.0, 0.35);
        let task = IkTask::position(hand, target);
        for pole in POLES {
            let mut pose = Pose::rest(&s);
            assert!(reseed_limb(&s, &mut pose, &task, shoulder, pole));
            // The bend plane kept reaches the target exactly; another pole may push the
            // shoulder onto its cone, which clamps it. Every answer is inside the limits.
            let got = WorldTransforms::compute(&s, &pose).point(hand).translation;
            assert!(pole.is_some() || (got - target).length() < 1e-9, "{got}");
            assert!(pose.limit_violations(&s, 1e-9).is_empty(), "{pole:?}");
        }
        // An orientation-only task has nothing to re-seed.
        let turn = IkTask::orientation(hand, glam::DQuat::IDENTITY);
        assert!(!reseed_limb(&s, &mut Pose::rest(&s), &turn, shoulder, None));
    }
}

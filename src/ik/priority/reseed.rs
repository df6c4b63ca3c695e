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
//!
//! When the limb re-seeds do not do, the trunk is re-seeded: the movable joints above the
//! missed limbs' upper joints ([`trunk_of`]: on `humanoid.kin` the spine, chest, upper chest
//! and clavicles) at rest, then at uniform samples of their limits ([`draw_trunk`]: the
//! first of a few that puts every limb's target within the limb's reach from its upper
//! joint), and every limb the trunk carries re-seeded analytically, the poles in turn. The
//! misses this addresses (measured on the whole-body property's seeds, `tests/ik_whole_body.rs`)
//! are hands short by 1e-3 to 0.1 m with the chest, upper chest and clavicles on their
//! stops: a trunk twisted or bent where no arm motion reaches both targets.

use std::f64::consts::PI;

use glam::{DQuat, DVec3};

use super::task::{IkTask, TaskTarget};
use crate::fk::WorldTransforms;
use crate::ik::dls::{MuSchedule, Units};
use crate::ik::problem::IkProblem;
use crate::ik::rng::SplitMix64;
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
        // The wrist's orientation in radians, as the rest of the priority solver: weighted
        // by the reach, the whole-body sweep (tests/ik_whole_body.rs) met 998 of its first
        // 1000 seeds instead of 999.
        let units = Units {
            slides: true,
            orientation: false,
        };
        let solved = IkProblem::new(skeleton, &[goal])
            .and_then(|mut p| dls.solve_scheduled(&mut p, &mut trial, MuSchedule::DEFAULT, units));
        if solved.is_ok() {
            *pose = trial;
        }
    }
    true
}

/// The trunk above the limbs whose roots are `uppers`: every movable joint of `p` above one
/// of them (each once, in the problem's order, parents first). A limb re-seed holds these;
/// a trunk stuck on its stops (twisted or bent away from where both hands need it) holds
/// every limb out of reach at once, which no limb re-seed alone can leave.
pub(super) fn trunk_of(p: &IkProblem, uppers: &[JointId]) -> Vec<usize> {
    let mut on = vec![false; p.joints.len()];
    for &u in uppers {
        let Some(i) = p.joints.iter().position(|j| j.id == u) else {
            continue;
        };
        let mut c = p.joints[i].parent;
        while let Some(k) = c {
            on[k] |= p.joints[k].movable;
            c = p.joints[k].parent;
        }
    }
    (0..on.len()).filter(|&k| on[k]).collect()
}

/// The reach of compiled goal `g`'s limb from its upper joint `upper` (a chain index of
/// `p`): the sum of the segment lengths from `upper` down to the effector, read from the
/// loaded state's frames (a joint's distance from its parent does not depend on the pose).
pub(super) fn limb_reach(p: &IkProblem, g: usize, upper: JointId) -> f64 {
    let mut reach = p.goals[g].offset_local.length();
    let mut c = Some(p.goals[g].anchor);
    while let Some(i) = c {
        if p.joints[i].id == upper {
            break;
        }
        c = p.joints[i].parent;
        if let Some(k) = c {
            reach += (p.frames[i].translation - p.frames[k].translation).length();
        }
    }
    reach
}

/// Sets the trunk joints `trunk` (indices into `p`'s joints, [`trunk_of`]) of `pose` to the
/// rest pose clamped into their limits (`rng` `None`), or to a uniform sample of their limits
/// (plain coordinates uniform in their ranges, an unlimited angle in `[-π, π]`, an unlimited
/// length kept; free joints by
/// [`SwingTwist::sample`](crate::skeleton::SwingTwist::sample)): the same distribution a
/// random in-limit pose has, restricted to the few joints the limbs hang from.
pub(super) fn reseed_trunk(
    skeleton: &Skeleton,
    pose: &mut Pose,
    p: &IkProblem,
    trunk: &[usize],
    mut rng: Option<&mut SplitMix64>,
) {
    for &k in trunk {
        let j = skeleton.joint(p.joints[k].id);
        let angular = Pose::is_angular(skeleton, p.joints[k].id);
        for (c, coord) in j.coord_range().enumerate() {
            // An unlimited angle ranges over the circle; an unlimited length (a floating
            // root's translation) keeps its value.
            let range = j
                .limit(c)
                .map(|l| (l.lo, l.hi))
                .or(angular.then_some((-PI, PI)));
            if let Some((lo, hi)) = range {
                pose.coords_all_mut()[coord] = match &mut rng {
                    Some(r) => r.uniform(lo, hi),
                    None => 0.0f64.clamp(lo, hi),
                };
            }
        }
        if let (Some(slot), Some(st)) = (j.rot_slot(), j.swing_twist()) {
            pose.rotations_all_mut()[slot] = match &mut rng {
                Some(r) => st.sample([r.next_f64(), r.next_f64(), r.next_f64()]),
                None => DQuat::IDENTITY,
            };
        }
    }
}

/// Uniform trunk samples drawn per trunk re-seed ([`draw_trunk`]). Measured on the 1000
/// seeds of the whole-body property (`tests/ik_whole_body.rs`): 1 draw (a plain uniform
/// sample) solved 996, 16 and 64 draws 997; on seeds 1000..2000, 998 each.
const TRUNK_DRAWS: usize = 16;

/// A trunk re-seed of `seed`: of [`TRUNK_DRAWS`] uniform samples of the trunk's limits
/// ([`reseed_trunk`]), the first that puts the target of every limb in `carried` (task,
/// upper joint, [`limb_reach`]) within its reach from the upper joint, else the one that
/// misses it least. A trunk that leaves a target beyond its limb's reach cannot lead to an
/// answer, and the test costs one FK pass.
pub(super) fn draw_trunk(
    skeleton: &Skeleton,
    seed: &Pose,
    p: &IkProblem,
    (trunk, carried): (&[usize], &[(usize, JointId, f64)]),
    rng: &mut SplitMix64,
) -> Pose {
    let mut best = seed.clone();
    let mut least = f64::INFINITY;
    for _ in 0..TRUNK_DRAWS {
        let mut draw = seed.clone();
        reseed_trunk(skeleton, &mut draw, p, trunk, Some(rng));
        let world = WorldTransforms::compute(skeleton, &draw);
        let over = carried
            .iter()
            .map(|&(g, upper, reach)| {
                (p.goals[g].target - world.joint(upper).translation).length() - reach
            })
            .fold(f64::NEG_INFINITY, f64::max);
        if over < least {
            least = over;
            best = draw;
        }
        if least < 0.0 {
            break;
        }
    }
    best
}

#[cfg(test)]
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
    fn the_trunk_is_what_the_limb_hangs_from_and_its_reseeds_stay_inside_the_limits() {
        let s = arm(true);
        let p = problem(&s);
        let shoulder = s.find("shoulder").unwrap();
        let trunk = trunk_of(&p, &[shoulder]);
        let names: Vec<&str> = trunk
            .iter()
            .map(|&k| s.joint(p.joints[k].id).name())
            .collect();
        // The fixed base is no part of it.
        assert_eq!(names, ["clavicle"]);
        // The reach: upper arm, forearm and hand.
        assert!((limb_reach(&p, 0, shoulder) - 0.68).abs() < 1e-12);
        let clav = s.find("clavicle").unwrap();
        let mut pose = Pose::rest(&s);
        pose.set_coords(&s, clav, &[1.0]).unwrap();
        reseed_trunk(&s, &mut pose, &p, &trunk, None);
        assert_eq!(pose.coords(&s, clav), [0.0]);
        let mut rng = SplitMix64::new(7);
        let target = DVec3::new(0.3, 1.0, 0.35);
        let mut p = p;
        p.goals[0].target = target;
        let carried = [(0, shoulder, limb_reach(&p, 0, shoulder))];
        for _ in 0..20 {
            let drawn = draw_trunk(&s, &pose, &p, (&trunk, &carried), &mut rng);
            assert!(drawn.limit_violations(&s, 1e-12).is_empty());
            // Only the trunk moved.
            assert_eq!(drawn.rotations_all(), pose.rotations_all());
            let world = WorldTransforms::compute(&s, &drawn);
            let d = (target - world.joint(shoulder).translation).length();
            assert!(d <= carried[0].2, "{d}");
        }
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

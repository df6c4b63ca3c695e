//! Unit tests of [`super::PositionDls`] on a small leg (free hip, knee, ankle, sole).

use glam::{DQuat, DVec3};

use super::*;
use crate::skeleton::{EffectorId, JointDef, JointKind, Limit, SkeletonBuilder};

/// A leg: free hip, knee hinge (0..150°), ankle hinge (-45..30°), a sole ahead of the
/// ankle (so the ankle changes the hip-sole distance, as in the humanoid).
fn leg() -> Skeleton {
    let mut b = SkeletonBuilder::new("leg");
    let root = b.add_root("pelvis", DVec3::new(0.0, 1.0, 0.0)).unwrap();
    let hip = b
        .add_joint(root, JointDef::new("hip", JointKind::Free, DVec3::ZERO))
        .unwrap();
    let knee = JointDef::new(
        "knee",
        JointKind::Hinge { axis: DVec3::X },
        DVec3::new(0.0, -0.45, 0.0),
    )
    .with_limits(vec![Some(Limit::new(0.0, 2.6))]);
    let knee = b.add_joint(hip, knee).unwrap();
    let ankle = JointDef::new(
        "ankle",
        JointKind::Hinge { axis: DVec3::X },
        DVec3::new(0.0, -0.45, 0.0),
    )
    .with_limits(vec![Some(Limit::new(-0.8, 0.5))]);
    let ankle = b.add_joint(knee, ankle).unwrap();
    b.add_effector(ankle, "sole", DVec3::new(0.0, -0.08, 0.04))
        .unwrap();
    b.build().unwrap()
}

fn sole(s: &Skeleton) -> PointId {
    PointId::Effector(s.find_effector("sole").unwrap())
}

/// The leg with a bent knee and a slight hip swing: the interpolated pose of a frame.
fn animated(s: &Skeleton, knee: f64) -> Pose {
    let mut p = Pose::rest(s);
    p.set_rotation(s, s.find("hip").unwrap(), DQuat::from_rotation_x(-0.3))
        .unwrap();
    p.set_coords(s, s.find("knee").unwrap(), &[knee]).unwrap();
    p
}

fn goal(effector: PointId, target_world: DVec3) -> FrameGoal {
    FrameGoal::new(effector, target_world, 1.0)
}

/// Largest difference of any coordinate or rotation (rad or m).
fn q_distance(a: &Pose, b: &Pose) -> f64 {
    let coords = a
        .coords_all()
        .iter()
        .zip(b.coords_all())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let rots = a
        .rotations_all()
        .iter()
        .zip(b.rotations_all())
        .map(|(p, q)| p.angle_between(*q))
        .fold(0.0, f64::max);
    coords.max(rots)
}

#[test]
fn a_target_at_the_animated_position_keeps_the_animation() {
    let s = leg();
    let anim = animated(&s, 0.4);
    let at = WorldTransforms::compute(&s, &anim).position(sole(&s));
    let mut pose = anim.clone();
    let r = PositionDls::default()
        .solve_frame(&s, &mut pose, &[goal(sole(&s), at)])
        .unwrap();
    assert!(r.converged);
    assert!(q_distance(&pose, &anim) < 1e-9);
}

#[test]
fn the_solution_does_not_depend_on_the_warm_start() {
    let s = leg();
    let anim = animated(&s, 0.4);
    let at = WorldTransforms::compute(&s, &anim).position(sole(&s));
    let target = at + DVec3::new(0.03, 0.06, -0.04);
    // A fresh solver, and one whose previous frame had another target (its correction
    // is the warm start of this frame). The problem is not convex, so a start far away
    // may end in another local minimum; a neighbouring frame's does not.
    let mut fresh = anim.clone();
    let r1 = PositionDls::default()
        .solve_frame(&s, &mut fresh, &[goal(sole(&s), target)])
        .unwrap();
    let mut solver = PositionDls::default();
    let mut elsewhere = anim.clone();
    solver
        .solve_frame(
            &s,
            &mut elsewhere,
            &[goal(sole(&s), at + DVec3::new(0.06, 0.03, 0.02))],
        )
        .unwrap();
    let mut warm = anim.clone();
    let r2 = solver
        .solve_frame(&s, &mut warm, &[goal(sole(&s), target)])
        .unwrap();
    assert!(r1.converged && r2.converged, "{r1:?} {r2:?}");
    assert!(
        q_distance(&fresh, &warm) < 1e-4,
        "{:?} vs {:?}",
        fresh.coords_all(),
        warm.coords_all()
    );
    // And it is a least-change solution: the swivel about the hip-sole line stays near
    // the animated one, so the knee leaves the leg's plane (x = 0) by less than the
    // sole, which is moved 3 cm sideways.
    let knee = PointId::Joint(s.find("knee").unwrap());
    let knee_x = WorldTransforms::compute(&s, &fresh).position(knee).x;
    assert!(knee_x.abs() < 0.03, "knee x {knee_x}");
}

#[test]
fn a_straight_knee_is_bent_again_rather_than_the_ankle_forced() {
    let s = leg();
    // Knee straight at its limit, and the target 5 cm nearer the hip: the first-order
    // model sees no use for the knee there.
    let anim = animated(&s, 0.0);
    let w = WorldTransforms::compute(&s, &anim);
    let hip = w.position(PointId::Joint(s.find("hip").unwrap()));
    let at = w.position(sole(&s));
    let target = at + (hip - at).normalize() * 0.05;
    let mut pose = anim.clone();
    let r = PositionDls::default()
        .solve_frame(&s, &mut pose, &[goal(sole(&s), target)])
        .unwrap();
    assert!(r.converged, "{r:?}");
    let knee = pose.coords(&s, s.find("knee").unwrap())[0];
    let ankle = pose.coords(&s, s.find("ankle").unwrap())[0];
    assert!(knee > 0.3, "knee {knee}, ankle {ankle}");
    assert!(ankle.abs() < 0.2, "knee {knee}, ankle {ankle}");
    assert!(pose.limit_violations(&s, 1e-12).is_empty());
}

/// Frames of a knee bending steadily under a held sole: from the second frame on the warm
/// start adds the correction of the frame before, and each frame lands on the pose a cold
/// solve finds, in fewer iterations than the first; from the third on it extrapolates the
/// two corrections before (`2 c₁ − c₂`), off by their second difference only, and a frame
/// settles in a single step.
#[test]
fn a_warm_started_frame_lands_where_a_cold_solve_does_in_fewer_iterations() {
    let s = leg();
    let target = {
        let mut world = WorldTransforms::new(&s);
        crate::fk::forward(&s, &animated(&s, 0.6), &mut world);
        world.position(sole(&s)) + DVec3::new(0.0, 0.0, 0.02)
    };
    let mut warm = PositionDls::default();
    let mut iterations = Vec::new();
    for k in 0..20 {
        let anim = animated(&s, 0.6 + 0.004 * f64::from(k));
        let mut pose = anim.clone();
        let r = warm
            .solve_frame(&s, &mut pose, &[goal(sole(&s), target)])
            .unwrap();
        let mut cold = anim.clone();
        let c = PositionDls {
            warm_start: false,
            ..PositionDls::default()
        }
        .solve_frame(&s, &mut cold, &[goal(sole(&s), target)])
        .unwrap();
        assert!(r.converged && c.converged, "{r:?} {c:?}");
        assert!(q_distance(&pose, &cold) < 1e-4, "frame {k}");
        iterations.push(r.iterations);
    }
    assert!(
        iterations[1..].iter().all(|&i| i < iterations[0]),
        "{iterations:?}"
    );
    assert!(iterations[2..].iter().all(|&i| i == 1), "{iterations:?}");
}

/// A frame whose solve from the extrapolated start does not converge (a target out of
/// reach) is solved again from the previous correction alone, and that answer is the
/// frame's: bit for bit what a solver that never extrapolated returns from the same
/// previous frame.
#[test]
fn an_unconverged_extrapolated_solve_falls_back_to_the_previous_correction() {
    let s = leg();
    let reach = |z: f64| {
        let mut world = WorldTransforms::new(&s);
        crate::fk::forward(&s, &animated(&s, 0.6), &mut world);
        world.position(sole(&s)) + DVec3::new(0.0, 0.0, z)
    };
    let mut a = PositionDls::default();
    let mut b = PositionDls::default();
    for k in 0..3 {
        let anim = animated(&s, 0.6 + 0.004 * f64::from(k));
        for solver in [&mut a, &mut b] {
            let mut pose = anim.clone();
            let r = solver
                .solve_frame(&s, &mut pose, &[goal(sole(&s), reach(0.02))])
                .unwrap();
            assert!(r.converged, "frame {k}: {r:?}");
        }
    }
    assert_eq!(a.last_converged, (true, true));
    // `b` forgets the frame before the last: it can only start from the last correction.
    b.before_last = None;
    let anim = animated(&s, 0.612);
    let far = [goal(sole(&s), reach(1.5))];
    let (mut pa, mut pb) = (anim.clone(), anim.clone());
    let ra = a.solve_frame(&s, &mut pa, &far).unwrap();
    let rb = b.solve_frame(&s, &mut pb, &far).unwrap();
    assert!(!ra.converged && !rb.converged, "{ra:?} {rb:?}");
    assert_eq!(pa, pb);
    assert_eq!(ra.position_error.to_bits(), rb.position_error.to_bits());
    assert!(ra.iterations > rb.iterations, "{ra:?} {rb:?}");
}

#[test]
fn unknown_points_are_errors() {
    let s = leg();
    let mut pose = Pose::rest(&s);
    let bad = PointId::Effector(EffectorId::from_index(7));
    let e = PositionDls::default().solve_frame(&s, &mut pose, &[goal(bad, DVec3::ZERO)]);
    assert_eq!(e, Err(UnknownGoalPoint { index: 0 }));
}

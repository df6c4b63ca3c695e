//! `scripts/euler_vs_slerp.kin`: one gimbal joint interpolated per Euler angle and one free
//! joint interpolated by slerp, keyed with the same two orientations. Slerp turns about one
//! axis at constant angular speed along the short arc; the Euler path agrees at the keys
//! and leaves the arc in between.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::f64::consts::PI;
use std::path::Path;

use glam::{DQuat, DVec3};
use kinema::fk::WorldTransforms;
use kinema::model::Model;
use kinema::skeleton::PointId;

fn load() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/euler_vs_slerp.kin");
    let src = std::fs::read_to_string(&path).unwrap();
    let (model, _) = kinema::lang::eval_source(&path.display().to_string(), &src)
        .expect("euler_vs_slerp.kin evaluates");
    model
}

/// Angle between two rotations (rad), sign-blind.
fn angle(a: DQuat, b: DQuat) -> f64 {
    2.0 * a.dot(b).abs().min(1.0).acos()
}

#[test]
fn slerp_keeps_the_arc_and_euler_leaves_it() {
    let model = load();
    let anim = &model.animations[0];
    let s = model.skeleton(anim.skeleton).unwrap();
    let euler = PointId::Joint(s.find("euler_arm").unwrap());
    let free = PointId::Joint(s.find("slerp_arm").unwrap());
    let key = DQuat::from_rotation_z(PI / 2.0) * DQuat::from_rotation_x(PI / 2.0);
    // The key is a 120° turn about the diagonal.
    let (axis, total) = key.to_axis_angle();
    assert!((total - 2.0 * PI / 3.0).abs() < 1e-12);
    assert!(axis.distance(DVec3::ONE.normalize()) < 1e-12);

    let duration = *anim.times.last().unwrap();
    assert_eq!(duration, 2.0);
    assert_eq!(anim.frames.len(), 61);
    let mut widest_gap: f64 = 0.0;
    for (pose, &t) in anim.frames.iter().zip(&anim.times) {
        let w = WorldTransforms::compute(s, pose);
        let (qe, qs) = (w.rotation(euler), w.rotation(free));
        assert!((qs.length() - 1.0).abs() < 1e-12);
        // Slerp: the turn from the first key grows linearly with time (constant angular
        // speed) along the short arc (60° at mid-time, not 120° of the long way round), and
        // always about the key's axis.
        let expected = total * t / duration;
        assert!(
            (angle(DQuat::IDENTITY, qs) - expected).abs() < 1e-9,
            "slerp at t = {t}: {} vs {expected}",
            angle(DQuat::IDENTITY, qs)
        );
        if t > 0.0 {
            let (a, _) = qs.to_axis_angle();
            assert!(a.distance(axis) < 1e-9, "slerp axis at t = {t}: {a}");
        }
        widest_gap = widest_gap.max(angle(qe, qs));
    }
    // Both paths meet at the keys.
    let w0 = WorldTransforms::compute(s, &anim.frames[0]);
    let w1 = WorldTransforms::compute(s, anim.frames.last().unwrap());
    assert!(angle(w0.rotation(euler), DQuat::IDENTITY) < 1e-12);
    assert!(angle(w1.rotation(euler), key) < 1e-9);
    assert!(angle(w1.rotation(free), key) < 1e-9);

    // Euler: each angle is linear in time, so mid-way the angles are (45°, 0, 45°) and the
    // rotation Rz(45°) Rx(45°) is off the slerp arc.
    let mid = anim.times.iter().position(|&t| t == 1.0).unwrap();
    let coords = anim.frames[mid].coords(s, s.find("euler_arm").unwrap());
    for (c, e) in coords.iter().zip([PI / 4.0, 0.0, PI / 4.0]) {
        assert!((c - e).abs() < 1e-9, "Euler angles at mid-time: {coords:?}");
    }
    let wm = WorldTransforms::compute(s, &anim.frames[mid]);
    let (qe, qs) = (wm.rotation(euler), wm.rotation(free));
    let euler_mid = DQuat::from_rotation_z(PI / 4.0) * DQuat::from_rotation_x(PI / 4.0);
    assert!(angle(qe, euler_mid) < 1e-9);
    // It has turned farther than half the key's angle, about another axis.
    assert!(angle(DQuat::IDENTITY, qe) > total / 2.0 + 0.03);
    let (euler_axis, _) = qe.to_axis_angle();
    assert!(euler_axis.angle_between(axis) > 0.1, "{euler_axis}");
    assert!(angle(qe, qs) > 0.1, "mid-time gap {}", angle(qe, qs));
    assert!(widest_gap >= angle(qe, qs));
}

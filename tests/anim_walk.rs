//! End-to-end: a humanoid walk cycle whose feet slide when merely interpolated, and
//! stay put when pinned (issue 5's acceptance, in Rust until `scripts/walk.kin`
//! can say it).

#![allow(clippy::unwrap_used)]

use glam::DVec3;
use kinema::anim::{
    Clip, ClipBuilder, GimbalMode, IkTarget, IkTrack, Interpolation, PositionDls,
    RotationInterpolation, ScalarKey, bake, bake_plain,
};
use kinema::fk::WorldTransforms;
use kinema::pose::Pose;
use kinema::rigs::humanoid;
use kinema::skeleton::{PointId, Skeleton};

/// `cycles` walk cycles of 2 s: left stance on [2c, 2c + 1], right on [2c + 1, 2c + 2];
/// the pelvis moves forward (+Z) at 0.5 m/s.
fn walk(s: &Skeleton, cycles: usize) -> Clip {
    let mut b = ClipBuilder::new(s, "walk");
    let pelvis = s.find("pelvis").unwrap();
    let thigh = [s.find("thigh_l").unwrap(), s.find("thigh_r").unwrap()];
    let calf = [s.find("calf_l").unwrap(), s.find("calf_r").unwrap()];
    let lin = Interpolation::Linear;
    for k in 0..=2 * cycles {
        let t = k as f64;
        b.key_coord(pelvis, 1, ScalarKey::new(t, 0.9, lin)).unwrap();
        b.key_coord(pelvis, 2, ScalarKey::new(t, 0.5 * t, lin))
            .unwrap();
        // The bent knee (0.2 rad) tilts the leg by about 0.1 rad: a stance from
        // -0.4 to 0.2 sweeps the foot symmetrically under the hip.
        let (l, r) = if k % 2 == 0 { (-0.4, 0.2) } else { (0.2, -0.4) };
        b.key_coord(thigh[0], 0, ScalarKey::new(t, l, lin)).unwrap();
        b.key_coord(thigh[1], 0, ScalarKey::new(t, r, lin)).unwrap();
    }
    for c in 0..cycles {
        let t = 2.0 * c as f64;
        let bz = Interpolation::Bezier;
        for (dt, l, r) in [
            (0.0, 0.2, 0.2),
            (0.5, 0.2, 1.0),
            (1.0, 0.2, 0.2),
            (1.5, 1.0, 0.2),
        ] {
            b.key_coord(calf[0], 0, ScalarKey::new(t + dt, l, bz))
                .unwrap();
            b.key_coord(calf[1], 0, ScalarKey::new(t + dt, r, bz))
                .unwrap();
        }
    }
    let end = 2.0 * cycles as f64;
    b.key_coord(calf[0], 0, ScalarKey::new(end, 0.2, Interpolation::Bezier))
        .unwrap();
    b.key_coord(calf[1], 0, ScalarKey::new(end, 0.2, Interpolation::Bezier))
        .unwrap();
    b.build().unwrap()
}

fn foot_pins(s: &Skeleton, cycles: usize, blend_out: f64) -> Vec<IkTrack> {
    let feet = [
        PointId::Effector(s.find_effector("foot_l_sole").unwrap()),
        PointId::Effector(s.find_effector("foot_r_sole").unwrap()),
    ];
    let mut tracks = Vec::new();
    for c in 0..cycles {
        for (side, foot) in feet.iter().enumerate() {
            let t0 = 2.0 * c as f64 + side as f64;
            let track = IkTrack::new(s, *foot, t0, t0 + 1.0, IkTarget::Pin)
                .unwrap()
                .with_blend(s, 0.0, blend_out)
                .unwrap();
            tracks.push(track);
        }
    }
    tracks
}

#[test]
fn pinned_feet_do_not_slide_and_unpinned_ones_do() {
    let s = humanoid().unwrap();
    let clip = walk(&s, 2);
    let tracks = foot_pins(&s, 2, 0.2);
    let baked = bake(&s, &clip, 120.0, &tracks, &mut PositionDls::default()).unwrap();
    assert_eq!(baked.times.len(), 481);
    assert_eq!(*baked.times.last().unwrap(), 4.0);
    assert_eq!(baked.metrics.pins.len(), 4);
    for pin in &baked.metrics.pins {
        assert!(pin.measured.frames > 90, "{pin:?}");
        assert!(pin.drift_max <= 1e-4, "{pin:?}");
        assert!(pin.drift_max_without > 0.01, "{pin:?}");
    }
    assert_eq!(
        baked.metrics.solves.unconverged_frames, 0,
        "{:?}",
        baked.metrics.solves
    );
    // Joint limits hold in every frame.
    for f in &baked.frames {
        assert!(f.limit_violations(&s, 1e-9).is_empty());
    }
}

#[test]
fn no_frame_jumps_more_than_the_animation_moves_at_range_edges() {
    let s = humanoid().unwrap();
    let clip = walk(&s, 2);
    let tracks = foot_pins(&s, 2, 0.2);
    let baked = bake(&s, &clip, 120.0, &tracks, &mut PositionDls::default()).unwrap();
    let plain = bake_plain(&s, &clip, 120.0).unwrap();
    let feet: Vec<PointId> = tracks[..2].iter().map(IkTrack::effector).collect();
    let step = |frames: &[Pose], p: PointId| -> Vec<f64> {
        let pos: Vec<DVec3> = frames
            .iter()
            .map(|f| WorldTransforms::compute(&s, f).position(p))
            .collect();
        pos.windows(2).map(|w| w[0].distance(w[1])).collect()
    };
    for &foot in &feet {
        let own = step(&plain.frames, foot);
        let own_max = own.iter().copied().fold(0.0, f64::max);
        let solved = step(&baked.frames, foot);
        let worst = solved.iter().copied().fold(0.0, f64::max);
        assert!(
            worst <= own_max * 1.05 + 1e-9,
            "jump {worst} vs own motion {own_max}"
        );
    }
}

#[test]
fn a_hard_switch_off_pops_and_a_blend_does_not() {
    let s = humanoid().unwrap();
    let clip = walk(&s, 1);
    let foot = PointId::Effector(s.find_effector("foot_l_sole").unwrap());
    let hard = [IkTrack::new(&s, foot, 0.0, 0.8, IkTarget::Pin).unwrap()];
    let soft = [hard[0].clone().with_blend(&s, 0.0, 0.3).unwrap()];
    let steps = |frames: &[Pose]| -> Vec<DVec3> {
        let pos: Vec<DVec3> = frames
            .iter()
            .map(|f| WorldTransforms::compute(&s, f).position(foot))
            .collect();
        pos.windows(2).map(|w| w[1] - w[0]).collect()
    };
    let own = steps(&bake_plain(&s, &clip, 120.0).unwrap().frames);
    // Largest per-frame displacement beyond the animation's own.
    let jump = |tracks: &[IkTrack]| {
        let b = bake(&s, &clip, 120.0, tracks, &mut PositionDls::default()).unwrap();
        let solved = steps(&b.frames);
        solved
            .iter()
            .zip(&own)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0, f64::max)
    };
    let (hard_jump, soft_jump) = (jump(&hard), jump(&soft));
    assert!(hard_jump > 0.01, "hard {hard_jump}");
    assert!(
        hard_jump > 10.0 * soft_jump,
        "hard {hard_jump} soft {soft_jump}"
    );
}

#[test]
fn moving_target_is_followed_within_tolerance() {
    let s = humanoid().unwrap();
    let clip = walk(&s, 1);
    let hand = PointId::Effector(s.find_effector("hand_l_tip").unwrap());
    let rest = WorldTransforms::compute(&s, &clip.pose_at(0.5)).position(hand);
    let curve = |a: f64, b: f64| {
        kinema::anim::ScalarChannel::from_points(
            &[(0.5, a), (1.5, b)],
            Interpolation::CatmullRom,
            kinema::anim::Extrapolation::Clamp,
        )
        .unwrap()
    };
    let target = IkTarget::Curve {
        x: curve(rest.x, rest.x - 0.1),
        y: curve(rest.y + 0.1, rest.y + 0.2),
        z: curve(rest.z + 0.25, rest.z + 0.6),
    };
    let track = IkTrack::new(&s, hand, 0.5, 1.5, target)
        .unwrap()
        .with_blend(&s, 0.1, 0.1)
        .unwrap();
    let baked = bake(&s, &clip, 60.0, &[track], &mut PositionDls::default()).unwrap();
    let goal = &baked.metrics.goals[0];
    assert!(goal.measured.frames > 40);
    assert!(goal.error_max < 1e-4, "{goal:?}");
}

#[test]
fn partial_keys_hold_and_gimbal_modes_differ() {
    let s = humanoid().unwrap();
    let thigh = s.find("thigh_l").unwrap();
    let head = s.find("head").unwrap();
    let mut a = Pose::rest(&s);
    a.set_coords(&s, thigh, &[0.0, 1.4, 0.0]).unwrap();
    let mut b = Pose::rest(&s);
    b.set_coords(&s, thigh, &[1.4, 0.0, 1.4]).unwrap();
    b.set_rotation(&s, head, glam::DQuat::from_rotation_y(0.5))
        .unwrap();
    let build = |mode: GimbalMode| {
        let mut cb = ClipBuilder::new(&s, "c");
        cb.set_default_interpolation(Interpolation::Linear);
        cb.set_gimbal_mode(thigh, mode).unwrap();
        cb.key_pose(0.0, &a).unwrap();
        cb.key_joints(2.0, &b, &[thigh]).unwrap(); // head keyed at 0 only
        cb.build().unwrap()
    };
    let euler = build(GimbalMode::Euler);
    let rot = build(GimbalMode::Rotation(RotationInterpolation::Slerp));
    assert_eq!(euler.key_times(), &[0.0, 2.0]);
    for clip in [&euler, &rot] {
        let end = clip.pose_at(2.0);
        for (x, y) in end.coords(&s, thigh).iter().zip([1.4, 0.0, 1.4]) {
            assert!((x - y).abs() < 1e-9, "{x} vs {y}");
        }
        // The head was keyed only at 0 (identity): it holds that value.
        assert!(
            clip.pose_at(1.0)
                .rotation(&s, head)
                .angle_between(glam::DQuat::IDENTITY)
                < 1e-12
        );
    }
    let mid_e = euler.pose_at(1.0).coords(&s, thigh).to_vec();
    let mid_r = rot.pose_at(1.0).coords(&s, thigh).to_vec();
    assert!((mid_e[0] - 0.7).abs() < 1e-12);
    let diff: f64 = mid_e.iter().zip(&mid_r).map(|(x, y)| (x - y).abs()).sum();
    assert!(diff > 0.05, "Euler {mid_e:?} vs rotation {mid_r:?}");
    // Mismatched pose: a typed error, not a panic.
    let other = kinema::rigs::hinge_chain(3, 0.1).unwrap();
    let mut wrong = Pose::rest(&other);
    assert!(euler.sample(0.5, &mut wrong).is_err());
}

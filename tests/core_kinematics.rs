//! End-to-end checks of the kinematics core: FK against closed forms, joint types against
//! their hinge decompositions, Jacobian axes against finite differences, q round trips and
//! every invalid definition.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::{DQuat, DVec3};
use kinema::fk::{DofKind, WorldTransforms, dof_axes, forward, point_jacobian_column};
use kinema::math::{EulerOrder, quat_angle_between};
use kinema::pose::{Pose, QKind, q_layout};
use kinema::skeleton::{
    DraftId, JointDef, JointId, JointKind, Limit, MAX_JOINT_DOF, PointId, Skeleton,
    SkeletonBuilder, SkeletonError,
};
use proptest::prelude::*;

fn hinge(axis: DVec3) -> JointKind {
    JointKind::Hinge { axis }
}

fn planar3(lengths: [f64; 3]) -> Skeleton {
    let mut b = SkeletonBuilder::new("planar");
    let root = b.add_root("base", DVec3::ZERO).unwrap();
    let j1 = b
        .add_joint(root, JointDef::new("j1", hinge(DVec3::Z), DVec3::ZERO))
        .unwrap();
    let j2 = b
        .add_joint(
            j1,
            JointDef::new("j2", hinge(DVec3::Z), DVec3::X * lengths[0]),
        )
        .unwrap();
    let j3 = b
        .add_joint(
            j2,
            JointDef::new("j3", hinge(DVec3::Z), DVec3::X * lengths[1]),
        )
        .unwrap();
    b.add_effector(j3, "tip", DVec3::X * lengths[2]).unwrap();
    b.build().unwrap()
}

proptest! {
    #[test]
    fn planar_chain_matches_closed_form(t1 in -3.2f64..3.2, t2 in -3.2f64..3.2, t3 in -3.2f64..3.2,
                                         l1 in 0.1f64..2.0, l2 in 0.1f64..2.0, l3 in 0.1f64..2.0) {
        let s = planar3([l1, l2, l3]);
        let mut pose = Pose::rest(&s);
        for (name, t) in [("j1", t1), ("j2", t2), ("j3", t3)] {
            pose.set_coords(&s, s.find(name).unwrap(), &[t]).unwrap();
        }
        let w = WorldTransforms::compute(&s, &pose);
        let tip = w.position(s.find_point("tip").unwrap());
        let x = l1 * t1.cos() + l2 * (t1 + t2).cos() + l3 * (t1 + t2 + t3).cos();
        let y = l1 * t1.sin() + l2 * (t1 + t2).sin() + l3 * (t1 + t2 + t3).sin();
        prop_assert!((tip - DVec3::new(x, y, 0.0)).length() < 1e-12);
    }

    #[test]
    fn universal_equals_two_hinges(a in -3.0f64..3.0, b in -3.0f64..3.0) {
        let (a1, a2) = (DVec3::new(1.0, 1.0, 0.0).normalize(), DVec3::Z);
        let mut sb = SkeletonBuilder::new("u");
        let r = sb.add_root("r", DVec3::ZERO).unwrap();
        let u = sb.add_joint(r, JointDef::new("u", JointKind::Universal { axis1: a1, axis2: a2 }, DVec3::Y)).unwrap();
        sb.add_effector(u, "e", DVec3::new(0.3, 0.2, 0.1)).unwrap();
        let su = sb.build().unwrap();
        let mut hb = SkeletonBuilder::new("h");
        let r = hb.add_root("r", DVec3::ZERO).unwrap();
        let h1 = hb.add_joint(r, JointDef::new("h1", hinge(a1), DVec3::Y)).unwrap();
        let h2 = hb.add_joint(h1, JointDef::new("h2", hinge(a2), DVec3::ZERO)).unwrap();
        hb.add_effector(h2, "e", DVec3::new(0.3, 0.2, 0.1)).unwrap();
        let sh = hb.build().unwrap();
        let pu = Pose::from_q(&su, &[0., 0., 0., 0., 0., 0., a, b]).unwrap();
        let ph = Pose::from_q(&sh, &[0., 0., 0., 0., 0., 0., a, b]).unwrap();
        let wu = WorldTransforms::compute(&su, &pu).effector(su.find_effector("e").unwrap());
        let wh = WorldTransforms::compute(&sh, &ph).effector(sh.find_effector("e").unwrap());
        prop_assert!(wu.abs_diff_eq(wh, 1e-12));
    }

    #[test]
    fn gimbal_equals_three_hinges(o in 0usize..6, a in -3.0f64..3.0, b in -3.0f64..3.0, c in -3.0f64..3.0) {
        let order = EulerOrder::ALL[o];
        let axes = order.axes().map(|k| [DVec3::X, DVec3::Y, DVec3::Z][k]);
        let mut gb = SkeletonBuilder::new("g");
        let r = gb.add_root("r", DVec3::ZERO).unwrap();
        let g = gb.add_joint(r, JointDef::new("g", JointKind::Gimbal { order }, DVec3::Y)).unwrap();
        gb.add_effector(g, "e", DVec3::new(0.3, 0.2, 0.1)).unwrap();
        let sg = gb.build().unwrap();
        // Extrinsic order i, j, k = intrinsic k, j, i: a chain of hinges about k, then j, then i.
        let mut hb = SkeletonBuilder::new("h");
        let r = hb.add_root("r", DVec3::ZERO).unwrap();
        let h3 = hb.add_joint(r, JointDef::new("h3", hinge(axes[2]), DVec3::Y)).unwrap();
        let h2 = hb.add_joint(h3, JointDef::new("h2", hinge(axes[1]), DVec3::ZERO)).unwrap();
        let h1 = hb.add_joint(h2, JointDef::new("h1", hinge(axes[0]), DVec3::ZERO)).unwrap();
        hb.add_effector(h1, "e", DVec3::new(0.3, 0.2, 0.1)).unwrap();
        let sh = hb.build().unwrap();
        let pg = Pose::from_q(&sg, &[0., 0., 0., 0., 0., 0., a, b, c]).unwrap();
        let ph = Pose::from_q(&sh, &[0., 0., 0., 0., 0., 0., c, b, a]).unwrap();
        let wg = WorldTransforms::compute(&sg, &pg).effector(sg.find_effector("e").unwrap());
        let wh = WorldTransforms::compute(&sh, &ph).effector(sh.find_effector("e").unwrap());
        prop_assert!(wg.abs_diff_eq(wh, 1e-12));
    }
}

#[test]
fn translational_joints_move_along_their_axes() {
    let mut b = SkeletonBuilder::new("t");
    let r = b.add_root("r", DVec3::new(0.0, 1.0, 0.0)).unwrap();
    let axes = [
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(-1.0, 1.0, 0.0),
        DVec3::Z,
    ];
    let t = b
        .add_joint(
            r,
            JointDef::new("t", JointKind::translational(&axes), DVec3::X),
        )
        .unwrap();
    b.add_effector(t, "e", DVec3::ZERO).unwrap();
    let s = b.build().unwrap();
    let mut pose = Pose::rest(&s);
    pose.set_coords(&s, s.find("t").unwrap(), &[0.5, -0.25, 2.0])
        .unwrap();
    let p = WorldTransforms::compute(&s, &pose).position(s.find_point("e").unwrap());
    let expect = DVec3::new(1.0, 1.0, 0.0)
        + 0.5 * axes[0].normalize()
        + -0.25 * axes[1].normalize()
        + 2.0 * DVec3::Z;
    assert!((p - expect).length() < 1e-12, "{p} vs {expect}");
}

#[test]
fn root_dofs_act_as_documented() {
    // Root: L = T(offset) R(rest) T(p) R(q): position then orientation.
    let mut b = SkeletonBuilder::new("r");
    let rest = DQuat::from_rotation_y(0.5);
    let r = b
        .add_root_def(
            JointDef::new("pelvis", JointKind::Root, DVec3::new(0.0, 1.0, 0.0)).with_rest(rest),
        )
        .unwrap();
    b.add_effector(r, "front", DVec3::Z).unwrap();
    let s = b.build().unwrap();
    let mut pose = Pose::rest(&s);
    let orient = DQuat::from_rotation_x(0.7);
    pose.set_coords(&s, JointId::ROOT, &[0.1, 0.2, 0.3])
        .unwrap();
    pose.set_rotation(&s, JointId::ROOT, orient).unwrap();
    let w = WorldTransforms::compute(&s, &pose);
    let root = w.joint(JointId::ROOT);
    let expect_pos = DVec3::new(0.0, 1.0, 0.0) + rest * DVec3::new(0.1, 0.2, 0.3);
    assert!((root.translation - expect_pos).length() < 1e-12);
    let front = w.position(s.find_point("front").unwrap());
    assert!((front - (expect_pos + rest * orient * DVec3::Z)).length() < 1e-12);
    assert!(quat_angle_between(w.rotation(PointId::Joint(JointId::ROOT)), rest * orient) < 1e-12);
    let q = pose.to_q(&s);
    assert_eq!(&q[..3], &[0.1, 0.2, 0.3]);
    assert!((DVec3::from_slice(&q[3..6]) - DVec3::X * 0.7).length() < 1e-12);
}

/// A skeleton with every joint kind, rest rotations and effectors.
fn every_kind() -> Skeleton {
    let mut b = SkeletonBuilder::new("all");
    let r = b
        .add_root_def(
            JointDef::new("root", JointKind::Root, DVec3::new(0.1, 1.0, -0.2))
                .with_rest(DQuat::from_rotation_z(0.2)),
        )
        .unwrap();
    let g = b
        .add_joint(
            r,
            JointDef::new(
                "spine",
                JointKind::Gimbal {
                    order: EulerOrder::ZXY,
                },
                DVec3::new(0.0, 0.1, 0.0),
            ),
        )
        .unwrap();
    let f = b
        .add_joint(
            g,
            JointDef::new("shoulder", JointKind::Free, DVec3::new(0.2, 0.4, 0.0))
                .with_rest(DQuat::from_rotation_x(0.3)),
        )
        .unwrap();
    let h = b
        .add_joint(
            f,
            JointDef::new(
                "elbow",
                hinge(DVec3::new(1.0, 0.2, 0.0)),
                DVec3::new(0.0, -0.3, 0.0),
            ),
        )
        .unwrap();
    let u = b
        .add_joint(
            h,
            JointDef::new(
                "wrist",
                JointKind::Universal {
                    axis1: DVec3::X,
                    axis2: DVec3::Z,
                },
                DVec3::new(0.0, -0.25, 0.0),
            ),
        )
        .unwrap();
    let t = b
        .add_joint(
            u,
            JointDef::new(
                "slide",
                JointKind::translational(&[DVec3::Y, DVec3::X]),
                DVec3::new(0.0, -0.05, 0.0),
            ),
        )
        .unwrap();
    b.add_effector(t, "hand", DVec3::new(0.02, -0.08, 0.01))
        .unwrap();
    b.build().unwrap()
}

#[test]
fn jacobian_axes_match_finite_differences() {
    let s = every_kind();
    let hand = s.find_point("hand").unwrap();
    let q: Vec<f64> = (0..s.q_len())
        .map(|i| 0.3 * ((i as f64) * 1.7).sin() + 0.1)
        .collect();
    let pose = Pose::from_q(&s, &q).unwrap();
    let w = WorldTransforms::compute(&s, &pose);
    let p0 = w.position(hand);
    let r0 = w.rotation(hand);
    let mut axes = [kinema::fk::DofAxis {
        kind: DofKind::Rotation,
        axis_world: DVec3::ZERO,
        origin_world: DVec3::ZERO,
    }; MAX_JOINT_DOF];
    let h = 1e-6;
    for id in s.joint_ids() {
        let n = dof_axes(&s, &pose, &w, id, &mut axes);
        let q0 = s.joint(id).q_range().start;
        for (k, axis) in axes.iter().take(n).enumerate() {
            let mut dq = vec![0.0; s.q_len()];
            dq[q0 + k] = h;
            let mut plus = pose.clone();
            plus.apply_tangent_step(&s, &dq, 1.0);
            let mut minus = pose.clone();
            minus.apply_tangent_step(&s, &dq, -1.0);
            let wp = WorldTransforms::compute(&s, &plus);
            let wm = WorldTransforms::compute(&s, &minus);
            let fd = (wp.position(hand) - wm.position(hand)) / (2.0 * h);
            let col = point_jacobian_column(axis, p0);
            assert!(
                (fd - col).length() < 1e-6,
                "{} dof {k}: fd {fd} vs {col}",
                s.joint(id).name()
            );
            // Angular part: the rotation vector of R0^-1 R(q+h) in world = axis * h.
            let dr = wp.rotation(hand) * r0.conjugate();
            let omega = kinema::math::rotvec_log(dr) / h;
            let expect = if axis.kind == DofKind::Rotation {
                axis.axis_world
            } else {
                DVec3::ZERO
            };
            assert!(
                (omega - expect).length() < 1e-5,
                "{} dof {k}: omega {omega} vs {expect}",
                s.joint(id).name()
            );
        }
    }
}

#[test]
fn q_round_trip_and_layout() {
    let s = every_kind();
    let q: Vec<f64> = (0..s.q_len())
        .map(|i| 0.5 * ((i as f64) * 0.9).cos())
        .collect();
    let pose = Pose::from_q(&s, &q).unwrap();
    let back = pose.to_q(&s);
    for (a, b) in q.iter().zip(&back) {
        assert!((a - b).abs() < 1e-12);
    }
    let layout = q_layout(&s);
    assert_eq!(layout.len(), s.q_len());
    assert_eq!(s.q_len(), 6 + 3 + 3 + 1 + 2 + 2);
    let labels: Vec<&str> = layout.iter().map(|e| e.label.as_str()).collect();
    assert_eq!(
        labels,
        [
            "root.tx",
            "root.ty",
            "root.tz",
            "root.rx",
            "root.ry",
            "root.rz",
            "spine.rz",
            "spine.rx",
            "spine.ry",
            "shoulder.rx",
            "shoulder.ry",
            "shoulder.rz",
            "elbow.angle",
            "wrist.a1",
            "wrist.a2",
            "slide.ty",
            "slide.tx"
        ]
    );
    assert_eq!(layout[0].kind, QKind::Length);
    assert_eq!(layout[4].kind, QKind::RotationVector);
    assert_eq!(layout[12].kind, QKind::Angle);
    assert!(Pose::from_q(&s, &q[1..]).is_err());
    let mut bad = q.clone();
    bad[3] = f64::NAN;
    assert!(matches!(
        Pose::from_q(&s, &bad),
        Err(SkeletonError::NonFinite { .. })
    ));
}

#[test]
fn limits_clamp_and_report() {
    let mut b = SkeletonBuilder::new("l");
    let r = b.add_root("r", DVec3::ZERO).unwrap();
    b.add_joint(
        r,
        JointDef::new("knee", hinge(DVec3::X), DVec3::Y)
            .with_limits(vec![Some(Limit::new(0.0, 2.6))]),
    )
    .unwrap();
    let s = b.build().unwrap();
    let knee = s.find("knee").unwrap();
    let mut pose = Pose::rest(&s);
    pose.set_coords(&s, knee, &[3.0]).unwrap();
    let v = pose.limit_violations(&s, 1e-9);
    assert_eq!(v.len(), 1);
    assert_eq!(v[0].joint, knee);
    pose.clamp_to_limits(&s);
    assert_eq!(pose.coords(&s, knee), &[2.6]);
    assert!(pose.limit_violations(&s, 0.0).is_empty());
}

#[test]
fn every_invalid_definition_has_its_own_error() {
    let fresh = || {
        let mut b = SkeletonBuilder::new("bad");
        let r = b.add_root("root", DVec3::ZERO).unwrap();
        (b, r)
    };
    let try_add = |def: JointDef| {
        let (mut b, r) = fresh();
        b.add_joint(r, def).unwrap_err()
    };
    let is = |e: SkeletonError, f: fn(&SkeletonError) -> bool| assert!(f(&e), "{e:?}");
    is(
        try_add(JointDef::new("h", hinge(DVec3::ZERO), DVec3::ZERO)),
        |e| matches!(e, SkeletonError::ZeroAxis { .. }),
    );
    is(
        try_add(JointDef::new(
            "u",
            JointKind::Universal {
                axis1: DVec3::X,
                axis2: DVec3::new(1.0, 1.0, 0.0),
            },
            DVec3::ZERO,
        )),
        |e| matches!(e, SkeletonError::NotPerpendicular { .. }),
    );
    is(
        try_add(JointDef::new(
            "t",
            JointKind::translational(&[]),
            DVec3::ZERO,
        )),
        |e| matches!(e, SkeletonError::AxisCount { .. }),
    );
    is(
        try_add(JointDef::new(
            "t",
            JointKind::translational(&[DVec3::X, DVec3::new(1.0, 0.1, 0.0)]),
            DVec3::ZERO,
        )),
        |e| matches!(e, SkeletonError::NotPerpendicular { .. }),
    );
    is(
        try_add(
            JointDef::new("h", hinge(DVec3::X), DVec3::ZERO)
                .with_limits(vec![Some(Limit::new(1.0, -1.0))]),
        ),
        |e| matches!(e, SkeletonError::LimitOrder { .. }),
    );
    is(
        try_add(JointDef::new("h", hinge(DVec3::X), DVec3::ZERO).with_limits(vec![None, None])),
        |e| matches!(e, SkeletonError::LimitCount { .. }),
    );
    is(
        try_add(JointDef::new("f", JointKind::Free, DVec3::ZERO).with_limits(vec![None])),
        |e| matches!(e, SkeletonError::LimitCount { .. }),
    );
    is(
        try_add(JointDef::new(
            "h",
            hinge(DVec3::X),
            DVec3::new(f64::NAN, 0.0, 0.0),
        )),
        |e| matches!(e, SkeletonError::NonFinite { .. }),
    );
    is(
        try_add(JointDef::new(
            "h",
            hinge(DVec3::new(f64::INFINITY, 0.0, 0.0)),
            DVec3::ZERO,
        )),
        |e| matches!(e, SkeletonError::NonFinite { .. }),
    );
    is(
        try_add(
            JointDef::new("h", hinge(DVec3::X), DVec3::ZERO)
                .with_limits(vec![Some(Limit::new(f64::NAN, 1.0))]),
        ),
        |e| matches!(e, SkeletonError::NonFinite { .. }),
    );
    is(
        try_add(
            JointDef::new("h", hinge(DVec3::X), DVec3::ZERO)
                .with_rest(DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)),
        ),
        |e| matches!(e, SkeletonError::ZeroRotation { .. }),
    );
    is(
        try_add(JointDef::new("root", hinge(DVec3::X), DVec3::ZERO)),
        |e| matches!(e, SkeletonError::DuplicateName { .. }),
    );
    is(
        try_add(JointDef::new("bad name", hinge(DVec3::X), DVec3::ZERO)),
        |e| matches!(e, SkeletonError::InvalidName { .. }),
    );
    is(
        try_add(JointDef::new("r2", JointKind::Root, DVec3::ZERO)),
        |e| matches!(e, SkeletonError::RootKindBelowRoot { .. }),
    );
    let (mut b, _) = fresh();
    is(b.add_root("again", DVec3::ZERO).unwrap_err(), |e| {
        matches!(e, SkeletonError::SecondRoot { .. })
    });
    let (mut b, _) = fresh();
    is(
        b.add_joint(
            DraftIdHack::foreign(),
            JointDef::new("x", hinge(DVec3::X), DVec3::ZERO),
        )
        .unwrap_err(),
        |e| matches!(e, SkeletonError::UnknownParent { .. }),
    );
    is(SkeletonBuilder::new("empty").build().unwrap_err(), |e| {
        matches!(e, SkeletonError::NoRoot { .. })
    });
    let s = every_kind();
    match s.find("elbw") {
        Err(SkeletonError::UnknownName { suggestions, .. }) => {
            assert_eq!(suggestions, vec!["elbow"])
        }
        other => panic!("{other:?}"),
    }
    let mut pose = Pose::rest(&s);
    is(
        pose.set_rotation(&s, s.find("elbow").unwrap(), DQuat::IDENTITY)
            .unwrap_err(),
        |e| matches!(e, SkeletonError::NoRotation { .. }),
    );
    is(
        pose.set_coords(&s, s.find("elbow").unwrap(), &[1.0, 2.0])
            .unwrap_err(),
        |e| matches!(e, SkeletonError::WrongLength { .. }),
    );
}

/// A draft handle that no builder issued, made by building a bigger builder.
struct DraftIdHack;
impl DraftIdHack {
    fn foreign() -> DraftId {
        let mut b = SkeletonBuilder::new("other");
        let mut last = b.add_root("r", DVec3::ZERO).unwrap();
        for i in 0..5 {
            last = b
                .add_joint(
                    last,
                    JointDef::new(format!("j{i}"), hinge(DVec3::X), DVec3::ZERO),
                )
                .unwrap();
        }
        last
    }
}

#[test]
fn deep_chain_builds_and_runs() {
    let mut b = SkeletonBuilder::new("deep");
    let mut last = b.add_root("r", DVec3::ZERO).unwrap();
    for i in 0..5000 {
        last = b
            .add_joint(
                last,
                JointDef::new(format!("j{i}"), hinge(DVec3::Z), DVec3::X * 0.001),
            )
            .unwrap();
    }
    let s = b.build().unwrap();
    let w = WorldTransforms::compute(&s, &Pose::rest(&s));
    assert!((w.joint(JointId::from_index(5000)).translation.x - 5.0).abs() < 1e-9);
    assert_eq!(s.joint(JointId::from_index(5000)).depth(), 5000);
    let mut buf = WorldTransforms::new(&s);
    forward(&s, &Pose::rest(&s), &mut buf);
    assert_eq!(buf, w);
}

#[test]
fn depth_first_order_as_declared() {
    let mut b = SkeletonBuilder::new("tree");
    let r = b.add_root("r", DVec3::ZERO).unwrap();
    let a = b
        .add_joint(r, JointDef::new("a", hinge(DVec3::X), DVec3::X))
        .unwrap();
    let c = b
        .add_joint(r, JointDef::new("c", hinge(DVec3::X), DVec3::Y))
        .unwrap();
    b.add_joint(a, JointDef::new("b", hinge(DVec3::X), DVec3::Z))
        .unwrap();
    b.add_joint(c, JointDef::new("d", hinge(DVec3::X), DVec3::Z))
        .unwrap();
    let s = b.build().unwrap();
    let names: Vec<&str> = s.joints().iter().map(|j| j.name()).collect();
    assert_eq!(names, ["r", "a", "b", "c", "d"]);
    for (i, j) in s.joints().iter().enumerate() {
        if let Some(p) = j.parent() {
            assert!(p.index() < i);
        }
    }
    assert_eq!(
        s.children(JointId::ROOT),
        &[JointId::from_index(1), JointId::from_index(3)]
    );
}

#[test]
fn ancestors_are_the_joints_on_the_path_to_the_root() {
    let s = kinema::rigs::humanoid().unwrap();
    let id = |n: &str| s.find(n).unwrap();
    let hand = id("hand_l");
    assert!(s.is_ancestor_or_self(hand, hand));
    assert!(s.is_ancestor_or_self(id("chest"), hand));
    assert!(s.is_ancestor_or_self(JointId::ROOT, hand));
    // Another branch, a descendant, a later sibling's subtree.
    assert!(!s.is_ancestor_or_self(id("thigh_l"), hand));
    assert!(!s.is_ancestor_or_self(hand, id("chest")));
    assert!(!s.is_ancestor_or_self(id("hand_r"), hand));
    // Declared earlier than the joint, on another arm: the walk passes it by.
    assert!(!s.is_ancestor_or_self(hand, id("hand_r")));
}

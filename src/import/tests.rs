//! The import's program evaluates back to the imported frames; reduction keeps what moves;
//! malformed takes are errors (moved here from the old `cli/kin_emit.rs` with the writer).

use glam::{DQuat, DVec3};

use super::*;
use crate::export::{Imported, ImportedAnimation, Interpolation};
use crate::fk::WorldTransforms;
use crate::math::EulerOrder;
use crate::model::SkeletonIndex;
use crate::pose::Pose;
use crate::skeleton::{JointDef, JointKind, Limit, Skeleton, SkeletonBuilder};

fn kin_source(
    imp: &Imported,
    reduce: Option<f64>,
) -> Result<(String, ImportSummary), ImportEmitError> {
    imported_text(imp, "t.bvh", reduce)
}
/// A skeleton with every joint kind, a rotated root, unusual axes, limits and names
/// that are not identifiers.
fn rig() -> Skeleton {
    let mut b = SkeletonBuilder::new("my-rig");
    let root = b
        .add_root_def(
            JointDef::new("Hips", JointKind::Root, DVec3::new(0.1, 0.9, -0.2))
                .with_rest(DQuat::from_rotation_x(-0.5)),
        )
        .unwrap();
    let mut add = |parent, def| b.add_joint(parent, def).unwrap();
    let gimbal = JointKind::Gimbal {
        order: EulerOrder::ZXY,
    };
    let g = add(
        root,
        JointDef::new("Bone-1", gimbal, DVec3::new(0.0, 0.2, 0.0)),
    );
    let hinge = JointKind::Hinge {
        axis: DVec3::new(0.6, 0.8, 0.0),
    };
    let knee = JointDef::new("1knee", hinge, DVec3::new(0.0, 0.3, 0.1))
        .with_rest(DQuat::from_rotation_y(0.3))
        .with_limits(vec![Some(Limit::new(-1.0, 2.0))]);
    let h = add(g, knee);
    let universal = JointKind::Universal {
        axis1: -DVec3::Z,
        axis2: DVec3::Y,
    };
    let u = add(
        h,
        JointDef::new("wrist", universal, DVec3::new(0.0, 0.25, 0.0)),
    );
    let slide = JointKind::translational(&[DVec3::X, DVec3::Z]);
    let t = add(u, JointDef::new("slide", slide, DVec3::ZERO));
    let f = add(
        t,
        JointDef::new("ball", JointKind::Free, DVec3::new(0.0, 0.1, 0.0)),
    );
    b.add_effector(f, "tip-end", DVec3::new(0.0, 0.05, 0.0))
        .unwrap();
    b.add_joint(
        root,
        JointDef::new("still", JointKind::Free, DVec3::new(0.2, 0.0, 0.0)),
    )
    .unwrap();
    b.build().unwrap()
}

fn frame(s: &Skeleton, k: usize) -> Pose {
    let mut p = Pose::rest(s);
    let x = k as f64;
    for id in s.joint_ids() {
        let j = s.joint(id);
        if j.name() == "still" {
            continue;
        }
        let n = j.kind().coord_count();
        let c: Vec<f64> = (0..n)
            .map(|i| 0.3 * (x + i as f64).sin() + 0.01 * x)
            .collect();
        p.set_coords(s, id, &c).unwrap();
        if j.kind().has_rotation() {
            let q = DQuat::from_rotation_y(0.4 * x) * DQuat::from_rotation_z(-0.2 * x);
            p.set_rotation(s, id, q).unwrap();
        }
    }
    p
}

fn imported(interpolation: Interpolation) -> Imported {
    let s = rig();
    let frames: Vec<Pose> = (0..6).map(|k| frame(&s, k)).collect();
    Imported {
        animations: vec![ImportedAnimation {
            name: "take 1".into(),
            skeleton: SkeletonIndex(0),
            fps: 5.0,
            times: (0..6).map(|k| k as f64 / 5.0).collect(),
            frames,
            interpolation,
            joint_interpolation: Vec::new(),
            source: None,
        }],
        skeletons: vec![s],
        notes: vec!["`1knee` was guessed\nover two lines".into()],
        ..Imported::default()
    }
}

fn points(s: &Skeleton, p: &Pose) -> Vec<DVec3> {
    let w = WorldTransforms::compute(s, p);
    w.joints()
        .iter()
        .chain(w.effectors())
        .map(|m| m.translation)
        .collect()
}

#[test]
fn the_script_checks_and_evaluates_to_the_imported_frames() {
    for interpolation in [Interpolation::Linear, Interpolation::Step] {
        let imp = imported(interpolation);
        let (src, summary) = kin_source(&imp, None).unwrap();
        assert_eq!(summary.keys, 6);
        let text = crate::lang::format_source(&src).unwrap();
        assert!(text.contains("// Named `Bone-1` in the file."), "{text}");
        assert!(
            text.contains("// `1knee` was guessed over two lines"),
            "{text}"
        );
        assert!(text.contains("limits(-1rad..2rad)"), "{text}");
        assert!(
            !text.contains("still ="),
            "an unmoved joint is not keyed: {text}"
        );
        let (model, _) = crate::lang::eval_source("t.kin", &text).unwrap();
        let s = &imp.skeletons[0];
        let back = &model.animations[0];
        let t = &model.skeletons[0];
        assert_eq!(back.name, "take_1");
        assert_eq!(back.frames.len(), 6);
        for (k, f) in imp.animations[0].frames.iter().enumerate() {
            let err = points(s, f)
                .iter()
                .zip(points(t, &back.frames[k]))
                .map(|(a, b)| (*a - b).length())
                .fold(0.0, f64::max);
            assert!(err < 1e-12, "frame {k}: {err}");
        }
    }
}

#[test]
fn reduction_keeps_the_ends_and_what_moves() {
    for interpolation in [Interpolation::Linear, Interpolation::Step] {
        let mut imp = imported(interpolation);
        // Frames 2..=4 equal frame 1: a hold.
        let held = imp.animations[0].frames[1].clone();
        for k in 2..=4 {
            imp.animations[0].frames[k] = held.clone();
        }
        let (_, summary) = kin_source(&imp, Some(1e-9)).unwrap();
        // Linear: 0, 1, 4, 5 (the hold needs both ends); step: 0, 1, 5.
        let expected = if interpolation == Interpolation::Step {
            3
        } else {
            4
        };
        assert_eq!(summary.keys, expected, "{interpolation:?}");
    }
}

#[test]
fn non_finite_numbers_and_empty_imports_are_errors() {
    let mut imp = imported(Interpolation::Linear);
    // A NaN straight into the pose's storage (the setters refuse it).
    imp.animations[0].frames[3].coords_all_mut()[4] = f64::NAN;
    assert!(matches!(
        kin_source(&imp, None),
        Err(ImportEmitError::NonFinite { .. })
    ));
    assert_eq!(
        kin_source(&Imported::default(), None),
        Err(ImportEmitError::NoSkeleton)
    );
    let mut imp = imported(Interpolation::Linear);
    imp.animations[0].fps = 0.0;
    assert!(matches!(
        kin_source(&imp, None),
        Err(ImportEmitError::FrameRate { .. })
    ));
    // A key time far out (a mutated file): 3e8 s at 5 fps is over any frame budget.
    let mut long = imported(Interpolation::Linear);
    long.animations[0].times[5] = 3e8;
    let Err(ImportEmitError::FrameBudget { name, budget, .. }) = kin_source(&long, None) else {
        panic!("a take over the frame budget imported");
    };
    assert_eq!(name, "take 1");
    assert!(budget.to_string().contains("--max-frames"), "{budget}");
    imp.animations[0].times.clear();
    let (text, summary) = kin_source(&imp, None).unwrap();
    assert_eq!(summary.animations, 0);
    assert!(text.contains("has no keys in the file"), "{text}");
}

/// Joints keyed otherwise than their take (glTF STEP and LINEAR channels in one
/// animation) get their own `interpolate` lines: every joint kind, each way round, checks
/// and plays as the importer interpolates it, between the keys too. A free joint's line
/// once said `linear`, which the checker refuses for a free joint.
#[test]
fn joints_keyed_otherwise_than_their_take_check_and_play_so() {
    for (take, joints) in [
        (Interpolation::Step, Interpolation::Linear),
        (Interpolation::Linear, Interpolation::Step),
    ] {
        let mut imp = imported(take);
        let s = imp.skeletons[0].clone();
        let a = &mut imp.animations[0];
        a.joint_interpolation = vec![joints; s.len()];
        // Keys at 5 per second, played at 10: every other frame lies between two keys.
        a.fps = 10.0;
        let (src, _) = kin_source(&imp, None).unwrap();
        let text = crate::lang::format_source(&src).unwrap();
        let written = if joints == Interpolation::Step {
            "interpolate ball step"
        } else {
            "interpolate ball slerp"
        };
        assert!(text.contains(written), "{text}");
        let (model, _) = crate::lang::eval_source("t.kin", &text)
            .unwrap_or_else(|e| panic!("{take:?} take, {joints:?} joints: {e:?}\n{text}"));
        let back = &model.animations[0];
        assert_eq!(back.frames.len(), 11);
        for (m, f) in back.frames.iter().enumerate() {
            let want = imp.animations[0].pose_at(&s, m as f64 / 10.0).unwrap();
            let err = points(&s, &want)
                .iter()
                .zip(points(&model.skeletons[0], f))
                .map(|(a, b)| (*a - b).length())
                .fold(0.0, f64::max);
            assert!(
                err < 1e-9,
                "{take:?} take, {joints:?} joints, frame {m}: {err}"
            );
        }
    }
}

/// A skeleton past what a script may declare is refused as the file's, not written into a
/// script that does not check (which `kinema import` then called its own bug).
#[test]
fn a_skeleton_past_the_skin_limit_is_the_file_s_error() {
    let n = crate::report::MAX_SKIN_JOINTS + 1;
    let mut b = SkeletonBuilder::new("long");
    let mut last = b
        .add_root_def(JointDef::new("j0", JointKind::Root, DVec3::ZERO))
        .unwrap();
    for k in 1..n {
        let def = JointDef::new(format!("j{k}"), JointKind::Free, DVec3::Y * 0.01);
        last = b.add_joint(last, def).unwrap();
    }
    let imp = Imported {
        skeletons: vec![b.build().unwrap()],
        ..Imported::default()
    };
    match kin_source(&imp, None) {
        Err(ImportEmitError::TooManyJoints { name, joints }) => {
            assert_eq!((name.as_str(), joints), ("long", n));
        }
        other => panic!("{:?}", other.map(|(_, s)| s)),
    }
}

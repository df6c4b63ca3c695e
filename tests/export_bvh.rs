//! BVH: round trips (export -> import -> world joint positions within 1e-4 m at every frame),
//! Z-up and unit scaling, the written layout, motion-capture files in the common layouts, and
//! malformed input as errors with line and column.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;

use std::path::Path;

use export_support::{
    assert_animations_match, humanoid_model, max_joint_error, named_points, shipped_scripts,
};
use glam::{DQuat, DVec3};
use kinema::export::{
    BvhPositions, BvhReadOptions, BvhWriteOptions, ExportOptions, FilePosition, ImportError,
    bvh_string, read_bvh, read_bvh_str,
};

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn round_trip(write: BvhWriteOptions, read: &BvhReadOptions) {
    let model = humanoid_model(2.0, 30.0);
    let options = ExportOptions {
        bvh: write,
        ..Default::default()
    };
    let text = bvh_string(&model, &options).unwrap();
    let imported = read_bvh_str(&text, read).unwrap();
    let s = &model.skeletons[0];
    let t = &imported.skeletons[0];
    let anim = &imported.animations[0];
    assert_eq!(anim.frames.len(), model.animations[0].frames.len());
    assert!((anim.fps - 30.0).abs() < 1e-6);
    for (k, pose) in model.animations[0].frames.iter().enumerate() {
        let err = max_joint_error(s, pose, t, &anim.frames[k]);
        assert!(err < 1e-4, "frame {k}: {err}");
        // End Sites come back as effectors `JOINT_end`, at the effectors' positions.
        let a = named_points(s, pose);
        let b = named_points(t, &anim.frames[k]);
        for e in s.effectors() {
            let p = a.iter().find(|(n, _)| n == e.name()).unwrap().1;
            let joint = s.joint(e.joint()).name();
            let found = b
                .iter()
                .filter(|(n, _)| n.starts_with(&format!("{joint}_end")))
                .any(|(_, q)| (p - *q).length() < 1e-4);
            assert!(found, "frame {k}: effector {}", e.name());
        }
    }
}

#[test]
fn round_trip_in_metres() {
    round_trip(BvhWriteOptions::default(), &BvhReadOptions::default());
}

#[test]
fn round_trip_z_up_in_centimetres() {
    let write = BvhWriteOptions {
        z_up: true,
        scale: 100.0,
        ..Default::default()
    };
    round_trip(
        write,
        &BvhReadOptions {
            z_up: true,
            scale: 0.01,
            ..BvhReadOptions::default()
        },
    );
}

#[test]
fn round_trip_in_every_rotation_order() {
    for order in kinema::math::EulerOrder::ALL {
        round_trip(
            BvhWriteOptions {
                rotation_order: order,
                ..Default::default()
            },
            &BvhReadOptions::default(),
        );
    }
}

#[test]
fn written_layout_follows_the_conventions() {
    let model = humanoid_model(1.0, 30.0);
    let text = bvh_string(&model, &ExportOptions::default()).unwrap();
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    assert_eq!(lines[0], "HIERARCHY");
    assert_eq!(lines[1], "ROOT pelvis");
    assert_eq!(lines[3], "OFFSET 0.000000 0.000000 0.000000");
    assert_eq!(
        lines[4],
        "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
    );
    // Gimbal joints keep their order: spine is ZXY (applied Z, X, Y: R = Ry Rx Rz).
    let spine = lines.iter().position(|l| *l == "JOINT spine").unwrap();
    assert_eq!(lines[spine + 3], "CHANNELS 3 Yrotation Xrotation Zrotation");
    let slide = lines.iter().position(|l| *l == "JOINT prop_slide").unwrap();
    assert_eq!(lines[slide + 2], "OFFSET 0.000000 0.000000 0.000000");
    assert_eq!(lines[slide + 3], "CHANNELS 3 Xposition Yposition Zposition");
    assert!(lines.iter().filter(|l| **l == "End Site").count() >= s_effectors(&model));
    assert!(lines.contains(&"Frames: 31"));
    assert!(lines.contains(&"Frame Time: 0.0333333333"));
    // The root's rest position is in its position channels.
    let first = lines[lines
        .iter()
        .position(|l| l.starts_with("Frame Time"))
        .unwrap()
        + 1];
    assert!(first.starts_with("0.000000 1.000000 0.000000 "), "{first}");
}

fn s_effectors(model: &kinema::model::Model) -> usize {
    model.skeletons[0].effectors().len()
}

#[test]
fn single_pose_and_rest_exports() {
    let model = humanoid_model(0.5, 30.0);
    let options = ExportOptions {
        pose: Some("reach".into()),
        ..Default::default()
    };
    let text = bvh_string(&model, &options).unwrap();
    let imported = read_bvh_str(&text, &BvhReadOptions::default()).unwrap();
    let err = max_joint_error(
        &model.skeletons[0],
        &model.poses[0].pose,
        &imported.skeletons[0],
        &imported.animations[0].frames[0],
    );
    assert!(err < 1e-4);
    assert!(text.contains("Frames: 1"));
}

/// The world position of a CMU joint computed by hand: `W = T(root) Rz Ry Rx` at the root,
/// then each joint's offset and `Rz Ry Rx` (file order is multiplication order).
#[test]
fn cmu_style_file_matches_hand_computed_positions() {
    const CMU: f64 = 0.056444; // metres per CMU unit ((1/0.45) * 2.54 / 100)
    let imported = read_bvh(
        &fixture("cmu_style.bvh"),
        &BvhReadOptions {
            scale: CMU,
            z_up: false,
            ..BvhReadOptions::default()
        },
    )
    .unwrap();
    let s = &imported.skeletons[0];
    let anim = &imported.animations[0];
    assert_eq!(s.len(), 25);
    assert_eq!(s.effectors().len(), 5);
    assert_eq!(anim.frames.len(), 3);
    assert!((anim.fps - 120.0).abs() < 0.01);
    assert_eq!(s.name(), "cmu_style");
    assert!(s.find_effector("LeftToeBase_end").is_ok());
    let zyx = |z: f64, y: f64, x: f64| {
        DQuat::from_rotation_z(z.to_radians())
            * DQuat::from_rotation_y(y.to_radians())
            * DQuat::from_rotation_x(x.to_radians())
    };
    let v = |x: f64, y: f64, z: f64| DVec3::new(x, y, z) * CMU;
    // Frame 1: root at (9.5, 17.7, -16.9) turned (10, -20, 5), LeftUpLeg (30, -45, 90).
    let root_r = zyx(10.0, -20.0, 5.0);
    let root_p = v(9.5, 17.7, -16.9);
    let up_leg = root_p + root_r * v(1.36306, -1.79463, 0.83929);
    let leg = up_leg + root_r * zyx(30.0, -45.0, 90.0) * v(2.44811, -6.72613, 0.0);
    let points = named_points(s, &anim.frames[1]);
    let get = |n: &str| points.iter().find(|(m, _)| m == n).unwrap().1;
    assert!((get("LeftUpLeg") - up_leg).length() < 1e-9);
    assert!(
        (get("LeftLeg") - leg).length() < 1e-9,
        "{} vs {leg}",
        get("LeftLeg")
    );
    // Frame 2 is near gimbal lock at the root (Y = 80°) and stays exact.
    let root_r = zyx(170.0, 80.0, -175.0);
    let points = named_points(s, &anim.frames[2]);
    let spine = v(9.6, 17.6, -16.7) + root_r * v(0.02827, 2.03559, -0.19338);
    assert!((points.iter().find(|(m, _)| m == "Spine").unwrap().1 - spine).length() < 1e-9);
}

#[test]
fn mocap_file_with_two_roots_crlf_and_odd_channels() {
    let imported = read_bvh(
        &fixture("mocap_two_roots.bvh"),
        &BvhReadOptions {
            scale: 0.01,
            z_up: false,
            ..BvhReadOptions::default()
        },
    )
    .unwrap();
    assert_eq!(imported.skeletons.len(), 2);
    assert_eq!(imported.animations.len(), 2);
    let s = &imported.skeletons[0];
    for name in [
        "mixamorig_Hips",
        "mixamorig_Spine",
        "Left_Arm",
        "Prop_slide",
        "Prop",
        "Tail",
    ] {
        assert!(
            s.find(name).is_ok(),
            "{name} in {:?}",
            s.joints().iter().map(|j| j.name()).collect::<Vec<_>>()
        );
    }
    assert_eq!(
        s.joint(s.find("Left_Arm").unwrap()).kind().type_name(),
        "hinge"
    );
    assert!(!imported.notes.is_empty());
    // Frame 1: hips at (10, -5, 3) cm, its position channels replacing its OFFSET (0, 95, 0)
    // as Blender, bvhio and MotionBuilder read them; turned 90° about X (X Y Z order).
    let f = &imported.animations[0].frames[1];
    let points = named_points(s, f);
    let hips = DVec3::new(0.10, -0.05, 0.03);
    let get = |n: &str| points.iter().find(|(m, _)| m == n).unwrap().1;
    assert!((get("mixamorig_Hips") - hips).length() < 1e-12);
    let spine = hips + DQuat::from_rotation_x(90f64.to_radians()) * DVec3::new(0.0, 0.10, 0.0);
    assert!((get("mixamorig_Spine") - spine).length() < 1e-12);
    // Read as three.js does, the channels add to the OFFSET: (0, 95, 0) + (10, -5, 3) cm;
    // the prop at (1, 2, 3) cm from the spine either way but for its OFFSET (0, 5, 5) cm.
    let add = read_bvh(
        &fixture("mocap_two_roots.bvh"),
        &BvhReadOptions {
            scale: 0.01,
            positions: BvhPositions::Add,
            ..BvhReadOptions::default()
        },
    )
    .unwrap();
    let added = named_points(&add.skeletons[0], &add.animations[0].frames[1]);
    let get_added = |n: &str| added.iter().find(|(m, _)| m == n).unwrap().1;
    assert!((get_added("mixamorig_Hips") - DVec3::new(0.10, 0.90, 0.03)).length() < 1e-12);
    let prop = |p: &[(String, DVec3)]| {
        let spine = p.iter().find(|(m, _)| m == "mixamorig_Spine").unwrap().1;
        let prop = p.iter().find(|(m, _)| m == "Prop").unwrap().1;
        prop - spine
    };
    // The hips' 90° about X, then the spine's 45° about Z.
    let turn =
        DQuat::from_rotation_x(90f64.to_radians()) * DQuat::from_rotation_z(45f64.to_radians());
    assert!((prop(&points) - turn * DVec3::new(0.01, 0.02, 0.03)).length() < 1e-12);
    assert!((prop(&added) - turn * DVec3::new(0.01, 0.07, 0.08)).length() < 1e-12);
    // The second root only translates.
    let ball = &imported.skeletons[1];
    let p = named_points(ball, &imported.animations[1].frames[1]);
    assert!((p[0].1 - DVec3::new(0.04, 0.05, 0.06)).length() < 1e-12);
}

fn line_of(e: &ImportError) -> usize {
    match e.position() {
        Some(FilePosition::LineColumn { line, .. }) => *line,
        other => panic!("expected a line, got {other:?}: {e}"),
    }
}

#[test]
fn malformed_files_report_line_and_column() {
    let text = std::fs::read_to_string(fixture("cmu_style.bvh")).unwrap();
    // Truncated inside the motion data.
    let cut = &text[..text.len() - 40];
    let e = read_bvh_str(cut, &BvhReadOptions::default()).unwrap_err();
    assert!(line_of(&e) > 100, "{e}");
    // Truncated in the hierarchy.
    let cut_at = text.find("JOINT LeftUpLeg").unwrap();
    let e = read_bvh_str(&text[..cut_at], &BvhReadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("ends"), "{e}");
    // A bad number, with its column.
    let bad = text.replacen("OFFSET 1.36306", "OFFSET 1.3x306", 1);
    let e = read_bvh_str(&bad, &BvhReadOptions::default()).unwrap_err();
    let line = bad.lines().position(|l| l.contains("1.3x306")).unwrap() + 1;
    assert_eq!(
        e.position(),
        Some(&FilePosition::LineColumn { line, column: 11 }),
        "{e}"
    );
    // A frame with a missing value.
    let mut lines: Vec<&str> = text.lines().collect();
    let last = lines.len() - 1;
    let short = lines[last]
        .rsplit_once(' ')
        .unwrap()
        .0
        .trim_end()
        .rsplit_once(' ')
        .unwrap()
        .0
        .to_string();
    lines[last] = &short;
    let e = read_bvh_str(&lines.join("\n"), &BvhReadOptions::default()).unwrap_err();
    assert_eq!(line_of(&e), last + 1, "{e}");
    // Unknown channel, unknown keyword.
    let e = read_bvh_str(
        &text.replacen("Xposition", "Wposition", 1),
        &BvhReadOptions::default(),
    )
    .unwrap_err();
    assert_eq!(line_of(&e), 5);
    let e = read_bvh_str(
        &text.replacen("JOINT LHipJoint", "JOIN LHipJoint", 1),
        &BvhReadOptions::default(),
    )
    .unwrap_err();
    assert_eq!(line_of(&e), 6);
}

#[test]
fn shipped_scripts_round_trip_through_bvh() {
    for (name, model) in shipped_scripts() {
        for anim in &model.animations {
            let options = ExportOptions {
                animation: Some(anim.name.clone()),
                ..Default::default()
            };
            let text = bvh_string(&model, &options).unwrap();
            let imported = read_bvh_str(&text, &BvhReadOptions::default())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_animations_match(&model, &imported, 1e-4, Some(&anim.name));
        }
    }
}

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
    // One joint per joint: the translational joints (6 channels, their rotation channels
    // holding the rest orientation in every frame) come back as translational joints, not
    // as `NAME_slide` carrying `NAME`.
    let names = |s: &kinema::skeleton::Skeleton| -> Vec<String> {
        s.joints().iter().map(|j| j.name().to_string()).collect()
    };
    assert_eq!(names(t), names(s), "{:?}", imported.notes);
    for name in ["prop_slide", "prop_tilt"] {
        let j = t.joint(t.find(name).unwrap());
        assert_eq!(j.kind().type_name(), "translational", "{name}");
    }
    let tilt = t.joint(t.find("prop_tilt").unwrap()).rest();
    let want = s.joint(s.find("prop_tilt").unwrap()).rest();
    assert!(tilt.dot(want).abs() > 1.0 - 1e-9, "{tilt} {want}");
    let slide = t.joint(t.find("prop_slide").unwrap());
    assert_eq!(slide.rest(), DQuat::IDENTITY);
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
    // A translational joint has 6 channels (Assimp reads position channels only on a joint
    // of 6), its rotation in the writer's order: zeros without a rest orientation, the rest
    // orientation with one (prop_tilt: 0.4 rad about Y).
    for name in ["prop_slide", "prop_tilt"] {
        let at = lines
            .iter()
            .position(|l| *l == format!("JOINT {name}"))
            .unwrap();
        assert_eq!(lines[at + 2], "OFFSET 0.000000 0.000000 0.000000");
        assert_eq!(
            lines[at + 3],
            "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        );
    }
    let channels = |l: &&str| {
        l.strip_prefix("CHANNELS ")
            .and_then(|r| r.split(' ').next())
            .map_or(0, |n| n.parse::<usize>().unwrap())
    };
    let before = |name: &str| -> usize {
        let at = lines
            .iter()
            .position(|l| *l == format!("JOINT {name}"))
            .unwrap();
        lines[..at].iter().map(channels).sum()
    };
    let frame_line = lines
        .iter()
        .position(|l| l.starts_with("Frame Time"))
        .unwrap()
        + 1;
    let values: Vec<&str> = lines[frame_line].split(' ').collect();
    let (slide, tilt) = (before("prop_slide"), before("prop_tilt"));
    assert_eq!(values[slide + 3..slide + 6], ["0.000000"; 3]);
    assert_eq!(
        values[tilt + 3..tilt + 6],
        ["0.000000", "0.000000", "22.918312"]
    );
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

/// A ROOT and one JOINT `arm` at OFFSET (0, 0.5, 0) with `channels`, then a frame line per
/// entry of `arm_values` (the root's six values all 0, then the joint's).
fn six_channel_file(channels: &str, arm_values: &[&str]) -> String {
    let mut text = format!(
        "HIERARCHY\nROOT hips\n{{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition \
         Zrotation Xrotation Yrotation\n  JOINT arm\n  {{\n    OFFSET 0 0.5 0\n    CHANNELS \
         {channels}\n    End Site\n    {{\n      OFFSET 0 1 0\n    }}\n  }}\n}}\nMOTION\n\
         Frames: {}\nFrame Time: 0.1\n",
        arm_values.len()
    );
    for v in arm_values {
        text.push_str("0 0 0 0 0 0 ");
        text.push_str(v);
        text.push('\n');
    }
    text
}

fn joint_names(imported: &kinema::export::Imported) -> Vec<&str> {
    imported.skeletons[0]
        .joints()
        .iter()
        .map(|j| j.name())
        .collect()
}

/// The world position of `name` (a joint or an effector) in frame `k`.
fn world(imported: &kinema::export::Imported, k: usize, name: &str) -> DVec3 {
    named_points(&imported.skeletons[0], &imported.animations[0].frames[k])
        .into_iter()
        .find(|(n, _)| n == name)
        .unwrap()
        .1
}

const SIX: &str = "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation";

/// Position channels that hold one value in every frame (Blender writes every unconnected
/// bone so): one rotating joint at that position, with a note saying so.
#[test]
fn held_positions_make_one_rotating_joint_at_that_position() {
    let text = six_channel_file(SIX, &["0 0.5 0 0 0 0", "0 0.5 0 90 0 0", "0 0.5 0 45 0 0"]);
    let imported = read_bvh_str(&text, &BvhReadOptions::default()).unwrap();
    assert_eq!(joint_names(&imported), ["hips", "arm"]);
    let s = &imported.skeletons[0];
    let arm = s.joint(s.find("arm").unwrap());
    assert_eq!(arm.kind().type_name(), "gimbal");
    assert_eq!(arm.offset(), DVec3::new(0.0, 0.5, 0.0));
    assert!(
        imported.notes.iter().any(|n| n
            == "`arm` has position channels that hold (0, 0.5, 0) in every frame: imported \
                as a rotating joint at that position, without a slide"),
        "{:?}",
        imported.notes
    );
    // Frame 1: 90° about Z turns the end site (0, 1, 0) to (-1, 0, 0).
    let end = world(&imported, 1, "arm_end");
    assert!((end - DVec3::new(-1.0, 0.5, 0.0)).length() < 1e-9, "{end}");
    // Held positions that differ from the OFFSET replace it (the default reading) or add
    // to it (three.js's).
    let moved = six_channel_file(SIX, &["0.1 0.2 0 0 0 0", "0.1 0.2 0 10 0 0"]);
    let replace = read_bvh_str(&moved, &BvhReadOptions::default()).unwrap();
    let s = &replace.skeletons[0];
    assert_eq!(
        s.joint(s.find("arm").unwrap()).offset(),
        DVec3::new(0.1, 0.2, 0.0)
    );
    let add = BvhReadOptions {
        positions: BvhPositions::Add,
        ..BvhReadOptions::default()
    };
    let added = read_bvh_str(&moved, &add).unwrap();
    let s = &added.skeletons[0];
    let at = s.joint(s.find("arm").unwrap()).offset();
    assert!((at - DVec3::new(0.1, 0.7, 0.0)).length() < 1e-12, "{at}");
}

/// Rotation channels that hold one value (Kinema writes a translational joint so): one
/// translational joint, with that rotation as its rest orientation, moving along the
/// parent's axes as the position channels say.
#[test]
fn held_rotations_make_one_translational_joint() {
    let frames = ["0 0.5 0 90 0 0", "0.2 0.5 0 90 0 0", "0.2 0.7 -0.1 90 0 0"];
    let imported =
        read_bvh_str(&six_channel_file(SIX, &frames), &BvhReadOptions::default()).unwrap();
    assert_eq!(joint_names(&imported), ["hips", "arm"]);
    let s = &imported.skeletons[0];
    let arm = s.joint(s.find("arm").unwrap());
    assert_eq!(arm.kind().type_name(), "translational");
    let rest = DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2);
    assert!(arm.rest().dot(rest).abs() > 1.0 - 1e-12, "{}", arm.rest());
    assert!(
        imported.notes.iter().any(|n| n
            == "`arm` has rotation channels that hold (90, 0, 0) degrees in every frame: imported \
                as a translational joint with that rest orientation"),
        "{:?}",
        imported.notes
    );
    for (k, want) in [
        (0, [0.0, 0.5, 0.0]),
        (1, [0.2, 0.5, 0.0]),
        (2, [0.2, 0.7, -0.1]),
    ] {
        let at = world(&imported, k, "arm");
        assert!((at - DVec3::from(want)).length() < 1e-12, "frame {k}: {at}");
        // The end site (0, 1, 0) turned 90° about Z.
        let end = world(&imported, k, "arm_end");
        assert!(
            (end - at - DVec3::new(-1.0, 0.0, 0.0)).length() < 1e-12,
            "{end}"
        );
    }
    // Zeros are no rest orientation.
    let zeros = ["0 0.5 0 0 0 0", "0.3 0.5 0 0 0 0"];
    let imported =
        read_bvh_str(&six_channel_file(SIX, &zeros), &BvhReadOptions::default()).unwrap();
    let s = &imported.skeletons[0];
    let arm = s.joint(s.find("arm").unwrap());
    assert_eq!(
        (arm.kind().type_name(), arm.rest()),
        ("translational", DQuat::IDENTITY)
    );
    assert!(
        imported.notes.iter().any(|n| n
            == "`arm` has rotation channels that hold (0, 0, 0) degrees in every frame: imported \
                as a translational joint"),
        "{:?}",
        imported.notes
    );
}

/// Both kinds moving: the slide carrying the rotating joint, as before; a value that
/// changes by more than 1e-9 of itself changes, one within it is held.
#[test]
fn moving_positions_and_rotations_stay_two_joints() {
    let frames = ["0 0.5 0 0 0 0", "0.1 0.5 0 10 0 0"];
    let imported =
        read_bvh_str(&six_channel_file(SIX, &frames), &BvhReadOptions::default()).unwrap();
    assert_eq!(joint_names(&imported), ["hips", "arm_slide", "arm"]);
    // 1e-6 apart (the last of six decimals) is a change; 1e-10 is the same value.
    let barely = ["0 0.5 0 0 0 0", "0 0.500001 0 10 0 0"];
    let imported =
        read_bvh_str(&six_channel_file(SIX, &barely), &BvhReadOptions::default()).unwrap();
    assert_eq!(joint_names(&imported), ["hips", "arm_slide", "arm"]);
    let same = ["0 0.5 0 0 0 0", "0 0.5000000001 0 10 0 0"];
    let imported = read_bvh_str(&six_channel_file(SIX, &same), &BvhReadOptions::default()).unwrap();
    assert_eq!(joint_names(&imported), ["hips", "arm"]);
    // No frame: nothing is known to hold, so the joint stays split.
    let imported = read_bvh_str(&six_channel_file(SIX, &[]), &BvhReadOptions::default());
    assert_eq!(
        joint_names(&imported.unwrap()),
        ["hips", "arm_slide", "arm"]
    );
}

/// A slide with one to three axes, with and without rest orientation, moving or held in
/// the take: exported and imported back, the same joints at the same world positions in
/// every frame (before, each slide came back as 3 channels Assimp drops, and one with a
/// rest orientation as two joints).
#[test]
fn slides_round_trip_as_one_joint_each() {
    let src = r#"
skeleton rig {
  root hips at (0, 1, 0) {
    joint one: translational(x) at (0, 0.1, 0) {
      joint two: translational(x, z) at (0.1, 0, 0) rest rot(y, 45deg) {
        joint three: translational(x, y, z) at (0, 0.2, 0) rest rot(x, 30deg) {
          joint bend: hinge(z) at (0, 0.3, 0) {
            effector tip at (0, 0.2, 0)
          }
        }
      }
    }
    joint still: translational(y) at (0.3, 0, 0) rest rot(z, 20deg) {
      effector still_tip at (0, 0.1, 0)
    }
  }
}

pose a on rig from rest {
  one = 0.2
  two = (0.1, -0.05)
  three = (0.03, 0.04, -0.02)
  bend = 40deg
}

animation go on rig {
  fps 10
  0s: rest
  1s: a
}
"#;
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("slides.kin");
    std::fs::write(&file, src).unwrap();
    let model = match kinema::lang::load_file(&file) {
        Ok((model, _)) => model,
        Err(d) => panic!("{}", kinema::lang::render_diagnostics(&d.items)),
    };
    let text = bvh_string(&model, &ExportOptions::default()).unwrap();
    assert_eq!(text.matches("CHANNELS 6").count(), 5, "{text}");
    let imported = read_bvh_str(&text, &BvhReadOptions::default()).unwrap();
    let s = &model.skeletons[0];
    let t = &imported.skeletons[0];
    assert_eq!(t.len(), s.len(), "{:?}", imported.notes);
    for name in ["one", "two", "three"] {
        let j = t.joint(t.find(name).unwrap());
        assert_eq!(j.kind().type_name(), "translational", "{name}");
    }
    // `still` does not move in the take: its positions hold too, so it comes back as a
    // rotating joint at its place (its rest orientation the pose of every frame).
    assert_eq!(
        t.joint(t.find("still").unwrap()).kind().type_name(),
        "gimbal"
    );
    let anim = &imported.animations[0];
    assert_eq!(anim.frames.len(), model.animations[0].frames.len());
    for (k, pose) in model.animations[0].frames.iter().enumerate() {
        let err = max_joint_error(s, pose, t, &anim.frames[k]);
        assert!(err < 1e-5, "frame {k}: {err}");
    }
}

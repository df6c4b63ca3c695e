//! `kinema import` rests a skinned glTF skeleton at its skin's bind pose (the inverse of its
//! inverse bind matrices), as Blender and three.js do, and keeps the pose the file's nodes
//! hold, when it differs, as a pose named for the file. Checked through the command line:
//! `kinema run SCRIPT -o reach.glb --pose reach` then `kinema import`, and hand-made glTF
//! files whose bind matrices disagree with their node TRS (and bind matrices that cannot be
//! a bind, which fall back to the node TRS with a note).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use glam::{DMat4, DQuat, DVec3};
use kinema::model::Model;
use kinema::pose::Pose;
use kinema::skeleton::Skeleton;

mod export_support;

/// f32 in the file.
const TOL: f64 = 1e-5;

fn kinema(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "kinema {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn load(path: &Path) -> Model {
    kinema::lang::load_file(path).unwrap().0
}

/// World positions of every joint and effector, by name.
fn points(s: &Skeleton, pose: &Pose) -> BTreeMap<String, DVec3> {
    export_support::named_points(s, pose).into_iter().collect()
}

/// The largest distance between the points `expected` names and the same points of `got`.
fn worst(expected: &BTreeMap<String, DVec3>, got: &BTreeMap<String, DVec3>) -> f64 {
    expected
        .iter()
        .map(|(n, p)| {
            let q = got
                .get(n)
                .unwrap_or_else(|| panic!("`{n}` missing: {got:?}"));
            (*p - *q).length()
        })
        .fold(0.0, f64::max)
}

fn import(file: &Path) -> (PathBuf, String, String) {
    let kin = file.with_extension("kin");
    let out = kinema(&[
        "import",
        file.to_str().unwrap(),
        "-o",
        kin.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&kin).unwrap();
    (kin, out, text)
}

#[test]
fn a_posed_export_comes_back_at_the_scripts_rest_with_its_pose_kept() {
    let dir = tempfile::tempdir().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/arm.kin");
    let model = load(&src);
    let s = &model.skeletons[0];
    let reach = &model.find_pose("reach").unwrap().pose;
    let rest = points(s, &Pose::rest(s));
    let posed = points(s, reach);
    assert!(worst(&rest, &posed) > 0.1, "the pose must move the arm");

    let glb = dir.path().join("reach.glb");
    kinema(&[
        "run",
        src.to_str().unwrap(),
        "-o",
        glb.to_str().unwrap(),
        "--pose",
        "reach",
    ]);
    let (kin, out, text) = import(&glb);
    assert!(out.contains("kept as 1 pose"), "{out}");
    assert!(text.contains("kept as pose `reach`"), "{text}");
    let back = load(&kin);
    let t = &back.skeletons[0];
    let at_rest = worst(&rest, &points(t, &Pose::rest(t)));
    let kept = &back
        .find_pose("reach")
        .expect("the file's pose is kept")
        .pose;
    let in_pose = worst(&posed, &points(t, kept));
    println!("arm via reach.glb: rest {at_rest:.3e} m, pose {in_pose:.3e} m");
    assert!(at_rest < TOL, "{at_rest} m");
    assert!(in_pose < TOL, "{in_pose} m");

    // At its rest, the same export holds no other pose.
    let plain = dir.path().join("plain.glb");
    kinema(&["run", src.to_str().unwrap(), "-o", plain.to_str().unwrap()]);
    let (kin, out, text) = import(&plain);
    assert!(!out.contains("pose"), "{out}");
    assert!(!text.contains("inverse bind"), "{text}");
    assert!(load(&kin).poses.is_empty());
}

#[test]
fn an_animated_posed_export_keeps_its_animation() {
    let dir = tempfile::tempdir().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/gimbal_lock.kin");
    let glb = dir.path().join("steep.glb");
    kinema(&[
        "run",
        src.to_str().unwrap(),
        "-o",
        glb.to_str().unwrap(),
        "--pose",
        "steep",
    ]);
    let model = load(&src);
    let s = &model.skeletons[0];
    let (kin, _, _) = import(&glb);
    let back = load(&kin);
    let t = &back.skeletons[0];
    assert!(worst(&points(s, &Pose::rest(s)), &points(t, &Pose::rest(t))) < TOL);
    let steep = &model.find_pose("steep").unwrap().pose;
    let kept = &back.find_pose("steep").unwrap().pose;
    assert!(worst(&points(s, steep), &points(t, kept)) < TOL);
    // Every frame of the animation is where the script puts it.
    let a = &model.animations[0];
    let b = back.find_animation(&a.name).unwrap();
    let mut err: f64 = 0.0;
    for (time, frame) in a.times.iter().zip(&a.frames) {
        let k = b
            .times
            .iter()
            .position(|x| (x - time).abs() < 1e-6)
            .unwrap();
        err = err.max(worst(&points(s, frame), &points(t, &b.frames[k])));
    }
    println!("gimbal_lock via steep.glb: animation {err:.3e} m");
    assert!(err < TOL, "{err} m");
}

/// A two-joint leg `hip` -> `knee` -> `foot` (a leaf node, read as an effector) under a
/// `rig` node lifted 0.2 m, bound straight up (hip at y 1.2, knee at 1.7, unrotated), its
/// nodes bent: the hip turned 90 degrees about +Z. `ibm` replaces the inverse bind matrices.
fn leg_gltf(dir: &Path, file: &str, ibm: Option<[DMat4; 2]>) -> PathBuf {
    let bind = [
        DMat4::from_translation(DVec3::new(0.0, 1.2, 0.0)),
        DMat4::from_translation(DVec3::new(0.0, 1.7, 0.0)),
    ];
    let ibm = ibm.unwrap_or(bind.map(|m| m.inverse()));
    let bytes: Vec<u8> = ibm
        .iter()
        .flat_map(|m| m.to_cols_array())
        .flat_map(|x| (x as f32).to_le_bytes())
        .collect();
    let stem = Path::new(file).file_stem().unwrap().to_str().unwrap();
    let bin = format!("{stem}.bin");
    std::fs::write(dir.join(&bin), &bytes).unwrap();
    let q = DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2);
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"name": "rig", "translation": [0.0, 0.2, 0.0], "children": [1]},
            {"name": "hip", "translation": [0.0, 1.0, 0.0],
             "rotation": [q.x, q.y, q.z, q.w], "children": [2]},
            {"name": "knee", "translation": [0.0, 0.5, 0.0], "children": [3]},
            {"name": "foot", "translation": [0.0, 0.4, 0.0]}
        ],
        "skins": [{"name": "leg", "joints": [1, 2], "inverseBindMatrices": 0}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 2, "type": "MAT4"}],
        "bufferViews": [{"buffer": 0, "byteLength": bytes.len()}],
        "buffers": [{"uri": bin, "byteLength": bytes.len()}]
    });
    let path = dir.join(file);
    std::fs::write(&path, serde_json::to_string_pretty(&json).unwrap()).unwrap();
    path
}

fn named(points: &[(&str, [f64; 3])]) -> BTreeMap<String, DVec3> {
    points
        .iter()
        .map(|(n, p)| ((*n).to_owned(), DVec3::from_array(*p)))
        .collect()
}

#[test]
fn bind_matrices_that_disagree_with_the_nodes_give_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let (kin, _, text) = import(&leg_gltf(dir.path(), "bent.gltf", None));
    assert!(text.contains("kept as pose `bent`"), "{text}");
    let back = load(&kin);
    let t = &back.skeletons[0];
    let bound = named(&[
        ("hip", [0.0, 1.2, 0.0]),
        ("knee", [0.0, 1.7, 0.0]),
        ("foot", [0.0, 2.1, 0.0]),
    ]);
    let bent = named(&[
        ("hip", [0.0, 1.2, 0.0]),
        ("knee", [-0.5, 1.2, 0.0]),
        ("foot", [-0.9, 1.2, 0.0]),
    ]);
    let at_rest = worst(&bound, &points(t, &Pose::rest(t)));
    let in_pose = worst(&bent, &points(t, &back.find_pose("bent").unwrap().pose));
    assert!(at_rest < TOL, "{at_rest} m");
    assert!(in_pose < TOL, "{in_pose} m");
}

#[test]
fn bind_matrices_that_are_no_bind_fall_back_to_the_nodes_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let singular = DMat4::from_scale(DVec3::new(1.0, 0.0, 1.0));
    let mut projective = DMat4::IDENTITY;
    projective.x_axis.w = 0.5;
    let mut nan = DMat4::IDENTITY;
    nan.w_axis.y = f64::NAN;
    let bent = named(&[
        ("hip", [0.0, 1.2, 0.0]),
        ("knee", [-0.5, 1.2, 0.0]),
        ("foot", [-0.9, 1.2, 0.0]),
    ]);
    for (file, ibm, why) in [
        (
            "singular.gltf",
            [DMat4::IDENTITY, singular],
            "is not invertible",
        ),
        (
            "projective.gltf",
            [projective, DMat4::IDENTITY],
            "is not affine",
        ),
        ("nan.gltf", [nan, DMat4::IDENTITY], "not a finite number"),
    ] {
        let (kin, _, text) = import(&leg_gltf(dir.path(), file, Some(ibm)));
        assert!(text.contains(why), "{file}: {text}");
        assert!(text.contains("rest at their node TRS"), "{file}: {text}");
        let back = load(&kin);
        assert!(back.poses.is_empty(), "{file}");
        let t = &back.skeletons[0];
        let err = worst(&bent, &points(t, &Pose::rest(t)));
        assert!(err < TOL, "{file}: {err} m");
    }
}

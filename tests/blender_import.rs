//! Issue 20, "Motion in": files made by Blender 3.4.1 (tests/fixtures/blender/make_rig.py:
//! offset heads, bone rolls, quaternion and XYZ/ZXY/YXZ euler bones, Bezier, LINEAR and
//! CONSTANT keys, an animated armature object) imported by `kinema import`, the script
//! evaluated by the language, and every bone head compared with Blender's own evaluation.
//!
//! Axes: Blender is Z-up; rig_eval.json holds its positions turned to +Y up as glTF does
//! ((x, y, z) -> (x, z, -y)); the BVH (Z-up, armature space) is read with `--z-up`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod blender_support;

use std::collections::HashMap;
use std::path::Path;

use blender_support::{GltfFile, blender_eval, fixtures};
use glam::DVec3;
use kinema::export::{BvhPositions, BvhReadOptions};
use kinema::fk::WorldTransforms;
use kinema::import::import_script;
use kinema::model::Model;

/// The acceptance bound of issue 20 (m).
const BOUND: f64 = 1e-4;

const BONES: [&str; 7] = ["hips", "spine", "arm", "hand", "leg", "tip", "foot"];

/// Imports `file` as `kinema import` does and evaluates the script, sampled at `fps` (the
/// script's own rate when `None`); also the script's text and the importer's lossy notes.
fn import_and_run(
    file: &Path,
    bvh: &BvhReadOptions,
    fps: Option<f64>,
) -> (Model, String, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("take.kin");
    let script = import_script(file, &out.display().to_string(), bvh, None).unwrap();
    std::fs::write(&out, &script.text).unwrap();
    let (model, _) = kinema::lang::load_file_with_fps(&out, fps).unwrap_or_else(|d| {
        panic!(
            "{}\n{}",
            kinema::lang::render_diagnostics(&d.items),
            script.text
        )
    });
    (model, script.text, script.lossy)
}

/// The world position of each bone head (by joint name) at every baked frame.
fn joint_paths(model: &Model) -> Vec<(f64, HashMap<String, DVec3>)> {
    let a = &model.animations[0];
    let s = &model.skeletons[a.skeleton.0];
    a.times
        .iter()
        .zip(&a.frames)
        .map(|(t, p)| {
            let w = WorldTransforms::compute(s, p);
            let heads = BONES
                .iter()
                .map(|b| {
                    (
                        b.to_string(),
                        w.joints()[s.find(b).unwrap().index()].translation,
                    )
                })
                .collect();
            (*t, heads)
        })
        .collect()
}

/// The baked frame at `t` (within 1e-6 s).
fn at(paths: &[(f64, HashMap<String, DVec3>)], t: f64) -> &HashMap<String, DVec3> {
    &paths
        .iter()
        .find(|(x, _)| (x - t).abs() < 1e-6)
        .unwrap_or_else(|| panic!("no frame at {t} s"))
        .1
}

fn worst(a: &HashMap<String, DVec3>, b: &HashMap<String, DVec3>) -> (f64, String) {
    BONES
        .iter()
        .map(|n| (a[*n].distance(b[*n]), n.to_string()))
        .fold((0.0, String::new()), |m, x| if x.0 > m.0 { x } else { m })
}

fn z_up() -> BvhReadOptions {
    BvhReadOptions {
        z_up: true,
        ..BvhReadOptions::default()
    }
}

#[test]
fn blender_bvh_matches_blender_at_every_frame() {
    let (model, _, _) = import_and_run(&fixtures().join("rig.bvh"), &z_up(), None);
    let paths = joint_paths(&model);
    let eval = blender_eval();
    let frames: Vec<_> = eval
        .samples
        .iter()
        .filter(|s| s.armature.is_some())
        .collect();
    assert_eq!(paths.len(), frames.len());
    for ((_, kinema), blender) in paths.iter().zip(&frames) {
        let (d, bone) = worst(kinema, blender.armature.as_ref().unwrap());
        assert!(
            d <= BOUND,
            "frame {}: `{bone}` is {d} m off Blender",
            blender.frame
        );
    }
}

/// Blender writes 6 channels on every unconnected bone (spine, arm, leg here), their
/// position channels holding the bone's offset in every frame: each BVH joint is one
/// Kinema joint, a rotating joint at that offset with a note saying so (it was a
/// `NAME_slide` carrying `NAME`, 10 joints for 7 bones).
#[test]
fn blender_bvh_imports_one_joint_per_bvh_joint() {
    let file = fixtures().join("rig.bvh");
    let imported = kinema::export::read_bvh(&file, &z_up()).unwrap();
    let s = &imported.skeletons[0];
    let names: Vec<&str> = s.joints().iter().map(|j| j.name()).collect();
    assert_eq!(
        names,
        ["hips", "spine", "arm", "hand", "tip", "leg", "foot"],
        "{:?}",
        imported.notes
    );
    for bone in ["spine", "arm", "leg"] {
        assert_eq!(s.joint(s.find(bone).unwrap()).kind().type_name(), "gimbal");
        assert!(
            imported
                .notes
                .iter()
                .any(|n| n.starts_with(&format!("`{bone}` has position channels that hold ("))),
            "{bone}: {:?}",
            imported.notes
        );
    }
}

/// Blender writes each joint's position channels as its whole position (OFFSET included):
/// the three.js reading (adding them to the OFFSET) puts the hips 1 m too high and every
/// joint further off; it stays available as `--bvh-positions add`.
#[test]
fn blender_bvh_read_additively_is_off_by_the_offsets() {
    let add = BvhReadOptions {
        positions: BvhPositions::Add,
        ..z_up()
    };
    let (model, _, _) = import_and_run(&fixtures().join("rig.bvh"), &add, None);
    let paths = joint_paths(&model);
    let eval = blender_eval();
    let first = eval.samples[0].armature.as_ref().unwrap();
    let hips = paths[0].1["hips"].distance(first["hips"]);
    assert!(
        (hips - 1.005).abs() < 1e-3,
        "hips {hips} m off (its OFFSET is 1.005 m)"
    );
}

#[test]
fn blender_sampled_gltf_matches_blender_at_every_frame() {
    let eval = blender_eval();
    let file = fixtures().join("rig_sampled.gltf");
    let (model, text, _) = import_and_run(&file, &BvhReadOptions::default(), None);
    assert!(text.contains("fps 24\n"), "{text}");
    let paths = joint_paths(&model);
    let mut checked = 0;
    for s in eval.samples.iter().filter(|s| s.frame.fract() == 0.0) {
        let (d, bone) = worst(at(&paths, s.time), &s.world);
        assert!(
            d <= BOUND,
            "frame {}: `{bone}` is {d} m off Blender",
            s.frame
        );
        checked += 1;
    }
    assert_eq!(checked, 13);
}

/// The keyed export, bone by bone: Kinema is within the bound of the file itself
/// (evaluated from the glTF specification) at every sample, and within the bound of Blender
/// wherever the file is. Where the file is not, it is Blender's conversion, measured here:
/// - LINEAR euler curves (`spine`, XYZ) become LINEAR quaternion keys: slerp is not
///   per-angle interpolation, so `arm` (below `spine`) is off between `spine`'s keys;
/// - LINEAR quaternion curves (`leg`) are interpolated by Blender per component, by slerp
///   in glTF: `foot` is off between `leg`'s keys (1 to 2 mm), right at them;
/// - the CONSTANT ZXY euler keys of `arm` become quaternions that differ from Blender's own
///   pose at every key but the first (a turn about X alone, where every order agrees), so
///   `hand` and `tip` are off from frame 1 on.
///
/// The Bezier curves (`hips`: location and quaternion) and the animated armature object
/// (`rig`) are right in the file, at keys and between them, and so in Kinema.
#[test]
fn blender_keyed_gltf_matches_blender_where_the_file_is_right() {
    let eval = blender_eval();
    let name = "rig_keys.gltf";
    let file = GltfFile::open(&fixtures().join(name));
    // Half frames: fps 48 samples every Blender sample time.
    let (model, text, lossy) = import_and_run(
        &fixtures().join(name),
        &BvhReadOptions::default(),
        Some(48.0),
    );
    assert!(
        lossy.iter().any(|l| l.contains("sampled densely")),
        "{lossy:?}"
    );
    assert!(text.contains("sampled densely"), "{text}");
    assert!(text.contains("interpolate arm step"), "{text}");
    assert!(text.contains("fps 24\n"), "{text}");
    let paths = joint_paths(&model);
    let mut right: HashMap<&str, Vec<f64>> = HashMap::new();
    for s in &eval.samples {
        let kinema = at(&paths, s.time);
        let own = file.world_positions(s.time);
        for bone in BONES {
            let to_file = kinema[bone].distance(own[bone]);
            assert!(
                to_file <= BOUND,
                "{} s: `{bone}` is {to_file} m off the file",
                s.time
            );
            if own[bone].distance(s.world[bone]) <= BOUND {
                let d = kinema[bone].distance(s.world[bone]);
                assert!(
                    d <= BOUND,
                    "frame {}: `{bone}` is {d} m off Blender",
                    s.frame
                );
                right.entry(bone).or_default().push(s.frame);
            }
        }
    }
    let n = eval.samples.len();
    for bone in ["hips", "spine", "leg"] {
        assert_eq!(right[bone].len(), n, "`{bone}` right at {:?}", right[bone]);
    }
    for key in [0.0, 6.0, 12.0] {
        assert!(
            right["foot"].contains(&key),
            "`foot` at {:?}",
            right["foot"]
        );
    }
    eprintln!("keyed glTF, frames where the file is right: {right:?}");
}

/// A node scale the joints cannot carry is said, in the script and among the lossy notes
/// (which `kinema import` prints on stderr); the world joint positions stay the file's.
#[test]
fn node_scale_is_kept_in_the_positions_and_said() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(fixtures().join("rig_sampled.gltf")).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let rig = doc["nodes"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|n| n["name"] == "rig")
        .unwrap();
    rig["scale"] = serde_json::json!([2.0, 2.0, 2.0]);
    let path = dir.path().join("scaled.gltf");
    std::fs::write(&path, doc.to_string()).unwrap();
    let (model, script, lossy) = import_and_run(&path, &BvhReadOptions::default(), None);
    assert!(
        lossy
            .iter()
            .any(|l| l.contains("`rig` has the scale (2, 2, 2)")),
        "{lossy:?}"
    );
    assert!(script.contains("has the scale (2, 2, 2)"), "{script}");
    let file = GltfFile::open(&path);
    for (t, kinema) in joint_paths(&model) {
        let own = file.world_positions(t);
        let (d, bone) = worst(&kinema, &own);
        assert!(d <= BOUND, "{t} s: `{bone}` is {d} m off the file");
    }
}

/// `fps` is a sampling rate: a key off the frame grid is baked at its own time (issue 20,
/// point 4: `fps 1.111` once made `run -o` write 3 frames and skip keys).
#[test]
fn keys_off_the_frame_grid_keep_their_times() {
    let src = "skeleton s {\n  root r at (0, 0, 0) {\n    joint j: hinge(z) at (1, 0, 0)\n  }\n}\n\
               animation a on s {\n  fps 2\n  interpolate * linear\n  0s: { j = 0rad }\n  0.37s: { j = 1rad }\n  1.2s: { j = 0.5rad }\n}\n";
    let (model, _) = kinema::lang::eval_source("k.kin", src).unwrap();
    let times = &model.animations[0].times;
    for key in [0.0, 0.37, 1.2] {
        assert!(times.contains(&key), "{key} s not in {times:?}");
    }
    assert!(times.contains(&0.5) && times.contains(&1.0), "{times:?}");
}

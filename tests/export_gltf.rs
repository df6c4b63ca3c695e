//! glTF export: document structure, round trips (export -> import -> world joint positions
//! within 1e-5 m at every frame), poses as static scenes, NaN refusal and atomic writes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;

use std::path::Path;

use export_support::{
    assert_animations_match, humanoid_model, max_joint_error, named_points, shipped_scripts,
};
use gltf_json as json;
use kinema::export::{
    ExportError, ExportOptions, Imported, build_gltf, glb_bytes, read_gltf, read_gltf_slice,
    write_model,
};
use kinema::model::Model;

fn check_round_trip(model: &Model, imported: &Imported, tol: f64) {
    let original = &model.animations[0];
    let s = &model.skeletons[0];
    let back = imported
        .animations
        .iter()
        .find(|a| a.name == original.name)
        .expect("animation back");
    let t = &imported.skeletons[back.skeleton.0];
    assert_eq!(back.times.len(), original.times.len());
    for (k, (pose, time)) in original.frames.iter().zip(&original.times).enumerate() {
        assert!((back.times[k] - time).abs() < 1e-6, "time of frame {k}");
        let err = max_joint_error(s, pose, t, &back.frames[k]);
        assert!(err < tol, "frame {k}: world joint error {err}");
        // Effectors too.
        let a = named_points(s, pose);
        let b = named_points(t, &back.frames[k]);
        for (name, p) in a.iter().skip(s.len()) {
            let q = b.iter().find(|(n, _)| n == name).expect("effector back").1;
            assert!((*p - q).length() < tol, "frame {k}, effector {name}");
        }
    }
}

#[test]
fn gltf_and_glb_round_trip_within_1e5() {
    let model = humanoid_model(2.0, 30.0);
    let dir = tempfile::tempdir().unwrap();
    for name in ["walk.gltf", "walk.glb"] {
        let path = dir.path().join(name);
        write_model(&model, &path, &ExportOptions::default()).unwrap();
        let imported = read_gltf(&path).unwrap();
        assert_eq!(imported.skeletons.len(), 2, "{name}");
        check_round_trip(&model, &imported, 1e-5);
    }
    let bin = kinema::export::bin_path(&dir.path().join("walk.gltf")).unwrap();
    assert!(bin.exists(), "{}", bin.display());
}

#[test]
fn bake_resamples_and_still_round_trips() {
    let model = humanoid_model(1.0, 30.0);
    let options = ExportOptions {
        bake_fps: Some(60.0),
        ..Default::default()
    };
    let bytes = glb_bytes(&model, &options).unwrap();
    let imported = read_gltf_slice(&bytes, None).unwrap();
    let back = &imported.animations[0];
    assert_eq!(back.times.len(), 61);
    assert_eq!(back.fps, 60.0);
    // Every other frame of the 60 fps bake is an original frame.
    let s = &model.skeletons[0];
    let t = &imported.skeletons[0];
    for (k, pose) in model.animations[0].frames.iter().enumerate() {
        let err = max_joint_error(s, pose, t, &back.frames[2 * k]);
        assert!(err < 1e-5, "frame {k}: {err}");
    }
}

#[test]
fn document_structure_follows_the_conventions() {
    let model = humanoid_model(0.5, 30.0);
    let doc = build_gltf(&model, &ExportOptions::default()).unwrap();
    let root = &doc.root;
    let s = &model.skeletons[0];
    // One node per joint and effector, the mesh node and the rig node, per skeleton.
    let marker = &model.skeletons[1];
    assert_eq!(
        root.nodes.len(),
        s.len() + s.effectors().len() + 2 + marker.len() + 2
    );
    // The scene holds each skeleton's rig node (its one child the root joint, no transform)
    // and its mesh node.
    let scene = &root.scenes[0].nodes;
    assert_eq!(scene.len(), 4);
    for (k, skin) in root.skins.iter().enumerate() {
        let rig = &root.nodes[scene[2 * k].value()];
        assert_eq!(rig.children.as_deref(), Some(&[skin.joints[0]][..]));
        assert!(rig.translation.is_none() && rig.rotation.is_none());
        assert!(root.nodes[scene[2 * k + 1].value()].skin.is_some());
    }
    let skin = &root.skins[0];
    assert_eq!(skin.joints.len(), s.len());
    for (k, j) in skin.joints.iter().enumerate() {
        assert_eq!(
            root.nodes[j.value()].name.as_deref(),
            Some(s.joints()[k].name())
        );
    }
    assert!(skin.inverse_bind_matrices.is_some());
    // Min/max on POSITION and on every animation input.
    for mesh in &root.meshes {
        for p in &mesh.primitives {
            let pos = p
                .attributes
                .get(&json::validation::Checked::Valid(
                    json::mesh::Semantic::Positions,
                ))
                .unwrap();
            assert!(
                root.accessors[pos.value()].min.is_some()
                    && root.accessors[pos.value()].max.is_some()
            );
            assert!(p.material.is_some());
        }
    }
    assert_eq!(root.animations.len(), 1);
    for s in &root.animations[0].samplers {
        let a = &root.accessors[s.input.value()];
        assert!(a.min.is_some() && a.max.is_some());
    }
    // Channels: translation for root and translational joints, rotation for the rest.
    let anim = &root.animations[0];
    let mut paths: Vec<(String, String)> = anim
        .channels
        .iter()
        .map(|c| {
            let n = root.nodes[c.target.node.value()].name.clone().unwrap();
            let p = serde_json::to_value(c.target.path)
                .unwrap()
                .as_str()
                .unwrap()
                .to_string();
            (n, p)
        })
        .collect();
    paths.sort();
    assert!(paths.contains(&("pelvis".into(), "translation".into())));
    assert!(paths.contains(&("pelvis".into(), "rotation".into())));
    assert!(paths.contains(&("prop_slide".into(), "translation".into())));
    assert!(!paths.contains(&("prop_slide".into(), "rotation".into())));
    assert!(paths.contains(&("knee_l".into(), "rotation".into())));
    assert!(!paths.contains(&("knee_l".into(), "translation".into())));
    // Materials per side.
    let names: Vec<_> = root
        .materials
        .iter()
        .filter_map(|m| m.name.clone())
        .collect();
    for side in ["kinema_left", "kinema_right", "kinema_center"] {
        assert!(names.iter().any(|n| n == side), "{side}");
    }
    // One input accessor shared by all channels of a baked animation.
    let inputs: std::collections::HashSet<_> =
        anim.samplers.iter().map(|s| s.input.value()).collect();
    assert_eq!(inputs.len(), 1);
}

#[test]
fn rotation_samples_are_unit_and_hemisphere_continuous() {
    let model = humanoid_model(3.0, 30.0);
    let doc = build_gltf(&model, &ExportOptions::default()).unwrap();
    let root = &doc.root;
    let anim = &root.animations[0];
    for c in &anim.channels {
        let is_rot = serde_json::to_value(c.target.path).unwrap() == "rotation";
        if !is_rot {
            continue;
        }
        let acc = &root.accessors[anim.samplers[c.sampler.value()].output.value()];
        let view = &root.buffer_views[acc.buffer_view.unwrap().value()];
        let off = view.byte_offset.unwrap().0 as usize;
        let n = acc.count.0 as usize;
        let q: Vec<[f32; 4]> = (0..n)
            .map(|k| {
                let b = &doc.bin[off + 16 * k..off + 16 * k + 16];
                [0, 1, 2, 3].map(|i| f32::from_le_bytes(b[4 * i..4 * i + 4].try_into().unwrap()))
            })
            .collect();
        for w in q.windows(2) {
            let dot: f32 = w[0].iter().zip(w[1]).map(|(a, b)| a * b).sum();
            assert!(dot >= 0.0, "hemisphere flip");
        }
        for x in &q {
            let len: f32 = x.iter().map(|a| a * a).sum::<f32>().sqrt();
            assert!((len - 1.0).abs() < 1e-6);
        }
    }
}

#[test]
fn a_pose_exports_as_a_static_scene() {
    let model = humanoid_model(0.5, 30.0);
    let options = ExportOptions {
        pose: Some("reach".into()),
        animation: Some("walk".into()),
        ..Default::default()
    };
    let bytes = glb_bytes(&model, &options).unwrap();
    let imported = read_gltf_slice(&bytes, None).unwrap();
    // The imported rest is the skin's bind pose (the script's rest); the exported pose,
    // which the nodes hold, is kept as a pose (named `file_pose`: bytes have no file name).
    let s = &model.skeletons[0];
    let t = &imported.skeletons[0];
    let rest = kinema::pose::Pose::rest;
    let err = max_joint_error(s, &rest(s), t, &rest(t));
    assert!(err < 1e-5, "{err}");
    assert_eq!(imported.poses.len(), 1, "{:?}", imported.notes);
    assert_eq!(imported.poses[0].name, "file_pose");
    let err = max_joint_error(s, &model.poses[0].pose, t, &imported.poses[0].pose);
    assert!(err < 1e-5, "{err}");
}

#[test]
fn single_joint_skeleton_exports() {
    let mut b = kinema::skeleton::SkeletonBuilder::new("dot");
    b.add_root("dot", glam::DVec3::new(0.0, 1.0, 0.0)).unwrap();
    let model = Model {
        masses: Vec::new(),
        skeletons: vec![b.build().unwrap()],
        ..Default::default()
    };
    let doc = build_gltf(&model, &ExportOptions::default()).unwrap();
    assert_eq!(doc.root.skins[0].joints.len(), 1);
    assert!(!doc.root.meshes[0].primitives.is_empty());
    let imported =
        read_gltf_slice(&glb_bytes(&model, &ExportOptions::default()).unwrap(), None).unwrap();
    assert_eq!(imported.skeletons[0].len(), 1);
}

#[test]
fn nan_is_refused_and_existing_files_are_untouched() {
    let mut model = humanoid_model(0.5, 30.0);
    model.animations[0].frames[3].coords_all_mut()[5] = f64::NAN;
    let dir = tempfile::tempdir().unwrap();
    for name in ["x.gltf", "x.glb", "x.bvh"] {
        let path = dir.path().join(name);
        std::fs::write(&path, b"previous").unwrap();
        let err = write_model(&model, &path, &ExportOptions::default()).unwrap_err();
        assert!(
            matches!(err, ExportError::NonFinite { .. }),
            "{name}: {err}"
        );
        assert_eq!(std::fs::read(&path).unwrap(), b"previous");
    }
    assert!(!dir.path().join("x.bin").exists());
    // No temporary left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
}

#[test]
fn unknown_names_and_extensions_are_errors() {
    let model = humanoid_model(0.2, 30.0);
    let dir = tempfile::tempdir().unwrap();
    let err =
        write_model(&model, &dir.path().join("a.fbx"), &ExportOptions::default()).unwrap_err();
    assert!(err.to_string().contains(".gltf, .glb or .bvh"), "{err}");
    let options = ExportOptions {
        animation: Some("run".into()),
        ..Default::default()
    };
    let err = write_model(&model, &dir.path().join("a.glb"), &options).unwrap_err();
    assert!(matches!(err, ExportError::UnknownAnimation { .. }));
    assert!(err.to_string().contains("`walk`"));
    let options = ExportOptions {
        pose: Some("nope".into()),
        ..Default::default()
    };
    assert!(matches!(
        write_model(&model, Path::new("a.glb"), &options),
        Err(ExportError::UnknownPose { .. })
    ));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn shipped_scripts_round_trip_through_gltf_and_glb() {
    let dir = tempfile::tempdir().unwrap();
    for (name, model) in shipped_scripts() {
        if model.skeletons.is_empty() {
            continue;
        }
        for ext in ["gltf", "glb"] {
            let path = dir.path().join(format!("{name}.{ext}"));
            write_model(&model, &path, &ExportOptions::default()).unwrap();
            let imported = read_gltf(&path).unwrap();
            assert_eq!(imported.skeletons.len(), model.skeletons.len(), "{name}");
            assert_animations_match(&model, &imported, 1e-5, None);
        }
    }
}

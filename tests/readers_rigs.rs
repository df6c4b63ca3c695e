//! What other programs show of the files Kinema writes is what Kinema computed, on rigs
//! nobody tuned the exporters for: every joint type and gimbal order, rest orientations,
//! 1-3 DOF slides, a 60-joint chain, a 30-child star, zero-length and 100 m bones,
//! non-ASCII and 63-byte names, one-frame and 40 s takes, step, bezier, catmull-rom, squad
//! and nlerp keys, IK goals and pins (`readers_support::rigs`).
//!
//! For each rig and each exported frame, every joint's world position (and every
//! effector's, where the reader shows it) is compared with Kinema's own FK, within
//! `Truth::tolerance` (f32 storage: 2e-6 of the rig's extent per tree level). The readers:
//! Kinema's own importer (always run), three.js (GLTFLoader, BVHLoader and AnimationMixer
//! under node), Blender 3.4 (its glTF and BVH importers), Assimp 5.2 (its glTF and BVH
//! importers, the library under many engines, viewers and converters) and the Khronos
//! glTF-Validator (0 errors, 0 warnings). The last four need tools outside cargo, so they
//! are ignored in a plain `cargo test`; `cargo test --test readers_rigs -- --ignored` runs
//! them where `npm ci --prefix .ci` and `apt-get install blender python3-numpy
//! libassimp-dev` have run.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;
mod readers_support;

use std::path::{Path, PathBuf};

use kinema::export::{BvhReadOptions, ExportOptions, read_file, write_model};
use kinema::fk::WorldTransforms;
use readers_support::{
    Compared, Rig, Truth, bvh_joints, compare, points_of, rigs, times_file, truth,
};

/// Writes `rig`'s animation as `NAME.glb` and `NAME.bvh` into `dir`.
fn export(rig: &Rig, truth: &Truth, dir: &Path) -> (PathBuf, PathBuf) {
    let options = ExportOptions {
        animation: Some(rig.anim.into()),
        ..Default::default()
    };
    let glb = dir.join(format!("{}.glb", rig.name));
    let bvh = dir.join(format!("{}.bvh", rig.name));
    write_model(&truth.model, &glb, &options).unwrap();
    write_model(&truth.model, &bvh, &options).unwrap();
    (glb, bvh)
}

/// Prints one reader's result per rig and fails on any point past its tolerance or missing.
fn judge(reader: &str, results: &[(String, Compared)]) {
    let mut bad = Vec::new();
    for (rig, c) in results {
        eprintln!(
            "{reader:>16} {rig:<20} max {:.2e} m ({:.2} of the bound) at `{}` frame {}",
            c.worst, c.worst_ratio, c.at, c.frame
        );
        if c.worst_ratio > 1.0 || !c.missing.is_empty() {
            bad.push(format!(
                "{rig}: {:.3e} m at `{}` frame {} ({:.1}x the bound), missing {:?}",
                c.worst, c.at, c.frame, c.worst_ratio, c.missing
            ));
        }
    }
    assert!(bad.is_empty(), "{reader}:\n{}", bad.join("\n"));
}

/// Kinema's importer reads back what its exporter wrote: the same world positions at every
/// frame (glTF: joints and effectors at the take's own times; BVH: joints on its frame grid),
/// and from a BVH one joint per ROOT or JOINT block (a translational joint's 6 channels,
/// their rotations held, are one joint, not `NAME_slide` carrying `NAME`).
#[test]
fn kinema_reads_back_what_it_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let (mut gltf, mut bvh) = (Vec::new(), Vec::new());
    let (mut rates, mut bad_rates) = (Vec::new(), Vec::new());
    let mut bad_counts = Vec::new();
    for rig in rigs() {
        let truth = truth(&rig);
        let (glb_file, bvh_file) = export(&rig, &truth, dir.path());
        for (file, want, out) in [
            (&glb_file, &truth, &mut gltf),
            (&bvh_file, &truth.on_grid(rig.anim), &mut bvh),
        ] {
            let imported = read_file(file, &BvhReadOptions::default()).unwrap();
            // The take by its name (a BVH holds one take, named after the file).
            let anim = imported
                .animations
                .iter()
                .find(|a| a.name == rig.anim)
                .unwrap_or(&imported.animations[0]);
            let skeleton = &imported.skeletons[anim.skeleton.0];
            let is_bvh = file.extension().is_some_and(|e| e == "bvh");
            // The take's rate comes back too (a glTF holds none: read from its times).
            rates.push(format!(
                "{} {}: {} fps, read {} fps",
                rig.name,
                file.extension().unwrap().to_string_lossy(),
                want.fps,
                anim.fps
            ));
            // A one-frame glTF take holds no rate at all.
            let one_frame_gltf = !is_bvh && want.times.len() == 1;
            if (anim.fps - want.fps).abs() > 1e-6 * want.fps && !one_frame_gltf {
                bad_rates.push(rates.last().unwrap().clone());
            }
            let mut points = std::collections::BTreeMap::<String, Vec<_>>::new();
            for &t in &want.times {
                let pose = anim.pose_at(skeleton, t).unwrap();
                let w = WorldTransforms::compute(skeleton, &pose);
                let joints = skeleton.joints().iter().map(|j| j.name()).zip(w.joints());
                let effectors = skeleton
                    .effectors()
                    .iter()
                    .map(|e| e.name())
                    .zip(w.effectors());
                for (name, x) in joints.chain(effectors) {
                    points.entry(name.into()).or_default().push(x.translation);
                }
            }
            let joints = bvh_joints(&bvh_file);
            let blocks = joints.len();
            let kept: usize = imported.skeletons.iter().map(|s| s.len()).sum();
            if is_bvh && kept != blocks {
                bad_counts.push(format!(
                    "{}: {blocks} BVH joints, {kept} imported",
                    rig.name
                ));
            }
            let c = compare(want, &points, |n| !is_bvh || joints.iter().any(|j| j == n));
            out.push((rig.name.to_string(), c));
        }
    }
    eprintln!("{}", rates.join("\n"));
    judge("kinema glTF", &gltf);
    judge("kinema BVH", &bvh);
    assert!(bad_rates.is_empty(), "rates:\n{}", bad_rates.join("\n"));
    assert!(bad_counts.is_empty(), "joints:\n{}", bad_counts.join("\n"));
}

#[test]
#[ignore = "needs node and three.js (npm ci --prefix .ci); run with --ignored"]
fn three_js_shows_what_kinema_computed() {
    assert!(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(".ci/node_modules/three/package.json")
            .exists(),
        "three.js is not installed: run `npm ci --prefix .ci`"
    );
    let dir = tempfile::tempdir().unwrap();
    let (mut gltf, mut bvh, mut skins) = (Vec::new(), Vec::new(), Vec::new());
    for rig in rigs() {
        let truth = truth(&rig);
        let (glb_file, bvh_file) = export(&rig, &truth, dir.path());
        let times = times_file(dir.path(), &truth.times);
        let shown = readers_support::three(&glb_file, &times);
        gltf.push((
            rig.name.to_string(),
            compare(
                &truth,
                &readers_support::three_points(&truth, &shown),
                |_| true,
            ),
        ));
        // Each skinned mesh three.js made; this take's skeleton's is the closest one.
        let (d, frame, row, stride, tol) = shown["skins"]
            .as_array()
            .unwrap()
            .iter()
            .map(|skin| {
                let stride = skin["stride"].as_u64().unwrap() as usize;
                let (want, tol) = readers_support::skin_truth(&truth, rig.anim, stride);
                let (d, frame, row) = readers_support::compare_skin(&want, skin);
                (d, frame, row, stride, tol)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        eprintln!(
            "   three.js skin {:<20} max {d:.2e} m (bound {tol:.1e}) at frame {frame}, vertex {}",
            rig.name,
            row * stride
        );
        if d.is_nan() || d > tol {
            skins.push(format!(
                "{}: vertex {} is {d:.3e} m off at frame {frame}",
                rig.name,
                row * stride
            ));
        }
        let grid = truth.on_grid(rig.anim);
        let times = times_file(dir.path(), &grid.times);
        let shown = readers_support::three(&bvh_file, &times);
        let joints = bvh_joints(&bvh_file);
        let only = |n: &str| joints.iter().any(|j| j == n);
        bvh.push((
            rig.name.to_string(),
            compare(&grid, &points_of(&shown), only),
        ));
    }
    judge("three.js glTF", &gltf);
    judge("three.js BVH", &bvh);
    assert!(skins.is_empty(), "three.js skinning:\n{}", skins.join("\n"));
}

#[test]
#[ignore = "needs Blender (apt-get install blender python3-numpy); run with --ignored"]
fn blender_shows_what_kinema_computed() {
    let dir = tempfile::tempdir().unwrap();
    let (mut gltf, mut bvh) = (Vec::new(), Vec::new());
    for rig in rigs() {
        let truth = truth(&rig);
        let (glb_file, bvh_file) = export(&rig, &truth, dir.path());
        let times = times_file(dir.path(), &truth.times);
        let shown = readers_support::blender(&glb_file, &times, truth.fps, dir.path());
        gltf.push((
            rig.name.to_string(),
            compare(
                &truth,
                &readers_support::blender_points(&truth, &shown),
                |_| true,
            ),
        ));
        let grid = truth.on_grid(rig.anim);
        let times = times_file(dir.path(), &grid.times);
        let shown = readers_support::blender(&bvh_file, &times, grid.fps, dir.path());
        let joints = bvh_joints(&bvh_file);
        let only = |n: &str| joints.iter().any(|j| j == n);
        bvh.push((
            rig.name.to_string(),
            compare(&grid, &readers_support::blender_points(&grid, &shown), only),
        ));
    }
    judge("Blender glTF", &gltf);
    judge("Blender BVH", &bvh);
}

#[test]
#[ignore = "needs node and .ci/node_modules/gltf-validator (npm ci --prefix .ci); run with --ignored"]
fn validator_passes_every_rig() {
    let (node, script) = export_support::validator::validator();
    let dir = tempfile::tempdir().unwrap();
    let mut bad = Vec::new();
    for rig in rigs() {
        let truth = truth(&rig);
        let (glb_file, _) = export(&rig, &truth, dir.path());
        let (errors, warnings, report) =
            export_support::validator::validate(&node, &script, &glb_file);
        eprintln!(
            "validator {:<20} {errors} errors, {warnings} warnings",
            rig.name
        );
        if (errors, warnings) != (0, 0) {
            bad.push(format!("{}: {}", rig.name, report["issues"]["messages"]));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// Assimp 5.2 (Debian's libassimp, `readers_support/assimp_points.c` on its C API, no
/// post-processing) shows Kinema's FK: the BVH compared with Kinema's FK as it is (Assimp
/// reads position channels only on a joint of exactly 6 channels, and Kinema writes every
/// translational joint with 6), the glTF except where Assimp is known to read a valid file
/// wrong: a glTF channel binds to the first node of its target's name (two skeletons with
/// the same joint names: `readers_support::assimp_gltf_view`). That case is compared with
/// what Assimp's code is known to make of it (so the rest of the rig is still checked, and a
/// fixed Assimp fails the test until the view is removed); the raw distance is printed.
#[test]
#[ignore = "needs Assimp (apt-get install libassimp-dev) and cc; run with --ignored"]
fn assimp_shows_what_kinema_computed() {
    let dir = tempfile::tempdir().unwrap();
    let (mut gltf, mut bvh) = (Vec::new(), Vec::new());
    let known = |format: &str, rig: &str, names: &[String], raw: &Compared| {
        if !names.is_empty() {
            eprintln!(
                "Assimp {format} {rig}: misreads {} ({} m off Kinema at `{}` frame {}, \
                 {:.0}x the bound); judged against Assimp's known reading",
                names.join(", "),
                raw.worst,
                raw.at,
                raw.frame,
                raw.worst_ratio
            );
        }
    };
    for rig in rigs() {
        let truth = truth(&rig);
        let (glb_file, bvh_file) = export(&rig, &truth, dir.path());
        let times = times_file(dir.path(), &truth.times);
        let shown = readers_support::assimp(&glb_file, &times);
        let points = readers_support::three_points(&truth, &shown);
        let (view, held) = readers_support::assimp_gltf_view(&truth, rig.anim);
        known("glTF", rig.name, &held, &compare(&truth, &points, |_| true));
        gltf.push((rig.name.to_string(), compare(&view, &points, |_| true)));
        let grid = truth.on_grid(rig.anim);
        let times = times_file(dir.path(), &grid.times);
        let shown = readers_support::assimp(&bvh_file, &times);
        let points = points_of(&shown);
        let joints = bvh_joints(&bvh_file);
        let only = |n: &str| joints.iter().any(|j| j == n);
        bvh.push((rig.name.to_string(), compare(&grid, &points, only)));
    }
    judge("Assimp glTF", &gltf);
    judge("Assimp BVH", &bvh);
}

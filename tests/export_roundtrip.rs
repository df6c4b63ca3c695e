//! Round trips through the command line, the way a user does them:
//! `kinema run SCRIPT -o out.{glb,gltf,bvh}` -> `kinema import out.* -o back.kin` ->
//! `kinema eval --json back.kin` equals the original `kinema eval --json SCRIPT` on world
//! joint positions at every frame: within 1e-5 m through glTF (f32 in the file) and 1e-4 m
//! through BVH (text, 6 decimals). Frames are matched by time; a baked export (`--bake 30`)
//! is compared at the baked frames.
//!
//! Scripts without animations (the humanoid, the Rhai rigs) are compared at rest, and at an
//! exported pose (`--pose stand`: the glTF nodes' state off the skin's bind pose, read back as a
//! pose; a one-frame BVH take).
//! Every test prints the largest error it measured (`cargo test -- --nocapture`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use std::process::Command;

use glam::DVec3;
use kinema::model::Model;
use kinema::pose::Pose;
use kinema::skeleton::Skeleton;
use serde_json::Value;

mod export_support;

const GLTF_TOL: f64 = 1e-5;
const BVH_TOL: f64 = 1e-4;

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scripts")
        .join(name)
}

/// Runs `kinema ARGS`, asserting success; returns stdout.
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

fn eval_json(path: &Path) -> Value {
    serde_json::from_str(&kinema(&["eval", "--json", path.to_str().unwrap()])).unwrap()
}

/// Exports `src` to `dir/stem.ext` with `extra` options, imports it back with
/// `import_extra`; returns the `.kin` path.
fn export_import(
    src: &Path,
    dir: &Path,
    file: &str,
    extra: &[&str],
    import_extra: &[&str],
) -> PathBuf {
    let out = dir.join(file);
    let back = dir.join(format!("{file}.kin"));
    let mut run = vec!["run", src.to_str().unwrap(), "-o", out.to_str().unwrap()];
    run.extend_from_slice(extra);
    kinema(&run);
    let mut import = vec![
        "import",
        out.to_str().unwrap(),
        "-o",
        back.to_str().unwrap(),
    ];
    import.extend_from_slice(import_extra);
    kinema(&import);
    back
}

fn position(v: &Value) -> DVec3 {
    let p = v["position"].as_array().unwrap();
    DVec3::new(
        p[0].as_f64().unwrap(),
        p[1].as_f64().unwrap(),
        p[2].as_f64().unwrap(),
    )
}

/// Names of the points of skeleton `s` in an `eval --json` document: the joints, and the
/// effectors too when `effectors`.
fn point_names(doc: &Value, s: &str, effectors: bool) -> Vec<String> {
    doc["skeletons"][s]["joints"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|j| effectors || j["type"] != "effector")
        .map(|j| j["name"].as_str().unwrap().to_owned())
        .collect()
}

/// Largest world-position error between animation `a` of `orig` and `b` of `back`, over
/// every frame of `b` (each matched to the frame of `a` at the same time) and every named
/// point of `a`'s skeleton (effectors too when `effectors`). Fails on a frame without a
/// partner or a missing point.
fn animation_error(orig: &Value, a: &str, back: &Value, b: &str, effectors: bool) -> f64 {
    let fa = orig["animations"][a]["frames"].as_array().unwrap();
    let fb = back["animations"][b]["frames"]
        .as_array()
        .unwrap_or_else(|| panic!("animation `{b}` missing after import"));
    let skel = orig["animations"][a]["skeleton"].as_str().unwrap();
    let names = point_names(orig, skel, effectors);
    let end_a = fa.last().unwrap()["t"].as_f64().unwrap();
    let end_b = fb.last().unwrap()["t"].as_f64().unwrap();
    assert!(
        (end_a - end_b).abs() < 1e-6,
        "`{a}` lasts {end_a} s, `{b}` {end_b} s"
    );
    let mut worst: f64 = 0.0;
    for frame in fb {
        let t = frame["t"].as_f64().unwrap();
        let partner = fa
            .iter()
            .find(|f| (f["t"].as_f64().unwrap() - t).abs() < 1e-6)
            .unwrap_or_else(|| panic!("`{a}` has no frame at t = {t}"));
        for n in &names {
            let p = position(&partner["joints"][n]);
            let q = &frame["joints"][n];
            assert!(q.is_object(), "`{n}` missing in `{b}` at t = {t}");
            worst = worst.max((p - position(q)).length());
        }
    }
    worst
}

/// The only animation of an imported document.
fn only_animation(doc: &Value) -> String {
    let anims = doc["animations"].as_object().unwrap();
    assert_eq!(anims.len(), 1, "{:?}", anims.keys().collect::<Vec<_>>());
    anims.keys().next().unwrap().clone()
}

fn load(path: &Path) -> Model {
    if path.extension().is_some_and(|e| e == "rhai") {
        kinema::script::run_file(path, &Vec::new()).unwrap()
    } else {
        kinema::lang::load_file(path).unwrap().0
    }
}

/// World positions of every joint and effector, by name.
fn points(s: &Skeleton, pose: &Pose) -> BTreeMap<String, DVec3> {
    export_support::named_points(s, pose).into_iter().collect()
}

/// Largest error between the points named in `only` (all of `expected` when `None`) and
/// the same-named points of `got`.
fn point_error(
    expected: &BTreeMap<String, DVec3>,
    got: &BTreeMap<String, DVec3>,
    only: Option<&HashSet<String>>,
) -> f64 {
    let mut worst: f64 = 0.0;
    for (n, p) in expected {
        if only.is_some_and(|o| !o.contains(n)) {
            continue;
        }
        let q = got
            .get(n)
            .unwrap_or_else(|| panic!("`{n}` missing after import"));
        worst = worst.max((*p - *q).length());
    }
    worst
}

fn joint_names(s: &Skeleton) -> HashSet<String> {
    s.joints().iter().map(|j| j.name().to_owned()).collect()
}

#[test]
fn walk_round_trips_through_glb_gltf_and_bvh() {
    let dir = tempfile::tempdir().unwrap();
    let src = script("walk.kin");
    let orig = eval_json(&src);
    let cases: [(&str, &[&str], f64, bool); 4] = [
        ("walk.glb", &[], GLTF_TOL, true),
        ("walk.gltf", &[], GLTF_TOL, true),
        ("walk_baked.glb", &["--bake", "30"], GLTF_TOL, true),
        ("walk.bvh", &[], BVH_TOL, false),
    ];
    for (file, extra, tol, effectors) in cases {
        let back = eval_json(&export_import(&src, dir.path(), file, extra, &[]));
        let name = only_animation(&back);
        let err = animation_error(&orig, "walk", &back, &name, effectors);
        println!("walk via {file}: max world joint error {err:.3e} m");
        assert!(err < tol, "walk via {file}: {err} m");
        let frames = back["animations"][&name]["frames"]
            .as_array()
            .unwrap()
            .len();
        // The script's own 61 frames (its keys on the 60 fps grid, read back from f32 key
        // times without doubling a frame), or 31 when `--bake` resamples.
        let expected = if extra.is_empty() { 61 } else { 31 };
        assert_eq!(frames, expected, "{file}");
    }
}

#[test]
fn reduced_keys_stay_within_the_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    for (src, anim) in [
        (script("walk.kin"), "walk"),
        (script("tentacle_wave.rhai"), "wave"),
    ] {
        let orig = eval_json(&src);
        let mut previous = usize::MAX;
        for tol in [1e-3, 1e-2, 5e-2] {
            let tol_text = tol.to_string();
            let back_path = export_import(
                &src,
                dir.path(),
                &format!("{anim}.glb"),
                &[],
                &["--reduce", &tol_text],
            );
            let text = std::fs::read_to_string(&back_path).unwrap();
            let keys = text
                .lines()
                .filter(|l| l.trim_end().ends_with("s: {"))
                .count();
            let frames = orig["animations"][anim]["frames"].as_array().unwrap().len();
            let back = eval_json(&back_path);
            let err = animation_error(&orig, anim, &back, anim, true);
            println!(
                "{anim} reduced within {tol}: {keys} keys of {frames} frames, max error {err:.3e} m"
            );
            assert!(keys <= previous.min(frames), "{anim}: more keys at {tol}");
            if tol >= 1e-2 {
                assert!(keys < frames, "{anim}: nothing was reduced at {tol}");
            }
            previous = keys;
            // The tolerance holds against the imported frames, which are within 1e-5 m of
            // the original ones.
            assert!(
                err <= tol + GLTF_TOL,
                "{anim} reduced within {tol}: {err} m"
            );
        }
    }
}

#[test]
fn humanoid_round_trips_at_rest_and_in_a_pose() {
    let dir = tempfile::tempdir().unwrap();
    let src = script("humanoid.kin");
    let model = load(&src);
    let s = &model.skeletons[0];
    let stand = &model.find_pose("stand").unwrap().pose;
    let orig = eval_json(&src);
    // The `eval --json` positions of the pose are the reference.
    let expected: BTreeMap<String, DVec3> = orig["poses"]["stand"]["joints"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(n, v)| (n.clone(), position(v)))
        .collect();
    let fk = points(s, stand);
    assert!(point_error(&expected, &fk, None) < 1e-12);
    let rest = points(s, &Pose::rest(s));
    for (file, extra, posed) in [
        ("human.glb", &[][..], false),
        ("human.gltf", &[][..], false),
        ("stand.glb", &["--pose", "stand"][..], true),
    ] {
        // A static glTF scene: the imported skeleton rests at the skin's bind pose (the
        // script's rest); a pose the nodes hold comes back as a pose named for the file.
        let back = load(&export_import(&src, dir.path(), file, extra, &[]));
        let t = &back.skeletons[0];
        let err = point_error(&rest, &points(t, &Pose::rest(t)), None);
        println!("humanoid via {file}: max world joint error at rest {err:.3e} m");
        assert!(err < GLTF_TOL, "{file}: {err} m");
        let kept = back.find_pose("stand");
        assert_eq!(kept.is_some(), posed, "{file}: {:?}", back.poses);
        if let Some(p) = kept {
            let err = point_error(&expected, &points(t, &p.pose), None);
            println!("humanoid via {file}: max world joint error in its pose {err:.3e} m");
            assert!(err < GLTF_TOL, "{file}: {err} m");
        }
    }
    // BVH: a pose is a one-frame take; compared through `eval --json`.
    let back = eval_json(&export_import(
        &src,
        dir.path(),
        "stand.bvh",
        &["--pose", "stand"],
        &[],
    ));
    let name = only_animation(&back);
    let frame = &back["animations"][&name]["frames"][0]["joints"];
    let joints = joint_names(s);
    let mut worst: f64 = 0.0;
    for n in &joints {
        worst = worst.max((expected[n] - position(&frame[n])).length());
    }
    println!("humanoid stand via BVH: max world joint error {worst:.3e} m");
    assert!(worst < BVH_TOL, "{worst} m");
}

#[test]
fn rhai_rigs_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let mut rigs: Vec<PathBuf> = std::fs::read_dir(script(""))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "rhai"))
        .collect();
    rigs.sort();
    assert!(rigs.len() >= 3, "{rigs:?}");
    for rig in &rigs {
        let stem = rig.file_stem().unwrap().to_string_lossy().into_owned();
        let model = load(rig);
        let s = &model.skeletons[0];
        let rest = points(s, &Pose::rest(s));
        for (ext, tol) in [("glb", GLTF_TOL), ("bvh", BVH_TOL)] {
            let file = format!("{stem}.{ext}");
            let back_path = export_import(rig, dir.path(), &file, &[], &[]);
            let err = if model.animations.is_empty() {
                // No animation: the rest pose (glTF scene; a one-frame BVH take).
                let back = load(&back_path);
                let t = &back.skeletons[0];
                let pose = back
                    .animations
                    .first()
                    .map_or_else(|| Pose::rest(t), |a| a.frames[0].clone());
                let only = (ext == "bvh").then(|| joint_names(s));
                point_error(&rest, &points(t, &pose), only.as_ref())
            } else {
                let orig = eval_json(rig);
                let back = eval_json(&back_path);
                let a = &model.animations[0].name;
                let b = if ext == "bvh" {
                    only_animation(&back)
                } else {
                    a.clone()
                };
                animation_error(&orig, a, &back, &b, ext == "glb")
            };
            println!("{file}: max world joint error {err:.3e} m");
            assert!(err < tol, "{file}: {err} m");
        }
    }
}

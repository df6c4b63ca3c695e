//! Issue 20's cleanup acceptance on a Blender-made take: `tests/fixtures/blender/make_walk.py`
//! keys a two-legged walk whose planted feet creep (6 cm/s) and exports it as BVH with the
//! stance intervals it keyed. `kinema cleanup` with default flags must find each foot's
//! contacts within two frames of them, cut the skate by at least 100x and add no pop (no
//! joint's frame-to-frame step above the take's own largest).
//!
//! The fixture, made by Blender (Debian's 3.4, which `.ci/run` installs), is committed, so
//! the test needs Blender only to remake it when its files are missing (and then fails
//! plainly if Blender is absent).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "cleanup_support/mod.rs"]
mod support;

use std::path::PathBuf;
use std::process::Command;

use support::*;

fn fixture(name: &str) -> PathBuf {
    repo("tests/fixtures/blender").join(name)
}

/// The fixture's files, made by Blender when missing.
fn make_fixture() -> (PathBuf, serde_json::Value) {
    let bvh = fixture("walk_skate.bvh");
    let json = fixture("walk_skate.json");
    if !(bvh.exists() && json.exists()) {
        let script = fixture("make_walk.py");
        let status = Command::new("blender")
            .args(["-b", "--factory-startup", "--python"])
            .arg(&script)
            .status()
            .expect("blender on PATH");
        assert!(status.success(), "blender failed on {}", script.display());
    }
    let meta = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    (bvh, meta)
}

#[test]
fn cleanup_finds_blenders_contacts_and_removes_the_skate() {
    let (bvh, meta) = make_fixture();
    let frame = 1.0 / meta["fps"].as_f64().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("clean.bvh");
    let (code, stdout, err) = kinema(&[
        "cleanup",
        bvh.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--z-up",
    ]);
    assert_eq!(code, 0, "{err}\n{stdout}");
    for (bone, want) in meta["contacts"].as_object().unwrap() {
        let want: Vec<(f64, f64)> = want
            .as_array()
            .unwrap()
            .iter()
            .map(|r| (r[0].as_f64().unwrap(), r[1].as_f64().unwrap()))
            .collect();
        // The import makes names valid (`foot.L` -> `foot_L`); the report prints those.
        let foot = format!("{}_end", bone.replace('.', "_"));
        let found = printed_contacts(&stdout, &foot);
        assert_matched(&found, &want, 2.0 * frame, &foot);
        let (before, after) = printed_skate(&stdout, &foot);
        assert!(before > 0.01, "{foot}: Blender's walk skates: {before}");
        assert!(before >= 100.0 * after, "{foot}: skate {before} -> {after}");
    }
    let (step_before, step_after) = printed_steps(&stdout);
    assert!(
        step_after <= step_before + 1e-6,
        "a pop: {step_before} -> {step_after}"
    );
}

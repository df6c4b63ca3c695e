//! The exported walk (`kinema run scripts/walk.kin --fps 120 -o walk.glb`) looks right in
//! other readers too (issue 13): three.js (GLTFLoader + AnimationMixer, `.ci/three_sample.mjs`,
//! pinned in .ci/package-lock.json) and Blender (its glTF importer, `.ci/blender_sample.py`)
//! play it back at 120 fps, and the same measures as `walk_pins.rs` hold on what they show:
//! pins hold over their declared ranges, no foot point below its planted height, 2 cm of
//! swing clearance, no pop at a pin's edges.
//!
//! Assimp 5.2 (Debian's libassimp, through `tests/readers_support/assimp_points.c`) plays
//! it at Kinema's own frame times, as an engine on Assimp would.
//!
//! All three need tools outside cargo (node with three.js installed by `npm ci --prefix .ci`,
//! Blender, libassimp-dev and cc), so they are ignored in a plain `cargo test`; `.ci/run`
//! installs the tools and runs them with `--ignored`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod readers_support;
mod walk_support;

use std::path::{Path, PathBuf};
use std::process::Command;

use walk_support::{Samples, all_foot_points, check_walk, walk_path, walk_pins};

/// Exports the walk at 120 fps into a temporary folder; returns it (kept alive) and the file.
fn export_walk() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("walk.glb");
    let out = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["run", "--fps", "120", "-o"])
        .arg(&glb)
        .arg(walk_path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (dir, glb)
}

fn pins() -> Vec<walk_support::Pin> {
    let (model, _) =
        kinema::lang::load_file_with_fps(&walk_path(), Some(120.0)).expect("walk.kin evaluates");
    walk_pins(&model)
}

/// Names of every point the checks read.
fn names() -> String {
    all_foot_points().join(",")
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
#[ignore = "needs node and three.js (npm ci --prefix .ci); .ci/run runs it with --ignored"]
fn three_js_plays_the_exported_walk_as_kinema_does() {
    let three = root().join(".ci/node_modules/three/package.json");
    assert!(
        three.exists(),
        "three.js is not installed: run `npm ci --prefix .ci`"
    );
    let (_dir, glb) = export_walk();
    let out = Command::new("node")
        .arg(root().join(".ci/three_sample.mjs"))
        .arg(&glb)
        .arg("120")
        .arg(names())
        .output()
        .expect("node runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let samples = Samples::from_json(&serde_json::from_slice(&out.stdout).unwrap());
    assert_eq!(samples.times.len(), 121);
    let report = check_walk(&samples, &pins());
    eprintln!("three.js: {report:#?}");
}

#[test]
#[ignore = "needs Blender (apt-get install blender python3-numpy); .ci/run runs it with --ignored"]
fn blender_plays_the_exported_walk_as_kinema_does() {
    let (dir, glb) = export_walk();
    let json = dir.path().join("blender.json");
    let out = Command::new("blender")
        .args([
            "-b",
            "--factory-startup",
            "--python-exit-code",
            "1",
            "--python",
        ])
        .arg(root().join(".ci/blender_sample.py"))
        .arg("--")
        .arg(&glb)
        .arg("120")
        .arg(names())
        .arg(&json)
        .output()
        .expect("blender runs (apt-get install blender python3-numpy)");
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&json).unwrap();
    let samples = Samples::from_json(&serde_json::from_str(&text).unwrap());
    assert_eq!(samples.times.len(), 121);
    let report = check_walk(&samples, &pins());
    eprintln!("Blender: {report:#?}");
}

#[test]
#[ignore = "needs Assimp (apt-get install libassimp-dev) and cc; .ci/run runs it with --ignored"]
fn assimp_plays_the_exported_walk_as_kinema_does() {
    let (dir, glb) = export_walk();
    let (model, _) =
        kinema::lang::load_file_with_fps(&walk_path(), Some(120.0)).expect("walk.kin evaluates");
    let times = model.animations[0].times.clone();
    let file = readers_support::times_file(dir.path(), &times);
    let shown = readers_support::points_of(&readers_support::assimp(&glb, &file));
    let points = all_foot_points()
        .into_iter()
        .map(|n| {
            let seq = shown
                .get(&n)
                .unwrap_or_else(|| panic!("Assimp shows no node `{n}`"));
            (n, seq.clone())
        })
        .collect();
    let samples = Samples { times, points };
    assert_eq!(samples.times.len(), 121);
    let report = check_walk(&samples, &pins());
    eprintln!("Assimp: {report:#?}");
}

//! `pin A, B auto(..)` end to end: `scripts/walk_auto.kin` (the walk with its contacts found
//! instead of declared) finds each sole's contacts within two frames of the ranges
//! `scripts/walk.kin` declares, pins them (the soles stop sliding), and `kinema run` lists
//! the intervals; the statement formats and parses back the same in both parsers.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "cleanup_support/mod.rs"]
mod support;

use kinema::model::Model;
use support::*;

/// The walk's frame time (it is sampled at 60 fps).
const FRAME: f64 = 1.0 / 60.0;

fn walk_auto() -> Model {
    kinema::lang::load_file_with_fps(&repo("scripts/walk_auto.kin"), None)
        .unwrap_or_else(|d| panic!("{d:?}"))
        .0
}

#[test]
fn the_contacts_found_are_the_declared_ones_and_the_soles_stop() {
    let model = walk_auto();
    let anim = model
        .animations
        .iter()
        .find(|a| a.name == "walk_auto")
        .unwrap();
    let only = |name: &str| -> Model {
        let mut m = model.clone();
        m.animations.retain(|a| a.name == name);
        m
    };
    let auto = only("walk_auto");
    for side in ["l_sole", "r_sole"] {
        let found: Vec<(f64, f64)> = anim
            .contacts
            .iter()
            .filter(|c| c.effector == side)
            .map(|c| (c.range[0], c.range[1]))
            .collect();
        assert_matched(&found, &declared(side), 2.0 * FRAME, side);
        // The same walk without IK, and with the found pins: the skate over the contacts.
        let path = path_of(&auto, side);
        let plain = kinema::lang::load_file_with_fps(&walk_without_pins_here(), None)
            .unwrap()
            .0;
        let unpinned = path_of(&plain, side);
        let before = skate_per_second(&anim.times, &unpinned, &found);
        let after = skate_per_second(&anim.times, &path, &found);
        assert!(before > 0.05, "{side}: the unpinned walk skates: {before}");
        assert!(before >= 100.0 * after, "{side}: skate {before} -> {after}");
    }
}

/// `scripts/walk.kin` without its pins, written beside `humanoid.kin` in a folder that
/// outlives the test's reads.
fn walk_without_pins_here() -> std::path::PathBuf {
    let dir = tempfile::tempdir().unwrap().keep();
    walk_without_pins(&dir)
}

#[test]
fn run_lists_the_contacts_found() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("walk.glb");
    let script = repo("scripts/walk_auto.kin");
    let (code, stdout, err) =
        kinema(&["run", script.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for side in ["l_sole", "r_sole"] {
        assert!(
            stdout.contains(&format!("  contact {side} ")),
            "{side} missing from:\n{stdout}"
        );
    }
    let (code, json, err) = kinema(&["eval", script.to_str().unwrap(), "--json", "--metrics"]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
    let contacts = doc["metrics"]["contacts"].as_array().unwrap();
    assert_eq!(
        contacts
            .iter()
            .filter(|c| c["animation"] == "walk_auto")
            .count(),
        3,
        "l_sole once, r_sole twice: {contacts:?}"
    );
}

#[test]
fn the_statement_formats_and_parses_back() {
    let src = "skeleton leg {\n  root hips at (0, 1, 0) {\n    joint knee: hinge(x) at (0, -0.5, 0) {\n      effector sole at (0, -0.5, 0)\n      effector toe at (0, -0.5, 0.1)\n    }\n  }\n}\n\nanimation kick on leg {\n  fps 30\n  0s: { knee = 0deg }\n  1s: { knee = 40deg }\n  pin sole,toe   auto ( speed : 30cm/s , height: 1cm, blend: 3f, min_duration: 40ms, )\n  pin toe auto\n}\n";
    let formatted = kinema::lang::format_source(src).unwrap();
    assert!(
        formatted.contains(
            "  pin sole, toe auto(speed: 30cm/s, height: 1cm, blend: 3f, min_duration: 40ms)\n"
        ) && formatted.contains("  pin toe auto\n"),
        "{formatted}"
    );
    assert_eq!(kinema::lang::format_source(&formatted).unwrap(), formatted);
    let (model, warnings) = kinema::lang::eval_source("kick.kin", &formatted).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(model.animations.len(), 1);
}

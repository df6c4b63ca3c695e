//! `kinema cleanup` on `scripts/walk.kin` with its pins removed, exported to BVH: it finds
//! both feet's contacts within 2 frames of the ones the original declares, cuts the foot
//! skate by at least 100x (measured here, on the file it writes), and no joint moves more
//! between two frames than the input's largest frame-to-frame step.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "cleanup_support/mod.rs"]
mod support;

use support::*;

/// The walk's frame time (it is sampled at 60 fps).
const FRAME: f64 = 1.0 / 60.0;

#[test]
fn cleanup_finds_the_walks_contacts_and_removes_the_skate() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = walk_bvh(dir.path());
    let out = dir.path().join("clean.bvh");
    // Default flags: the 0.3 m/s. The unpinned stance foot is faster than that for
    // up to three frames at a time around its keys (0.38 m/s), while it stays on the floor:
    // the detector keeps such a skid inside the contact.
    let (code, stdout, err) = kinema(&[
        "cleanup",
        bvh.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}\n{stdout}");
    // BVH keeps effectors as End Sites: the soles come back as `l_ankle_end`, `r_ankle_end`,
    // and cleanup found them by the ankles' names.
    for (side, foot) in [("l_sole", "l_ankle_end"), ("r_sole", "r_ankle_end")] {
        let found = printed_contacts(&stdout, foot);
        assert_matched(&found, &declared(side), 2.0 * FRAME, foot);
        let (before, after) = printed_skate(&stdout, foot);
        assert!(before > 0.05, "the unpinned walk skates: {before}");
        assert!(before >= 100.0 * after, "{foot}: skate {before} -> {after}");
        // Measured here on the files: the input and the written output.
        let input = read_motion(&bvh);
        let cleaned = read_motion(&out);
        let times = &cleaned.animations[0].times;
        let s_in = skate_per_second(times, &path_of(&input, foot), &found);
        let s_out = skate_per_second(times, &path_of(&cleaned, foot), &found);
        assert!(
            (s_in - before).abs() < 1e-3 * before.max(1e-3),
            "{s_in} vs {before}"
        );
        assert!(
            s_in >= 100.0 * s_out,
            "{foot}: file skate {s_in} -> {s_out}"
        );
    }
    let (step_before, step_after) = printed_steps(&stdout);
    assert!(
        step_after <= step_before + 1e-6,
        "a pop: {step_before} -> {step_after}"
    );
}

#[test]
fn cleanup_writes_a_kin_script_that_runs() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = walk_bvh(dir.path());
    let out = dir.path().join("clean.kin");
    let (code, stdout, err) = kinema(&[
        "cleanup",
        bvh.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}\n{stdout}");
    let (code, _, err) = kinema(&["check", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn unknown_feet_and_bad_thresholds_are_errors_with_hints() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = walk_bvh(dir.path());
    let out = dir.path().join("clean.bvh");
    let b = bvh.to_str().unwrap();
    let o = out.to_str().unwrap();
    let (code, _, err) = kinema(&["cleanup", b, "-o", o, "--feet", "l_ankle_ned,r_ankle_end"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("no joint or effector `l_ankle_ned`")
            && err.contains("did you mean `l_ankle_end`"),
        "{err}"
    );
    let (code, _, err) = kinema(&["cleanup", b, "-o", o, "--speed=-1"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--speed") && err.contains("0 to 10 m/s"),
        "{err}"
    );
    let (code, _, err) = kinema(&[
        "cleanup",
        b,
        "-o",
        &dir.path().join("x.txt").display().to_string(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(!out.exists(), "nothing written on errors");
    // A skeleton whose names say nothing about feet: an error with the hint to name them.
    let chain = dir.path().join("chain.kin");
    std::fs::write(
        &chain,
        "skeleton s {\n  root base at (0, 0, 0) {\n    joint a: hinge(x) at (0, 1, 0) {\n      effector tip at (0, 1, 0)\n    }\n  }\n}\nanimation m on s {\n  0s: { a = 0deg }\n  1s: { a = 30deg }\n}\n",
    )
    .unwrap();
    let (code, _, err) = kinema(&["cleanup", chain.to_str().unwrap(), "-o", o]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--feet"), "{err}");
}

#[test]
fn every_contact_parameter_has_its_flag() {
    let (code, help, _) = kinema(&["cleanup", "--help"]);
    assert_eq!(code, 0);
    for spec in kinema::anim::CONTACT_PARAMS {
        let flag = format!("--{}", spec.name.replace('_', "-"));
        assert!(help.contains(&flag), "{flag} missing from:\n{help}");
    }
}

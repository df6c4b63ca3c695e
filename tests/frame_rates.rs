//! Frame rates whose period `1 / fps` is not a usable number are refused in every layer
//! (hostile input): `fps 1e-320` is positive but its BVH `Frame Time` was `inf`, and a
//! BVH's `Frame Time: 1e-300` made `kinema import` write a script that did not check.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::{Command, Output};

const KINEMA: &str = env!("CARGO_BIN_EXE_kinema");

const ARM: &str = "skeleton arm {
  root pelvis at (0, 1, 0) {
    joint elbow: hinge(x) at (0, -0.3, 0) limits(-150deg..0deg) {
      effector hand at (0, -0.08, 0)
    }
  }
}
pose start on arm {}
";

const BVH_HEAD: &str = "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition \
    Yposition Zposition Zrotation Xrotation Yrotation\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\n\
    MOTION\nFrames: 3\n";

fn kinema(args: &[&str]) -> Output {
    Command::new(KINEMA).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_owned()
}

/// `NAME.kin` in `dir`: the arm and a one-second animation with `fps` lines before its keys.
fn one_second(dir: &Path, name: &str, fps: &str) -> String {
    let anim = format!("animation a on arm {{\n{fps}  0s: start\n  1s: start\n}}\n");
    write(dir, &format!("{name}.kin"), &format!("{ARM}{anim}"))
}

#[test]
fn a_script_rate_too_low_for_a_finite_frame_time_is_a_diagnostic() {
    let dir = tempfile::tempdir().unwrap();
    for fps in ["1e-320", "1e-300", "0.0001"] {
        let kin = one_second(dir.path(), "slow", &format!("  fps {fps}\n"));
        let out = dir.path().join("slow.bvh");
        for args in [
            vec!["check", &kin],
            vec!["run", &kin, "-o", out.to_str().unwrap()],
        ] {
            let o = kinema(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "fps {fps}, {args:?}: {err}");
            assert!(err.contains("`fps` must be at least 0.001"), "{err}");
            assert!(err.contains("too low a rate"), "a label at the rate: {err}");
            assert!(!out.exists(), "fps {fps}: nothing written");
        }
    }
    // The floor itself is a rate.
    let kin = one_second(dir.path(), "floor", "  fps 0.001\n");
    let o = kinema(&["check", &kin]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn fps_and_bake_flags_take_the_same_floor() {
    let dir = tempfile::tempdir().unwrap();
    let kin = one_second(dir.path(), "a", "");
    let out = dir.path().join("a.bvh");
    for flag in ["--fps", "--bake"] {
        let o = kinema(&["run", &kin, flag, "1e-320", "-o", out.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flag}: {err}");
        assert!(err.contains("from 0.001 to 10000"), "{flag}: {err}");
        assert!(!out.exists(), "{flag}: nothing written");
    }
}

#[test]
fn a_bvh_frame_time_outside_the_rates_is_refused_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let rig = write(dir.path(), "rig.kin", ARM);
    for dt in ["1e-300", "1e-9", "1e300", "1e30"] {
        let bvh = write(
            dir.path(),
            "take.bvh",
            &format!("{BVH_HEAD}Frame Time: {dt}\n0 1 0 0 0 0\n0 1 0 0 0 0\n0 1 0 0 0 0\n"),
        );
        let kin_out = dir.path().join("take.kin");
        let glb_out = dir.path().join("take.glb");
        for (args, out) in [
            (
                vec!["import", &bvh, "-o", kin_out.to_str().unwrap()],
                &kin_out,
            ),
            (
                vec![
                    "retarget",
                    &bvh,
                    "--onto",
                    &rig,
                    "-o",
                    glb_out.to_str().unwrap(),
                ],
                &glb_out,
            ),
            (
                vec!["cleanup", &bvh, "-o", glb_out.to_str().unwrap()],
                &glb_out,
            ),
        ] {
            let o = kinema(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{dt} {args:?}: {err}");
            assert!(err.contains("the frame time"), "{dt} {args:?}: {err}");
            assert!(err.contains("BVH 13:13"), "{dt}: at `Frame Time`: {err}");
            assert!(!err.contains("a bug in"), "{dt}: {err}");
            assert!(!out.exists(), "{dt} {args:?}: nothing written");
        }
    }
    // An ordinary mocap rate still reads.
    let bvh = write(
        dir.path(),
        "take.bvh",
        &format!("{BVH_HEAD}Frame Time: 0.008333\n0 1 0 0 0 0\n0 1 0 0 0 0\n0 1 0 0 0 0\n"),
    );
    let out = dir.path().join("ok.kin");
    let o = kinema(&["import", &bvh, "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
}

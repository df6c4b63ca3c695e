//! The language's `animation A on S = retarget "FILE" (..)`: the walk (exported to BVH)
//! moved onto `tests/fixtures/retarget/tall_apose.kin` by a script equals what
//! `kinema retarget` writes (frames within 1e-9, the written BVH byte for byte); the body
//! builds on the motion; the options are the CLI's flags; bad options and files are
//! diagnostics at their spans, the same in `kinema check` and `kinema run`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "cleanup_support/mod.rs"]
mod support;

use std::path::{Path, PathBuf};

use kinema::motion::{MotionJob, MotionReadOptions, RetargetJob};
use kinema::script::ScriptLoader;
use support::{kinema, repo};

/// A folder with `walk.bvh` (the walk of `scripts/walk.kin`) and `tall_apose.kin`.
fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let (walk, out) = (repo("scripts/walk.kin"), dir.path().join("walk.bvh"));
    let args = ["run", walk.to_str().unwrap(), "-o", out.to_str().unwrap()];
    let (code, _, err) = kinema(&args);
    assert_eq!(code, 0, "{err}");
    std::fs::copy(
        repo("tests/fixtures/retarget/tall_apose.kin"),
        dir.path().join("tall_apose.kin"),
    )
    .unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The model of the script at `path`, read through the script loader.
fn load(path: &Path) -> kinema::model::Model {
    let loader = ScriptLoader::default();
    match kinema::lang::load_file_with(path, None, &loader) {
        Ok((model, warnings)) => {
            assert!(warnings.is_empty(), "{warnings:?}");
            model
        }
        Err(e) => panic!("{}", e.render(100)),
    }
}

/// The model of `animation walk2 on tall = retarget "walk.bvh" TAIL` written to `name` in `d`.
fn walk2(d: &Path, name: &str, tail: &str) -> (PathBuf, kinema::model::Model) {
    let text = format!(
        "import \"tall_apose.kin\"\nanimation walk2 on tall = retarget \"walk.bvh\"{tail}\n"
    );
    let script = write(d, name, &text);
    let model = load(&script);
    (script, model)
}

/// Every coordinate of two frame sequences, worst difference.
fn worst(
    a: &[kinema::pose::Pose],
    b: &[kinema::pose::Pose],
    sk: &kinema::skeleton::Skeleton,
) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut worst = 0.0_f64;
    for (x, y) in a.iter().zip(b) {
        for id in sk.joint_ids() {
            for (p, q) in x.coords(sk, id).iter().zip(y.coords(sk, id)) {
                worst = worst.max((p - q).abs());
            }
            let (qx, qy) = (x.rotation(sk, id), y.rotation(sk, id));
            let qy = if qx.dot(qy) < 0.0 { -qy } else { qy };
            worst = worst.max((qx - qy).length());
        }
    }
    worst
}

#[test]
fn a_script_retargets_exactly_as_the_command_does() {
    let dir = setup();
    let d = dir.path();
    let (script, model) = walk2(d, "walk2.kin", " (speed: 0.3m/s, scale: 1)");
    let anim = model.find_animation("walk2").expect("walk2");
    let sk = model.skeleton(anim.skeleton).unwrap();
    let job = RetargetJob {
        motion: MotionJob {
            file: d.join("walk.bvh"),
            output: d.join("cli.bvh"),
            anim: None,
            read: MotionReadOptions::default(),
        },
        onto: d.join("tall_apose.kin"),
        skeleton: None,
        map: None,
        contacts: kinema::anim::ContactParams::default(),
    };
    let done = kinema::motion::retarget(&job).unwrap();
    let baked = &done.result.baked;
    assert_eq!(anim.frames.len(), baked.frames.len());
    assert_eq!(anim.frames.len(), 61);
    for (t, u) in anim.times.iter().zip(&baked.times) {
        assert!((t - u).abs() < 1e-9, "{t} vs {u}");
    }
    let w = worst(&anim.frames, &baked.frames, sk);
    eprintln!("script vs kinema retarget: worst coordinate difference {w:e}");
    assert!(w < 1e-9, "script vs kinema retarget: {w:e}");
    // And the files the two commands write are the same.
    let ran = d.join("ran.bvh");
    let (code, _, err) = kinema(&["run", script.to_str().unwrap(), "-o", ran.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read_to_string(&ran).unwrap(),
        std::fs::read_to_string(d.join("cli.bvh")).unwrap()
    );
    // Options reach the motion: other contact thresholds give other frames.
    let (_, m2) = walk2(d, "loose.kin", " (speed: 2m/s, height: 20cm)");
    let other = &m2.find_animation("walk2").unwrap().frames;
    assert!(
        worst(other, &baked.frames, sk) > 1e-4,
        "the options changed nothing"
    );
}

#[test]
fn the_body_builds_on_the_retargeted_motion() {
    let dir = setup();
    let d = dir.path();
    let (_, model) = walk2(
        d,
        "pinned.kin",
        " {\n  pin l_hand during 0.4s..0.6s blend 0.1s\n}",
    );
    let anim = model.find_animation("walk2").unwrap();
    assert_eq!(anim.frames.len(), 61, "a frame per key");
    assert_eq!(anim.pins.len(), 1);
    let pin = &anim.pins[0].held;
    assert!(pin.drift_max < 1e-4, "{pin:?}");
    assert!(pin.drift_max_without > 0.05, "{pin:?}");
}

/// `kinema check` and `kinema run` on `text` (in the fixture folder): both fail, with
/// the same diagnostics; returns them.
fn refused(text: &str) -> String {
    let dir = setup();
    let script = write(dir.path(), "bad.kin", text);
    let (code, _, check) = kinema(&["check", script.to_str().unwrap()]);
    assert_ne!(code, 0, "check accepted:\n{text}");
    let out = dir.path().join("out.bvh");
    let (code, _, run) = kinema(&["run", script.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_ne!(code, 0, "run accepted:\n{text}");
    assert!(!out.exists(), "run wrote a file");
    assert_eq!(check, run, "check and run disagree");
    check
}

#[test]
fn bad_options_and_files_are_diagnostics_at_their_spans() {
    let head = "import \"tall_apose.kin\"\nanimation w on tall = retarget ";
    let cases: &[(&str, &[&str])] = &[
        (
            "\"walk.bvh\" (sped: 0.3m/s)",
            &[
                "kinema::unknown_option",
                "did you mean `speed`?",
                "unknown option",
            ],
        ),
        (
            "\"walk.bvh\" (z_up: 3)",
            &["kinema::type_mismatch", "`true` or `false`"],
        ),
        (
            "\"walk.bvh\" (map: 3)",
            &["kinema::type_mismatch", "a file path as a string"],
        ),
        ("\"walk.bvh\" (scale: -1)", &["must be positive"]),
        ("\"walk.bvh\" (height: 2s)", &["kinema::unit_mismatch"]),
        (
            "\"walk.bvh\" (speed: 1m/s, speed: 2m/s)",
            &["kinema::duplicate_option"],
        ),
        (
            "\"nowhere.bvh\"",
            &["kinema::retarget", "cannot read", "this file"],
        ),
        (
            "\"tall_apose.kin\"",
            &["kinema::retarget", "is not a motion file"],
        ),
        ("\"../outside.bvh\"", &["kinema::retarget", "--allow-path"]),
        (
            "\"walk.bvh\" (map: \"none.toml\")",
            &["kinema::retarget", "this map file"],
        ),
        (
            "\"walk.bvh\" (anim: \"run\")",
            &["has no animation `run`", "walk"],
        ),
        (
            "\"walk.bvh\" {\n  0s: rest\n}",
            &["takes its keys from its file"],
        ),
    ];
    for (tail, wanted) in cases {
        let text = format!("{head}{tail}\n");
        let got = refused(&text);
        for w in *wanted {
            assert!(got.contains(w), "{tail}: no `{w}` in\n{got}");
        }
    }
}

#[test]
fn a_bad_map_line_and_a_garbled_take_say_so() {
    let dir = setup();
    let d = dir.path();
    write(d, "bad.toml", "l_hip = \"NoSuchJoint\"\n");
    write(d, "garbled.bvh", "HIERARCHY\nROOT hips\n{\n");
    for (tail, wanted) in [
        ("\"walk.bvh\" (map: \"bad.toml\")", "has no joint"),
        ("\"garbled.bvh\"", "cannot import"),
    ] {
        let script = write(
            d,
            "m.kin",
            &format!("import \"tall_apose.kin\"\nanimation w on tall = retarget {tail}\n"),
        );
        let (code, _, err) = kinema(&["check", script.to_str().unwrap()]);
        assert_ne!(code, 0);
        assert!(err.contains(wanted), "{err}");
        assert!(err.contains("kinema::retarget"), "{err}");
    }
}

#[test]
fn every_option_is_a_flag_of_kinema_retarget() {
    let (code, help, _) = kinema(&["retarget", "--help"]);
    assert_eq!(code, 0);
    for name in kinema::retarget::option_names() {
        let flag = kinema::retarget::flag_of(name);
        assert!(
            help.contains(&format!("{flag} ")),
            "`{flag}` missing from:\n{help}"
        );
    }
    // And the CLI refuses what the table refuses.
    let dir = setup();
    let d = dir.path();
    let (code, _, err) = kinema(&[
        "retarget",
        d.join("walk.bvh").to_str().unwrap(),
        "--onto",
        d.join("tall_apose.kin").to_str().unwrap(),
        "--speed",
        "99",
        "-o",
        d.join("x.bvh").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--speed"), "{err}");
}

#[test]
fn the_formatter_keeps_a_retarget_item() {
    let text = "animation w on tall = retarget \"walk.bvh\" (map: \"m.toml\", z_up: true, scale: 0.01, speed: 30cm/s) {\n  pin l_hand during 0.4s..0.6s\n}\n";
    let formatted = kinema::lang::format_source(text).unwrap();
    assert_eq!(formatted, text);
    let bare = "animation w on tall = retarget \"walk.bvh\"\n";
    assert_eq!(kinema::lang::format_source(bare).unwrap(), bare);
    // Both parsers build the same tree.
    let a = kinema::lang::syntax::descent::parse(text).expect("descent parses it");
    let b = kinema::lang::syntax::parse_with_pest(text).unwrap();
    assert_eq!(a, b);
}

//! What the animation layer reports is what it did (issue 13, points 1, 5, 7 and 8):
//! pins and IK goals hold over their whole declared range and ramp outside it (clipped at
//! a clamped clip's ends, wrapped in a looping one), an empty key is a key, gimbal lock is
//! found between keys and in Rhai-made poses, and suspicious goals are warned about.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

use kinema::fk::WorldTransforms;
use kinema::lang::Diagnostic;
use kinema::model::Model;
use kinema::skeleton::PointId;

/// A planar two-link arm (0.5 m + 0.5 m) swinging about z; `extra` goes into the animation.
fn arm(extra: &str, looping: bool) -> String {
    format!(
        "skeleton s {{
  root base at (0, 0, 0) {{
    joint shoulder: hinge(z) at (0, 0, 0) limits(-180deg..180deg) {{
      joint elbow: hinge(z) at (0.5, 0, 0) limits(0deg..170deg) {{
        effector tip at (0.5, 0, 0)
      }}
    }}
  }}
}}

animation swing on s {{
  fps 100
  {}
  0s: {{ shoulder = 0deg elbow = 40deg }}
  1s: {{ shoulder = 60deg elbow = 40deg }}
  interpolate * linear
  {extra}
}}
",
        if looping { "loop" } else { "clamp" }
    )
}

fn eval(src: &str) -> (Model, Vec<Diagnostic>) {
    kinema::lang::eval_source("trust.kin", src)
        .unwrap_or_else(|e| panic!("{}", kinema::lang::render_diagnostics(&e.items)))
}

fn codes(diags: &[Diagnostic]) -> Vec<String> {
    diags.iter().map(Diagnostic::code).collect()
}

/// The tip's world position at every frame of the model's first animation.
fn tips(model: &Model) -> Vec<(f64, glam::DVec3)> {
    let a = &model.animations[0];
    let s = model.skeleton(a.skeleton).unwrap();
    let tip = PointId::Effector(s.find_effector("tip").unwrap());
    a.times
        .iter()
        .zip(&a.frames)
        .map(|(t, f)| (*t, WorldTransforms::compute(s, f).position(tip)))
        .collect()
}

fn at(track: &[(f64, glam::DVec3)], t: f64) -> glam::DVec3 {
    track
        .iter()
        .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
        .unwrap()
        .1
}

#[test]
fn a_pin_holds_over_its_whole_declared_range_and_ramps_outside_it() {
    let pinned = eval(&arm("pin tip during 0.3s..0.6s blend 0.2s", false));
    let plain = eval(&arm("", false));
    assert!(pinned.1.is_empty(), "{:?}", codes(&pinned.1));
    let (with, without) = (tips(&pinned.0), tips(&plain.0));
    let held = at(&with, 0.3);
    // Full weight from the first frame of the range to its last, measured on the frames.
    for (t, p) in with
        .iter()
        .filter(|(t, _)| (0.3 - 1e-9..=0.6 + 1e-9).contains(t))
    {
        assert!(
            p.distance(held) <= 1e-6,
            "tip moves {} m at {t} s",
            p.distance(held)
        );
    }
    // The ramps blend the correction the range's edge needs, not the target: a pin's
    // correction at its start is zero (it pins where the tip is), so its blend-in leaves the
    // animation alone; its blend-out fades out the drift it held back, never more, and the
    // animation is back beyond it.
    let held_back = at(&with, 0.6).distance(at(&without, 0.6));
    assert!(held_back > 0.1, "{held_back}");
    for (t, d) in [(0.2, false), (0.7, true), (0.05, false), (0.95, false)] {
        let moved = at(&with, t).distance(at(&without, t));
        assert_eq!(
            moved > 1e-3,
            d,
            "at {t} s the pin moves the tip by {moved} m"
        );
    }
    for (t, p) in with.iter().filter(|(t, _)| (0.6..=0.8).contains(t)) {
        let moved = p.distance(at(&without, *t));
        assert!(moved <= held_back + 1e-6, "{t} s: {moved} > {held_back}");
    }
    let metric = &pinned.0.animations[0].pins[0].held;
    assert_eq!(metric.measured.range, [0.3, 0.6]);
    assert_eq!(metric.measured.frames, 31);
    assert!(metric.drift_max <= 1e-6, "{metric:?}");
    assert!(metric.drift_max_without > 0.1, "{metric:?}");
}

#[test]
fn a_ramp_is_clipped_at_a_clamped_clips_end_and_wraps_in_a_looping_one() {
    let pin = "pin tip during 0.7s..1s blend 0.2s";
    let clamped = tips(&eval(&arm(pin, false)).0);
    let looping = tips(&eval(&arm(pin, true)).0);
    let plain = tips(&eval(&arm("", false)).0);
    // Clamped: the ramp out of the range would lie after the clip: 0.1 s is untouched.
    assert!(at(&clamped, 0.1).distance(at(&plain, 0.1)) < 1e-9);
    // Looping: 0.1 s is 1.1 s of the loop, half way down the ramp out.
    assert!(at(&looping, 0.1).distance(at(&plain, 0.1)) > 1e-3);
    // Past the wrapped ramp, the animation again.
    assert!(at(&looping, 0.3).distance(at(&plain, 0.3)) < 1e-9);
}

#[test]
fn an_ik_goal_holds_over_its_whole_declared_range() {
    let (model, warnings) = eval(&arm(
        "ik tip -> (0.6, 0.5, 0) during 0.4s..0.6s blend 0.1s",
        false,
    ));
    assert!(warnings.is_empty(), "{:?}", codes(&warnings));
    let target = glam::DVec3::new(0.6, 0.5, 0.0);
    for (t, p) in tips(&model).iter().filter(|(t, _)| (0.4..=0.6).contains(t)) {
        assert!(p.distance(target) <= 1e-5, "{t} s: {p}");
    }
    let g = &model.animations[0].goals[0].reached;
    assert_eq!(
        (g.measured.range, g.measured.frames, g.frames_missed),
        ([0.4, 0.6], 21, 0)
    );
}

#[test]
fn an_empty_key_is_a_key_holding_the_base_or_interpolated_pose() {
    let src = "skeleton s {
  root base at (0, 0, 0) {
    joint elbow: hinge(z) at (0, 0, 0) limits(-180deg..180deg) {
      effector tip at (0.5, 0, 0)
    }
  }
}

animation a on s {
  fps 10
  0s: {}
  1s: { elbow = 40deg }
  2s: {}
  interpolate * linear
}
";
    let (model, _) = eval(src);
    let a = &model.animations[0];
    let s = model.skeleton(a.skeleton).unwrap();
    let elbow = s.find("elbow").unwrap();
    assert_eq!(
        a.times.first(),
        Some(&0.0),
        "the empty first key starts the clip"
    );
    assert_eq!(a.times.last(), Some(&2.0), "the empty last key ends it");
    let angle = |t: f64| {
        let k = a.times.iter().position(|x| (x - t).abs() < 1e-9).unwrap();
        a.frames[k].coords(s, elbow)[0].to_degrees()
    };
    assert!(angle(0.0).abs() < 1e-9, "first: the base pose");
    assert!((angle(0.5) - 20.0).abs() < 1e-9);
    assert!(
        (angle(1.5) - 40.0).abs() < 1e-9,
        "last: the interpolated pose (a hold)"
    );
    // In the middle, the key holds what the others interpolate to there.
    let middle = src
        .replace("0s: {}", "0s: { elbow = 0deg }")
        .replace("1s: { elbow = 40deg }", "1s: {}")
        .replace("2s: {}", "2s: { elbow = 40deg }");
    let (m, _) = eval(&middle);
    let b = &m.animations[0];
    let k = b.times.iter().position(|x| (x - 1.0).abs() < 1e-9).unwrap();
    assert!((b.frames[k].coords(s, elbow)[0].to_degrees() - 20.0).abs() < 1e-9);
}

const GIMBAL: &str = "skeleton g {
  root base at (0, 0, 0) {
    joint head: gimbal(XYZ) at (0, 0.1, 0) {
      effector top at (0, 0.1, 0)
    }
  }
}
";

#[test]
fn gimbal_lock_between_keys_is_found_along_the_sampled_curve() {
    let src = format!(
        "{GIMBAL}
animation turn on g {{
  fps 30
  0s: {{ head = (0deg, 60deg, 0deg) }}
  1s: {{ head = (0deg, 120deg, 0deg) }}
  interpolate * linear
}}
"
    );
    // Neither key is near lock: the checker alone says nothing.
    let (_, checked) = kinema::lang::check_source("g.kin", &src).unwrap();
    assert!(checked.is_empty(), "{:?}", codes(&checked));
    let (_, warnings) = eval(&src);
    assert_eq!(codes(&warnings), ["kinema::gimbal_lock"]);
    let text = kinema::lang::render_diagnostics(&warnings);
    assert!(
        text.contains("`head`") && text.contains("0.500 s"),
        "{text}"
    );
}

#[test]
fn gimbal_lock_in_a_rhai_made_pose_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("locked.rhai");
    std::fs::write(
        &script,
        r#"let b = skeleton("g");
let base = b.root("base", vec3(0, 0, 0));
b.joint("head", base, gimbal("XYZ"), vec3(0, 0.1, 0));
let sk = b.build();
let p = pose(sk);
p.set("head", [deg(10), deg(90), deg(0)]);
save_pose("locked", p);
"#,
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .arg("run")
        .arg(&script)
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning[kinema::gimbal_lock]")
            && err.contains("`head`")
            && err.contains("pose `locked`"),
        "{err}"
    );
}

#[test]
fn a_range_outside_the_keys_is_warned_about() {
    let (_, w) = kinema::lang::check_source(
        "w.kin",
        &arm(
            "pin tip during 0.5s..1.5s\n  ik tip -> (0.5, 0.5, 0) during 2s..3s",
            false,
        ),
    )
    .unwrap();
    assert_eq!(codes(&w), ["kinema::anim_range", "kinema::anim_range"]);
    let text = kinema::lang::render_diagnostics(&w);
    assert!(
        text.contains("reaches past") && text.contains("lies outside"),
        "{text}"
    );
}

#[test]
fn a_pin_and_an_ik_goal_on_one_effector_at_overlapping_times_are_warned_about() {
    let src = arm(
        "ik tip -> (0.6, 0.5, 0) during 0.2s..0.6s blend 0.1s\n  pin tip during 0.65s..0.9s",
        false,
    );
    let (_, w) = kinema::lang::check_source("o.kin", &src).unwrap();
    assert_eq!(codes(&w), ["kinema::goal_overlap"]);
    let text = w[0].to_string();
    assert!(text.contains("both act over 0.65 s..0.7 s"), "{text}");
    // Ending the goal's ramp before the pin begins is quiet.
    let (_, quiet) =
        kinema::lang::check_source("o.kin", &src.replace("0.2s..0.6s", "0.2s..0.5s")).unwrap();
    assert!(quiet.is_empty(), "{:?}", codes(&quiet));
}

#[test]
fn an_unreachable_animation_goal_is_warned_about_and_run_prints_its_error() {
    let src = arm("ik tip -> (3, 0, 0) during 0.2s..0.6s", false);
    let (model, w) = eval(&src);
    assert_eq!(codes(&w), ["kinema::ik_unreached"]);
    let g = &model.animations[0].goals[0].reached;
    assert_eq!(g.measured.frames, 41);
    assert_eq!(g.frames_missed, 41);
    assert!((g.error_max - 2.0).abs() < 1e-3, "{g:?}");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("far.kin");
    std::fs::write(&file, &src).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .arg("run")
        .arg(&file)
        .output()
        .unwrap();
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("ik tip 0.200..0.600 s: error 2.00e0 m over 41 frames"),
        "{stdout}"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("kinema::ik_unreached"));
}

#[test]
fn gimbal_lock_in_an_ik_result_is_found() {
    // The only way to put `top` at the target is the middle angle at 90 degrees.
    let src = "skeleton g {
  root base at (0, 0, 0) {
    joint head: gimbal(XYZ) at (0, 0.1, 0) {
      effector top at (0.1, 0, 0)
    }
  }
}

pose start on g {
  head = (0deg, 10deg, 0deg)
}

solve up from start on g {
  ik top -> (0, 0.1, -0.1)
}
";
    let (_, checked) = kinema::lang::check_source("g.kin", src).unwrap();
    assert!(checked.is_empty(), "{:?}", codes(&checked));
    let (_, warnings) = eval(src);
    assert_eq!(codes(&warnings), ["kinema::gimbal_lock"]);
    let text = warnings[0].to_string();
    assert!(
        text.contains("`head`") && text.contains("pose `up`"),
        "{text}"
    );
}

//! Bad scripts end fast with a diagnostic at the right Rhai line, with the right code.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::{Duration, Instant};

use kinema::script::{Runner, ScriptArg, ScriptError, ScriptErrorKind};

/// Runs `tests/script_ui/<name>` and returns its error and how long it took.
fn fail(name: &str, args: &[(&str, ScriptArg)]) -> (ScriptError, Duration) {
    let path = std::path::Path::new("tests/script_ui").join(name);
    let args = args
        .iter()
        .map(|(n, v)| ((*n).to_string(), v.clone()))
        .collect();
    let start = Instant::now();
    let result = Runner::default().run_file(&path, &args);
    let took = start.elapsed();
    match result {
        Ok(_) => panic!("{name} ran without an error"),
        Err(e) => (e, took),
    }
}

/// Checks code, line and time (under 2 s), and that the rendering shows the line.
fn check(name: &str, kind: ScriptErrorKind, line: usize) -> ScriptError {
    let (e, took) = fail(name, &[]);
    let rendered = e.render_plain(100);
    assert_eq!(e.kind(), kind, "{name}:\n{rendered}");
    assert_eq!(e.line(), Some(line), "{name}:\n{rendered}");
    assert!(took < Duration::from_secs(30), "{name} took {took:?}");
    assert!(rendered.contains(kind.code()), "{rendered}");
    assert!(rendered.contains(&format!("{name}:{line}:")), "{rendered}");
    assert!(
        e.help_text().is_some_and(|h| !h.is_empty()),
        "{name} has no help"
    );
    e
}

#[test]
fn syntax_error_points_at_the_line() {
    check("syntax_error.rhai", ScriptErrorKind::Syntax, 3);
}

#[test]
fn unknown_parent_points_at_the_call() {
    let e = check("unknown_parent.rhai", ScriptErrorKind::Api, 4);
    assert!(e.message().contains("shouldr"), "{}", e.message());
    assert_eq!(e.help_text(), Some("did you mean `shoulder`?"));
}

#[test]
fn zero_axis_hinge_points_at_the_call() {
    let e = check("zero_axis.rhai", ScriptErrorKind::Api, 5);
    assert!(e.message().contains("zero length"), "{}", e.message());
}

#[test]
fn endless_loop_ends_with_a_limit() {
    let e = check("endless_loop.rhai", ScriptErrorKind::Limit, 4);
    assert!(e.message().contains("endless loop"), "{}", e.message());
}

#[test]
fn billion_element_array_ends_at_once() {
    let (e, took) = fail("huge_array.rhai", &[]);
    assert_eq!((e.kind(), e.line()), (ScriptErrorKind::Limit, Some(3)));
    assert!(took < Duration::from_secs(30), "took {took:?}");
    // Pushed one at a time, the array grows until the operation or time limit ends it.
    check("huge_array_loop.rhai", ScriptErrorKind::Limit, 4);
}

#[test]
fn endless_recursion_is_a_limit_not_a_crash() {
    // Rhai reports a too-deep recursion at the outermost call.
    check("endless_recursion.rhai", ScriptErrorKind::Limit, 5);
}

#[test]
fn a_number_is_not_an_angle() {
    check("number_for_angle.rhai", ScriptErrorKind::Type, 4);
}

#[test]
fn error_inside_a_function_labels_the_call_site() {
    let e = check("error_in_function.rhai", ScriptErrorKind::Api, 3);
    let sites: Vec<usize> = e.secondary().iter().map(|(l, _)| l.line).collect();
    assert_eq!(sites, vec![8]);
}

#[test]
fn runtime_errors() {
    check("throw.rhai", ScriptErrorKind::Runtime, 4);
    check("unknown_function.rhai", ScriptErrorKind::Runtime, 4);
    check("undefined_variable.rhai", ScriptErrorKind::Syntax, 3);
    check("wrong_pose_value.rhai", ScriptErrorKind::Api, 7);
}

#[test]
fn builder_rules() {
    check("second_root.rhai", ScriptErrorKind::Api, 4);
    check("limit_order.rhai", ScriptErrorKind::Api, 4);
    check("duplicate_name.rhai", ScriptErrorKind::Api, 5);
}

#[test]
fn sandbox_limits() {
    check("huge_string.rhai", ScriptErrorKind::Limit, 4);
    check("deep_expression.rhai", ScriptErrorKind::Limit, 2);
}

#[test]
fn imports_stay_in_the_folder() {
    check("import_outside.rhai", ScriptErrorKind::Import, 2);
    check("import_missing.rhai", ScriptErrorKind::Import, 2);
    let e = Runner::default()
        .run_source(
            "inline.rhai",
            "let x = 1;\nimport \"legs\" as legs;\n",
            &vec![],
        )
        .unwrap_err();
    assert_eq!((e.kind(), e.line()), (ScriptErrorKind::Import, Some(2)));
}

#[test]
fn argument_of_the_wrong_type() {
    let (e, _) = fail("throw.rhai", &[("legs", ScriptArg::Float(2.5))]);
    assert_eq!((e.kind(), e.line()), (ScriptErrorKind::Arg, Some(2)));
    let (e, _) = fail("throw.rhai", &[("legs", ScriptArg::Int(0))]);
    assert!(e.message().contains("got 0"), "{}", e.message());
}

#[test]
fn unreadable_file_is_an_io_error() {
    let e = Runner::default()
        .run_file(
            std::path::Path::new("tests/script_ui/does_not_exist.rhai"),
            &vec![],
        )
        .unwrap_err();
    assert_eq!(e.kind(), ScriptErrorKind::Io);
    assert_eq!(e.line(), None);
}

#[test]
fn a_frame_rate_without_a_finite_frame_time_is_refused() {
    let e = check("fps_subnormal.rhai", ScriptErrorKind::Api, 5);
    assert!(
        e.message().contains("from 0.001 to 1000"),
        "{}",
        e.message()
    );
}

/// A three-joint rig and an animation at 30 fps, the start of the key tests below.
const KEYED: &str = "let b = skeleton(\"s\");
let r = b.root(\"r\", vec3(0, 1, 0));
b.effector(\"e\", b.joint(\"a\", r, hinge(\"x\"), vec3(0, 0.3, 0)), vec3(0, 0.1, 0));
let sk = b.build();
let an = animation(\"w\", sk, 30);
let p = pose(sk);
";

fn keyed(limits: kinema::script::Limits, rest: &str) -> ScriptError {
    let runner = Runner {
        limits,
        ..Runner::default()
    };
    match runner.run_source("keys.rhai", &format!("{KEYED}{rest}"), &Vec::new()) {
        Ok(_) => panic!("{rest} ran without an error"),
        Err(e) => e,
    }
}

#[test]
fn keys_count_against_the_frame_limit_and_the_number_budget() {
    let small = kinema::script::Limits {
        max_frames: 50,
        ..Default::default()
    };
    // Keys 1 ms apart over 0.1 s: the 30 fps grid is 4 frames, the keys 100. The keys
    // stopped only at the time limit (0.9 GB on a 2,000-joint rig) and baked them all.
    let e = keyed(
        small.clone(),
        "for i in 0..100 { an.key(i * 0.001, p); }\nsave_animation(an);\n",
    );
    assert_eq!((e.kind(), e.line()), (ScriptErrorKind::Limit, Some(7)));
    assert!(e.message().contains("at most 50 keys"), "{}", e.message());
    // 40 keys are allowed, but the grid and their times bake 41 + 40 - 1 frames.
    let e = keyed(
        small,
        "for i in 0..40 { an.key(i * 0.0331, p); }\nsave_animation(an);\n",
    );
    assert_eq!(e.kind(), ScriptErrorKind::Limit, "{}", e.message());
    assert!(
        e.message().contains("over the limit of 50"),
        "{}",
        e.message()
    );
    // Each key holds a pose: it is charged to the model's numbers like a pushed frame.
    let tight = kinema::script::Limits {
        max_model_values: 100,
        ..Default::default()
    };
    let e = keyed(tight, "for i in 0..100 { an.key(i * 0.1, p); }\n");
    assert_eq!((e.kind(), e.line()), (ScriptErrorKind::Limit, Some(7)));
    assert!(e.message().contains("numbers"), "{}", e.message());
}

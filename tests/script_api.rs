//! The Rhai API's behaviour: values print as the conventions write them, arguments arrive
//! typed, keyed animations go through the animation layer, `solve` through the IK layer,
//! imports resolve next to the script.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod script_common;

use kinema::script::{Runner, ScriptArg, ScriptArgs, ScriptErrorKind, generate_skeleton};
use script_common::check_model;

fn run(src: &str, args: ScriptArgs) -> kinema::script::ScriptOutput {
    Runner::default()
        .run_source("test.rhai", src, &args)
        .unwrap_or_else(|e| panic!("{}", e.render_plain(100)))
}

fn printed(src: &str) -> Vec<String> {
    run(src, vec![]).printed
}

#[test]
fn quaternions_are_written_w_first() {
    let out = printed(
        r#"
        print(quat(1, 0, 0, 0));
        print(rot("z", deg(90)));
        let q = quat(0, 0, 1, 0);
        print(`${q.w} ${q.y}`);
        print(deg(30));
        print(vec3(1, 2.5, -3));
        print(euler("XYZ", deg(0), deg(0), deg(90)) == rot("z", deg(90)));
        "#,
    );
    assert_eq!(out[0], "quat(1, 0, 0, 0)");
    assert_eq!(out[1], "quat(0.707106781, 0, 0, 0.707106781)");
    assert_eq!(out[2], "0.0 1.0");
    assert_eq!(out[3], "30deg");
    assert_eq!(out[4], "vec3(1, 2.5, -3)");
}

#[test]
fn arguments_are_typed_in_scope_and_through_arg() {
    let args = vec![
        ("legs".to_string(), ScriptArg::parse_value("12")),
        ("scale".to_string(), ScriptArg::parse_value("0.5")),
        ("mirror".to_string(), ScriptArg::parse_value("true")),
        ("label".to_string(), ScriptArg::parse_value("bug")),
    ];
    let out = run(
        r#"
        print(type_of(legs)); print(type_of(scale)); print(type_of(mirror)); print(type_of(label));
        print(arg("legs", 1) + 1);
        print(arg("scale", 1.0) * 2.0);
        print(arg("missing", 7));
        print(arg("legs", 1.0));
        "#,
        args,
    )
    .printed;
    assert_eq!(
        out,
        ["i64", "f64", "bool", "string", "13", "1.0", "7", "12.0"]
    );
}

#[test]
fn keyed_animation_is_interpolated_by_the_anim_layer() {
    let out = run(
        r#"
        let b = skeleton("arm");
        let r = b.root("base", vec3(0, 0, 0));
        b.joint("elbow", r, hinge("x").limit(deg(-180), deg(180)), vec3(0, 0.3, 0));
        let sk = b.build();
        let a = animation("bend", sk, 10);
        a.key(0.0, pose(sk));
        a.key(1.0, pose(sk).with_joint("elbow", deg(-90)));
        a.interpolate("elbow", "linear");
        save_animation(a);
        "#,
        vec![],
    );
    check_model(&out.model).unwrap();
    let a = &out.model.animations[0];
    assert_eq!(a.frames.len(), 11);
    let s = &out.model.skeletons[0];
    let elbow = s.find("elbow").unwrap();
    let mid = a.frames[5].coords(s, elbow)[0];
    assert!((mid - (-45f64).to_radians()).abs() < 1e-9, "{mid}");
}

#[test]
fn solve_reaches_a_reachable_target() {
    let out = run(
        r#"
        let b = skeleton("arm");
        let r = b.root("base", vec3(0, 0, 0));
        let s = b.joint("shoulder", r, free(), vec3(0, 0, 0));
        let e = b.joint("elbow", s, hinge("z").limit(deg(-150), deg(150)), vec3(0, 0.3, 0));
        b.effector("hand", e, vec3(0, 0.25, 0));
        let sk = b.build();
        let target = pose(sk).with_joint("elbow", deg(40)).position("hand");
        let res = solve(pose(sk), [goal("hand", target)]);
        print(res.converged);
        print(res.pose.position("hand").distance(target) < 1e-4);
        save_pose("reach", res.pose);
        let far = solve(pose(sk), goal("hand", vec3(5, 0, 0)));
        print(far.converged);
        "#,
        vec![],
    );
    assert_eq!(out.printed, ["true", "true", "false"]);
    check_model(&out.model).unwrap();
}

#[test]
fn a_free_joint_takes_swing_and_twist_and_solves_stay_inside() {
    let out = run(
        r#"
        let b = skeleton("arm");
        let r = b.root("base", vec3(0, 0, 0));
        let s = b.joint("shoulder", r, free().swing(deg(30), deg(15)).twist(deg(-10), deg(10)), vec3(0, 0, 0));
        b.effector("hand", s, vec3(0, -0.5, 0));
        let sk = b.build();
        let side = solve(pose(sk), goal("hand", vec3(0.5, 0, 0)));
        print(side.converged);
        print(side.limited);
        save_pose("side", side.pose);
        let near = solve(pose(sk), goal("hand", vec3(0.0, -0.48, 0.14)));
        print(near.converged);
        print(near.limited);
        "#,
        vec![],
    );
    assert_eq!(out.printed, ["false", "true", "true", "false"]);
    let model = &out.model;
    let sk = &model.skeletons[0];
    for p in &model.poses {
        assert!(p.pose.limit_violations(sk, 1e-9).is_empty(), "{}", p.name);
    }
    let err = Runner::default()
        .run_source("t.rhai", "hinge(\"x\").swing(deg(10))", &vec![])
        .unwrap_err();
    assert!(
        err.render_plain(100).contains("takes no swing"),
        "{}",
        err.render_plain(100)
    );
}

#[test]
fn imports_resolve_next_to_the_script() {
    let s = generate_skeleton("tests/script_modules/rig.rhai", &vec![]).unwrap();
    assert_eq!(s.len(), 7);
    let e = Runner::default()
        .run_file(
            std::path::Path::new("tests/script_modules/uses_broken.rhai"),
            &vec![],
        )
        .unwrap_err();
    assert_eq!(e.kind(), ScriptErrorKind::Api);
    assert_eq!(e.source_name(), Some("parts/legs.rhai"));
    assert_eq!(e.line(), Some(9));
    // The call site in the main script is a related diagnostic.
    assert_eq!(e.related_errors().len(), 1);
    assert_eq!(e.related_errors()[0].line(), Some(5));
}

#[test]
fn generator_with_several_skeletons_must_return_one() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two.rhai");
    std::fs::write(
        &path,
        "let a = skeleton(\"a\"); a.root(\"r\", vec3(0,0,0)); a.build();\nlet b = skeleton(\"b\"); b.root(\"r\", vec3(0,0,0)); b.build();\nlet done = true;\n",
    )
    .unwrap();
    let e = generate_skeleton(&path, &vec![]).unwrap_err();
    assert_eq!(e.kind(), ScriptErrorKind::Output);
}

#[test]
fn com_and_support_distance_weigh_the_segments() {
    let out = run(
        r#"
        let b = skeleton("legs");
        let r = b.root("hips", vec3(0, 1, 0));
        let l = b.joint("l_hip", r, free(), vec3(0.1, 0, 0));
        b.effector("l_sole", l, vec3(0, -1, 0));
        let rr = b.joint("r_hip", r, free(), vec3(-0.1, 0, 0));
        b.effector("r_sole", rr, vec3(0, -1, 0.2));
        let sk = b.build();
        let p = pose(sk);
        // Legs of 10 kg centred halfway down, hips of 20 kg at their origin (no offset
        // children on average: (0.1 - 0.1) / 2 = 0).
        let m = #{ hips: 20.0, l_hip: 10, r_hip: 10.0 };
        let c = p.com(m);
        print(c);
        print(p.support_distance(m, ["l_sole", "r_sole"]));
        print(p.support_distance(m, ["l_sole"]));
        "#,
        vec![],
    );
    // z: r_hip's segment centre is at z = 0.1 (half its effector's offset): 10 * 0.1 / 40.
    assert_eq!(out.printed[0], "vec3(0, 0.75, 0.025)");
    // The segment from (0.1, 0) to (-0.1, 0.2) in (x, z): the CoM (0, 0.025) is off it.
    let d: f64 = out.printed[1].parse().unwrap();
    let want = (0.1f64 - 0.025) / 2f64.sqrt();
    assert!((d - want).abs() < 1e-9, "{d} vs {want}");
    let d: f64 = out.printed[2].parse().unwrap();
    assert!((d - (0.1f64.powi(2) + 0.025f64.powi(2)).sqrt()).abs() < 1e-9);
    let err = Runner::default()
        .run_source(
            "t.rhai",
            r#"let b = skeleton("s"); let r = b.root("base", vec3(0, 0, 0));
               b.effector("tip", r, vec3(0, 1, 0)); let sk = b.build();
               pose(sk).com(#{ base: -1.0 })"#,
            &vec![],
        )
        .unwrap_err();
    assert!(
        err.render_plain(100).contains("positive"),
        "{}",
        err.render_plain(100)
    );
}

//! Balance along time from Rhai (issue 19): `a.balance(points, t0, t1, #{tolerance, blend})`
//! on a keyed animation bakes with the balance step, and the model reports how it held, as
//! the language's `balance over .. during` does. `scripts/lean_balance.rhai` with and
//! without its balance: the CoM's worst distance from the support drops, and the feet stay
//! where the keys put them. Bad arguments end the run with an API error at the call's line
//! and a hint, checked by the language's rules (one table of options).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod balance_common;
mod script_common;

use kinema::fk::WorldTransforms;
use kinema::model::{BakedAnimation, Model};
use kinema::script::{Runner, ScriptArg, ScriptErrorKind};
use script_common::{check_model, script_path};

fn lean(balance: bool) -> Model {
    let args = vec![("balance".to_string(), ScriptArg::Bool(balance))];
    let out = Runner::default()
        .run_file(&script_path("lean_balance.rhai"), &args)
        .unwrap_or_else(|e| panic!("{}", e.render_plain(100)));
    check_model(&out.model).unwrap();
    out.model
}

const FEET: [&str; 4] = ["l_sole", "r_sole", "l_toe", "r_toe"];

/// The worst distance from the feet's polygon over `range` of `a`.
fn worst_distance(model: &Model, a: &BakedAnimation, range: [f64; 2]) -> f64 {
    balance_common::worst_distance(model, a, &FEET, range)
}

#[test]
fn balance_keeps_the_lean_over_the_feet() {
    let (plain, balanced) = (lean(false), lean(true));
    let (a0, a1) = (&plain.animations[0], &balanced.animations[0]);
    assert!(a0.balance.is_empty());
    assert_eq!(a1.balance.len(), 1);
    let held = &a1.balance[0].held;
    assert_eq!(held.support, FEET);
    assert_eq!(held.range, [0.2, 1.8]);
    assert_eq!(held.frames, 49);
    assert!((held.tolerance - 0.001).abs() < 1e-12);
    // Without the balance the lean leaves the support by centimetres; with it, the worst
    // frame is within the tolerance, and the metric is what the frames show.
    let without = worst_distance(&plain, a0, held.range);
    let with = worst_distance(&balanced, a1, held.range);
    assert!(without > 0.05, "the lean alone is {without} m outside");
    balance_common::assert_held(held, without, with, 50.0);
    // The feet stay where the keys put them (the plain bake's).
    let s = &balanced.skeletons[0];
    for (p0, p1) in a0.frames.iter().zip(&a1.frames) {
        let (w0, w1) = (
            WorldTransforms::compute(s, p0),
            WorldTransforms::compute(s, p1),
        );
        for f in FEET {
            let p = s.find_point(f).unwrap();
            let moved = w0.position(p).distance(w1.position(p));
            assert!(moved < 1e-3, "{f} moved {moved} m");
        }
    }
    // `kinema run` reports it.
    let text = kinema::report::summary(&balanced);
    assert!(
        text.contains("balance over l_sole, r_sole, l_toe, r_toe 0.200..1.800 s"),
        "{text}"
    );
}

/// The script up to its animation, then `tail`.
fn with_tail(tail: &str) -> String {
    let src = std::fs::read_to_string(script_path("lean_balance.rhai")).unwrap();
    let head = &src[..src.find("if arg(").unwrap()];
    format!("{head}{tail}\nsave_animation(a);\n")
}

#[test]
fn bad_balances_are_refused_with_a_hint() {
    let line_of = |src: &str| {
        src.lines()
            .position(|l| l.starts_with("a.balance"))
            .unwrap()
            + 1
    };
    for (tail, says, hint) in [
        (
            r#"a.balance(["l_sole", "r_sol"], 0.0, 2.0);"#,
            "r_sol",
            "support points are joints or effectors",
        ),
        (
            r#"a.balance(["l_sole"], 1.0, 1.0);"#,
            "start < end",
            "t0 < t1",
        ),
        (
            r#"a.balance(["l_sole"], 0.0, 2.0, #{weight: 2.0});"#,
            "`weight` does not apply to an animation's balance",
            "tolerance, blend",
        ),
        (
            r#"a.balance(["l_sole"], 0.0, 2.0, #{tolerence: 0.001});"#,
            "no option `tolerence`",
            "options: tolerance, blend",
        ),
        (
            r#"a.balance(["l_sole"], 0.0, 2.0, #{tolerance: -1.0});"#,
            "tolerance must be a positive",
            "positive number of metres",
        ),
        (
            r#"a.balance(["l_sole"], 0.0, 1.0, #{blend: 0.6});"#,
            "longer than half the range",
            "at most half the range",
        ),
        (
            "a.balance([\"l_sole\"], 0.0, 1.0);\na.balance([\"r_sole\"], 0.5, 2.0);",
            "overlaps another balance's 0 s..1 s",
            "one balance holds at a time",
        ),
        (
            r#"a.balance([], 0.0, 1.0);"#,
            "at least one point",
            "name the points",
        ),
        (
            r#"a.balance("l_sole", 0.0, 1.0);"#,
            "an array of point names or a vec3",
            "e.g.",
        ),
    ] {
        let src = with_tail(tail);
        let e = Runner::default()
            .run_source("lean.rhai", &src, &vec![])
            .map(|_| ())
            .expect_err(tail);
        let text = e.render_plain(100);
        assert!(
            matches!(e.kind(), ScriptErrorKind::Api | ScriptErrorKind::Type),
            "{text}"
        );
        assert!(text.contains(says), "{tail}:\n{text}");
        assert!(
            e.help_text().is_some_and(|h| h.contains(hint)),
            "{tail}:\n{text}"
        );
        let line = line_of(&src) + tail.lines().count() - 1;
        assert_eq!(e.line(), Some(line), "{tail}:\n{text}");
    }
    // A skeleton without masses has nothing to balance.
    let src = r#"
let b = skeleton("arm");
let base = b.root("base", vec3(0, 0, 0));
b.effector("tip", b.joint("j", base, hinge("x"), vec3(0, 1, 0)), vec3(0, 1, 0));
let sk = b.build();
let a = animation("a", sk, 30);
a.key(0.0, pose(sk));
a.balance(["tip"], 0.0, 1.0);
"#;
    let e = Runner::default()
        .run_source("arm.rhai", src, &vec![])
        .map(|_| ())
        .unwrap_err();
    let text = e.render_plain(100);
    assert!(
        text.contains("needs the masses of `arm`'s segments"),
        "{text}"
    );
    assert_eq!(e.line(), Some(8), "{text}");
}

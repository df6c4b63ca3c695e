//! What `check` accepts runs: random scripts made from the grammar's constructs (a random
//! chain of every joint type, poses, solves with every IK method of the table and random
//! parameters and goal options, `from rest`, animations with pose, rest and partial keys,
//! IK goals with `using` and `chain`, pins) that `kinema check` passes also `eval` and `run`
//! (export to glTF and BVH). Library API for speed, plus CLI cases.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fmt::Write as _;

use kinema::export::{ExportOptions, write_model};
use kinema::ik::params::{METHODS, ParamUnit};
use kinema::lang::{check_source, eval_source};
use proptest::prelude::*;
use proptest::strategy::ValueTree as _;

/// One joint of the random chain: type index, offset, optional limits.
#[derive(Debug, Clone)]
struct JointSpec {
    kind: usize,
    offset: (f64, f64, f64),
    limited: bool,
}

/// A random script's choices.
#[derive(Debug, Clone)]
struct Plan {
    joints: Vec<JointSpec>,
    pose_values: Vec<(usize, f64)>,
    method: usize,
    params: Vec<(usize, f64)>,
    target: (f64, f64, f64),
    chain_from: Option<usize>,
    tolerance: Option<f64>,
    weight: Option<f64>,
    from_rest: bool,
    anim_method: Option<usize>,
    anim_chain: Option<usize>,
    pin: bool,
    rest_key: bool,
}

const TYPES: [&str; 5] = [
    "hinge(x)",
    "universal(x, z)",
    "gimbal(XYZ)",
    "free",
    "translational(y)",
];

fn value_for(kind: usize, v: f64) -> String {
    match kind {
        0 => format!("{v}deg"),
        1 => format!("({v}deg, {}deg)", v / 2.0),
        2 => format!("euler(XYZ, {v}deg, {}deg, 0deg)", v / 3.0),
        3 => format!("rot(z, {v}deg)"),
        _ => format!("{}cm", v / 10.0),
    }
}

fn limits_for(kind: usize) -> &'static str {
    match kind {
        0 => " limits(-120deg..120deg)",
        1 => " limits(-60deg..60deg, -40deg..40deg)",
        2 => " limits(-50deg..50deg, -50deg..50deg, -50deg..50deg)",
        3 => " limits(swing: 100deg, twist: -60deg..60deg)",
        _ => " limits(-0.1..0.1)",
    }
}

/// A parameter value from its range: the table's example or a random point inside.
fn param_source(unit: ParamUnit, lo: f64, hi: f64, u: f64) -> String {
    match unit {
        ParamUnit::Direction => format!("({}, 0.3, {})", u - 0.5, 1.0 - u),
        ParamUnit::Count => format!("{}", 1 + (u * 60.0) as usize),
        ParamUnit::Angle => format!("{}rad", (lo + (hi.min(3.0) - lo) * u).max(1e-3)),
        _ => format!("{}", (lo + (hi.min(2.0) - lo) * u).max(1e-3)),
    }
}

fn script(p: &Plan) -> String {
    let n = p.joints.len();
    let mut s = String::from("skeleton rig {\n  root base at (0, 1, 0) {\n");
    for (i, j) in p.joints.iter().enumerate() {
        let _ = writeln!(
            s,
            "{}joint j{i}: {} at ({}, {}, {}){} {{",
            "  ".repeat(i + 2),
            TYPES[j.kind],
            j.offset.0,
            j.offset.1,
            j.offset.2,
            if j.limited { limits_for(j.kind) } else { "" }
        );
    }
    let _ = writeln!(s, "{}effector tip at (0, 0.1, 0)", "  ".repeat(n + 2));
    for i in (0..n).rev() {
        let _ = writeln!(s, "{}}}", "  ".repeat(i + 2));
    }
    s.push_str("  }\n}\n");
    s.push_str("pose p0 on rig from rest {\n");
    for &(j, v) in &p.pose_values {
        let j = j % n;
        let _ = writeln!(s, "  j{j} = {}", value_for(p.joints[j].kind, v));
    }
    s.push_str("}\n");
    let row = &METHODS[p.method % METHODS.len()];
    let mut params = Vec::new();
    for &(k, u) in &p.params {
        let spec = &row.params[k % row.params.len().max(1)];
        if row.params.is_empty() || params.iter().any(|(n, _): &(&str, String)| *n == spec.name) {
            continue;
        }
        if row.conflicts.iter().any(|(a, b)| {
            (*a == spec.name && params.iter().any(|(n, _)| n == b))
                || (*b == spec.name && params.iter().any(|(n, _)| n == a))
        }) {
            continue;
        }
        params.push((spec.name, param_source(spec.unit, spec.min, spec.max, u)));
    }
    let using = if params.is_empty() {
        row.name.to_string()
    } else {
        let list: Vec<String> = params.iter().map(|(k, v)| format!("{k}: {v}")).collect();
        format!("{}({})", row.name, list.join(", "))
    };
    let mut options = String::new();
    if let Some(c) = p.chain_from {
        let _ = write!(options, " chain j{}", c % n);
    }
    if let Some(t) = p.tolerance {
        let _ = write!(options, " tolerance {t}mm");
    }
    if let Some(w) = p.weight {
        let _ = write!(options, " weight {w}");
    }
    let from = if p.from_rest { "rest" } else { "p0" };
    let (x, y, z) = p.target;
    let _ = writeln!(
        s,
        "solve s from {from} on rig using {using} {{\n  ik tip -> ({x}, {y}, {z}){options}\n}}"
    );
    let first = if p.rest_key { "rest" } else { "p0" };
    let _ = writeln!(
        s,
        "animation a on rig {{\n  fps 12\n  0s: {first}\n  0.5s: {{ j0 = {} }}\n  1s: s",
        value_for(p.joints[0].kind, 15.0)
    );
    let mut anim_opts = String::new();
    if let Some(m) = p.anim_method {
        let _ = write!(anim_opts, " using {}", METHODS[m % METHODS.len()].name);
    }
    if let Some(c) = p.anim_chain {
        let _ = write!(anim_opts, " chain j{}", c % n);
    }
    let _ = writeln!(
        s,
        "  ik tip -> ({}, {}, {}){anim_opts} during 0.2s..0.6s blend 0.1s",
        x * 0.9,
        y,
        z * 0.9
    );
    if p.pin {
        s.push_str("  pin tip during 0.7s..0.9s\n");
    }
    s.push_str("}\n");
    s
}

fn plan() -> impl Strategy<Value = Plan> {
    let joint = (
        0usize..5,
        (-0.1f64..0.1, 0.05f64..0.4, -0.1f64..0.1),
        any::<bool>(),
    )
        .prop_map(|(kind, offset, limited)| JointSpec {
            kind,
            offset,
            limited,
        });
    (
        prop::collection::vec(joint, 1..7),
        prop::collection::vec((0usize..8, -80.0f64..80.0), 0..4),
        0usize..METHODS.len(),
        prop::collection::vec((0usize..8, 0.0f64..1.0), 0..3),
        (-0.6f64..0.6, 0.6f64..2.0, -0.6f64..0.6),
        prop::option::of(0usize..8),
        prop::option::of(0.5f64..20.0),
        prop::option::of(0.1f64..2.0),
        any::<bool>(),
        (
            prop::option::of(0usize..METHODS.len()),
            prop::option::of(0usize..8),
            any::<bool>(),
            any::<bool>(),
        ),
    )
        .prop_map(
            |(
                joints,
                pose_values,
                method,
                params,
                target,
                chain_from,
                tolerance,
                weight,
                from_rest,
                (anim_method, anim_chain, pin, rest_key),
            )| Plan {
                joints,
                pose_values,
                method,
                params,
                target,
                chain_from,
                tolerance,
                weight,
                from_rest,
                anim_method,
                anim_chain,
                pin,
                rest_key,
            },
        )
}

/// `kinema check`'s verdict, through the library: the static check, then the evaluation
/// that `check` runs (solves and bakes, nothing written).
fn check_passes(src: &str) -> bool {
    check_source("prop.kin", src).is_ok() && eval_source("prop.kin", src).is_ok()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]

    #[test]
    fn what_check_accepts_evaluates_and_exports(p in plan()) {
        let src = script(&p);
        if check_passes(&src) {
            let (model, _) = match eval_source("prop.kin", &src) {
                Ok(m) => m,
                Err(d) => panic!("check passed, eval failed:\n{}\n{src}", kinema::lang::render_diagnostics(&d.items)),
            };
            let dir = tempfile::tempdir().unwrap();
            for name in ["out.glb", "out.bvh"] {
                let path = dir.path().join(name);
                if let Err(e) = write_model(&model, &path, &ExportOptions::default()) {
                    panic!("check passed, run ({name}) failed: {e}\n{src}");
                }
            }
        }
    }

    #[test]
    fn the_static_check_misses_only_what_needs_a_solve(p in plan()) {
        // The checker alone accepts a script whose evaluation fails only when a solver cannot
        // take the chain (`kinema::unsupported`), which `kinema check` finds by evaluating.
        let src = script(&p);
        if check_source("prop.kin", &src).is_ok()
            && let Err(d) = eval_source("prop.kin", &src)
        {
            let codes: Vec<String> = d.items.iter().filter(|x| !x.is_warning()).map(|x| x.code()).collect();
            prop_assert!(
                codes.iter().all(|c| c == "kinema::unsupported"),
                "the checker passed but eval failed with {codes:?}:\n{}\n{src}",
                kinema::lang::render_diagnostics(&d.items)
            );
        }
    }
}

#[test]
fn cli_check_ok_means_eval_and_run_ok() {
    let dir = tempfile::tempdir().unwrap();
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut passed = 0;
    for i in 0..6 {
        let p = plan().new_tree(&mut runner).unwrap().current();
        let file = dir.path().join(format!("s{i}.kin"));
        std::fs::write(&file, script(&p)).unwrap();
        let f = file.to_string_lossy().into_owned();
        let out = |args: &[&str]| {
            std::process::Command::new(env!("CARGO_BIN_EXE_kinema"))
                .args(args)
                .output()
                .unwrap()
        };
        let check = out(&["check", &f]);
        if !check.status.success() {
            continue;
        }
        passed += 1;
        let eval = out(&["eval", &f, "--json"]);
        assert!(
            eval.status.success(),
            "eval: {}",
            String::from_utf8_lossy(&eval.stderr)
        );
        let glb = dir
            .path()
            .join(format!("s{i}.glb"))
            .to_string_lossy()
            .into_owned();
        let run = out(&["run", &f, "-o", &glb]);
        assert!(
            run.status.success(),
            "run: {}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    assert!(passed > 0, "no generated script passed check");
}

#[test]
fn most_generated_scripts_pass_check() {
    // The property tests above say something only if the generator makes valid scripts.
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let total = 40;
    let mut ok = 0;
    let mut first_failure = None;
    for _ in 0..total {
        let src = script(&plan().new_tree(&mut runner).unwrap().current());
        match check_source("prop.kin", &src) {
            Ok(_) => ok += 1,
            Err(d) => {
                first_failure.get_or_insert_with(|| {
                    format!("{}\n{src}", kinema::lang::render_diagnostics(&d.items))
                });
            }
        }
    }
    assert!(
        ok * 2 >= total,
        "only {ok} of {total} generated scripts check; the first failure:\n{}",
        first_failure.unwrap_or_default()
    );
}

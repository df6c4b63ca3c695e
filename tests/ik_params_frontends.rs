//! The REPL's `:ik` and Rhai's `solve()` read the same table of IK methods and parameters
//! as the language: a parameter set there reaches the solver, a bad one is refused with the
//! table's range.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use kinema::model::Model;
use kinema::repl::ReplState;
use kinema::script::run_source;

fn arm_session() -> ReplState {
    let s = kinema::rigs::every_kind_arm().unwrap();
    ReplState::with_model(Model {
        masses: Vec::new(),
        skeletons: vec![s],
        poses: Vec::new(),
        animations: Vec::new(),
    })
}

#[test]
fn repl_ik_takes_the_tables_parameters() {
    let mut repl = arm_session();
    let out = repl.eval_line(":ik hand -> (0.3, 1.3, 0.25) using ccd(max_iters: 1)");
    assert!(!out.is_error, "{}", out.text);
    assert!(out.text.starts_with("ccd: "), "{}", out.text);
    assert!(
        out.text.contains(" in 1 iteration (max-iterations)"),
        "{}",
        out.text
    );
    let out = repl.eval_line(":ik hand -> (0.3, 1.3, 0.25) using transpose(max_iters: 0)");
    assert!(out.is_error, "{}", out.text);
    assert!(out.text.contains("1 to 10000"), "{}", out.text);
    let out = repl.eval_line(":ik hand -> (0.3, 1.3, 0.25) using ccd(stepp: 1)");
    assert!(
        out.is_error && out.text.contains("no parameter `stepp`"),
        "{}",
        out.text
    );
}

const RHAI: &str = r#"
let b = skeleton("leg");
b.root("hip", vec3(0, 1, 0));
b.joint("thigh", "hip", free(), vec3(0, 0, 0));
b.joint("knee", "thigh", hinge(vec3(1, 0, 0)), vec3(0, -0.45, 0));
b.effector("foot", "knee", vec3(0, -0.45, 0));
let s = b.build();
let p = pose(s);
let g = goal("foot", vec3(0.25, 0.35, 0.3));
let one = solve(p, g, #{ method: "dls", max_iters: 1 });
let all = solve(p, g, #{ method: "dls" });
if one.iterations != 1 || all.iterations <= 1 { throw `iterations ${one.iterations} ${all.iterations}`; }
s
"#;

#[test]
fn rhai_solve_takes_the_tables_parameters() {
    if let Err(e) = run_source("solve.rhai", RHAI, &Vec::new()) {
        panic!("{e:?}");
    }
    let bad = RHAI.replace("max_iters: 1", "max_iters: 0");
    let e = run_source("solve.rhai", &bad, &Vec::new()).expect_err("max_iters 0");
    assert!(format!("{e:?}").contains("1 to 10000"), "{e:?}");
    let bad = RHAI.replace("max_iters: 1", "damping: 0.1, bias: 0.1");
    assert!(
        run_source("solve.rhai", &bad, &Vec::new()).is_err(),
        "conflict"
    );
}

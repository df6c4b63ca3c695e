//! Segment masses on skeletons built in Rhai (`free().mass(kg)`, `.mass(kg, com)`,
//! `b.mass(joint, kg)`), checked at the call as the balance layer checks them; carried into
//! the model, through `generate` into a `.kin` program (where `balance` uses them), and
//! written back by `program_from_model` (what `kinema import` and `:save` write) so that
//! the script it writes has the same masses.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::DVec3;
use kinema::lang::emit::{EmitOptions, program_from_model, script};
use kinema::model::Model;
use kinema::script::{Runner, ScriptLoader};

const RIG: &str = r#"
let b = skeleton("legs");
let hips = b.root("hips", vec3(0, 0.95, 0));
b.mass(hips, 8);
for side in [["l", 0.09], ["r", -0.09]] {
    let hip = b.joint(side[0] + "_hip", hips, free().mass(10), vec3(side[1], -0.05, 0));
    let knee = b.joint(side[0] + "_knee", hip,
        hinge("x").limit(deg(0), deg(150)).mass(3, vec3(0, -0.2, 0)), vec3(0, -0.43, 0));
    b.effector(side[0] + "_sole", knee, vec3(0, -0.43, 0.04));
}
b.mass("hips", 9.5);
b.build()
"#;

fn run(src: &str) -> Model {
    Runner::default()
        .run_source("test.rhai", src, &vec![])
        .unwrap_or_else(|e| panic!("{}", e.render_plain(100)))
        .model
}

fn error(src: &str) -> String {
    Runner::default()
        .run_source("test.rhai", src, &vec![])
        .map(|_| ())
        .unwrap_err()
        .render_plain(100)
}

/// `(joint name, kg, centre)` of the model's masses on its skeleton 0, sorted by name.
fn masses(model: &Model) -> Vec<(String, f64, Option<DVec3>)> {
    let sk = &model.skeletons[0];
    let m = model.masses_of(kinema::model::SkeletonIndex(0)).unwrap();
    let mut out: Vec<_> = m
        .segments
        .iter()
        .map(|&(j, kg, c)| (sk.joint(j).name().to_owned(), kg, c))
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[test]
fn a_rhai_skeleton_carries_its_masses_into_the_model() {
    let model = run(RIG);
    let c = Some(DVec3::new(0.0, -0.2, 0.0));
    assert_eq!(
        masses(&model),
        [
            ("hips".to_owned(), 9.5, None),
            ("l_hip".to_owned(), 10.0, None),
            ("l_knee".to_owned(), 3.0, c),
            ("r_hip".to_owned(), 10.0, None),
            ("r_knee".to_owned(), 3.0, c),
        ]
    );
    // Without any mass, no entry.
    let bare = run(
        r#"let b = skeleton("s"); let r = b.root("r", vec3(0, 0, 0)); b.joint("j", r, hinge("x"), vec3(0, 1, 0)); b.build()"#,
    );
    assert!(bare.masses.is_empty());
}

#[test]
fn bad_masses_are_errors_at_the_call() {
    for (src, says) in [
        (
            r#"let b = skeleton("s"); let r = b.root("r", vec3(0, 0, 0)); b.joint("j", r, hinge("x").mass(-1), vec3(0, 1, 0));"#,
            "positive finite number of kg",
        ),
        (
            r#"let b = skeleton("s"); let r = b.root("r", vec3(0, 0, 0)); b.mass(r, 0.0);"#,
            "positive finite number of kg",
        ),
        (
            r#"let b = skeleton("s"); let r = b.root("r", vec3(0, 0, 0)); b.mass("rr", 1);"#,
            "no joint named `rr`",
        ),
        (r#"let s = free().mass("heavy");"#, "the mass (kg)"),
        (
            r#"let b = skeleton("s"); let r = b.root("r", vec3(0, 0, 0)); b.build(); b.mass(r, 1);"#,
            "already built",
        ),
    ] {
        let e = error(src);
        assert!(e.contains(says), "{src}\n{e}");
    }
}

#[test]
fn generate_brings_the_masses_into_the_program_and_balance_uses_them() {
    let dir = std::env::temp_dir().join(format!("kinema_masses_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("legs.rhai"), RIG).unwrap();
    let main = dir.join("main.kin");
    std::fs::write(
        &main,
        "skeleton legs = generate \"legs.rhai\"\n\
         solve shift from rest on legs {\n  \
           ik l_sole -> (0.09, 0.04, 0.04) priority 1\n  \
           balance over l_sole, r_sole\n\
         }\n",
    )
    .unwrap();
    let loader = ScriptLoader::default();
    let (program, _) = kinema::lang::check_file_with(&main, &loader)
        .map_err(|d| kinema::lang::render_diagnostics(&d.items))
        .unwrap();
    let knee = program.skeletons[0]
        .joints
        .iter()
        .find(|j| j.name == "l_knee")
        .unwrap();
    assert_eq!(knee.mass, Some((3.0, Some(DVec3::new(0.0, -0.2, 0.0)))));
    let (model, _) = kinema::lang::load_file_with(&main, None, &loader)
        .map_err(|d| kinema::lang::render_diagnostics(&d.items))
        .unwrap();
    assert_eq!(masses(&model), masses(&run(RIG)));
    let solve = model.find_pose("shift").unwrap().solve.as_ref().unwrap();
    assert!(solve.balance.as_ref().is_some_and(|b| b.met), "{solve:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn program_from_model_writes_the_masses_back() {
    // From Rhai: the written script declares the masses, and evaluates to the same ones.
    let model = run(RIG);
    let text = script(&program_from_model(&model), &EmitOptions::default()).unwrap();
    assert!(text.contains("mass 9.5kg"), "{text}");
    assert!(text.contains("mass 3kg com at (0, -0.2, 0)"), "{text}");
    let (again, _) = kinema::lang::eval_source("t.kin", &text)
        .map_err(|d| kinema::lang::render_diagnostics(&d.items))
        .unwrap();
    assert_eq!(masses(&again), masses(&model));
    // From a `.kin` script: the humanoid's table survives the round trip.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/humanoid.kin");
    let (human, _) = kinema::lang::load_file(&path)
        .map_err(|d| kinema::lang::render_diagnostics(&d.items))
        .unwrap();
    let text = script(&program_from_model(&human), &EmitOptions::default()).unwrap();
    let (again, _) = kinema::lang::eval_source("t.kin", &text)
        .map_err(|d| kinema::lang::render_diagnostics(&d.items))
        .unwrap();
    assert_eq!(masses(&human).len(), 17);
    assert_eq!(masses(&again), masses(&human));
}

//! The one `.kin` writer (`lang::emit`) against the evaluator: every shipped script survives
//! `emit(check(parse(src)))` (keys, interpolations, goals and pins as written) and
//! `emit(eval(parse(src)))` (the baked frames as keys), a 10,000-joint chain goes through
//! emitter, formatter, parser, checker and evaluator, and emitted text is canonical.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "emit_support/mod.rs"]
mod support;

use std::path::{Path, PathBuf};

use glam::DVec3;
use kinema::lang::ast::InterpMode;
use kinema::lang::check::program::Program;
use kinema::lang::emit::{EmitOptions, keyed_animation, program_from_model, script, skeleton_def};
use kinema::pose::Pose;
use kinema::script::ScriptLoader;
use support::{evaluate, round_trip, same_model};

fn shipped_scripts() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts");
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "kin"))
        .collect();
    out.sort();
    assert!(out.len() >= 5, "{out:?}");
    out
}

#[test]
fn every_shipped_script_survives_emit_of_its_checked_program() {
    for path in shipped_scripts() {
        let (program, _) = kinema::lang::check_file_with(&path, &ScriptLoader::default())
            .map_err(|d| kinema::lang::render_diagnostics(&d.items))
            .unwrap();
        let original = evaluate(&program);
        let (text, again) = round_trip(&program).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        same_model(&original, &again).unwrap_or_else(|e| panic!("{path:?}: {e}\n{text}"));
        // Keys, goals and pins are written as such, not baked.
        let src = std::fs::read_to_string(&path).unwrap();
        for word in ["pin ", "ik ", "ease ", "loop"] {
            assert_eq!(
                src.contains(word),
                text.contains(word),
                "{path:?}: `{word}`\n{text}"
            );
        }
    }
}

#[test]
fn every_shipped_script_survives_emit_of_its_evaluated_model() {
    for path in shipped_scripts() {
        let (model, _) =
            kinema::lang::load_file_with(&path, None, &ScriptLoader::default()).unwrap();
        let (text, again) =
            round_trip(&program_from_model(&model)).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        same_model(&model, &again)
            .unwrap_or_else(|e| panic!("{path:?}: {e}\n{}", support::head(&text)));
    }
}

#[test]
fn emitted_text_is_canonical() {
    for path in shipped_scripts() {
        let (program, _) = kinema::lang::check_file_with(&path, &ScriptLoader::default()).unwrap();
        let text = script(&program, &EmitOptions::default()).unwrap();
        assert_eq!(
            kinema::lang::format_source(&text).unwrap(),
            text,
            "{path:?}"
        );
    }
}

/// A chain of 10,000 hinges with a three-key animation: no stack overflow in the emitter,
/// the formatter, the parser, the checker or the evaluator, linear text, the same frames.
#[test]
fn a_10000_joint_chain_round_trips() {
    const N: usize = 10_000;
    let s = kinema::rigs::hinge_chain(N, 0.01).unwrap();
    let poses: Vec<Pose> = (0..3)
        .map(|k| {
            let mut p = Pose::rest(&s);
            for id in s.joint_ids().skip(1) {
                let a = 1e-3 * ((id.index() * (k + 1)) as f64).sin();
                let _ = p.set_coords(&s, id, &[a]);
            }
            p
        })
        .collect();
    let keys: Vec<(f64, &Pose)> = poses
        .iter()
        .enumerate()
        .map(|(k, p)| (0.4 * k as f64, p))
        .collect();
    let joints: Vec<_> = s.joint_ids().collect();
    let program = Program {
        skeletons: vec![skeleton_def(&s)],
        animations: vec![keyed_animation(
            "bend",
            0,
            &s,
            Some(5.0),
            &keys,
            InterpMode::CatmullRom,
            &joints,
        )],
        ..Program::default()
    };
    let original = evaluate(&program);
    let (text, again) = round_trip(&program).unwrap();
    assert!(text.len() < N * 400, "{} bytes", text.len());
    same_model(&original, &again).unwrap();
    let tip = again.skeletons[0]
        .joints()
        .last()
        .unwrap()
        .name()
        .to_owned();
    assert!(text.contains(&tip), "{tip}");
}

/// Imported names that are no identifiers get unique identifiers, with the original in a
/// comment; keywords stay (they are names like any other where a name stands).
#[test]
fn names_are_made_valid_and_unique() {
    let mut b = kinema::skeleton::SkeletonBuilder::new("my rig");
    let root = b.add_root("Hips", DVec3::Y).unwrap();
    let a = b
        .add_joint(
            root,
            kinema::skeleton::JointDef::new(
                "rest",
                kinema::skeleton::JointKind::Hinge { axis: DVec3::X },
                DVec3::new(0.0, 0.2, 0.0),
            ),
        )
        .unwrap();
    b.add_joint(
        a,
        kinema::skeleton::JointDef::new(
            "Bone-1",
            kinema::skeleton::JointKind::Free,
            DVec3::new(0.0, 0.2, 0.0),
        ),
    )
    .unwrap();
    b.add_effector(a, "Bone_1", DVec3::Y).unwrap();
    let s = b.build().unwrap();
    let program = Program {
        skeletons: vec![skeleton_def(&s)],
        ..Program::default()
    };
    let (text, again) = round_trip(&program).unwrap();
    for expected in [
        "skeleton my_rig {",
        "joint rest: hinge(x)",
        "joint Bone_1_2: free",
        "effector Bone_1 at (0, 1, 0)",
    ] {
        assert!(text.contains(expected), "{expected}\n{text}");
    }
    assert_eq!(again.skeletons[0].len(), 3);
}

//! Every script in `scripts/*.rhai` runs, builds what its header's formula says, and passes
//! the model checks.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod script_common;

use kinema::script::{Runner, ScriptArg, ScriptArgs, generate_skeleton};
use script_common::{check_model, script_path};

fn args(list: &[(&str, ScriptArg)]) -> ScriptArgs {
    list.iter()
        .map(|(n, v)| ((*n).to_string(), v.clone()))
        .collect()
}

fn run(name: &str, a: &[(&str, ScriptArg)]) -> kinema::script::ScriptOutput {
    match Runner::default().run_file(&script_path(name), &args(a)) {
        Ok(out) => out,
        Err(e) => panic!("{name} failed:\n{}", e.render_plain(100)),
    }
}

#[test]
fn every_script_runs_with_defaults() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("rhai") {
            continue;
        }
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        let out = run(&name, &[]);
        assert!(!out.model.skeletons.is_empty(), "{name} built no skeleton");
        check_model(&out.model).unwrap_or_else(|e| panic!("{name}: {e}"));
        count += 1;
    }
    assert!(count >= 4, "expected the four scripts, found {count}");
}

#[test]
fn centipede_joint_count_formula() {
    for legs in [1_i64, 2, 5, 12, 40] {
        let out = run("centipede.rhai", &[("legs", ScriptArg::Int(legs))]);
        check_model(&out.model).unwrap();
        let s = &out.model.skeletons[0];
        let segments = (legs as usize).div_ceil(2);
        assert_eq!(s.len(), segments + 3 * legs as usize, "legs = {legs}");
        assert_eq!(s.effectors().len(), legs as usize + 1);
        // Every leg joint has limits on all its coordinates.
        for j in s
            .joints()
            .iter()
            .filter(|j| !j.name().starts_with("segment_0"))
        {
            for k in 0..j.kind().coord_count() {
                assert!(
                    j.limit(k).is_some(),
                    "{} coordinate {k} unlimited",
                    j.name()
                );
            }
        }
    }
}

#[test]
fn centipede_as_a_generator() {
    let s = generate_skeleton(
        script_path("centipede.rhai"),
        &args(&[("legs", ScriptArg::Int(12))]),
    )
    .unwrap();
    assert_eq!(s.len(), 6 + 36);
    assert_eq!(s.name(), "centipede");
}

#[test]
fn spine_joint_count_formula() {
    for n in [1_i64, 7, 24, 200] {
        let out = run("spine.rhai", &[("vertebrae", ScriptArg::Int(n))]);
        check_model(&out.model).unwrap();
        let s = &out.model.skeletons[0];
        assert_eq!(s.len(), n as usize + 1);
        assert!(
            s.joints()
                .iter()
                .skip(1)
                .all(|j| j.kind().type_name() == "gimbal")
        );
        assert_eq!(s.q_len(), 6 + 3 * n as usize);
    }
}

#[test]
fn tentacle_joint_and_frame_formulas() {
    let out = run(
        "tentacle_wave.rhai",
        &[
            ("segments", ScriptArg::Int(25)),
            ("fps", ScriptArg::Int(24)),
            ("duration", ScriptArg::Float(1.5)),
        ],
    );
    check_model(&out.model).unwrap();
    let s = &out.model.skeletons[0];
    assert_eq!(s.len(), 26);
    let a = &out.model.animations[0];
    assert_eq!(a.frames.len(), 37); // round(1.5 * 24) + 1
    assert!((a.times.last().unwrap() - 1.5).abs() < 1e-12);
    // The wave moves: the first segment's angle at t = 0 and at a quarter period differ.
    let seg0 = s.find("seg_0").unwrap();
    let a0 = a.frames[0].coords(s, seg0)[0];
    let a6 = a.frames[6].coords(s, seg0)[0];
    assert!((a0 - 0.0).abs() < 1e-12);
    assert!((a6 - 12f64.to_radians() * (2.0 * std::f64::consts::PI * 0.25).sin()).abs() < 1e-9);
}

#[test]
fn random_rig_joint_count_and_every_type() {
    for seed in 0..20_i64 {
        let out = run(
            "random_rig.rhai",
            &[
                ("seed", ScriptArg::Int(seed)),
                ("joints", ScriptArg::Int(15)),
            ],
        );
        check_model(&out.model).unwrap();
        let s = &out.model.skeletons[0];
        assert_eq!(s.len(), 15);
        for ty in [
            "root",
            "hinge",
            "universal",
            "gimbal",
            "free",
            "translational",
        ] {
            assert!(
                s.joints().iter().any(|j| j.kind().type_name() == ty),
                "seed {seed}: no {ty}"
            );
        }
        assert!(!s.effectors().is_empty());
    }
}

#[test]
fn random_rig_is_deterministic_per_seed() {
    let a = run("random_rig.rhai", &[("seed", ScriptArg::Int(7))]);
    let b = run("random_rig.rhai", &[("seed", ScriptArg::Int(7))]);
    let c = run("random_rig.rhai", &[("seed", ScriptArg::Int(8))]);
    assert_eq!(a.model.skeletons[0].joints(), b.model.skeletons[0].joints());
    assert_ne!(a.model.skeletons[0].joints(), c.model.skeletons[0].joints());
}

//! `skeleton NAME = generate "FILE.rhai" (name: value)`: a `.kin` script uses a skeleton
//! built by a Rhai generator, exactly as if it were written out.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use kinema::fk::WorldTransforms;
use kinema::lang::{self, eval::backend::CoreBackend, source::MemLoader};
use kinema::pose::Pose;
use kinema::script::{ScriptArg, ScriptLoader};

fn eval(src: &str) -> kinema::model::Model {
    lang::eval_source_with(
        "scripts/inline.kin",
        src,
        &ScriptLoader::default(),
        &CoreBackend::default(),
    )
    .map_err(|d| lang::render_diagnostics(&d.items))
    .unwrap()
    .0
}

#[test]
fn generated_skeleton_equals_the_scripts_own() {
    for legs in [1usize, 2, 7, 12] {
        let model = eval(&format!(
            "skeleton bugs = generate \"centipede.rhai\" (legs: {legs}, segment: 15cm)\n"
        ));
        let generated = &model.skeletons[0];
        assert_eq!(generated.name(), "bugs");
        // ceil(N / 2) body segments and 3 joints per leg; a foot per leg and the head.
        assert_eq!(generated.len(), legs.div_ceil(2) + 3 * legs, "legs {legs}");
        assert_eq!(generated.effectors().len(), legs + 1);

        let args = vec![
            ("legs".to_owned(), ScriptArg::Int(legs as i64)),
            ("segment".to_owned(), ScriptArg::Float(0.15)),
        ];
        let direct = kinema::script::generate_skeleton("scripts/centipede.rhai", &args).unwrap();
        assert_eq!(direct.len(), generated.len());
        assert_eq!(direct.q_len(), generated.q_len());
        // Same joints, kinds, limits and world positions under the same coordinates.
        let q: Vec<f64> = (0..direct.q_len())
            .map(|i| 0.3 * (i as f64 * 0.9).sin())
            .collect();
        let wd = WorldTransforms::compute(&direct, &Pose::from_q(&direct, &q).unwrap());
        let wg = WorldTransforms::compute(generated, &Pose::from_q(generated, &q).unwrap());
        for (a, b) in direct.joints().iter().zip(generated.joints()) {
            assert_eq!(a.name(), b.name());
            assert_eq!(a.kind(), b.kind());
            for k in 0..3 {
                assert_eq!(a.limit(k), b.limit(k), "{}", a.name());
            }
        }
        for (a, b) in wd.joints().iter().zip(wg.joints()) {
            assert!(a.abs_diff_eq(*b, 1e-12));
        }
        for (a, b) in wd.effectors().iter().zip(wg.effectors()) {
            assert!(a.translation.abs_diff_eq(b.translation, 1e-12));
        }
    }
}

#[test]
fn poses_animations_and_ik_work_on_a_generated_skeleton() {
    let model = eval(
        "skeleton s = generate \"spine.rhai\" (vertebrae: 10, length: 60cm)\n\
         pose start on s from rest { vertebra_3 = euler(XYZ, 5deg, 0deg, 0deg) }\n\
         solve reach from start { ik skull -> (0.04, 1.66, 0.05) }\n",
    );
    let solved = &model.poses[1];
    let summary = solved.solve.as_ref().expect("a solve report");
    assert!(summary.converged, "{summary:?}");
}

#[test]
fn the_shipped_crawl_runs() {
    let (model, warnings) = lang::load_file_with(
        Path::new("scripts/centipede_crawl.kin"),
        None,
        &ScriptLoader::default(),
    )
    .map_err(|d| lang::render_diagnostics(&d.items))
    .unwrap();
    assert!(
        warnings.is_empty(),
        "{}",
        lang::render_diagnostics(&warnings)
    );
    assert_eq!(model.skeletons[0].len(), 3 + 18);
    let crawl = &model.animations[0];
    assert_eq!(crawl.frames.len(), 25);
}

#[test]
fn a_loader_without_rhai_says_where_generators_run() {
    let mut files = MemLoader::new();
    files.insert("main.kin", "skeleton s = generate \"gen.rhai\"\n");
    let (_, diags) = lang::check_with(
        Path::new("main.kin"),
        "skeleton s = generate \"gen.rhai\"\n",
        &files,
    );
    let text = lang::render_diagnostics(&diags.items);
    assert!(text.contains("kinema::generate"), "{text}");
    assert!(text.contains("ScriptLoader"), "{text}");
}

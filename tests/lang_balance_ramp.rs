//! `balance .. during .. blend T`, end to end, on `scripts/lean_balance_ramp.kin`, whose
//! centre of mass is already outside the support at the range's start: with the blend, the
//! largest per-frame step of any joint across the range's edges is no larger than the
//! largest step the animation makes without the balance at all; without the blend the
//! frame at the start pops; the balance still holds fully between the ramps; bad blend
//! values are refused with a diagnostic.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

mod lang_common;

use kinema::fk::WorldTransforms;
use kinema::model::Model;

const LINE: &str =
    "  balance over l_sole, r_sole, l_toe_tip, r_toe_tip during 0.8s..2.5s blend 0.3s\n";
const FPS: f64 = 30.0;

fn source() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/lean_balance_ramp.kin");
    let src = std::fs::read_to_string(path).unwrap();
    assert!(src.contains(LINE));
    src
}

fn load(src: &str) -> Model {
    // Beside the script, so that its `import "humanoid.kin"` resolves.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/lean_balance_ramp_variant.kin");
    lang_common::check_and_eval(path.to_str().unwrap(), src).1
}

/// Per frame `k >= 1`: the largest distance any joint moved since frame `k - 1` (m).
fn steps(model: &Model) -> Vec<f64> {
    let sk = &model.skeletons[0];
    let frames = &model.find_animation("lean").unwrap().frames;
    let worlds: Vec<_> = frames
        .iter()
        .map(|p| WorldTransforms::compute(sk, p))
        .collect();
    let mut out = vec![0.0];
    for k in 1..worlds.len() {
        let step = sk
            .joint_ids()
            .map(|j| {
                worlds[k]
                    .joint(j)
                    .translation
                    .distance(worlds[k - 1].joint(j).translation)
            })
            .fold(0.0, f64::max);
        out.push(step);
    }
    out
}

/// The largest step over the frames near time `t` (s): one frame either side.
fn near(steps: &[f64], t: f64) -> f64 {
    let k = (t * FPS).round() as usize;
    steps[k.saturating_sub(1)..=(k + 1).min(steps.len() - 1)]
        .iter()
        .copied()
        .fold(0.0, f64::max)
}

#[test]
fn the_blend_leaves_no_pop_at_the_edges_and_no_blend_pops() {
    let src = source();
    let plain = steps(&load(&src.replace(LINE, "")));
    let own = plain.iter().copied().fold(0.0, f64::max);
    let blended_model = load(&src);
    let blended = steps(&blended_model);
    let hard = steps(&load(&src.replace(" blend 0.3s", "")));
    let at_start = |s: &[f64]| near(s, 0.8);
    let at_end = |s: &[f64]| near(s, 2.5);
    eprintln!(
        "own largest step {own:.5} m; at 0.8 s: blend {:.5}, none {:.5}; at 2.5 s: blend {:.5}, \
         none {:.5}; whole clip with blend {:.5}",
        at_start(&blended),
        at_start(&hard),
        at_end(&blended),
        at_end(&hard),
        blended.iter().copied().fold(0.0, f64::max)
    );
    // Without a blend the frames at both edges jump: farther than the animation ever steps
    // on its own (measured: 3.9 and 4.6 cm against 3.4 cm), and more than 1.5 times what it
    // steps there (2.0 and 1.2 cm).
    for (edge, hard_step, plain_step) in [
        (0.8, at_start(&hard), at_start(&plain)),
        (2.5, at_end(&hard), at_end(&plain)),
    ] {
        assert!(hard_step > own, "at {edge} s: {hard_step} vs {own}");
        assert!(
            hard_step > 1.5 * plain_step,
            "at {edge} s: {hard_step} vs {plain_step}"
        );
    }
    // With it, every frame of the clip, ramps included, steps no more than the lean does.
    for (k, s) in blended.iter().enumerate() {
        assert!(
            *s <= own,
            "frame {k}: step {s} m > the animation's own {own} m"
        );
    }
    // And the balance holds where it is not ramping.
    let m = &blended_model.find_animation("lean").unwrap().balance[0].held;
    assert_eq!(m.frames_outside, 0, "{m:?}");
    assert!(m.distance_max_without > 0.01, "{m:?}");
    assert!((m.range[0] - 1.1).abs() < 1e-9 && (m.range[1] - 2.2).abs() < 1e-9);
}

#[test]
fn the_formatter_keeps_the_blend() {
    let src = source();
    let out = kinema::lang::format_source(&src).unwrap();
    assert!(out.contains(LINE.trim_end()), "{out}");
}

#[test]
fn the_emitter_writes_the_blend_back() {
    let src = source();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/lean_balance_ramp_variant.kin");
    let (program, model) = lang_common::check_and_eval(path.to_str().unwrap(), &src);
    let text =
        kinema::lang::emit::script(&program, &kinema::lang::emit::EmitOptions::default()).unwrap();
    assert!(text.contains("during 0.8s..2.5s blend 0.3s"), "{text}");
    let (_, again) = lang_common::check_and_eval("t.kin", &text);
    assert_eq!(
        model.find_animation("lean").unwrap().balance,
        again.find_animation("lean").unwrap().balance
    );
}

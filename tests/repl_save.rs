//! `:save` writes through the language's one emitter (`lang::emit`), and what it writes
//! evaluates back to the session: the root's orientation relative to its rest (saved as
//! the local rotation before, so a root with a rest orientation came back turned), and the
//! baked animations of a model the session was opened on (only listed in a comment before).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod repl_common;

use kinema::fk::WorldTransforms;
use kinema::model::Model;
use kinema::repl::ReplState;
use repl_common::ok;

/// World joint positions and orientations of every frame of `name`, in both models, agree.
fn same_frames(a: &Model, b: &Model, name: &str) {
    let x = a.find_animation(name).unwrap();
    let y = b.find_animation(name).unwrap();
    assert_eq!(x.times, y.times);
    let sa = &a.skeletons[x.skeleton.0];
    let sb = &b.skeletons[y.skeleton.0];
    for (k, (fa, fb)) in x.frames.iter().zip(&y.frames).enumerate() {
        let wa = WorldTransforms::compute(sa, fa);
        let wb = WorldTransforms::compute(sb, fb);
        for (ma, mb) in wa.joints().iter().zip(wb.joints()) {
            let d = (ma.translation - mb.translation).length();
            let r = (ma.matrix3 - mb.matrix3)
                .to_cols_array()
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(d <= 1e-12 && r <= 1e-12, "frame {k}: {d} m, {r}");
        }
    }
}

#[test]
fn a_root_with_a_rest_orientation_keeps_its_keyed_orientation() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("rig.kin");
    std::fs::write(
        &script,
        "skeleton s {\n  root hips at (0, 1, 0) rest rot(x, 40deg) {\n    joint knee: hinge(x) at (0, -0.5, 0)\n  }\n}\n",
    )
    .unwrap();
    let mut repl = ReplState::new();
    ok(&mut repl, &format!(":load {}", script.display()));
    for line in [
        ":set hips.orientation = rot(y, 30deg)",
        ":set hips.position = (0.5, 1, 0)",
        ":key 0s",
        ":set knee = 20deg",
        ":key 1s",
    ] {
        ok(&mut repl, line);
    }
    let out = dir.path().join("out.kin");
    ok(&mut repl, &format!(":save {}", out.display()));
    let (saved, _) = kinema::lang::load_file(&out).unwrap();
    same_frames(repl.model(), &saved, "take");
    // The working pose too.
    let s = &saved.skeletons[0];
    let current = saved.find_pose("current").unwrap();
    let w = WorldTransforms::compute(s, &current.pose);
    let want = glam::DQuat::from_rotation_y(30f64.to_radians());
    let got = glam::DQuat::from_mat3(&w.joints()[0].matrix3);
    assert!(got.dot(want).abs() > 1.0 - 1e-12, "{got} vs {want}");
}

#[test]
fn a_model_s_baked_animations_survive_save() {
    let (model, _) = kinema::lang::load_file(std::path::Path::new("scripts/arm_wave.kin")).unwrap();
    assert!(!model.animations.is_empty());
    let repl = ReplState::with_model(model.clone());
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.kin");
    std::fs::write(&out, repl.save_text().unwrap()).unwrap();
    let (saved, _) = kinema::lang::load_file(&out).unwrap();
    for a in &model.animations {
        same_frames(&model, &saved, &a.name);
    }
}

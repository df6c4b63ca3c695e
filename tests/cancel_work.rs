//! Ctrl-C's cancel flag ([`Cancel`]) stops every kind of long work, not only a solve: a
//! bake between frames (and inside a frame's IK), an export while it samples and writes
//! frames, the language's evaluation at the item it is on, and a REPL command, which then
//! leaves the session as it was.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fmt::Write as _;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use glam::DVec3;
use kinema::anim::{
    AnimError, ClipBuilder, IkFrameSolver, IkTarget, IkTrack, Interpolation, ScalarKey, bake,
    bake_until,
};
use kinema::ik::Cancel;
use kinema::lang::eval::backend::CoreBackend;
use kinema::skeleton::{EffectorId, JointDef, JointKind, PointId, Skeleton, SkeletonBuilder};

/// A planar chain of `n` hinges about Z, 1 cm apart, with a tip effector.
fn chain(n: usize) -> Skeleton {
    let mut b = SkeletonBuilder::new("chain");
    let mut parent = b.add_root("root", DVec3::ZERO).unwrap();
    for i in 0..n {
        let def = JointDef::new(
            format!("j{i}"),
            JointKind::Hinge { axis: DVec3::Z },
            DVec3::Y * 0.01,
        );
        parent = b.add_joint(parent, def).unwrap();
    }
    b.add_effector(parent, "tip", DVec3::Y * 0.01).unwrap();
    b.build().unwrap()
}

/// Ten seconds of the first hinge swinging, keyed every second.
fn swing(s: &Skeleton) -> kinema::anim::Clip {
    let mut b = ClipBuilder::new(s, "swing");
    let j0 = s.joint_ids().nth(1).unwrap();
    for k in 0..=10 {
        let v = if k % 2 == 0 { 0.0 } else { 0.5 };
        b.key_coord(
            j0,
            0,
            ScalarKey::new(f64::from(k), v, Interpolation::Linear),
        )
        .unwrap();
    }
    b.build().unwrap()
}

fn tip() -> PointId {
    PointId::Effector(EffectorId::from_index(0))
}

#[test]
fn a_set_cancel_stops_a_bake_before_its_first_frame() {
    let s = chain(20);
    let clip = swing(&s);
    let flag = Arc::new(AtomicBool::new(true));
    let cancel = Cancel::never().with_flag(Arc::clone(&flag));
    let r = bake_until(&s, &clip, 30.0, &[], &mut IkFrameSolver::default(), &cancel);
    assert!(
        matches!(r, Err(AnimError::Cancelled { time }) if time == 0.0),
        "{r:?}"
    );
    // The same bake without the flag bakes every frame.
    flag.store(false, Ordering::Relaxed);
    let baked = bake_until(&s, &clip, 30.0, &[], &mut IkFrameSolver::default(), &cancel).unwrap();
    assert_eq!(baked.frames.len(), 301);
    assert_eq!(
        baked,
        bake(&s, &clip, 30.0, &[], &mut IkFrameSolver::default()).unwrap()
    );
}

#[test]
fn a_flag_set_during_a_bake_with_ik_stops_it_within_a_frame() {
    // 400 hinges, an IK goal out of reach on every frame at 1,000 fps: the DLS fallback
    // with its restarts runs on every frame, minutes in all.
    let s = chain(400);
    let clip = swing(&s);
    let track = IkTrack::new(
        &s,
        tip(),
        0.0,
        10.0,
        IkTarget::Point(DVec3::new(9.0, 9.0, 0.0)),
    )
    .unwrap();
    let flag = Arc::new(AtomicBool::new(false));
    let cancel = Cancel::never().with_flag(Arc::clone(&flag));
    let mut solver = IkFrameSolver::default();
    solver.cancel = cancel.clone();
    let setter = {
        let flag = Arc::clone(&flag);
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(300));
            flag.store(true, Ordering::Relaxed);
        })
    };
    let started = Instant::now();
    let r = bake_until(&s, &clip, 1000.0, &[track], &mut solver, &cancel);
    let took = started.elapsed();
    setter.join().unwrap();
    match r {
        Err(AnimError::Cancelled { time }) => assert!(time > 0.0 && time < 10.0, "{time}"),
        other => panic!("not cancelled: {other:?}"),
    }
    assert!(took < Duration::from_secs(20), "took {took:?}");
}

/// A script of a chain of `n` joints with an animation of `keys` keys and an IK track.
fn script(n: usize) -> String {
    let mut s = String::from("skeleton s {\n  root r at (0, 0, 0) {\n");
    for i in 0..n {
        let _ = writeln!(s, "joint j{i}: hinge(z) at (0, 0.01, 0) {{");
    }
    s.push_str("effector tip at (0, 0.01, 0)\n");
    for _ in 0..n {
        s.push_str("}\n");
    }
    s.push_str("  }\n}\n");
    s.push_str("pose bent on s from rest { j0 = 20deg }\n");
    s.push_str("animation a on s {\n  fps 30\n  0s: rest\n  2s: bent\n  4s: rest\n}\n");
    s
}

#[test]
fn a_cancelled_backend_stops_the_evaluation_at_its_item() {
    let src = script(10);
    let loader = kinema::lang::source::FsLoader;
    let ok = kinema::lang::eval_source_with("c.kin", &src, &loader, &CoreBackend::default());
    assert!(ok.is_ok(), "the script evaluates");
    let cancel = Cancel::never().with_flag(Arc::new(AtomicBool::new(true)));
    let backend = CoreBackend::default().with_cancel(cancel);
    let d = kinema::lang::eval_source_with("c.kin", &src, &loader, &backend)
        .expect_err("a cancelled evaluation fails");
    let text = kinema::lang::render_diagnostics(&d.items);
    assert!(text.contains("cancelled (Ctrl-C)"), "{text}");
    // It stopped at the first item after the flag went up, the pose, before the bake.
    assert!(text.contains("26 │ pose bent on s"), "{text}");
    assert_eq!(d.items.len(), 1, "{text}");
}

#[test]
fn a_cancelled_export_writes_nothing() {
    let (model, _) = kinema::lang::eval_source("c.kin", &script(10)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for name in ["out.glb", "out.gltf", "out.bvh"] {
        let path = dir.path().join(name);
        let options = kinema::export::ExportOptions {
            bake_fps: Some(60.0),
            cancel: Cancel::never().with_flag(Arc::new(AtomicBool::new(true))),
            ..Default::default()
        };
        let e = kinema::export::export_model(&model, &path, &options).unwrap_err();
        assert!(
            matches!(e, kinema::export::ExportError::Cancelled),
            "{name}: {e}"
        );
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "{name}: {left:?}");
        // Not cancelled, the same export writes.
        let options = kinema::export::ExportOptions {
            bake_fps: Some(60.0),
            ..Default::default()
        };
        kinema::export::export_model(&model, &path, &options).unwrap();
        assert!(path.exists());
        for f in std::fs::read_dir(dir.path()).unwrap() {
            std::fs::remove_file(f.unwrap().path()).unwrap();
        }
    }
}

#[test]
fn a_cancelled_repl_command_leaves_the_session_as_it_was() {
    let mut repl = kinema::repl::ReplState::new();
    let flag = Arc::new(AtomicBool::new(false));
    repl.set_cancel(Cancel::never().with_flag(Arc::clone(&flag)));
    let out = repl.eval_line(&script(10).replace('\n', " "));
    assert!(!out.is_error, "{}", out.text);
    let before = repl.source_text();
    let pose_before = repl.current().map(|(_, p)| p.clone());
    // The flag is up (Ctrl-C came while the command ran): each command fails as
    // cancelled and changes nothing.
    flag.store(true, Ordering::Relaxed);
    for line in [
        ":ik tip -> (0.05, 0.05, 0)",
        ":compare tip -> (0.05, 0.05, 0)",
        "pose p2 on s from rest { j1 = 10deg }",
    ] {
        let out = repl.eval_line(line);
        assert!(out.is_error, "{line}: {}", out.text);
        assert!(out.text.contains("was cancelled"), "{line}: {}", out.text);
        assert_eq!(repl.source_text(), before, "{line}");
        assert_eq!(
            repl.current().map(|(_, p)| p.clone()),
            pose_before,
            "{line}"
        );
    }
    // Down again, the same goal is solved (nothing cancelled was cached).
    flag.store(false, Ordering::Relaxed);
    let out = repl.eval_line(":ik tip -> (0.05, 0.05, 0)");
    assert!(
        !out.is_error && out.text.contains("converged"),
        "{}",
        out.text
    );
    assert!(!out.text.contains("cancelled"), "{}", out.text);
}

//! The REPL speaks the language (issue 15): keys that survive `:save`, `:ik` read by the
//! language's parser and checker, `:export` through the export layer, and the conventions
//! users bring from other REPLs (`:q` leaves, a bare `joint = value` sets).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use kinema::repl::ReplState;

fn ok(repl: &mut ReplState, line: &str) -> String {
    let out = repl.eval_line(line);
    assert!(
        !out.is_error && !out.needs_more,
        "`{line}` failed:\n{}",
        out.text
    );
    out.text
}

fn err(repl: &mut ReplState, line: &str) -> String {
    let out = repl.eval_line(line);
    assert!(out.is_error, "`{line}` should fail, got:\n{}", out.text);
    assert!(!out.quit);
    out.text
}

fn arm() -> ReplState {
    let mut repl = ReplState::new();
    ok(&mut repl, ":load scripts/arm.kin");
    repl
}

fn elbow_of(model: &kinema::model::Model, pose: &kinema::pose::Pose) -> f64 {
    let s = &model.skeletons[0];
    pose.coords(s, s.find("elbow").unwrap())[0]
}

/// The sequence: a key at the rest pose between two bent ones. The saved script
/// re-evaluates to the session's animation frame for frame, and the elbow is straight at
/// 0.5 s (it was near -75deg when rest keys were saved as `{}`).
#[test]
fn keys_at_rest_survive_save_frame_for_frame() {
    let dir = tempfile::tempdir().unwrap();
    let mut repl = arm();
    for line in [
        ":set elbow = -90deg",
        ":key 0s",
        ":set elbow = 0deg",
        ":key 0.5s",
        ":set elbow = -60deg",
        ":key 1s",
    ] {
        ok(&mut repl, line);
    }
    let path = dir.path().join("x.kin");
    ok(&mut repl, &format!(":save {}", path.display()));
    let (saved, _) = kinema::lang::load_file(&path).unwrap();
    let session = repl.model().find_animation("take").unwrap();
    let again = saved.find_animation("take").unwrap();
    assert_eq!(session.times, again.times);
    assert_eq!(session.frames.len(), again.frames.len());
    for (k, (a, b)) in session.frames.iter().zip(&again.frames).enumerate() {
        for (x, y) in a.coords_all().iter().zip(b.coords_all()) {
            assert!((x - y).abs() <= 1e-12, "frame {k}: {x} vs {y}");
        }
        for (x, y) in a.rotations_all().iter().zip(b.rotations_all()) {
            assert!(x.dot(*y).abs() >= 1.0 - 1e-12, "frame {k}: {x} vs {y}");
        }
    }
    let half = again
        .times
        .iter()
        .position(|t| (t - 0.5).abs() < 1e-9)
        .unwrap();
    assert!(elbow_of(&saved, &again.frames[half]).abs() < 1e-9);
    let first = elbow_of(&saved, &again.frames[0]);
    assert!((first + 90f64.to_radians()).abs() < 1e-9, "{first}");
}

//! The REPL core driven without a terminal: commands over a model built in code (the
//! language-backed session is in `repl_session.rs`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod repl_common;

use kinema::model::{Model, NamedPose, SkeletonIndex};
use kinema::pose::Pose;
use kinema::repl::{ReplOutput, ReplState};
use kinema::skeleton::Skeleton;
use repl_common::{err, ok};

/// An arm with every joint type, like `scripts/arm.kin`.
fn arm() -> Skeleton {
    kinema::rigs::every_kind_arm().unwrap()
}

fn session() -> ReplState {
    let s = arm();
    let mut reach = Pose::rest(&s);
    reach
        .set_coords(&s, s.find("elbow").unwrap(), &[-0.5])
        .unwrap();
    let model = Model {
        masses: Vec::new(),
        skeletons: vec![s],
        poses: vec![NamedPose {
            name: "reach".into(),
            skeleton: SkeletonIndex(0),
            pose: reach,
            solve: None,
        }],
        animations: Vec::new(),
    };
    ReplState::with_model(model)
}

fn elbow(repl: &ReplState) -> f64 {
    let (s, p) = repl.current().unwrap();
    p.coords(s, s.find("elbow").unwrap())[0]
}

#[test]
fn help_lists_every_command_once() {
    let mut repl = ReplState::new();
    let help = ok(&mut repl, ":help");
    for c in kinema::repl::commands::COMMANDS {
        assert!(help.contains(c.name), "{}", c.name);
    }
}

#[test]
fn typos_get_did_you_mean_and_the_session_goes_on() {
    let mut repl = session();
    let text = err(&mut repl, ":joitns");
    assert!(text.contains("did you mean `:joints`?"), "{text}");
    assert!(text.contains("kinema::repl::unknown_command"), "{text}");
    let text = err(&mut repl, ":set elbw = -45deg");
    assert!(text.contains("unknown joint `elbw`"), "{text}");
    assert!(text.contains("did you mean `elbow`?"), "{text}");
    let text = err(&mut repl, ":pose reac");
    assert!(text.contains("did you mean `reach`?"), "{text}");
    let text = err(&mut repl, ":fk han");
    assert!(text.contains("did you mean `hand`?"), "{text}");
    // The label points at the typed name: the rendered source line is the typed line.
    assert!(text.contains(":fk han"), "{text}");
    for junk in [
        ":",
        ":set",
        ":set =",
        ":set elbow =",
        ":key",
        ":key soon",
        ":fk a b",
        ":load",
        "\u{0}",
        ":undo now",
    ] {
        let out = repl.eval_line(junk);
        assert!(out.is_error && !out.quit, "{junk:?}: {out:?}");
    }
    assert!(ok(&mut repl, ":joints").contains("elbow"));
}

#[test]
fn joints_q_and_fk() {
    let mut repl = session();
    let joints = ok(&mut repl, ":joints");
    assert!(
        joints.starts_with("skeleton arm: 6 joints, 1 effector, 16 DOF"),
        "{joints}"
    );
    assert!(
        joints.contains("hinge(x)") && joints.contains("limits [-150.00deg, 0.00deg]"),
        "{joints}"
    );
    assert!(
        joints.contains("universal(x, z)") && joints.contains("gimbal(ZXY)"),
        "{joints}"
    );
    let q = ok(&mut repl, ":coords");
    assert_eq!(q.lines().count(), 2 + 16, "{q}");
    assert!(q.contains("shoulder.rx") && q.contains("wrist.a2"), "{q}");
    let fk = ok(&mut repl, ":fk hand");
    // Rest: hand at pelvis (0,1,0) + spine 0.1 + shoulder (0.2, 0.4) - 0.3 - 0.25 - 0.08.
    assert!(fk.contains("(  0.2000,   0.8700,   0.0000)"), "{fk}");
}

#[test]
fn set_undo_redo() {
    let mut repl = session();
    assert_eq!(elbow(&repl), 0.0);
    let text = ok(&mut repl, ":set elbow = -45deg");
    assert!(text.contains("elbow = -45.00deg"), "{text}");
    assert!((elbow(&repl) + 45f64.to_radians()).abs() < 1e-12);
    ok(&mut repl, ":set elbow = -90deg");
    assert_eq!(ok(&mut repl, ":undo"), "undid `:set elbow = -90deg`");
    assert!((elbow(&repl) + 45f64.to_radians()).abs() < 1e-12);
    ok(&mut repl, ":undo");
    assert_eq!(elbow(&repl), 0.0);
    assert_eq!(ok(&mut repl, ":undo"), "nothing to undo");
    ok(&mut repl, ":redo");
    assert!((elbow(&repl) + 45f64.to_radians()).abs() < 1e-12);
    // A failed command is not an undo step.
    err(&mut repl, ":set elbow = 3m");
    assert!((elbow(&repl) + 45f64.to_radians()).abs() < 1e-12);
    assert_eq!(ok(&mut repl, ":undo"), "undid `:set elbow = -45deg`");
    // A value outside the limit is set, with a warning naming the limit.
    let text = ok(&mut repl, ":set elbow = 20deg");
    assert!(
        text.contains("kinema::limit") && text.contains("outside its limit"),
        "{text}"
    );
    ok(&mut repl, ":pose reach");
    assert_eq!(elbow(&repl), -0.5);
    ok(&mut repl, ":pose rest");
    assert_eq!(elbow(&repl), 0.0);
}

#[test]
fn keys_make_an_animation() {
    let mut repl = session();
    ok(&mut repl, ":key 0s");
    ok(&mut repl, ":set elbow = -90deg");
    let text = ok(&mut repl, ":key 15f");
    assert!(text.contains("2 keys (0s, 0.5s)"), "{text}");
    let anim = repl.model().find_animation("take").unwrap();
    assert_eq!(
        anim.times.len(),
        16,
        "0..0.5 s at 30 fps, last key included"
    );
    let s = &repl.model().skeletons[0];
    let mid = &anim.frames[8];
    let e = mid.coords(s, s.find("elbow").unwrap())[0];
    assert!(
        (e + 45f64.to_radians() * 8.0 / 7.5).abs() < 1e-9,
        "linear between keys: {e}"
    );
    // Replacing a key keeps the count; undo removes it again.
    assert!(ok(&mut repl, ":key 0.5s").contains("replaced"));
    ok(&mut repl, ":undo");
    ok(&mut repl, ":undo");
    ok(&mut repl, ":undo");
    assert!(
        repl.model()
            .find_animation("take")
            .is_none_or(|a| a.times.len() == 1)
    );
    ok(&mut repl, ":anim wave");
    ok(&mut repl, ":key 1s");
    assert!(ok(&mut repl, ":anim").contains("wave on arm: 1 key (1s)"));
}

#[test]
fn multi_line_input_waits_for_the_closing_brace() {
    let mut repl = session();
    let out = repl.eval_line("skeleton leg {");
    assert!(out.needs_more && out.text.is_empty());
    assert!(repl.is_pending());
    assert_eq!(repl.prompt(), "   ... ");
    assert!(repl.eval_line("  root hip at (0, 1, 0) {").needs_more);
    repl.cancel_pending();
    assert!(!repl.is_pending());
    assert_eq!(repl.prompt(), "arm> ");
}

#[test]
fn show_writes_a_parseable_svg() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pose.svg");
    let mut repl = session();
    ok(&mut repl, ":set elbow = -60deg");
    let text = ok(&mut repl, &format!(":show {}", path.display()));
    assert!(text.contains("front, side and top"), "{text}");
    let svg = std::fs::read_to_string(&path).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    for j in ["pelvis", "spine", "shoulder", "elbow", "wrist", "lift"] {
        assert_eq!(
            doc.descendants()
                .filter(|n| n.attribute("data-joint") == Some(j))
                .count(),
            3,
            "{j}"
        );
    }
    let bad = err(
        &mut repl,
        &format!(":show {}", dir.path().join("no/such/dir.svg").display()),
    );
    assert!(bad.contains("cannot write"), "{bad}");
}

#[test]
fn completion_and_hints() {
    let repl = session();
    assert_eq!(repl.complete(":se", 3), (0, vec![":set".to_string()]));
    assert_eq!(repl.complete(":set el", 7), (5, vec!["elbow".to_string()]));
    let (_, poses) = repl.complete(":pose ", 6);
    assert_eq!(poses, ["reach", "rest"]);
    let (start, m) = repl.complete(":ik hand -> (0, 1, 0) using d", 29);
    assert_eq!(
        (start, m),
        (28, vec!["dls".to_string(), "dls_fixed".to_string()])
    );
    let (_, words) = repl.complete("pose p on arm from rest { sh", 28);
    assert_eq!(words, ["shoulder"]);
    let (_, words) = repl.complete("ske", 3);
    assert_eq!(words, ["skeleton"]);
    // Paths after :load.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("walk.kin"), "").unwrap();
    std::fs::create_dir(dir.path().join("wild")).unwrap();
    let line = format!(":load {}/w", dir.path().display());
    let (start, paths) = repl.complete(&line, line.len());
    assert_eq!(start, 6);
    assert_eq!(
        paths,
        [
            format!("{}/walk.kin", dir.path().display()),
            format!("{}/wild/", dir.path().display())
        ]
    );
    assert_eq!(
        repl.hint(":ik", 3).as_deref(),
        Some(" EFFECTOR -> (x, y, z) [OPTIONS]")
    );
    assert_eq!(repl.hint(":joints", 7), None);
}

#[test]
fn rhai_sees_the_pose() {
    let mut repl = session();
    ok(&mut repl, ":set elbow = -0.25rad");
    assert_eq!(ok(&mut repl, ":rhai q.len()"), "16");
    assert_eq!(ok(&mut repl, ":rhai joints[3]"), "elbow");
    assert_eq!(ok(&mut repl, ":rhai q[12] * 4.0"), "-1.0");
    let text = err(&mut repl, ":rhai loop { }");
    assert!(text.contains("rhai"), "{text}");
}

#[test]
fn quit() {
    let mut repl = ReplState::new();
    let out = repl.eval_line(":quit");
    assert_eq!(
        out,
        ReplOutput {
            quit: true,
            ..ReplOutput::default()
        }
    );
}

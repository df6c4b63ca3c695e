//! The acceptance session of the REPL core, without a terminal: load `scripts/arm.kin`, set
//! joints, solve IK, undo, key, save; the saved `.kin` re-evaluates to the same pose. Also
//! statements typed at the prompt, their diagnostics, and response times on the humanoid;
//! `:com` and `:ik` with several goals (balance, priorities) on `scripts/reach_balance.kin`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod repl_common;

use std::time::Instant;

use kinema::fk::WorldTransforms;
use kinema::pose::Pose;
use kinema::repl::ReplState;
use repl_common::{err, ok};

fn point(repl: &ReplState, name: &str) -> glam::DVec3 {
    let (s, p) = repl.current().unwrap();
    WorldTransforms::compute(s, p).position(s.find_point(name).unwrap())
}

fn coords(repl: &ReplState, joint: &str) -> Vec<f64> {
    let (s, p) = repl.current().unwrap();
    p.coords(s, s.find(joint).unwrap()).to_vec()
}

fn same_pose(a: &Pose, b: &Pose) -> bool {
    a.coords_all().len() == b.coords_all().len()
        && a.coords_all()
            .iter()
            .zip(b.coords_all())
            .all(|(x, y)| (x - y).abs() < 1e-12)
        && a.rotations_all()
            .iter()
            .zip(b.rotations_all())
            .all(|(x, y)| x.dot(*y).abs() > 1.0 - 1e-12)
}

#[test]
fn scripted_session_on_the_arm() {
    let mut repl = ReplState::new();
    let text = ok(&mut repl, ":load scripts/arm.kin");
    assert!(
        text.contains("loaded scripts/arm.kin: 1 skeleton, 2 poses"),
        "{text}"
    );
    assert_eq!(repl.prompt(), "arm> ");
    let joints = ok(&mut repl, ":joints");
    assert!(
        joints.contains("└─ elbow") || joints.contains("├─ elbow"),
        "{joints}"
    );
    assert!(joints.contains("limits [-150.00deg, 0.00deg]"), "{joints}");

    // :set is checked as in a pose block.
    let text = ok(&mut repl, ":set elbow = -45deg");
    assert_eq!(text, "elbow = -45.00deg");
    assert!((coords(&repl, "elbow")[0] + 45f64.to_radians()).abs() < 1e-12);
    ok(&mut repl, ":set wrist = (10deg, -5deg)");
    ok(&mut repl, ":set pelvis.position = (0, 1.05, 0)");
    ok(&mut repl, ":set shoulder = euler(XYZ, 0deg, 0deg, 60deg)");
    ok(&mut repl, ":set elbow = -upper * 100deg"); // the script's `let`s are in scope
    assert!((coords(&repl, "elbow")[0] + 30f64.to_radians()).abs() < 1e-9);
    let text = err(&mut repl, ":set elbw = -45deg");
    assert!(text.contains("did you mean `elbow`?"), "{text}");
    let text = err(&mut repl, ":set elbow = 0.5m");
    assert!(
        text.contains(":set elbow = 0.5m"),
        "rendered against the typed line:\n{text}"
    );
    let text = ok(&mut repl, ":set elbow = 30deg");
    assert!(
        text.contains("limit"),
        "a value outside a limit warns:\n{text}"
    );
    ok(&mut repl, ":undo");
    let before_ik = point(&repl, "hand");

    // :ik applies the result and prints the report.
    let text = ok(&mut repl, ":ik hand -> (0.3, 1.3, 0.25)");
    assert!(text.starts_with("dls: converged"), "{text}");
    let hand = point(&repl, "hand");
    assert!(
        (hand - glam::DVec3::new(0.3, 1.3, 0.25)).length() < 1e-4,
        "{hand}"
    );
    let text = err(&mut repl, ":ik hand -> (0.3, 1.3, 0.25) using dl");
    assert!(text.contains("did you mean `dls`?"), "{text}");
    let table = ok(&mut repl, ":compare hand -> (0.25, 1.25, 0.2)");
    for m in ["dls", "ccd", "fabrik", "transpose", "pinv"] {
        assert!(table.lines().any(|l| l.starts_with(m)), "{m}:\n{table}");
    }
    assert!(
        (point(&repl, "hand") - hand).length() < 1e-12,
        ":compare leaves the pose alone"
    );
    ok(&mut repl, ":undo");
    assert!(
        (point(&repl, "hand") - before_ik).length() < 1e-12,
        "undo restores the pre-IK pose"
    );
    ok(&mut repl, ":redo");
    assert!((point(&repl, "hand") - hand).length() < 1e-12);

    // Keys, then save and re-evaluate.
    ok(&mut repl, ":key 0s");
    ok(&mut repl, ":set elbow = -90deg");
    let text = ok(&mut repl, ":key 0.5s");
    assert!(text.contains("2 keys"), "{text}");
    assert!(ok(&mut repl, ":fk hand").contains("hand"));
    let dir = tempfile::tempdir().unwrap();
    let saved = dir.path().join("session.kin");
    ok(&mut repl, &format!(":save {}", saved.display()));
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("pose current on arm from rest"), "{text}");
    assert_eq!(
        kinema::lang::format_source(&text).unwrap(),
        text,
        "saved text is formatted"
    );
    let (s, working) = repl.current().map(|(s, p)| (s.clone(), p.clone())).unwrap();

    let mut again = ReplState::new();
    ok(&mut again, &format!(":load {}", saved.display()));
    ok(&mut again, ":pose current");
    let (s2, p2) = again.current().unwrap();
    assert_eq!(s2.q_len(), s.q_len());
    assert!(
        same_pose(p2, &working),
        "the saved script reproduces the pose:\n{:?}\n{:?}\n{:?}\n{:?}",
        p2.coords_all(),
        working.coords_all(),
        p2.rotations_all(),
        working.rotations_all()
    );
    let take = again
        .model()
        .find_animation("take")
        .expect("the take is saved as an animation");
    assert_eq!(take.times.last().copied(), Some(0.5));
}

#[test]
fn statements_at_the_prompt() {
    let mut repl = ReplState::new();
    ok(&mut repl, ":load scripts/arm.kin");
    let text = ok(&mut repl, "pose bent on arm from rest { elbow = -30deg }");
    assert!(text.contains("defined pose `bent`"), "{text}");
    ok(&mut repl, ":pose bent");
    assert!((coords(&repl, "elbow")[0] + 30f64.to_radians()).abs() < 1e-12);
    let text = err(&mut repl, "pose oops on arm from rest { elbw = -30deg }");
    assert!(text.contains("did you mean `elbow`?"), "{text}");
    assert!(
        text.contains("pose oops on arm from rest { elbw = -30deg }"),
        "shown against the typed line:\n{text}"
    );
    assert!(
        !text.contains("let upper"),
        "not against the script:\n{text}"
    );
    // A multi-line skeleton typed line by line becomes current.
    assert!(repl.eval_line("skeleton leg {").needs_more);
    assert!(repl.eval_line("  root hip at (0, 1, 0) {").needs_more);
    assert!(
        repl.eval_line(
            "    joint knee: hinge(x) at (0, -0.45, 0) { effector foot at (0, -0.45, 0) }"
        )
        .needs_more
    );
    let out = repl.eval_line("  }");
    assert!(out.needs_more);
    let out = repl.eval_line("}");
    assert!(!out.is_error, "{}", out.text);
    assert!(
        out.text
            .contains("defined skeleton `leg` (2 joints, 7 DOF)"),
        "{}",
        out.text
    );
    assert_eq!(repl.prompt(), "leg> ");
    let text = ok(&mut repl, ":ik foot -> (0, 0.3, 0.4)");
    assert!(text.contains("foot at"), "{text}");
    // Undo drops the statement again.
    ok(&mut repl, ":undo");
    ok(&mut repl, ":undo");
    assert!(repl.model().find_skeleton("leg").is_none());
    assert!(!repl.source_text().contains("skeleton leg"));
    // Completion sees the script's names.
    assert_eq!(repl.complete(":pose be", 8).1, ["bent"]);
    assert_eq!(repl.complete(":set wr", 7).1, ["wrist"]);
}

/// `:set` and `:ik` response times on the humanoid (the acceptance bar is 20 ms each).
#[test]
fn response_times_on_the_humanoid() {
    let mut repl = ReplState::new();
    ok(&mut repl, ":load scripts/humanoid.kin");
    ok(&mut repl, ":pose stand");
    let mut set_us = Vec::new();
    let mut ik_us = Vec::new();
    for i in 0..10 {
        let angle = -10 - 5 * i;
        let started = Instant::now();
        ok(&mut repl, &format!(":set l_elbow = {angle}deg"));
        set_us.push(started.elapsed().as_secs_f64() * 1e6);
        let started = Instant::now();
        let text = ok(
            &mut repl,
            &format!(":ik l_hand -> (0.35, {}, 0.25)", 1.0 + 0.02 * f64::from(i)),
        );
        ik_us.push(started.elapsed().as_secs_f64() * 1e6);
        assert!(text.contains("converged"), "{text}");
    }
    set_us.sort_by(f64::total_cmp);
    ik_us.sort_by(f64::total_cmp);
    let (set_med, ik_med) = (set_us[5], ik_us[5]);
    let (set_max, ik_max) = (set_us[9], ik_us[9]);
    eprintln!(
        "humanoid response ({} build): :set median {set_med:.0} µs, max {set_max:.0} µs; :ik median {ik_med:.0} µs, max {ik_max:.0} µs",
        if cfg!(debug_assertions) {
            "debug"
        } else {
            "release"
        }
    );
    let bound = if cfg!(debug_assertions) {
        200_000.0
    } else {
        20_000.0
    };
    assert!(
        set_med < bound && ik_med < bound,
        "set {set_med} µs, ik {ik_med} µs"
    );
}

/// The distance `:com` printed, metres.
fn distance(text: &str) -> f64 {
    let after = text.split("its ground projection is ").nth(1).unwrap();
    after.split(' ').next().unwrap().parse().unwrap()
}

const FEET: &str = "l_sole, r_sole, l_toe_tip, r_toe_tip";

#[test]
fn com_and_several_goals_with_balance() {
    let mut repl = ReplState::new();
    ok(&mut repl, ":load scripts/reach_balance.kin");
    ok(&mut repl, ":pose stand");
    let text = ok(&mut repl, ":com");
    assert!(text.starts_with("CoM ("), "{text}");
    assert!(text.contains("of 73 kg (17 segments)"), "{text}");
    let text = ok(&mut repl, &format!(":com {FEET}"));
    assert!(
        text.contains(&format!("from the support polygon of {FEET}")),
        "{text}"
    );
    // Standing, the CoM is above the ankles, behind the soles (humanoid.kin has no heel
    // points): outside the polygon by the 4 cm from ankle to sole.
    let standing = distance(&text);
    assert!((0.02..0.05).contains(&standing), "{text}");
    assert!(text.ends_with("(outside)"), "{text}");
    // A typo in a support point: the name is suggested.
    let text = err(&mut repl, ":com l_sole, r_sloe");
    assert!(text.contains("r_sloe") && text.contains("r_sole"), "{text}");
    // Reach forward at priority 1, feet and balance at 0: four goals in one line.
    let line = format!(
        ":ik l_sole -> (0.09, -0.04, 0.04) orient quat(1, 0, 0, 0); \
         ik r_sole -> (-0.09, -0.04, 0.04) orient quat(1, 0, 0, 0); \
         balance over {FEET}; ik r_hand -> (-0.15, 1.1, 0.7) priority 1"
    );
    let text = ok(&mut repl, &line);
    assert!(text.starts_with("priority: converged"), "{text}");
    assert!(text.contains("\nr_sole at ("), "{text}");
    assert!(
        text.contains("\nr_hand at (-0.1500, 1.1000, 0.7000)"),
        "{text}"
    );
    assert!(text.contains("\nbalance: CoM ("), "{text}");
    // The pose was applied: the CoM is still over the feet.
    let text = ok(&mut repl, &format!(":com {FEET}"));
    assert!(distance(&text) <= 1e-4, "{text}");
    // `:compare` has no methods to compare on a prioritized solve.
    let text = err(&mut repl, ":compare r_hand -> (-0.15, 1.1, 0.6) priority 1");
    assert!(text.contains("one solver"), "{text}");
    // A mistake in a later goal points into the typed line.
    let text = err(
        &mut repl,
        ":ik l_sole -> (0.09, 0, 0.04); ik r_sloe -> (0, 0, 0)",
    );
    assert!(
        text.contains("r_sloe") && text.contains("did you mean `r_sole`"),
        "{text}"
    );
}

#[test]
fn com_needs_masses() {
    let mut repl = ReplState::new();
    ok(&mut repl, ":load scripts/arm.kin");
    let text = err(&mut repl, ":com");
    assert!(text.contains("has a mass"), "{text}");
}

//! End to end: the real `kinema repl` in a pseudo-terminal. Types a session with a typo (a
//! "did you mean" diagnostic, then the prompt again), a multi-line skeleton, a tab
//! completion and `:ik`, then Ctrl-D, and checks the screen output.
//!
//! A second session (issue 15) keys a rest pose, solves with a `solve` block's goal syntax,
//! exports a `.glb` (checked by the Khronos glTF-Validator), saves and leaves with `:q`; the
//! saved script re-evaluates to the session's animation.
#![cfg(unix)]
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod export_support;

use std::process::Command;

use rexpect::session::spawn_command;

#[test]
fn interactive_session_in_a_pty() -> Result<(), rexpect::error::Error> {
    let dir = tempfile::tempdir().unwrap();
    let history = dir.path().join("history.txt");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_kinema"));
    cmd.arg("repl")
        .arg("scripts/arm.kin")
        .env("KINEMA_HISTORY", &history)
        .env("NO_COLOR", "1")
        .env("TERM", "xterm");
    let mut p = spawn_command(cmd, Some(20_000))?;
    p.exp_string("loaded scripts/arm.kin")?;
    p.exp_string("arm> ")?;

    // A typo: a diagnostic with a suggestion, and the prompt comes back.
    p.send_line(":set elbw = -45deg")?;
    p.exp_string("did you mean `elbow`?")?;
    p.exp_string("arm> ")?;
    p.send_line(":set elbow = -45deg")?;
    p.exp_string("elbow = -45.00deg")?;
    p.exp_string("arm> ")?;

    // Tab completion of a command: `:joi<Tab>` becomes `:joints`.
    p.send(":joi")?;
    p.send("\t")?;
    p.send_line("")?;
    p.exp_string("skeleton arm: 7 joints")?;
    p.exp_string("arm> ")?;

    // A multi-line skeleton: the open `{` continues the entry.
    p.send_line("skeleton leg {")?;
    p.send_line("  root hip at (0, 1, 0) {")?;
    p.send_line("    joint knee: hinge(x) at (0, -0.45, 0) { effector foot at (0, -0.45, 0) }")?;
    p.send_line("  }")?;
    p.send_line("}")?;
    p.exp_string("defined skeleton `leg`")?;
    p.exp_string("leg> ")?;

    // IK on the new skeleton.
    p.send_line(":ik foot -> (0, 0.3, 0.4)")?;
    p.exp_string("dls: ")?;
    p.exp_string("foot at")?;
    p.exp_string("leg> ")?;

    // Ctrl-C cancels a line, Ctrl-D leaves.
    p.send("pose half")?;
    p.send_control('c')?;
    p.exp_string("line cancelled")?;
    p.send_control('d')?;
    p.exp_eof()?;
    let saved = std::fs::read_to_string(&history).unwrap_or_default();
    assert!(
        saved.contains(":set elbow = -45deg"),
        "history is kept: {saved}"
    );
    Ok(())
}

#[test]
fn keys_ik_export_save_and_quit_in_a_pty() -> Result<(), rexpect::error::Error> {
    keys_ik_export_save_and_quit(false)
}

/// The same session, and its `.glb` through the Khronos glTF-Validator: ignored in a plain
/// `cargo test` (listed as ignored, not passed); `.ci/run` installs the validator and runs it.
#[test]
#[ignore = "needs node and .ci/node_modules/gltf-validator (.ci/install-validator.sh); .ci/run runs it with --ignored"]
fn the_sessions_export_passes_the_gltf_validator() -> Result<(), rexpect::error::Error> {
    keys_ik_export_save_and_quit(true)
}

fn keys_ik_export_save_and_quit(validate: bool) -> Result<(), rexpect::error::Error> {
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("wave.glb");
    let saved = dir.path().join("wave.kin");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_kinema"));
    cmd.arg("repl")
        .arg("scripts/arm.kin")
        .env("KINEMA_HISTORY", dir.path().join("history.txt"))
        .env("NO_COLOR", "1")
        .env("TERM", "xterm");
    let mut p = spawn_command(cmd, Some(20_000))?;
    p.exp_string("arm> ")?;
    // A bent key, a key at the rest pose, then a key solved by IK.
    p.send_line("elbow = -90deg")?;
    p.exp_string("elbow = -90.00deg")?;
    p.exp_string("arm> ")?;
    p.send_line(":key 0s")?;
    p.exp_string("1 key (0s)")?;
    p.exp_string("arm> ")?;
    p.send_line(":pose rest")?;
    p.exp_string("arm> ")?;
    p.send_line(":key 0.5s")?;
    p.exp_string("2 keys")?;
    p.exp_string("arm> ")?;
    p.send_line(":ik hand -> (0.3, 1.2, 0.3) using dls(damping: 0.1) chain shoulder")?;
    p.exp_string("dls: converged")?;
    p.exp_string("hand at (0.3000, 1.2000, 0.3000)")?;
    p.exp_string("arm> ")?;
    p.send_line(":key 1s")?;
    p.exp_string("3 keys")?;
    p.exp_string("arm> ")?;
    p.send_line(&format!(":export {}", glb.display()))?;
    p.exp_string("as glTF binary")?;
    p.exp_string("animation `take` (31 frames)")?;
    p.exp_string("arm> ")?;
    p.send_line(&format!(":save {}", saved.display()))?;
    p.exp_string("wrote")?;
    p.exp_string("arm> ")?;
    p.send_line(":q")?;
    p.exp_eof()?;

    // The saved script: every key names every joint, and it re-evaluates to the animation
    // the session exported (the same bytes).
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("0.5s: {"), "{text}");
    let half = text.split("0.5s: {").nth(1).unwrap();
    let half = &half[..half.find('}').unwrap()];
    assert!(
        half.contains("elbow = 0deg") && half.contains("wrist = (0deg, 0deg)"),
        "{half}"
    );
    let (model, _) = kinema::lang::load_file(&saved).unwrap();
    let again = dir.path().join("again.glb");
    kinema::export::write_model(&model, &again, &kinema::export::ExportOptions::default()).unwrap();
    assert_eq!(std::fs::read(&glb).unwrap(), std::fs::read(&again).unwrap());

    // The export passes the Khronos glTF-Validator with no errors and no warnings.
    if validate {
        let (node, script) = export_support::validator::validator();
        let (errors, warnings, report) = export_support::validator::validate(&node, &script, &glb);
        assert_eq!((errors, warnings), (0, 0), "{report:#}");
    }
    Ok(())
}

#[test]
fn a_paste_without_bracketed_paste_runs_every_line() -> Result<(), rexpect::error::Error> {
    let dir = tempfile::tempdir().unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_kinema"));
    cmd.arg("repl")
        .arg("scripts/arm.kin")
        .env("KINEMA_HISTORY", dir.path().join("history.txt"))
        .env("NO_COLOR", "1")
        .env("TERM", "xterm");
    let mut p = spawn_command(cmd, Some(20_000))?;
    p.exp_string("arm> ")?;
    // Five lines in one write, as a terminal without bracketed paste delivers a paste.
    let lines: Vec<String> = (1..=5)
        .map(|k| format!(":set elbow = -{}deg\n", 10 * k))
        .collect();
    p.send(&lines.concat())?;
    p.flush()?;
    for k in 1..=5 {
        p.exp_string(&format!("elbow = -{}.00deg", 10 * k))?;
    }
    p.send_control('d')?;
    p.exp_eof()?;
    Ok(())
}

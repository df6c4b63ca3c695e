//! End to end: the real `kinema repl` in a pseudo-terminal. Types a session with a typo (a
//! "did you mean" diagnostic, then the prompt again), a multi-line skeleton, a tab
//! completion and `:ik`, then Ctrl-D, and checks the screen output.
#![cfg(unix)]
#![allow(clippy::unwrap_used, clippy::expect_used)]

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

//! End to end: Ctrl-C in the real `kinema repl`, in a pseudo-terminal, stops a `:compare`
//! that would run for minutes (every IK method on a 60,000-joint chain) and the prompt comes
//! back with a message, the session intact. At the prompt, Ctrl-C keeps cancelling the
//! line being typed.
#![cfg(unix)]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fmt::Write as _;
use std::process::Command;
use std::time::{Duration, Instant};

use rexpect::session::spawn_command;

/// A chain of `n` hinges 1 mm apart, written as Kinema writes a deep chain (indentation
/// capped), with a tip effector.
fn chain(n: usize) -> String {
    let pad = |d: usize| "  ".repeat(d.min(32));
    let mut s = String::from("skeleton s {\n  root r at (0, 0, 0) {\n");
    for i in 0..n {
        let _ = writeln!(s, "{}joint j{i}: hinge(z) at (0, 0.001, 0) {{", pad(i + 2));
    }
    let _ = writeln!(s, "{}effector tip at (0, 0.001, 0)", pad(n + 2));
    for i in (0..n).rev() {
        let _ = writeln!(s, "{}}}", pad(i + 2));
    }
    s.push_str("  }\n}\n");
    s
}

#[test]
fn ctrl_c_stops_a_compare_on_a_sixty_thousand_joint_chain() -> Result<(), rexpect::error::Error> {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("chain.kin");
    std::fs::write(&script, chain(60_000)).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_kinema"));
    cmd.arg("repl")
        .arg(&script)
        .env("KINEMA_HISTORY", dir.path().join("history.txt"))
        .env("NO_COLOR", "1")
        .env("TERM", "xterm");
    let mut p = spawn_command(cmd, Some(120_000))?;
    p.exp_string("60001 joints")?;
    p.exp_string("s> ")?;

    // Every method on a 60 m chain: minutes of work (over 2 minutes in a debug build).
    p.send_line(":compare tip -> (10, 50, 0)")?;
    // Time for the session's script (10 MB) to be checked and evaluated again, so that
    // the solvers are running when Ctrl-C comes.
    std::thread::sleep(Duration::from_secs(15));
    let sent = Instant::now();
    p.send_control('c')?;
    p.exp_string("`:compare` was cancelled")?;
    let took = sent.elapsed();
    p.exp_string("s> ")?;
    assert!(
        took < Duration::from_secs(10),
        "the prompt came back after {took:?}"
    );

    // The session goes on, its skeleton intact.
    p.send_line(":set j0 = 10deg")?;
    p.exp_string("j0 = 10.00deg")?;
    p.exp_string("s> ")?;
    // At the prompt Ctrl-C still cancels the line being typed.
    p.send(":set j1")?;
    p.send_control('c')?;
    p.exp_string("line cancelled")?;
    p.send_control('d')?;
    p.exp_eof()?;
    Ok(())
}

//! A reader that goes away (`kinema eval x.kin --json | head`) ends output quietly: no
//! panic message, no exit code 101.

use std::io::Read as _;
use std::process::{Command, Stdio};

#[test]
fn closed_stdout_is_not_a_panic() -> std::io::Result<()> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["eval", "scripts/walk.kin", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()?;
    // Read a little, then hang up.
    let mut first = [0u8; 16];
    if let Some(mut out) = child.stdout.take() {
        out.read_exact(&mut first)?;
    }
    let result = child.wait_with_output()?;
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_ne!(result.status.code(), Some(101), "{stderr}");
    assert_eq!(&first[..1], b"{");
    Ok(())
}

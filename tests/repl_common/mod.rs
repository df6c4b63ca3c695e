//! Shared helpers of the `repl_*` tests: run a line and expect it to pass or fail.

#![allow(dead_code)]

use kinema::repl::ReplState;

/// Runs `line`, which must succeed and be complete; its text.
pub fn ok(repl: &mut ReplState, line: &str) -> String {
    let out = repl.eval_line(line);
    assert!(
        !out.is_error && !out.needs_more,
        "`{line}` failed:\n{}",
        out.text
    );
    out.text
}

/// Runs `line`, which must fail without ending the session; its text.
pub fn err(repl: &mut ReplState, line: &str) -> String {
    let out = repl.eval_line(line);
    assert!(out.is_error, "`{line}` should fail, got:\n{}", out.text);
    assert!(!out.quit);
    out.text
}

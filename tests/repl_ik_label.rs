//! A syntax error at the end of a REPL `:ik` line (the goal ends too early) is shown with
//! its label on the typed line, at its last character, not as a bare message.
#![allow(clippy::unwrap_used)]

use kinema::repl::ReplState;

#[test]
fn a_goal_cut_short_is_labelled_at_the_end_of_the_line() {
    let mut repl = ReplState::new();
    let out = repl.eval_line(
        "skeleton arm { root r { joint a: hinge(z) at (0, 0.5, 0) { effector tip at (0, 0.5, 0) } } }",
    );
    assert!(!out.is_error, "{}", out.text);
    let out = repl.eval_line(":ik tip -> (0.3, 0.4");
    assert!(
        out.text.contains("(after the end of the line)"),
        "{}",
        out.text
    );
    for line in [":ik tip -> (0.3, 0.4", ":ik tip -> (0.3, 0.4, 0) weight"] {
        let out = repl.eval_line(line);
        assert!(out.is_error, "{line}: {}", out.text);
        assert!(
            out.text.contains(line),
            "{line}: the typed line is shown: {}",
            out.text
        );
        assert!(out.text.contains("╰──"), "{line}: labelled: {}", out.text);
    }
}

//! The length rule of issue #16: no function is over [`MAX_LINES`] lines (`fn` to its
//! closing brace), and one of [`SAY_WHY_LINES`] or more says why it reads best as one piece in
//! a line comment that starts `// Long:` just above its `fn` line (within [`ABOVE`] lines, past its doc
//! comment and attributes) or in the first lines of its body.

use super::cli_rules::functions;
use super::paths::blank_non_code;

/// The most lines a function may have.
pub const MAX_LINES: usize = 120;
/// From this many lines on, a function says why in a `// Long:` comment.
pub const SAY_WHY_LINES: usize = 80;
/// How far above the `fn` line the reason may stand (a doc comment and attributes between).
const ABOVE: usize = 12;
/// How far into the body it may stand.
const INTO: usize = 3;

/// `file:line: problem` for each function of `text` that breaks the rule.
#[must_use]
pub fn length_problems(file_name: &str, text: &str) -> Vec<String> {
    let lines: Vec<&str> = text.lines().collect();
    let says_why = |first: usize| {
        let from = first.saturating_sub(1 + ABOVE);
        let to = (first + INTO).min(lines.len());
        lines[from..to]
            .iter()
            .any(|l| l.trim_start().starts_with("// Long:"))
    };
    functions(&blank_non_code(text))
        .into_iter()
        .filter_map(|(line, name, len)| {
            let problem = if len > MAX_LINES {
                format!("fn {name} is {len} lines (at most {MAX_LINES}): cut it into named steps")
            } else if len >= SAY_WHY_LINES && !says_why(line) {
                format!(
                    "fn {name} is {len} lines: cut it, or say why it reads best as one piece in a `// Long:` comment"
                )
            } else {
                return None;
            };
            Some(format!("{file_name}:{line}: {problem}"))
        })
        .collect()
}

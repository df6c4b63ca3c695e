//! Diagnostics as the page shows them: severity, code, message, help, file and `line:col`
//! (1-based; the column counts characters, as editors do).

use serde_json::{Value, json};

use crate::lang::Diagnostic;

/// 1-based line and column of byte `offset` in `text` (clamped to the text).
#[must_use]
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// One diagnostic as JSON: `{"severity", "code", "message", "help", "file", "line", "col"}`.
#[must_use]
pub fn diagnostic_json(d: &Diagnostic) -> Value {
    use miette::Diagnostic as _;
    let text = d.file.inner();
    let (line, col) = line_col(text, d.error.offset());
    json!({
        "severity": if d.is_warning() { "warning" } else { "error" },
        "code": d.code(),
        "message": d.error.to_string(),
        "help": d.error.help().map(|h| h.to_string()),
        "file": d.file.name(),
        "line": line,
        "col": col,
    })
}

/// Every diagnostic, in order.
#[must_use]
pub fn diagnostics_json(diags: &[Diagnostic]) -> Value {
    Value::Array(diags.iter().map(diagnostic_json).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one_and_characters_not_bytes() {
        assert_eq!(line_col("abc", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 3), (2, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
        assert_eq!(line_col("é\nxé y", 7), (2, 4));
        assert_eq!(line_col("ab", 99), (1, 3));
    }

    #[test]
    fn an_unknown_skeleton_names_its_code_and_line() {
        let err = crate::lang::check_source("t.kin", "// c\npose p on nowhere {\n}\n").unwrap_err();
        let v = diagnostics_json(&err.items);
        assert_eq!(v[0]["severity"], "error");
        assert!(
            v[0]["code"].as_str().unwrap().starts_with("kinema::"),
            "{v}"
        );
        assert_eq!(v[0]["line"], 2);
        assert_eq!(v[0]["file"], "t.kin");
    }
}

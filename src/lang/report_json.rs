//! Diagnostics as JSON, one object a line (`--message-format json`), for editors, CI
//! annotations and the language server. The shape is written down in
//! `docs/diagnostic.schema.json` and the README; `tests/lang_json.rs` holds it.
//!
//! Offsets are bytes into the file; lines and columns count from 1, columns in characters
//! ([`crate::lang::position`]).

use serde_json::{Value, json};

use crate::lang::position::line_col;
use crate::lang::report::Diagnostic;

/// One diagnostic as a JSON object.
#[must_use]
pub fn to_json(d: &Diagnostic) -> Value {
    object(&d.error, d.file.name(), d.file.inner())
}

fn object(e: &dyn miette::Diagnostic, file: &str, text: &str) -> Value {
    let severity = match e.severity() {
        Some(miette::Severity::Warning) => "warning",
        Some(miette::Severity::Advice) => "advice",
        _ => "error",
    };
    let spans: Vec<Value> = e
        .labels()
        .into_iter()
        .flatten()
        .enumerate()
        .map(|(i, l)| {
            let start = l.offset().min(text.len());
            let end = (l.offset() + l.len()).min(text.len());
            let (a, b) = (line_col(text, start), line_col(text, end));
            json!({
                "file": file,
                "byte_start": start,
                "byte_end": end,
                "line_start": a.line,
                "column_start": a.column,
                "line_end": b.line,
                "column_end": b.column,
                "label": l.label(),
                "primary": l.primary() || (i == 0 && !e.labels().into_iter().flatten().any(|l| l.primary())),
            })
        })
        .collect();
    let related: Vec<Value> = e
        .related()
        .into_iter()
        .flatten()
        .map(|r| object(r, file, text))
        .collect();
    json!({
        "code": e.code().map(|c| c.to_string()),
        "severity": severity,
        "message": e.to_string(),
        "file": file,
        "spans": spans,
        "help": e.help().map(|h| h.to_string()),
        "related": related,
    })
}

/// Every diagnostic, one JSON object a line, each line ending in `\n`.
#[must_use]
pub fn json_lines(items: &[Diagnostic]) -> String {
    let mut out = String::new();
    for d in items {
        out.push_str(&to_json(d).to_string());
        out.push('\n');
    }
    out
}

//! Quick fixes: a diagnostic whose help offers a replacement ("did you mean `elbow`?",
//! "write `30deg` or `30rad`") becomes one code action per replacement, editing the
//! diagnostic's span.

use std::collections::HashMap;

use lsp_types::{CodeAction, CodeActionKind, CodeActionOrCommand, Range, TextEdit, WorkspaceEdit};
use miette::Diagnostic as _;

use crate::lsp::analysis::Analysis;
use crate::lsp::diagnostics::primary_span;
use crate::lsp::position::Encoding;

/// The replacements a help line offers: after "did you mean", the name in backticks;
/// after "write" in a `kinema::missing_unit`, each backticked alternative before any `;`.
#[must_use]
pub fn replacements(code: &str, help: &str) -> Vec<String> {
    let quoted =
        |s: &str| -> Vec<String> { s.split('`').skip(1).step_by(2).map(str::to_owned).collect() };
    if let Some(i) = help.find("did you mean `") {
        return quoted(&help[i..]).into_iter().take(1).collect();
    }
    if code == "kinema::missing_unit"
        && let Some(rest) = help.strip_prefix("write `")
    {
        let clause = rest.split(';').next().unwrap_or(rest);
        return quoted(&format!("write `{clause}"));
    }
    Vec::new()
}

/// The quick fixes for the document's diagnostics that touch `range`.
#[must_use]
pub fn quick_fixes(a: &Analysis, range: Range, enc: Encoding) -> Vec<CodeActionOrCommand> {
    let text = &a.doc.text;
    let want = a.doc.lines.span(text, range, enc);
    let mut out = Vec::new();
    let published = crate::lsp::diagnostics::by_file(a, enc)
        .into_iter()
        .next()
        .map(|(_, v)| v)
        .unwrap_or_default();
    for d in &a.diags.items {
        if d.file.name() != a.program.files.first().map_or("", |f| f.name()) {
            continue;
        }
        let Some(span) = primary_span(&d.error, text.len()) else {
            continue;
        };
        if span.end < want.start || span.start > want.end {
            continue;
        }
        let Some(help) = d.error.help().map(|h| h.to_string()) else {
            continue;
        };
        let r = a.doc.lines.range(text, span, enc);
        let code = d.code();
        let diagnostic = published.iter().find(|x| {
            x.range == r && x.code == Some(lsp_types::NumberOrString::String(code.clone()))
        });
        for new in replacements(&code, &help) {
            let mut changes = HashMap::new();
            changes.insert(a.doc.uri.clone(), vec![TextEdit::new(r, new.clone())]);
            out.push(CodeActionOrCommand::CodeAction(CodeAction {
                title: format!("replace with `{new}`"),
                kind: Some(CodeActionKind::QUICKFIX),
                diagnostics: diagnostic.map(|x| vec![x.clone()]),
                edit: Some(WorkspaceEdit {
                    changes: Some(changes),
                    ..WorkspaceEdit::default()
                }),
                is_preferred: Some(true),
                ..CodeAction::default()
            }));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::replacements;

    #[test]
    fn helps_to_replacements() {
        let unit = "kinema::missing_unit";
        assert_eq!(
            replacements("kinema::unknown_joint", "did you mean `elbow`?"),
            vec!["elbow"]
        );
        assert_eq!(
            replacements(unit, "write `30deg` or `30rad`"),
            vec!["30deg", "30rad"]
        );
        assert_eq!(
            replacements(unit, "write `2deg` or `2rad`; `rot` takes an angle"),
            vec!["2deg", "2rad"]
        );
        assert_eq!(
            replacements(unit, "write `0.5s`, `0.5ms` or `0.5f`").len(),
            3
        );
        assert!(replacements("kinema::unknown_joint", "joints of `quad`: a, b").is_empty());
        assert!(replacements("kinema::value", "write `elbow = value`").is_empty());
    }
}

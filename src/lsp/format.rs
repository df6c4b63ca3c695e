//! Formatting: the `fmt` formatter's canonical text as one edit over the document;
//! nothing when the document does not parse (the formatter never guesses).

use lsp_types::TextEdit;

use crate::lang::ast::Span;
use crate::lsp::analysis::Analysis;
use crate::lsp::position::Encoding;

/// The edits that format the document (none when it is formatted or does not parse).
#[must_use]
pub fn format(a: &Analysis, enc: Encoding) -> Vec<TextEdit> {
    let text = &a.doc.text;
    let Ok(ast) = crate::lang::syntax::parse(text) else {
        return Vec::new();
    };
    let formatted = crate::lang::fmt::format_file(&ast, text);
    if formatted == **text {
        return Vec::new();
    }
    let whole = a.doc.lines.range(text, Span::new(0, text.len()), enc);
    vec![TextEdit::new(whole, formatted)]
}

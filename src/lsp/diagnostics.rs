//! The checker's diagnostics as the protocol's: the primary label's span is the range,
//! the other labels and related diagnostics are related information, the help line
//! follows the message, and the code links to its entry in docs/language.md.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use lsp_types::{
    CodeDescription, Diagnostic, DiagnosticRelatedInformation, DiagnosticSeverity, Location,
    NumberOrString, Range, Url,
};

use crate::lang::ast::Span;
use crate::lsp::analysis::Analysis;
use crate::lsp::position::{Encoding, LineIndex};

/// The diagnostics of `a` by the file they point into (the document first).
#[must_use]
pub fn by_file(a: &Analysis, enc: Encoding) -> Vec<(PathBuf, Vec<Diagnostic>)> {
    let mut out: Vec<(PathBuf, Vec<Diagnostic>)> = a
        .program
        .files
        .iter()
        .map(|f| (PathBuf::from(f.name()), Vec::new()))
        .collect();
    let mut lines: HashMap<String, LineIndex> = HashMap::new();
    for d in &a.diags.items {
        let name = d.file.name();
        let text = d.file.inner();
        let file = a.file_of(Path::new(name));
        let ix = match file.and_then(|i| a.lines.get(i)) {
            Some(l) => l.as_ref(),
            None => lines
                .entry(name.to_owned())
                .or_insert_with(|| LineIndex::new(text)),
        };
        let uri = url_of(Path::new(name));
        let converted = convert(&d.error, text, ix, enc, uri.as_ref());
        match out.iter_mut().find(|(p, _)| p == Path::new(name)) {
            Some((_, v)) => v.push(converted),
            None => out.push((PathBuf::from(name), vec![converted])),
        }
    }
    out
}

/// The `file:` URL of a path, when it is absolute.
#[must_use]
pub fn url_of(path: &Path) -> Option<Url> {
    Url::from_file_path(path).ok()
}

/// The byte span of a diagnostic's primary label (the first label when none is primary).
#[must_use]
pub fn primary_span(e: &dyn miette::Diagnostic, len: usize) -> Option<Span> {
    let labels: Vec<miette::LabeledSpan> = e.labels().into_iter().flatten().collect();
    let l = labels
        .iter()
        .find(|l| l.primary())
        .or_else(|| labels.first())?;
    let start = l.offset().min(len);
    Some(Span::new(start, (l.offset() + l.len()).min(len)))
}

fn convert(
    e: &dyn miette::Diagnostic,
    text: &str,
    ix: &LineIndex,
    enc: Encoding,
    uri: Option<&Url>,
) -> Diagnostic {
    let range = primary_span(e, text.len()).map_or(Range::default(), |s| ix.range(text, s, enc));
    let severity = match e.severity() {
        Some(miette::Severity::Warning) => DiagnosticSeverity::WARNING,
        Some(miette::Severity::Advice) => DiagnosticSeverity::HINT,
        _ => DiagnosticSeverity::ERROR,
    };
    let code = e.code().map(|c| c.to_string());
    let mut message = e.to_string();
    if let Some(h) = e.help() {
        message.push_str("\nhelp: ");
        message.push_str(&h.to_string());
    }
    let mut related = Vec::new();
    if let Some(uri) = uri {
        let primary = primary_span(e, text.len());
        for l in e.labels().into_iter().flatten() {
            let s = Span::new(
                l.offset().min(text.len()),
                (l.offset() + l.len()).min(text.len()),
            );
            if Some(s) != primary {
                related.push(DiagnosticRelatedInformation {
                    location: Location::new(uri.clone(), ix.range(text, s, enc)),
                    message: l.label().unwrap_or("here").to_owned(),
                });
            }
        }
        for r in e.related().into_iter().flatten() {
            let s = primary_span(r, text.len()).unwrap_or_default();
            related.push(DiagnosticRelatedInformation {
                location: Location::new(uri.clone(), ix.range(text, s, enc)),
                message: r.to_string(),
            });
        }
    }
    Diagnostic {
        range,
        severity: Some(severity),
        code_description: code.as_deref().and_then(docs_link),
        code: code.map(NumberOrString::String),
        source: Some("kinema".to_owned()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        tags: None,
        data: None,
    }
}

/// The link to a code's entry in the language reference (docs/language.md, in the
/// source tree this binary was built from), when that file is there.
#[must_use]
pub fn docs_link(code: &str) -> Option<CodeDescription> {
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/language.md");
    if !doc.is_file() {
        return None;
    }
    let mut href = Url::from_file_path(doc).ok()?;
    href.set_fragment(Some(&crate::lang::diag_codes::anchor(code)));
    Some(CodeDescription { href })
}

//! [`JobsFileError`]: a problem in a jobs file, with its span in the TOML, a label and a help
//! line, rendered as the language's diagnostics are (miette, no colour, a fixed width).

use std::sync::Arc;

use miette::{GraphicalReportHandler, GraphicalTheme, NamedSource, SourceSpan};

/// One problem of a jobs file.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{message}")]
pub struct JobsFileError {
    /// What is wrong.
    pub message: String,
    /// The stable code, e.g. `kinema::batch_unknown_key`.
    pub code: &'static str,
    /// Where, in the jobs file's text.
    pub span: SourceSpan,
    /// The label on the span.
    pub label: String,
    /// How to fix it.
    pub help: Option<String>,
    /// The jobs file.
    pub file: Arc<NamedSource<String>>,
}

// By hand: the derive takes a code fixed per type, and these codes differ per error.
impl miette::Diagnostic for JobsFileError {
    fn code<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        Some(Box::new(self.code))
    }

    fn help<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn std::fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(self.file.as_ref())
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        Some(Box::new(std::iter::once(
            miette::LabeledSpan::new_with_span(Some(self.label.clone()), self.span),
        )))
    }
}

impl JobsFileError {
    /// The code without the `kinema::` prefix is what the report's JSON carries.
    #[must_use]
    pub fn code(&self) -> &'static str {
        self.code
    }

    /// Rendered without colour at `width` columns.
    #[must_use]
    pub fn render(&self, width: usize) -> String {
        let handler =
            GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor()).with_width(width);
        let mut out = String::new();
        if handler.render_report(&mut out, self).is_err() {
            out = format!("error: {}\n", self.message);
        }
        out
    }
}

/// Builds the errors of one jobs file: it holds the file's name and text once.
#[derive(Debug, Clone)]
pub struct Reporter {
    file: Arc<NamedSource<String>>,
}

impl Reporter {
    /// A reporter for the file `name` with `text`.
    #[must_use]
    pub fn new(name: &str, text: &str) -> Self {
        Self {
            file: Arc::new(NamedSource::new(name, text.to_string())),
        }
    }

    /// An error with `code` at the byte range `span`.
    #[must_use]
    pub fn error(
        &self,
        code: &'static str,
        span: std::ops::Range<usize>,
        message: impl Into<String>,
        label: impl Into<String>,
        help: Option<String>,
    ) -> JobsFileError {
        JobsFileError {
            message: message.into(),
            code,
            span: (span.start, span.end.saturating_sub(span.start)).into(),
            label: label.into(),
            help,
            file: Arc::clone(&self.file),
        }
    }
}

/// The errors rendered one after the other, at most the language's
/// [`MAX_RENDERED`](crate::lang::report::MAX_RENDERED), then how many were not shown: each
/// rendering reads the file from its start to find its line, so a jobs file of 50,000
/// unknown keys rendered all of them for minutes.
#[must_use]
pub fn render_all(errors: &[JobsFileError], width: usize) -> String {
    let shown = crate::lang::report::MAX_RENDERED;
    let mut out: String = errors.iter().take(shown).map(|e| e.render(width)).collect();
    let rest = errors.len().saturating_sub(shown);
    if rest > 0 {
        let s = if rest == 1 { "" } else { "s" };
        out.push_str(&format!(
            "... and {} more error{s} (not shown)\n",
            crate::lang::report::thousands(rest)
        ));
    }
    out
}

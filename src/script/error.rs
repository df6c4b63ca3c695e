//! [`ScriptError`]: every failure of a Rhai script run as one miette diagnostic with the
//! script's source, a labelled span at the Rhai line and column, a stable code and a help
//! line (STYLE.md, "Errors and docs").

use std::fmt;
use std::sync::Arc;

use miette::{Diagnostic, LabeledSpan, NamedSource, SourceCode, SourceSpan};
use thiserror::Error;

/// What went wrong, which fixes the diagnostic's stable code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ScriptErrorKind {
    /// The script does not parse (`kinema::rhai_syntax`).
    Syntax,
    /// A Rhai runtime error: unknown variable or function, bad index, `throw`, arithmetic
    /// overflow (`kinema::rhai_runtime`).
    Runtime,
    /// A sandbox limit was hit: operations, time, call or expression depth, string, array
    /// or map size, modules, or one of Kinema's caps (`kinema::rhai_limit`).
    Limit,
    /// Kinema's API rejected a value: a joint with an unknown parent, a zero axis, a limit
    /// with `lo > hi`, a duplicate name (`kinema::rhai_api`).
    Api,
    /// A Kinema function got the wrong kind of value, a number where an angle belongs, say
    /// (`kinema::rhai_type`).
    Type,
    /// A `--arg name=value` is malformed (`kinema::rhai_arg`).
    Arg,
    /// The script file could not be read (`kinema::rhai_io`).
    Io,
    /// An `import` was refused or not found (`kinema::rhai_import`).
    Import,
    /// The script ran but did not produce what was asked of it, no skeleton for
    /// `generate`, say (`kinema::rhai_output`).
    Output,
}

impl ScriptErrorKind {
    /// The stable diagnostic code, e.g. `kinema::rhai_syntax`.
    #[must_use]
    pub const fn code(self) -> &'static str {
        match self {
            Self::Syntax => "kinema::rhai_syntax",
            Self::Runtime => "kinema::rhai_runtime",
            Self::Limit => "kinema::rhai_limit",
            Self::Api => "kinema::rhai_api",
            Self::Type => "kinema::rhai_type",
            Self::Arg => "kinema::rhai_arg",
            Self::Io => "kinema::rhai_io",
            Self::Import => "kinema::rhai_import",
            Self::Output => "kinema::rhai_output",
        }
    }
}

/// A place in a script: 1-based line and column (columns count characters, as Rhai does),
/// and the byte span miette draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScriptLocation {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, in characters.
    pub column: usize,
    /// Byte offset and length in the source.
    pub span: SourceSpan,
}

/// A script's failure as a diagnostic. Build with [`ScriptError::new`] and the `with_*`
/// methods; read with the accessors (tests assert [`line`](Self::line)).
#[derive(Debug, Clone, Error)]
#[error("{message}")]
pub struct ScriptError {
    kind: ScriptErrorKind,
    message: String,
    help: Option<String>,
    source_name: Option<String>,
    source_text: Option<Arc<str>>,
    named: Option<NamedSource<Arc<str>>>,
    location: Option<ScriptLocation>,
    label: String,
    secondary: Vec<(ScriptLocation, String)>,
    related: Vec<ScriptError>,
}

impl ScriptError {
    /// A diagnostic of `kind` saying `message`, not yet tied to a source.
    #[must_use]
    pub fn new(kind: ScriptErrorKind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
            help: None,
            source_name: None,
            source_text: None,
            named: None,
            location: None,
            label: String::new(),
            secondary: Vec::new(),
            related: Vec::new(),
        }
    }

    /// Sets the help line.
    #[must_use]
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// Attaches the script's source (its name, a path, and its whole text).
    #[must_use]
    pub fn with_source(mut self, name: impl Into<String>, text: Arc<str>) -> Self {
        let name = name.into();
        self.named = Some(NamedSource::new(&name, Arc::clone(&text)));
        self.source_name = Some(name);
        self.source_text = Some(text);
        self
    }

    /// Points the diagnostic at a 1-based `line` and `column` of the attached source, with
    /// `label` under it. Out-of-range positions are clamped to the source's end.
    #[must_use]
    pub fn at(mut self, line: usize, column: usize, label: impl Into<String>) -> Self {
        self.location = self.locate(line, column);
        self.label = label.into();
        self
    }

    /// Adds a secondary label (a call site, say) in the same source.
    #[must_use]
    pub fn with_secondary(mut self, line: usize, column: usize, label: impl Into<String>) -> Self {
        if let Some(loc) = self.locate(line, column) {
            self.secondary.push((loc, label.into()));
        }
        self
    }

    /// Adds a related diagnostic (a call site in another file, say).
    #[must_use]
    pub fn with_related(mut self, related: ScriptError) -> Self {
        self.related.push(related);
        self
    }

    fn locate(&self, line: usize, column: usize) -> Option<ScriptLocation> {
        let text = self.source_text.as_deref()?;
        let (offset, len) = byte_span(text, line, column);
        Some(ScriptLocation {
            line,
            column,
            span: SourceSpan::new(offset.into(), len),
        })
    }

    /// What went wrong.
    #[must_use]
    pub fn kind(&self) -> ScriptErrorKind {
        self.kind
    }
    /// The stable code, e.g. `kinema::rhai_limit`.
    #[must_use]
    pub fn code_str(&self) -> &'static str {
        self.kind.code()
    }
    /// The main message.
    #[must_use]
    pub fn message(&self) -> &str {
        &self.message
    }
    /// The help line, if any.
    #[must_use]
    pub fn help_text(&self) -> Option<&str> {
        self.help.as_deref()
    }
    /// The name of the source the primary label is in (a script path or module path).
    #[must_use]
    pub fn source_name(&self) -> Option<&str> {
        self.source_name.as_deref()
    }
    /// Where the primary label is, if the error has a place in a script.
    #[must_use]
    pub fn location(&self) -> Option<ScriptLocation> {
        self.location
    }
    /// The 1-based line of the primary label.
    #[must_use]
    pub fn line(&self) -> Option<usize> {
        self.location.map(|l| l.line)
    }
    /// Secondary labels (call sites in the same source), outermost last.
    #[must_use]
    pub fn secondary(&self) -> &[(ScriptLocation, String)] {
        &self.secondary
    }
    /// Related diagnostics (call sites in other sources).
    #[must_use]
    pub fn related_errors(&self) -> &[ScriptError] {
        &self.related
    }

    /// The diagnostic rendered as text without colour at `width` columns (what the tests
    /// store beside broken scripts).
    #[must_use]
    pub fn render_plain(&self, width: usize) -> String {
        let handler =
            miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
                .with_width(width);
        let mut out = String::new();
        if crate::lang::long_lines::render_report(&handler, &mut out, self).is_err() {
            out = self.to_string();
        }
        out
    }
}

/// Byte offset and length (the rest of the token, at least one char) of 1-based
/// `line`/`column` (characters) in `text`.
fn byte_span(text: &str, line: usize, column: usize) -> (usize, usize) {
    let mut start = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let body = l.trim_end_matches(['\n', '\r']);
            let col_off = body
                .char_indices()
                .nth(column.saturating_sub(1))
                .map_or(body.len(), |(o, _)| o);
            let rest = &body[col_off..];
            let token_len = token_length(rest);
            return (start + col_off, token_len);
        }
        start += l.len();
    }
    (text.len(), 0)
}

/// Length of the token at the start of `rest`: an identifier or number, else one char.
fn token_length(rest: &str) -> usize {
    let ident: usize = rest
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .map(char::len_utf8)
        .sum();
    if ident > 0 {
        ident
    } else {
        rest.chars().next().map_or(0, char::len_utf8)
    }
}

impl Diagnostic for ScriptError {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.kind.code()))
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h.as_str()) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        self.location?;
        self.named_source_ref()
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let primary = self.location?;
        let mut labels = vec![LabeledSpan::new_primary_with_span(
            Some(self.label.clone()),
            primary.span,
        )];
        labels.extend(
            self.secondary
                .iter()
                .map(|(loc, text)| LabeledSpan::new_with_span(Some(text.clone()), loc.span)),
        );
        Some(Box::new(labels.into_iter()))
    }

    fn related<'a>(&'a self) -> Option<Box<dyn Iterator<Item = &'a dyn Diagnostic> + 'a>> {
        if self.related.is_empty() {
            return None;
        }
        Some(Box::new(
            self.related.iter().map(|e| e as &'a dyn Diagnostic),
        ))
    }
}

impl ScriptError {
    fn named_source_ref(&self) -> Option<&dyn SourceCode> {
        self.named.as_ref().map(|n| n as &dyn SourceCode)
    }
}

//! The REPL's own diagnostics (bad commands and arguments), as miette diagnostics with spans
//! into the typed line, and the one function that renders any diagnostic for the terminal.

use miette::{Diagnostic, GraphicalReportHandler, NamedSource, SourceSpan};
use thiserror::Error;

use crate::skeleton::closest_names;

// Variants share a shape on purpose, as in `LangError`: one code and label per variant.
/// An error in a REPL command line. Spans are byte ranges of the typed line.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
pub enum ReplError {
    /// `:something` that is not a command.
    #[error("unknown command `{name}`")]
    #[diagnostic(code(kinema::repl::unknown_command))]
    UnknownCommand {
        /// The command as typed.
        name: String,
        /// Where.
        #[label("not a REPL command")]
        span: SourceSpan,
        /// "did you mean ...?" or a pointer to `:help`.
        #[help]
        help: Option<String>,
    },
    /// A command's arguments do not follow its syntax.
    #[error("{message}")]
    #[diagnostic(code(kinema::repl::usage))]
    Usage {
        /// What is wrong.
        message: String,
        /// Where.
        #[label("{label}")]
        span: SourceSpan,
        /// Label text.
        label: String,
        /// The command's syntax.
        #[help]
        help: Option<String>,
    },
    /// A command needs a skeleton and the session has none.
    #[error("no skeleton in the session")]
    #[diagnostic(
        code(kinema::repl::no_skeleton),
        help("`:load FILE` a script, or type a `skeleton NAME {{ ... }}`")
    )]
    NoSkeleton {
        /// The command.
        #[label("needs a skeleton")]
        span: SourceSpan,
    },
    /// A joint, effector, pose, animation or method name that does not exist.
    #[error("unknown {what} `{name}`{context}")]
    #[diagnostic(code(kinema::repl::unknown_name))]
    UnknownName {
        /// "joint", "effector", "pose", "IK method", ...
        what: &'static str,
        /// The name as typed.
        name: String,
        /// Where it was looked up, e.g. " in skeleton `arm`".
        context: String,
        /// Where.
        #[label("not a known {what}")]
        span: SourceSpan,
        /// "did you mean ...?"
        #[help]
        help: Option<String>,
    },
    /// A value that the command cannot use (wrong unit, wrong arity, not finite).
    #[error("{message}")]
    #[diagnostic(code(kinema::repl::bad_value))]
    BadValue {
        /// What is wrong.
        message: String,
        /// Where.
        #[label("{label}")]
        span: SourceSpan,
        /// Label text.
        label: String,
        /// How to fix it.
        #[help]
        help: Option<String>,
    },
    /// A file could not be read or written.
    #[error("{action} `{path}`: {message}")]
    #[diagnostic(code(kinema::repl::io))]
    Io {
        /// "cannot read", "cannot write".
        action: &'static str,
        /// The path.
        path: String,
        /// The system's message.
        message: String,
        /// Where the path is typed.
        #[label("this file")]
        span: SourceSpan,
    },
    /// The kinematics core, IK, animation or export refused the request.
    #[error("{message}")]
    #[diagnostic(code(kinema::repl::failed))]
    Failed {
        /// The core's message.
        message: String,
        /// Where.
        #[label("{label}")]
        span: SourceSpan,
        /// Label text.
        label: String,
    },
}

impl ReplError {
    /// [`ReplError::Usage`] labelled "here": a command line that does not follow the
    /// command's syntax, with the syntax or an example as `help`.
    #[must_use]
    pub fn usage(message: String, span: SourceSpan, help: Option<String>) -> Self {
        Self::Usage {
            message,
            span,
            label: "here".into(),
            help,
        }
    }
}

/// `help: did you mean ...?` for `name` among `candidates`, or `None` without a close one.
#[must_use]
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    one_of(&closest_names(name, candidates))
}

/// `did you mean `x`?` or `did you mean one of `x`, `y`?`, or `None` for no names.
#[must_use]
pub fn one_of(names: &[impl std::fmt::Display]) -> Option<String> {
    match names {
        [] => None,
        [one] => Some(format!("did you mean `{one}`?")),
        many => Some(format!(
            "did you mean one of {}?",
            many.iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
}

/// How diagnostics are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderStyle {
    /// ANSI colours (the terminal) or none (tests, pipes).
    pub colour: bool,
    /// Line width for wrapping.
    pub width: usize,
    /// ASCII box drawing (`TERM=dumb`).
    pub ascii: bool,
}

impl Default for RenderStyle {
    /// No colour, 100 columns: stable output for tests.
    fn default() -> Self {
        Self {
            colour: false,
            width: 100,
            ascii: false,
        }
    }
}

fn handler(style: RenderStyle) -> GraphicalReportHandler {
    let theme = crate::lang::style::Style {
        colour: style.colour,
        width: style.width,
        ascii: style.ascii,
    }
    .theme();
    GraphicalReportHandler::new_themed(theme).with_width(style.width)
}

/// Renders a diagnostic whose spans point into `source` (the typed line, named `<repl>`).
#[must_use]
pub fn render_against(error: ReplError, source: &str, style: RenderStyle) -> String {
    let report =
        miette::Report::new(error).with_source_code(NamedSource::new("<repl>", source.to_string()));
    render_diagnostic(report.as_ref(), style)
}

/// Renders any diagnostic that carries its own source code.
#[must_use]
pub fn render_diagnostic(diagnostic: &dyn Diagnostic, style: RenderStyle) -> String {
    let mut out = String::new();
    if crate::lang::long_lines::render_report(&handler(style), &mut out, diagnostic).is_err() {
        out = format!("error: {diagnostic}\n");
    }
    out
}

/// A byte span `start..end` as miette's span.
#[must_use]
pub fn span(start: usize, end: usize) -> SourceSpan {
    SourceSpan::new(start.into(), end.saturating_sub(start))
}

/// A diagnostic from a larger source, re-anchored on the typed entry: labels are moved back
/// by `shift` bytes (labels outside the entry are dropped) and the source shown is the
/// entry itself, so the user sees the line they typed, not the session's whole script.
pub struct Shifted<'a> {
    inner: &'a dyn Diagnostic,
    shift: usize,
    entry: NamedSource<String>,
    entry_len: usize,
}

impl<'a> Shifted<'a> {
    /// `inner`'s spans point into a source where the entry starts at byte `shift`.
    #[must_use]
    pub fn new(inner: &'a dyn Diagnostic, shift: usize, entry: &str) -> Self {
        Self {
            inner,
            shift,
            entry: NamedSource::new("<repl>", entry.to_string()),
            entry_len: entry.len(),
        }
    }
}

impl Shifted<'_> {
    /// Whether any label of the inner diagnostic falls inside the entry.
    #[must_use]
    pub fn has_labels(&self) -> bool {
        self.labels().is_some_and(|mut l| l.next().is_some())
    }
}

impl std::fmt::Debug for Shifted<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Shifted")
            .field("shift", &self.shift)
            .finish_non_exhaustive()
    }
}

impl std::fmt::Display for Shifted<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Display::fmt(self.inner, f)
    }
}

impl std::error::Error for Shifted<'_> {}

impl Diagnostic for Shifted<'_> {
    fn code<'b>(&'b self) -> Option<Box<dyn std::fmt::Display + 'b>> {
        self.inner.code()
    }
    fn severity(&self) -> Option<miette::Severity> {
        self.inner.severity()
    }
    fn help<'b>(&'b self) -> Option<Box<dyn std::fmt::Display + 'b>> {
        self.inner.help()
    }
    fn url<'b>(&'b self) -> Option<Box<dyn std::fmt::Display + 'b>> {
        self.inner.url()
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.entry)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        let labels: Vec<miette::LabeledSpan> = self
            .inner
            .labels()?
            .filter_map(|l| {
                let start = l.offset().checked_sub(self.shift)?;
                (start <= self.entry_len).then(|| {
                    let len = l.len().min(self.entry_len - start);
                    miette::LabeledSpan::new(l.label().map(str::to_string), start, len)
                })
            })
            .collect();
        Some(Box::new(labels.into_iter()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_with_label_and_help() {
        let line = ":sett elbow = 1deg";
        let e = ReplError::UnknownCommand {
            name: ":sett".into(),
            span: span(0, 5),
            help: did_you_mean(":sett", [":set", ":show"]),
        };
        let text = render_against(e, line, RenderStyle::default());
        assert!(text.contains("kinema::repl::unknown_command"), "{text}");
        assert!(text.contains("did you mean `:set`?"), "{text}");
        assert!(text.contains(line), "{text}");
        assert!(text.contains("not a REPL command"), "{text}");
    }
}

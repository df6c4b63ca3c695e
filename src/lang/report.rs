//! Diagnostics paired with their source file, collected per run, and rendered as text.

use std::fmt;
use std::sync::Arc;

use miette::GraphicalReportHandler;

use crate::lang::diag::LangError;
use crate::lang::script_text::ScriptText;
use crate::lang::style::Style;

/// A source file shared by every diagnostic that points into it.
pub type SourceFile = Arc<ScriptText>;

/// Makes a [`SourceFile`] from a display name and its text.
#[must_use]
pub fn source_file(name: &str, text: &str) -> SourceFile {
    Arc::new(ScriptText::new(name, Arc::<str>::from(text)))
}

/// One diagnostic and the file its spans point into: miette sees the error's code, help,
/// severity and labels, drawn against the file.
#[derive(Clone, miette::Diagnostic)]
#[diagnostic(forward(error))]
pub struct Diagnostic {
    /// What happened (its code, message, spans).
    pub error: LangError,
    /// The file the spans refer to.
    #[source_code]
    pub file: SourceFile,
}

impl Diagnostic {
    /// Pairs an error with its file.
    #[must_use]
    pub fn new(error: LangError, file: SourceFile) -> Self {
        Self { error, file }
    }

    /// True for warnings.
    #[must_use]
    pub fn is_warning(&self) -> bool {
        self.error.is_warning()
    }

    /// The stable code, e.g. `"kinema::unknown_joint"`.
    #[must_use]
    pub fn code(&self) -> String {
        use miette::Diagnostic as _;
        self.error.code().map(|c| c.to_string()).unwrap_or_default()
    }
}

impl fmt::Debug for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} in {}: {:?}",
            self.code(),
            self.file.name(),
            self.error
        )
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.error, f)
    }
}

impl std::error::Error for Diagnostic {}

/// Every diagnostic of one run: errors and warnings, each file's in source order.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics {
    /// The diagnostics.
    pub items: Vec<Diagnostic>,
}

impl Diagnostics {
    /// True when at least one diagnostic is an error.
    #[must_use]
    pub fn has_errors(&self) -> bool {
        self.items.iter().any(|d| !d.is_warning())
    }

    /// The number of errors.
    #[must_use]
    pub fn error_count(&self) -> usize {
        self.items.iter().filter(|d| !d.is_warning()).count()
    }

    /// The warnings only.
    pub fn warnings(&self) -> impl Iterator<Item = &Diagnostic> {
        self.items.iter().filter(|d| d.is_warning())
    }

    /// The codes in order (handy in tests).
    #[must_use]
    pub fn codes(&self) -> Vec<String> {
        self.items.iter().map(Diagnostic::code).collect()
    }

    /// Renders every diagnostic without colour at `width` columns (see [`render`]).
    #[must_use]
    pub fn render(&self, width: usize) -> String {
        render(&self.items, width)
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let errors = self.error_count();
        let warnings = self.items.len() - errors;
        write!(
            f,
            "{}, {}",
            crate::plural::count(errors, "error"),
            crate::plural::count(warnings, "warning")
        )
    }
}

impl std::error::Error for Diagnostics {}

impl miette::Diagnostic for Diagnostics {
    fn related<'a>(&'a self) -> Option<Box<dyn Iterator<Item = &'a dyn miette::Diagnostic> + 'a>> {
        Some(Box::new(
            self.items.iter().map(|d| d as &dyn miette::Diagnostic),
        ))
    }
}

/// Most diagnostics [`render`] shows; the rest are counted in one line. Each rendering
/// reads its file from the start (miette), so the cap also keeps the time linear in the
/// file's size: 16,000 diagnostics once took 16.7 s.
pub const MAX_RENDERED: usize = 100;

/// Renders diagnostics with miette's graphical handler, no colour, fixed `width`, one
/// after the other (at most [`MAX_RENDERED`], then a line such as `... and 15,900 more
/// errors`), followed by a summary line such as `2 errors, 1 warning`. Long lines are cut
/// around the labels ([`long_lines`](super::long_lines)). This is the exact text stored by
/// the UI tests in `tests/ui/`.
#[must_use]
pub fn render(items: &[Diagnostic], width: usize) -> String {
    render_styled(items, Style::plain(width))
}

/// Renders diagnostics as [`render`] does, in `style` (colour, width, ASCII art: see
/// [`Style::for_stderr`]).
#[must_use]
pub fn render_styled(items: &[Diagnostic], style: Style) -> String {
    let handler = GraphicalReportHandler::new_themed(style.theme())
        .with_width(style.width)
        .with_links(false);
    let mut out = String::new();
    for d in items.iter().take(MAX_RENDERED) {
        if super::long_lines::render_report(&handler, &mut out, d).is_err() {
            out.push_str(&format!("{}: {}\n", d.code(), d));
        }
    }
    let count = |list: &[Diagnostic]| {
        let errors = list.iter().filter(|d| !d.is_warning()).count();
        (errors, list.len() - errors)
    };
    let plural = |n: usize, w: &str| {
        if n == 1 {
            format!("{} {w}", thousands(n))
        } else {
            format!("{} {w}s", thousands(n))
        }
    };
    if let Some(rest) = items.get(MAX_RENDERED..).filter(|r| !r.is_empty()) {
        let (errors, warnings) = count(rest);
        let what = match (errors, warnings) {
            (e, 0) => plural(e, "more error"),
            (0, w) => plural(w, "more warning"),
            (e, w) => format!(
                "{} and {}",
                plural(e, "more error"),
                plural(w, "more warning")
            ),
        };
        out.push_str(&format!("... and {what} (not shown)\n"));
    }
    let (errors, warnings) = count(items);
    out.push_str(&format!(
        "{}, {}\n",
        plural(errors, "error"),
        plural(warnings, "warning")
    ));
    out
}

/// `n` with a comma between groups of three digits (`15,900`).
#[must_use]
pub fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_groups_digits() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(15_900), "15,900");
        assert_eq!(thousands(1_234_567), "1,234,567");
    }

    #[test]
    fn sixteen_thousand_diagnostics_render_capped() {
        let n = 16_000;
        let src: String = (0..n).map(|i| format!("let a{i} = zz{i}\n")).collect();
        let file = source_file("many.kin", &src);
        let mut items = Vec::new();
        let mut at = 0;
        for line in src.lines() {
            let s = at + line.find("zz").unwrap();
            items.push(Diagnostic::new(
                LangError::Value {
                    message: "bad".into(),
                    label: "here".into(),
                    span: (s, 2).into(),
                    help: None,
                },
                file.clone(),
            ));
            at += line.len() + 1;
        }
        let out = render(&items, 100);
        assert_eq!(out.matches("kinema::value").count(), MAX_RENDERED, "{out}");
        assert!(
            out.contains("... and 15,900 more errors (not shown)\n"),
            "{out}"
        );
        assert!(out.ends_with("16,000 errors, 0 warnings\n"), "{out}");
    }
}

//! Rendering diagnostics whose source has very long lines.
//!
//! miette pads a label's underline with a `{:width$}` format argument, and a width above
//! `u16::MAX` panics (a label past column ~65,529 crashed `check`, `eval`, `fmt`, the REPL).
//! A long line is also unreadable in a terminal. So before rendering, every line longer
//! than [`MAX_LINE`] bytes is cut to a window around the labels on it, with `…` where text
//! was left out, and the labels are moved into the cut text. The header keeps the real
//! `line:column` (the cut source reports the columns of the original file), so no input
//! can crash the renderer and the position stays exact.
//!
//! Every renderer of the crate goes through [`render_report`]: the language's
//! [`report`](super::report), the REPL and Rhai errors.

use std::fmt;

use miette::{
    Diagnostic, GraphicalReportHandler, LabeledSpan, MietteError, MietteSpanContents, SourceCode,
    SourceSpan, SpanContents,
};

/// Longest line (bytes) rendered as it is.
pub const MAX_LINE: usize = 400;
/// Bytes kept before the first label of a cut line.
const BEFORE: usize = 120;
/// Marker of left-out text.
const ELLIPSIS: &str = "…";

/// Renders `d` with `handler` into `out`, cutting long lines first (module docs).
///
/// # Errors
/// As [`GraphicalReportHandler::render_report`].
pub fn render_report(
    handler: &GraphicalReportHandler,
    out: &mut impl fmt::Write,
    d: &dyn Diagnostic,
) -> fmt::Result {
    match cut(d) {
        None => handler.render_report(out, d),
        Some(view) => {
            handler.render_report(out, &view)?;
            for r in d.related().into_iter().flatten() {
                render_report(handler, out, r)?;
            }
            Ok(())
        }
    }
}

/// The diagnostic with its long lines cut, or `None` when it has none (or no source).
fn cut(d: &dyn Diagnostic) -> Option<CutView<'_>> {
    let src = d.source_code()?;
    let whole = src
        .read_span(&SourceSpan::new(0.into(), 0), usize::MAX, usize::MAX)
        .ok()?;
    let text = std::str::from_utf8(whole.data()).ok()?;
    if !text.split('\n').any(|l| l.len() > MAX_LINE) {
        return None;
    }
    let labels: Vec<LabeledSpan> = d.labels().into_iter().flatten().collect();
    let source = CutSource::new(whole.name().map(str::to_owned), text, &labels);
    let labels = labels
        .into_iter()
        .map(|l| {
            let start = source.map(l.offset());
            let end = source.map(l.offset() + l.len()).max(start);
            LabeledSpan::new_with_span(l.label().map(str::to_owned), (start, end - start))
        })
        .collect();
    Some(CutView {
        inner: d,
        source,
        labels,
    })
}

/// One cut line: its window of the original text and where that window went.
#[derive(Debug, Clone, Copy)]
struct Window {
    /// Original line start, window start and end, line end (bytes).
    line_start: usize,
    start: usize,
    end: usize,
    line_end: usize,
    /// Offset of the window's first byte in the cut text.
    new_start: usize,
}

/// The source with long lines cut; reports original columns.
struct CutSource {
    name: Option<String>,
    text: String,
    /// Cut lines in order.
    windows: Vec<Window>,
    /// Start offsets of every original line and of its copy in the cut text.
    lines: Vec<(usize, usize)>,
}

impl CutSource {
    fn new(name: Option<String>, original: &str, labels: &[LabeledSpan]) -> Self {
        let mut text = String::with_capacity(original.len().min(1 << 20));
        let mut windows = Vec::new();
        let mut lines = Vec::new();
        let mut line_start = 0;
        for line in original.split_inclusive('\n') {
            let body = line.strip_suffix('\n').unwrap_or(line);
            let line_end = line_start + body.len();
            lines.push((line_start, text.len()));
            if body.len() <= MAX_LINE {
                text.push_str(line);
            } else {
                // Anchor on the first label that starts on this line (else the line start).
                let anchor = labels
                    .iter()
                    .map(|l| l.offset())
                    .filter(|o| (line_start..=line_end).contains(o))
                    .min()
                    .unwrap_or(line_start);
                let start = floor_char(original, anchor.saturating_sub(BEFORE).max(line_start));
                let end = floor_char(original, (start + MAX_LINE).min(line_end));
                if start > line_start {
                    text.push_str(ELLIPSIS);
                }
                let new_start = text.len();
                text.push_str(&original[start..end]);
                if end < line_end {
                    text.push_str(ELLIPSIS);
                }
                text.push_str(&line[body.len()..]);
                windows.push(Window {
                    line_start,
                    start,
                    end,
                    line_end,
                    new_start,
                });
            }
            line_start += line.len();
        }
        Self {
            name,
            text,
            windows,
            lines,
        }
    }

    /// Where the original byte offset `o` lies in the cut text (clamped into a cut line's
    /// window).
    fn map(&self, o: usize) -> usize {
        let i = self
            .lines
            .partition_point(|&(s, _)| s <= o)
            .saturating_sub(1);
        let Some(&(old, new)) = self.lines.get(i) else {
            return o.min(self.text.len());
        };
        let w = self.windows.iter().find(|w| w.line_start == old);
        let mapped = match w {
            None => new + (o - old),
            Some(w) if o <= w.start => w.new_start,
            Some(w) if o >= w.end && o <= w.line_end => w.new_start + (w.end - w.start),
            Some(w) if o > w.line_end => w.new_start + (w.end - w.start) + (o - w.line_end),
            Some(w) => w.new_start + (o - w.start),
        };
        mapped.min(self.text.len())
    }

    /// The original byte column of cut-text offset `o` when it lies in a window.
    fn original_column(&self, o: usize) -> Option<usize> {
        self.windows
            .iter()
            .find(|w| o >= w.new_start && o <= w.new_start + (w.end - w.start))
            .map(|w| w.start - w.line_start + (o - w.new_start))
    }
}

impl SourceCode for CutSource {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        before: usize,
        after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let c = self.text.as_str().read_span(span, before, after)?;
        let start = c.span().offset();
        let column = if before == 0 {
            self.original_column(start).unwrap_or(c.column())
        } else {
            c.column()
        };
        let (data, span, line, count) = (c.data(), *c.span(), c.line(), c.line_count());
        Ok(Box::new(match &self.name {
            Some(n) => MietteSpanContents::new_named(n.clone(), data, span, line, column, count),
            None => MietteSpanContents::new(data, span, line, column, count),
        }))
    }
}

/// The largest char boundary of `s` at or below `i`.
fn floor_char(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// A diagnostic shown against its cut source: everything but the labels and the source is
/// the original's.
struct CutView<'a> {
    inner: &'a dyn Diagnostic,
    source: CutSource,
    labels: Vec<LabeledSpan>,
}

impl fmt::Debug for CutView<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.inner, f)
    }
}

impl fmt::Display for CutView<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self.inner, f)
    }
}

impl std::error::Error for CutView<'_> {}

impl Diagnostic for CutView<'_> {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.inner.code()
    }
    fn severity(&self) -> Option<miette::Severity> {
        self.inner.severity()
    }
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.inner.help()
    }
    fn url<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.inner.url()
    }
    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&self.source)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        Some(Box::new(self.labels.iter().cloned()))
    }
    fn diagnostic_source(&self) -> Option<&dyn Diagnostic> {
        self.inner.diagnostic_source()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::report::{Diagnostic as LangDiagnostic, source_file};

    fn render(src: &str, at: usize, len: usize) -> String {
        let err = crate::lang::LangError::Value {
            message: "bad".into(),
            label: "here".into(),
            span: (at, len).into(),
            help: None,
        };
        let d = LangDiagnostic::new(err, source_file("long.kin", src));
        let handler = GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
            .with_width(100);
        let mut out = String::new();
        render_report(&handler, &mut out, &d).unwrap();
        out
    }

    #[test]
    fn a_label_past_column_65535_renders_with_its_real_column() {
        let src = format!("let a = 1\nlet b = {}zzz\nlet c = 2\n", " ".repeat(70_000));
        let at = src.find("zzz").unwrap();
        let out = render(&src, at, 3);
        assert!(out.contains("[long.kin:2:70009]"), "{out}");
        assert!(out.contains("zzz"), "{out}");
        assert!(out.contains('…'), "{out}");
        assert!(
            out.lines().all(|l| l.chars().count() < MAX_LINE + 40),
            "{out}"
        );
        assert!(
            out.contains("let a = 1") && out.contains("let c = 2"),
            "{out}"
        );
    }

    #[test]
    fn multibyte_text_and_a_label_spanning_the_cut_stay_valid() {
        let src = format!("{}é{}\n", "é".repeat(40_000), "x".repeat(40_000));
        let at = src.find('x').unwrap();
        let out = render(&src, at - 2, 30_000);
        assert!(out.contains("[long.kin:1:"), "{out}");
        let out = render(&src, src.len() - 1, 0);
        assert!(out.contains("here"), "{out}");
    }

    #[test]
    fn short_lines_render_as_before() {
        let src = "let a = zzz\n";
        let out = render(src, 8, 3);
        assert!(
            out.contains("[long.kin:1:9]") && !out.contains('…'),
            "{out}"
        );
    }
}

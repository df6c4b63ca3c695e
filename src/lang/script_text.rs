//! The text of one script as diagnostics read it: miette's [`SourceCode`] over the text,
//! with the column of a span counted in characters (miette counts bytes, which puts every
//! column after `é` or `→` on a line one or more places too far right).

use std::sync::Arc;

use miette::{MietteError, MietteSpanContents, SourceCode, SourceSpan, SpanContents};

/// A script's display name and text.
#[derive(Clone, Debug)]
pub struct ScriptText {
    name: String,
    text: Arc<str>,
}

impl ScriptText {
    /// Names `text`.
    #[must_use]
    pub fn new(name: &str, text: Arc<str>) -> Self {
        Self {
            name: name.to_owned(),
            text,
        }
    }

    /// The display name (a path, `<repl>`, `<input>`).
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The text.
    #[must_use]
    pub fn inner(&self) -> &Arc<str> {
        &self.text
    }
}

impl SourceCode for ScriptText {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let c = self
            .text
            .read_span(span, context_lines_before, context_lines_after)?;
        // miette reports a column only without lines before (else it is 0): recount it.
        let column = if c.column() == 0 {
            0
        } else {
            crate::lang::position::char_column(&self.text, span.offset())
        };
        Ok(Box::new(MietteSpanContents::new_named(
            self.name.clone(),
            c.data(),
            *c.span(),
            c.line(),
            column,
            c.line_count(),
        )))
    }
}

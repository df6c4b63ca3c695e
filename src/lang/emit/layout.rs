//! Where the emitted nodes "stand", so that the formatter places the emitter's comments.
//!
//! The formatter re-attaches comments by byte position: a comment is printed before the
//! first node that starts after it ([`crate::lang::fmt::format_file`]). An emitted tree has
//! no source, so the emitter writes one: a text of its comments, each on its own line, with
//! one space for every node. A node's span points at its space; a comment written before a
//! node's space is printed on its own line above that node. The formatter then prints the
//! tree and the comments as it prints any parsed file: one printer of the language.

use crate::lang::ast::Span;

/// The synthetic source: comments and one space per node.
#[derive(Debug, Default)]
pub struct Layout {
    src: String,
}

impl Layout {
    /// A comment line above the next node; line breaks in `text` become spaces.
    pub fn comment(&mut self, text: &str) {
        self.src.push_str("// ");
        self.src.push_str(&one_line(text));
        self.src.push('\n');
    }

    /// A position for the next node to start at.
    pub fn mark(&mut self) -> usize {
        self.src.push(' ');
        self.src.len() - 1
    }

    /// A span from `start` (a [`Layout::mark`]) to here: the node ends after everything
    /// marked since.
    pub fn since(&mut self, start: usize) -> Span {
        let end = self.mark() + 1;
        Span::new(start, end)
    }

    /// A one-byte span for a node without children.
    pub fn leaf(&mut self) -> Span {
        let at = self.mark();
        Span::new(at, at + 1)
    }

    /// The source text the formatter reads the comments from.
    #[must_use]
    pub fn source(&self) -> &str {
        &self.src
    }
}

/// `text` on one line: line breaks (and other control characters) become spaces.
#[must_use]
pub fn one_line(text: &str) -> String {
    text.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

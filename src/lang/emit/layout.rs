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

/// `text` on one line: line breaks (and other control characters) become spaces, and the
/// invisible characters that reorder or hide text (bidirectional overrides and isolates,
/// zero-width marks, a byte-order mark) are written as `\u{..}` escapes. A name read from a
/// file is copied into a comment, and a U+202E there made an editor show the code after it
/// reversed ("Trojan Source", CVE-2021-42574).
#[must_use]
pub fn one_line(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() {
            out.push(' ');
        } else if invisible(c) {
            out.push_str(&format!("\\u{{{:X}}}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    out
}

/// A name read from a file as a comment quotes it (`Named `NAME` in the file.`), written so
/// that the comment gives the name back exactly: `\\` for a backslash, `\u{..}` for a
/// control character and for the invisible characters [`one_line`] escapes. (A comment
/// showing a tab as a space, or a name holding the text `\u{202E}` as the escape, named
/// two names alike.)
#[must_use]
pub fn quoted_name(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for c in name.chars() {
        if c == '\\' {
            out.push_str("\\\\");
        } else if c.is_control() || invisible(c) {
            out.push_str(&format!("\\u{{{:X}}}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    out
}

/// Unicode's format characters that change how text around them is shown: U+061C, U+200B
/// to U+200F, U+202A to U+202E, U+2060 to U+2069, U+FEFF.
fn invisible(c: char) -> bool {
    matches!(
        c,
        '\u{061C}' | '\u{200B}'..='\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2060}'..='\u{2069}' | '\u{FEFF}'
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quoted name reads back as the name: `\\` and `\u{..}` undone give it exactly.
    #[test]
    fn quoted_names_give_the_name_back() {
        let unquote = |q: &str| {
            let mut out = String::new();
            let mut rest = q;
            while let Some(i) = rest.find('\\') {
                out.push_str(&rest[..i]);
                rest = &rest[i + 1..];
                if let Some(r) = rest.strip_prefix('\\') {
                    out.push('\\');
                    rest = r;
                } else {
                    let end = rest.find('}').unwrap();
                    let hex = &rest["u{".len()..end];
                    out.push(char::from_u32(u32::from_str_radix(hex, 16).unwrap()).unwrap());
                    rest = &rest[end + 1..];
                }
            }
            out.push_str(rest);
            out
        };
        for name in [
            "le\u{202E}ft",
            "a\tb",
            "x\\u{202E}y",
            "Épaule",
            "a\nb\\",
            "`q`",
        ] {
            let q = quoted_name(name);
            assert!(!q.chars().any(|c| c.is_control() || invisible(c)), "{q}");
            assert_eq!(one_line(&q), q);
            assert_eq!(unquote(&q), name, "{q}");
        }
        assert_eq!(quoted_name("le\u{202E}ft"), "le\\u{202E}ft");
        assert_eq!(quoted_name("a\tb"), "a\\u{9}b");
    }

    #[test]
    fn comments_show_what_would_reorder_or_hide_text_as_escapes() {
        assert_eq!(one_line("le\u{202E}ft\nx"), "le\\u{202E}ft x");
        assert_eq!(one_line("a\u{200B}b\u{FEFF}"), "a\\u{200B}b\\u{FEFF}");
        assert_eq!(one_line("Schulter_links é"), "Schulter_links é");
    }
}

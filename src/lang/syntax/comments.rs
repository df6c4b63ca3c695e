//! Finds the comments of a source file, so that the formatter can keep them.

use crate::lang::ast::Span;

/// A `// line` or `/* block */` comment.
#[derive(Clone, Debug, PartialEq)]
pub struct Comment {
    /// Where it is.
    pub span: Span,
    /// Its text, including the `//` or `/* */`, without the line break.
    pub text: String,
    /// True when only whitespace precedes it on its line.
    pub own_line: bool,
}

/// Every comment in `src`, in order. Strings are skipped (`"//"` is not a comment).
#[must_use]
pub fn scan(src: &str) -> Vec<Comment> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut line_blank = true;
    while let Some(&c) = b.get(i) {
        match c {
            b'\n' => {
                line_blank = true;
                i += 1;
                continue;
            }
            b'"' => {
                i = string_end(b, i);
                line_blank = false;
                continue;
            }
            b'/' if matches!(b.get(i + 1), Some(b'/') | Some(b'*')) => {
                let start = i;
                i = comment_end(b, i).unwrap_or(i + 1);
                let text = src.get(start..i).unwrap_or("").trim_end().to_owned();
                out.push(Comment {
                    span: Span::new(start, i),
                    text,
                    own_line: line_blank,
                });
                line_blank = false;
                continue;
            }
            c if c.is_ascii_whitespace() => {}
            _ => line_blank = false,
        }
        i += 1;
    }
    out
}

/// The end of the comment starting at byte `i` of `b`: a `//` comment ends before its
/// newline, a `/* .. */` one after its `*/` (or at the end of the text); `None` when no
/// comment starts there. The one rule every scanner of the source (comments, the nesting
/// prescan, brace recovery) uses.
#[must_use]
pub(crate) fn comment_end(b: &[u8], i: usize) -> Option<usize> {
    if b.get(i) != Some(&b'/') {
        return None;
    }
    let rest = b.get(i + 2..).unwrap_or(&[]);
    match b.get(i + 1) {
        Some(b'/') => Some(i + 2 + rest.iter().position(|&c| c == b'\n').unwrap_or(rest.len())),
        Some(b'*') => Some(
            rest.windows(2)
                .position(|w| w == b"*/")
                .map_or(b.len(), |n| i + 2 + n + 2),
        ),
        _ => None,
    }
}

/// The end of the string starting at byte `i` of `b` (a `"`): after its closing quote, or
/// after the newline that ends an unclosed one (strings do not span lines).
#[must_use]
pub(crate) fn string_end(b: &[u8], i: usize) -> usize {
    let rest = b.get(i + 1..).unwrap_or(&[]);
    i + 1
        + rest
            .iter()
            .position(|&c| c == b'"' || c == b'\n')
            .map_or(rest.len(), |n| n + 1)
}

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
                i += 1;
                while b.get(i).is_some_and(|&c| c != b'"' && c != b'\n') {
                    i += 1;
                }
                i += 1;
                line_blank = false;
                continue;
            }
            b'/' if matches!(b.get(i + 1), Some(b'/') | Some(b'*')) => {
                let start = i;
                if b[i + 1] == b'/' {
                    while b.get(i).is_some_and(|&c| c != b'\n') {
                        i += 1;
                    }
                } else {
                    i += 2;
                    while i < b.len() && !(b[i] == b'*' && b.get(i + 1) == Some(&b'/')) {
                        i += 1;
                    }
                    i = (i + 2).min(b.len());
                }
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

//! LSP positions (0-based line, column in the negotiated encoding) to byte offsets and
//! back. Lines end at `\n`, `\r\n` or a lone `\r`, as the protocol and
//! [`crate::lang::position`] count them.
//!
//! Columns are UTF-8 bytes when the client offers `utf-8` (no conversion), otherwise
//! UTF-16 code units, the protocol's default: a character outside the Basic Multilingual
//! Plane (an emoji in a comment) is two units but four bytes.

use lsp_types::{Position, Range};

use crate::lang::ast::Span;

/// How columns are counted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Bytes of UTF-8.
    Utf8,
    /// UTF-16 code units.
    Utf16,
}

/// Where each line of a text starts, for conversions in `O(log lines)`.
#[derive(Clone, Debug)]
pub struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    /// Indexes `text`.
    #[must_use]
    pub fn new(text: &str) -> Self {
        let b = text.as_bytes();
        let mut starts = vec![0];
        let mut i = 0;
        while i < b.len() {
            match b[i] {
                b'\n' => starts.push(i + 1),
                b'\r' if b.get(i + 1) != Some(&b'\n') => starts.push(i + 1),
                _ => {}
            }
            i += 1;
        }
        Self { starts }
    }

    /// The byte offset of `pos` in `text`: a column past the line's end is the line's end,
    /// a line past the text's end is the text's end, a column inside a character is that
    /// character's start.
    #[must_use]
    pub fn offset(&self, text: &str, pos: Position, enc: Encoding) -> usize {
        let Some(&start) = self.starts.get(pos.line as usize) else {
            return text.len();
        };
        let end = self.line_end(text, pos.line as usize);
        let line = text.get(start..end).unwrap_or("");
        let want = pos.character as usize;
        let mut units = 0;
        for (i, c) in line.char_indices() {
            if units >= want {
                return start + i;
            }
            units += match enc {
                Encoding::Utf8 => c.len_utf8(),
                Encoding::Utf16 => c.len_utf16(),
            };
            if units > want {
                return start + i;
            }
        }
        end
    }

    /// Where line `line` ends (before its line break).
    fn line_end(&self, text: &str, line: usize) -> usize {
        let next = self.starts.get(line + 1).copied().unwrap_or(text.len());
        let b = text.as_bytes();
        let mut end = next;
        if end > self.starts[line] && b.get(end - 1) == Some(&b'\n') {
            end -= 1;
        }
        if end > self.starts[line] && b.get(end - 1) == Some(&b'\r') {
            end -= 1;
        }
        end
    }

    /// The position of byte `offset` (moved back to a character boundary).
    #[must_use]
    pub fn position(&self, text: &str, offset: usize, enc: Encoding) -> Position {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self
            .starts
            .partition_point(|&s| s <= offset)
            .saturating_sub(1);
        let start = self.starts[line];
        let before = text.get(start..offset).unwrap_or("");
        let character = match enc {
            Encoding::Utf8 => before.len(),
            Encoding::Utf16 => before.encode_utf16().count(),
        };
        Position::new(to_u32(line), to_u32(character))
    }

    /// The range of `span`.
    #[must_use]
    pub fn range(&self, text: &str, span: Span, enc: Encoding) -> Range {
        Range::new(
            self.position(text, span.start, enc),
            self.position(text, span.end, enc),
        )
    }

    /// The span of `range`.
    #[must_use]
    pub fn span(&self, text: &str, range: Range, enc: Encoding) -> Span {
        let a = self.offset(text, range.start, enc);
        let b = self.offset(text, range.end, enc);
        Span::new(a.min(b), a.max(b))
    }
}

/// `n` as a protocol number (texts longer than 4 GiB are clamped).
#[must_use]
pub fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_and_utf8_columns_after_non_ascii() {
        let text = "// 𝄞é\nlet x = 1\r\nz\rw";
        let ix = LineIndex::new(text);
        let x = text.find('x').unwrap_or(0);
        assert_eq!(ix.position(text, x, Encoding::Utf16), Position::new(1, 4));
        let end = text.find('\n').unwrap_or(0);
        assert_eq!(ix.position(text, end, Encoding::Utf16), Position::new(0, 6));
        assert_eq!(ix.position(text, end, Encoding::Utf8), Position::new(0, 9));
        assert_eq!(ix.offset(text, Position::new(0, 6), Encoding::Utf16), end);
        // Inside the surrogate pair: the character's start.
        assert_eq!(ix.offset(text, Position::new(0, 4), Encoding::Utf16), 3);
        let w = text.find('w').unwrap_or(0);
        assert_eq!(ix.position(text, w, Encoding::Utf16), Position::new(3, 0));
        assert_eq!(ix.offset(text, Position::new(2, 9), Encoding::Utf16), w - 1);
        assert_eq!(
            ix.offset(text, Position::new(1, 99), Encoding::Utf16),
            x + 5
        );
        assert_eq!(
            ix.offset(text, Position::new(9, 0), Encoding::Utf16),
            text.len()
        );
    }
}

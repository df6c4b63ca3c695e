//! Positions for people and editors: spans hold byte offsets; lines and columns are made
//! from them only at the edge (the rendered header `file:line:col`, the JSON output, the
//! LSP). Columns count characters (Unicode scalar values), as rustc's do; editors that
//! speak the Language Server Protocol count UTF-16 code units, so that is here too.

/// A 1-based line and column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LineCol {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, in the unit asked for.
    pub column: usize,
}

/// The byte offset where the line holding `offset` starts (after `\n` or a lone `\r`).
fn line_start(text: &str, offset: usize) -> usize {
    let offset = floor_boundary(text, offset);
    text.as_bytes()
        .get(..offset)
        .and_then(|b| b.iter().rposition(|&c| c == b'\n' || c == b'\r'))
        .map_or(0, |i| i + 1)
}

/// `offset` moved back to a char boundary (and into the text).
fn floor_boundary(text: &str, offset: usize) -> usize {
    let mut o = offset.min(text.len());
    while !text.is_char_boundary(o) {
        o -= 1;
    }
    o
}

/// The 0-based line of `offset` (`\n`, `\r\n` and a lone `\r` end a line, as in miette).
fn line_index(text: &str, offset: usize) -> usize {
    let b = text.as_bytes();
    let end = floor_boundary(text, offset);
    let mut line = 0;
    let mut i = 0;
    while i < end {
        match b[i] {
            b'\n' => line += 1,
            b'\r' if b.get(i + 1) != Some(&b'\n') => line += 1,
            _ => {}
        }
        i += 1;
    }
    line
}

/// The 0-based column of `offset` in characters.
#[must_use]
pub fn char_column(text: &str, offset: usize) -> usize {
    let offset = floor_boundary(text, offset);
    text.get(line_start(text, offset)..offset)
        .map_or(0, |s| s.chars().count())
}

/// The 1-based line and character column of the byte `offset`.
#[must_use]
pub fn line_col(text: &str, offset: usize) -> LineCol {
    LineCol {
        line: line_index(text, offset) + 1,
        column: char_column(text, offset) + 1,
    }
}

/// The 1-based line and UTF-16 column (code units, as the LSP counts) of the byte `offset`.
#[must_use]
pub fn line_col_utf16(text: &str, offset: usize) -> LineCol {
    let offset = floor_boundary(text, offset);
    let column = text
        .get(line_start(text, offset)..offset)
        .map_or(0, |s| s.encode_utf16().count());
    LineCol {
        line: line_index(text, offset) + 1,
        column: column + 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_characters_not_bytes() {
        let text = "// Ellbogen (Gelenk für Arme)\nlet é = 1\n  x";
        let x = text.rfind('x').unwrap_or(0);
        assert_eq!(line_col(text, x), LineCol { line: 3, column: 3 });
        let one = text.rfind('1').unwrap_or(0);
        assert_eq!(line_col(text, one), LineCol { line: 2, column: 9 });
        let after = text.find(')').unwrap_or(0);
        assert_eq!(char_column(text, after), 28);
        assert_eq!(after, 29, "one more byte than characters");
    }

    #[test]
    fn utf16_counts_code_units() {
        let text = "a𝄞b"; // U+1D11E: 4 bytes, 1 char, 2 UTF-16 units
        assert_eq!(line_col(text, 5).column, 3);
        assert_eq!(line_col_utf16(text, 5).column, 4);
    }

    #[test]
    fn line_ends_and_bounds() {
        assert_eq!(line_col("a\r\nb", 3), LineCol { line: 2, column: 1 });
        assert_eq!(line_col("a\rb", 2), LineCol { line: 2, column: 1 });
        assert_eq!(line_col("ab", 99), LineCol { line: 1, column: 3 });
        assert_eq!(line_col("é", 1), LineCol { line: 1, column: 1 });
    }
}

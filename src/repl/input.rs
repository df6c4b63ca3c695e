//! Lexical view of a REPL line: brace balance (for multi-line input) and a token stream (for
//! highlighting and completion). A deliberately small lexer: it never fails, so it works on
//! half-typed input that the language's parser would reject.

use std::ops::Range;

/// The words the REPL colours and completes as the language's: its keywords, then the
/// interpolation and easing names, each from the language's one table.
pub fn keywords() -> impl Iterator<Item = &'static str> {
    use crate::lang::ast::{EASING_NAMES, InterpMode};
    let keywords = crate::lang::syntax::keywords::KEYWORDS;
    // `euler` and `cubic-bezier` are keywords too: each word once.
    keywords.iter().copied().chain(
        InterpMode::ALL
            .map(InterpMode::as_str)
            .into_iter()
            .chain(EASING_NAMES)
            .filter(|w| !keywords.contains(w)),
    )
}

/// Whether `word` is one of [`keywords`].
pub fn is_keyword(word: &str) -> bool {
    keywords().any(|k| k == word)
}

/// Whether `suffix` is a unit a number may carry ([`crate::lang::ast::Unit::ALL`]).
fn is_unit(suffix: &str) -> bool {
    crate::lang::ast::Unit::ALL
        .iter()
        .any(|u| u.as_str() == suffix)
}

/// What a token is, for colouring.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TokenKind {
    /// A `:command` at the start of the line.
    Command,
    /// A language keyword.
    Keyword,
    /// A number, with its unit suffix if any (`30deg`, `0.25`, `12f`).
    Number,
    /// Any other identifier: joint, pose, skeleton, animation names.
    Name,
    /// A `"string"` (imports, file names).
    String,
    /// A `// comment` to the end of the line.
    Comment,
    /// Punctuation and operators.
    Punct,
}

/// A token: its kind and its byte range in the line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Token {
    /// What it is.
    pub kind: TokenKind,
    /// Byte range in the text.
    pub range: Range<usize>,
}

fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_'
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The tokens of `text` (white space skipped). Total: any input gives a token list covering
/// every non-blank byte.
#[must_use]
pub fn tokens(text: &str) -> Vec<Token> {
    let sc = Scanner {
        text,
        chars: text.char_indices().collect(),
    };
    let mut out = Vec::new();
    let mut k = 0;
    while let Some(&(start, c)) = sc.chars.get(k) {
        if c.is_whitespace() {
            k += 1;
            continue;
        }
        let (j, kind) = if c == '/' && sc.is(k + 1, |c| c == '/') {
            (sc.skip(k + 1, |c| c != '\n'), TokenKind::Comment)
        } else if c == '"' {
            let j = sc.skip(k + 1, |c| c != '"' && c != '\n');
            let j = if sc.is(j, |c| c == '"') { j + 1 } else { j };
            (j, TokenKind::String)
        } else if c == ':' && text[..start].trim().is_empty() {
            (sc.skip(k + 1, is_ident_char), TokenKind::Command)
        } else if c.is_ascii_digit() || (c == '.' && sc.is(k + 1, |c| c.is_ascii_digit())) {
            (sc.number(k), TokenKind::Number)
        } else if is_ident_start(c) {
            sc.word(k)
        } else {
            (k + 1, TokenKind::Punct)
        };
        out.push(Token {
            kind,
            range: start..sc.end_of(j),
        });
        k = j;
    }
    out
}

/// The characters of a line with their byte offsets, scanned by character index.
struct Scanner<'a> {
    text: &'a str,
    chars: Vec<(usize, char)>,
}

impl Scanner<'_> {
    /// The byte offset of character `k` (the text's length past the end).
    fn end_of(&self, k: usize) -> usize {
        self.chars.get(k).map_or(self.text.len(), |&(b, _)| b)
    }

    /// Whether character `k` exists and satisfies `p`.
    fn is(&self, k: usize, p: impl Fn(char) -> bool) -> bool {
        self.chars.get(k).is_some_and(|&(_, c)| p(c))
    }

    /// The first index from `k` whose character does not satisfy `p`.
    fn skip(&self, mut k: usize, p: impl Fn(char) -> bool) -> usize {
        while self.is(k, &p) {
            k += 1;
        }
        k
    }

    /// The end of the number starting at `k`: digits and dots, an exponent, then a unit
    /// suffix when it is a unit ([`is_unit`]).
    fn number(&self, k: usize) -> usize {
        let mut j = self.skip(k + 1, |c| c.is_ascii_digit() || c == '.');
        if self.is(j, |c| c == 'e' || c == 'E') {
            let mut e = j + 1;
            if self.is(e, |c| c == '+' || c == '-') {
                e += 1;
            }
            if self.is(e, |c| c.is_ascii_digit()) {
                j = self.skip(e, |c| c.is_ascii_digit());
            }
        }
        // Unit suffix: letters right after the number.
        let u = self.skip(j, is_ident_char);
        if is_unit(&self.text[self.end_of(j)..self.end_of(u)]) {
            j = u;
        }
        j
    }

    /// The word starting at `k`, a name or a keyword; hyphenated keywords (`in-out`,
    /// `catmull-rom`, `cubic-bezier`) are one word.
    fn word(&self, k: usize) -> (usize, TokenKind) {
        let start = self.end_of(k);
        let mut j = self.skip(k + 1, is_ident_char);
        let word_end = j;
        if self.is(j, |c| c == '-') {
            let h = self.skip(j + 1, is_ident_char);
            let word = &self.text[start..self.end_of(h)];
            if is_keyword(word) {
                j = h;
            }
        }
        let word = &self.text[start..self.end_of(j)];
        if j == word_end && !is_keyword(word) {
            (j, TokenKind::Name)
        } else {
            (j, TokenKind::Keyword)
        }
    }
}

/// How many `{` are still open at the end of `text` (negative when there are more `}`),
/// ignoring braces inside comments and strings.
#[must_use]
pub fn open_braces(text: &str) -> i64 {
    tokens(text)
        .iter()
        .filter(|t| t.kind == TokenKind::Punct)
        .map(|t| match &text[t.range.clone()] {
            "{" => 1,
            "}" => -1,
            _ => 0,
        })
        .sum()
}

/// Whether `text` is a complete entry: a `:command` (always one line) or language text with
/// every `{` closed. An unclosed `{` means the REPL asks for another line.
#[must_use]
pub fn is_complete(text: &str) -> bool {
    text.trim_start().starts_with(':') || open_braces(text) <= 0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(text: &str) -> Vec<(TokenKind, &str)> {
        tokens(text)
            .into_iter()
            .map(|t| (t.kind, &text[t.range]))
            .collect()
    }

    #[test]
    fn numbers_carry_their_units() {
        use TokenKind::*;
        assert_eq!(
            kinds("elbow = -45deg + 1.5e-2rad"),
            [
                (Name, "elbow"),
                (Punct, "="),
                (Punct, "-"),
                (Number, "45deg"),
                (Punct, "+"),
                (Number, "1.5e-2rad"),
            ]
        );
        assert_eq!(kinds("12f 3x")[0], (Number, "12f"));
        // `3x` is not a unit: the number stops at the digits.
        assert_eq!(kinds("3x"), [(Number, "3"), (Name, "x")]);
    }

    #[test]
    fn keywords_commands_strings_comments() {
        use TokenKind::*;
        assert_eq!(
            kinds(":ik hand -> (0.4, 1, 0) using dls"),
            [
                (Command, ":ik"),
                (Name, "hand"),
                (Punct, "-"),
                (Punct, ">"),
                (Punct, "("),
                (Number, "0.4"),
                (Punct, ","),
                (Number, "1"),
                (Punct, ","),
                (Number, "0"),
                (Punct, ")"),
                (Keyword, "using"),
                (Name, "dls"),
            ]
        );
        assert_eq!(
            kinds("import \"a{.kin\" // {"),
            [
                (Keyword, "import"),
                (String, "\"a{.kin\""),
                (Comment, "// {")
            ]
        );
        assert_eq!(kinds("ease in-out")[1], (Keyword, "in-out"));
        assert_eq!(kinds("a:b")[1], (Punct, ":"));
    }

    #[test]
    fn braces_outside_comments_and_strings() {
        assert_eq!(open_braces("skeleton a {"), 1);
        assert_eq!(open_braces("skeleton a { root r at (0,0,0) { // }"), 2);
        assert_eq!(open_braces("import \"}\" }"), -1);
        assert!(!is_complete("skeleton a {\n root r at (0, 0, 0)"));
        assert!(is_complete("skeleton a {\n root r at (0, 0, 0)\n}"));
        assert!(is_complete(":help {"));
        assert!(is_complete(""));
    }

    #[test]
    fn lexer_is_total() {
        for text in [
            "\u{0}\u{7f}é→",
            "\"unterminated",
            "1e",
            "1.2.3deg",
            "-",
            "//",
        ] {
            let toks = tokens(text);
            for t in &toks {
                assert!(text.is_char_boundary(t.range.start) && text.is_char_boundary(t.range.end));
            }
        }
    }
}

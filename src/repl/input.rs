//! Lexical view of a REPL line: brace balance (for multi-line input) and a token stream (for
//! highlighting and completion). A deliberately small lexer: it never fails, so it works on
//! half-typed input that the language's parser would reject.

use std::ops::Range;

/// Keywords of the language (`grammar/kinema.pest`), for highlighting and completion.
pub const KEYWORDS: &[&str] = &[
    "import",
    "let",
    "skeleton",
    "root",
    "joint",
    "effector",
    "at",
    "rest",
    "limits",
    "swing",
    "twist",
    "hinge",
    "universal",
    "gimbal",
    "free",
    "translational",
    "pose",
    "on",
    "from",
    "solve",
    "ik",
    "orient",
    "weight",
    "tolerance",
    "chain",
    "using",
    "animation",
    "fps",
    "loop",
    "clamp",
    "interpolate",
    "ease",
    "pin",
    "during",
    "blend",
    "path",
    "quat",
    "rot",
    "euler",
    "step",
    "linear",
    "bezier",
    "catmull-rom",
    "bspline",
    "slerp",
    "nlerp",
    "squad",
    "in",
    "out",
    "in-out",
];

/// Unit suffixes a number may carry.
pub const UNITS: &[&str] = &["deg", "rad", "ms", "s", "f", "mm", "cm", "m"];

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
    let mut out = Vec::new();
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let end_of = |k: usize| chars.get(k).map_or(text.len(), |&(b, _)| b);
    let mut k = 0;
    while let Some(&(start, c)) = chars.get(k) {
        if c.is_whitespace() {
            k += 1;
            continue;
        }
        let mut j = k + 1;
        let kind = if c == '/' && chars.get(k + 1).map(|&(_, c)| c) == Some('/') {
            while chars.get(j).is_some_and(|&(_, c)| c != '\n') {
                j += 1;
            }
            TokenKind::Comment
        } else if c == '"' {
            while chars.get(j).is_some_and(|&(_, c)| c != '"' && c != '\n') {
                j += 1;
            }
            if chars.get(j).is_some_and(|&(_, c)| c == '"') {
                j += 1;
            }
            TokenKind::String
        } else if c == ':' && text[..start].trim().is_empty() {
            while chars.get(j).is_some_and(|&(_, c)| is_ident_char(c)) {
                j += 1;
            }
            TokenKind::Command
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(k + 1).is_some_and(|&(_, c)| c.is_ascii_digit()))
        {
            while chars
                .get(j)
                .is_some_and(|&(_, c)| c.is_ascii_digit() || c == '.')
            {
                j += 1;
            }
            // Exponent.
            if chars.get(j).is_some_and(|&(_, c)| c == 'e' || c == 'E') {
                let mut e = j + 1;
                if chars.get(e).is_some_and(|&(_, c)| c == '+' || c == '-') {
                    e += 1;
                }
                if chars.get(e).is_some_and(|&(_, c)| c.is_ascii_digit()) {
                    j = e;
                    while chars.get(j).is_some_and(|&(_, c)| c.is_ascii_digit()) {
                        j += 1;
                    }
                }
            }
            // Unit suffix: letters right after the number.
            let mut u = j;
            while chars.get(u).is_some_and(|&(_, c)| is_ident_char(c)) {
                u += 1;
            }
            if UNITS.contains(&&text[end_of(j)..end_of(u)]) {
                j = u;
            }
            TokenKind::Number
        } else if is_ident_start(c) {
            while chars.get(j).is_some_and(|&(_, c)| is_ident_char(c)) {
                j += 1;
            }
            // Hyphenated keywords: `in-out`, `catmull-rom`, `cubic-bezier`.
            let word_end = j;
            if chars.get(j).is_some_and(|&(_, c)| c == '-') {
                let mut h = j + 1;
                while chars.get(h).is_some_and(|&(_, c)| is_ident_char(c)) {
                    h += 1;
                }
                let word = &text[start..end_of(h)];
                if KEYWORDS.contains(&word) || word == "cubic-bezier" {
                    j = h;
                }
            }
            let word = &text[start..end_of(j)];
            if j == word_end && !KEYWORDS.contains(&word) {
                TokenKind::Name
            } else {
                TokenKind::Keyword
            }
        } else {
            TokenKind::Punct
        };
        out.push(Token {
            kind,
            range: start..end_of(j),
        });
        k = j;
    }
    out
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

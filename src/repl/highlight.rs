//! Syntax highlighting of a REPL line with ANSI colours: commands, keywords, numbers with
//! their units, names (known names brighter than unknown ones), strings and comments.

use super::input::{TokenKind, tokens};

const RESET: &str = "\x1b[0m";

/// The ANSI colour of a token kind.
#[must_use]
pub const fn colour(kind: TokenKind, known_name: bool) -> &'static str {
    match kind {
        TokenKind::Command => "\x1b[1;35m",
        TokenKind::Keyword => "\x1b[1;34m",
        TokenKind::Number => "\x1b[33m",
        TokenKind::Name if known_name => "\x1b[36m",
        TokenKind::Name => "",
        TokenKind::String => "\x1b[32m",
        TokenKind::Comment => "\x1b[2;37m",
        TokenKind::Punct => "",
    }
}

/// `line` with ANSI colour codes around its tokens. `is_known` says whether a name is in
/// scope (a joint, pose, skeleton or animation), which gets its own colour. The visible text
/// is unchanged: removing the escape codes gives `line` back.
#[must_use]
pub fn highlight(line: &str, is_known: &dyn Fn(&str) -> bool) -> String {
    let mut out = String::with_capacity(line.len() * 2);
    let mut at = 0;
    for t in tokens(line) {
        let (Some(gap), Some(text)) = (line.get(at..t.range.start), line.get(t.range.clone()))
        else {
            continue;
        };
        out.push_str(gap);
        let c = colour(t.kind, t.kind == TokenKind::Name && is_known(text));
        if c.is_empty() {
            out.push_str(text);
        } else {
            out.push_str(c);
            out.push_str(text);
            out.push_str(RESET);
        }
        at = t.range.end;
    }
    out.push_str(line.get(at..).unwrap_or_default());
    out
}

/// `text` without ANSI escape sequences (`ESC [ ... letter`).
#[must_use]
pub fn strip_ansi(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '\x1b' && chars.peek() == Some(&'[') {
            chars.next();
            for c in chars.by_ref() {
                if c.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_tokens_and_keeps_text() {
        let line = ":set elbow = -45deg // bend";
        let known = |n: &str| n == "elbow";
        let h = highlight(line, &known);
        assert_eq!(strip_ansi(&h), line);
        assert!(h.contains("\x1b[1;35m:set\x1b[0m"));
        assert!(h.contains("\x1b[36melbow\x1b[0m"));
        assert!(h.contains("\x1b[33m45deg\x1b[0m"));
        assert!(h.contains("\x1b[2;37m// bend\x1b[0m"));
        let h = highlight("joint knee: hinge(x)", &known);
        assert!(h.contains("\x1b[1;34mjoint\x1b[0m") && h.contains("\x1b[1;34mhinge\x1b[0m"));
        assert!(h.contains(" knee:"), "unknown names stay plain: {h:?}");
    }
}

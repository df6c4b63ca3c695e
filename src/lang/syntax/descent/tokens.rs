//! Tokens of the grammar read at the cursor: keywords, punctuation, identifiers and
//! words from a closed list. Every other file of the descent parser uses these; they use
//! only the cursor.

use crate::lang::ast::{Ident, Span};
use crate::lang::syntax::descent::cursor::{Cursor, is_ident_char};

/// A keyword, then a skip.
pub(crate) fn kw(c: &mut Cursor<'_>, word: &str) -> Option<Span> {
    let s = c.keyword(word)?;
    c.skip();
    Some(s)
}

/// A literal byte, then a skip.
pub(crate) fn lit(c: &mut Cursor<'_>, b: u8) -> Option<()> {
    if !c.eat(b) {
        return None;
    }
    c.skip();
    Some(())
}

/// A name, then a skip.
pub(crate) fn ident(c: &mut Cursor<'_>) -> Option<Ident> {
    let n = c.ident()?;
    c.skip();
    Some(n)
}

/// The first of `words` at the cursor not followed by a name character or `-`
/// (`@{ "word" ~ !(ident_char | "-") }`), consumed. Like pest's ordered choice, a word
/// that matches but is followed by such a character fails the rule, unless a later word
/// matches.
pub(crate) fn word(c: &mut Cursor<'_>, words: &[&'static str]) -> Option<&'static str> {
    let rest = &c.b[c.pos..];
    for &w in words {
        if rest.starts_with(w.as_bytes()) {
            let after = rest.get(w.len()).copied().unwrap_or(0);
            if !(is_ident_char(after) || after == b'-') {
                c.pos += w.len();
                return Some(w);
            }
        }
    }
    None
}

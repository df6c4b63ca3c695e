//! The byte cursor of the recursive-descent parser: pest's implicit whitespace, keywords,
//! names, numbers and strings, each matched exactly as `grammar/kinema.pest` matches them.
//!
//! Every `eat_*` either consumes its token and returns it, or consumes nothing and
//! returns `None`/`false`, so a failed alternative leaves the cursor where it was.

use crate::lang::ast::{Ident, Span};
use crate::lang::syntax::limits::{MAX_BRACE_DEPTH, MAX_PAREN_DEPTH};

/// The position in one source, and whether the parse must give up to pest.
pub(crate) struct Cursor<'s> {
    /// The source text.
    pub src: &'s str,
    /// Its bytes (the grammar is ASCII; other bytes only appear in comments and strings).
    pub b: &'s [u8],
    /// The byte offset of the next token.
    pub pos: usize,
    /// Set when the input parses but its lowering would fail (an unknown unit, an
    /// expression too deep), or when it nests deeper than the pre-scan allows: pest's
    /// path reports those.
    pub bail: bool,
    /// Open parentheses and braces at the cursor. In a script that parses, these are the
    /// counts [`crate::lang::syntax::prescan::check_nesting`] keeps at each bracket, so bailing
    /// past its limits lets the fast path skip the pre-scan.
    parens: usize,
    braces: usize,
}

/// `ident_char = ASCII_ALPHANUMERIC | "_"`.
#[inline]
pub(crate) const fn is_ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// `WHITESPACE = (" " | '\t'..'\r')+`.
#[inline]
const fn is_space(c: u8) -> bool {
    c == b' ' || (c >= b'\t' && c <= b'\r')
}

/// The offset of the first `*/` at or after `from`.
fn find_block_end(b: &[u8], from: usize) -> Option<usize> {
    let rest = b.get(from..)?;
    rest.windows(2).position(|w| w == b"*/").map(|i| from + i)
}

impl<'s> Cursor<'s> {
    /// A cursor at the start of `src`.
    pub fn new(src: &'s str) -> Self {
        Self {
            src,
            b: src.as_bytes(),
            pos: 0,
            bail: false,
            parens: 0,
            braces: 0,
        }
    }

    /// The byte at the cursor, or 0 at the end (0 matches no token of the grammar).
    #[inline]
    pub fn peek(&self) -> u8 {
        self.b.get(self.pos).copied().unwrap_or(0)
    }

    /// The byte `n` past the cursor, or 0.
    #[inline]
    pub fn peek_at(&self, n: usize) -> u8 {
        self.b.get(self.pos + n).copied().unwrap_or(0)
    }

    /// True at the end of the input (`EOI`).
    #[inline]
    pub fn at_end(&self) -> bool {
        self.pos >= self.b.len()
    }

    /// pest's implicit `skip` between two elements of a non-atomic rule:
    /// `WHITESPACE* ~ (COMMENT ~ WHITESPACE*)*`. An unterminated block comment is no
    /// comment (its `/` is left for the operator that may want it).
    #[inline]
    pub fn skip(&mut self) {
        loop {
            while is_space(self.peek()) {
                self.pos += 1;
            }
            if self.peek() != b'/' || !self.skip_comment() {
                return;
            }
        }
    }

    /// Steps over one comment at the cursor; false when none starts here.
    #[inline]
    pub fn skip_comment(&mut self) -> bool {
        if self.peek() != b'/' {
            return false;
        }
        match self.peek_at(1) {
            b'/' => {
                let rest = &self.b[self.pos..];
                self.pos += rest.iter().position(|&c| c == b'\n').unwrap_or(rest.len());
                true
            }
            b'*' => match find_block_end(self.b, self.pos + 2) {
                Some(end) => {
                    self.pos = end + 2;
                    true
                }
                None => false,
            },
            _ => false,
        }
    }

    /// Consumes the literal `c` (one ASCII byte), counting brackets; an opening bracket
    /// past the nesting limits bails instead.
    #[inline]
    pub fn eat(&mut self, c: u8) -> bool {
        if self.peek() != c {
            return false;
        }
        let (depth, limit) = match c {
            b'(' | b')' => (&mut self.parens, MAX_PAREN_DEPTH),
            b'{' | b'}' => (&mut self.braces, MAX_BRACE_DEPTH),
            _ => {
                self.pos += 1;
                return true;
            }
        };
        if c == b'(' || c == b'{' {
            *depth += 1;
            if *depth > limit {
                self.bail = true;
                return false;
            }
        } else {
            *depth = depth.saturating_sub(1);
        }
        self.pos += 1;
        true
    }

    /// A skip, then the closing bracket `c`.
    #[inline]
    pub fn close(&mut self, c: u8) -> Option<()> {
        self.skip();
        self.eat(c).then_some(())
    }

    /// Consumes the two-byte literal `s` (`..`, `->`).
    #[inline]
    pub fn eat2(&mut self, s: &[u8; 2]) -> bool {
        if self.b.get(self.pos..self.pos + 2) == Some(&s[..]) {
            self.pos += 2;
            true
        } else {
            false
        }
    }

    /// True when `word` stands at the cursor and no name character follows it
    /// (`kw_* = @{ "word" ~ !ident_char }`); consumes nothing.
    #[inline]
    pub fn at_keyword(&self, word: &str) -> bool {
        let w = word.as_bytes();
        self.b.get(self.pos..self.pos + w.len()) == Some(w)
            && !is_ident_char(self.b.get(self.pos + w.len()).copied().unwrap_or(0))
    }

    /// Consumes the keyword `word`; returns its span.
    #[inline]
    pub fn keyword(&mut self, word: &str) -> Option<Span> {
        if self.at_keyword(word) {
            let start = self.pos;
            self.pos += word.len();
            Some(Span::new(start, self.pos))
        } else {
            None
        }
    }

    /// The end of the name starting at the cursor (`ident = @{ (ASCII_ALPHA | "_") ~
    /// ident_char* }`), or `None` when no name starts here.
    #[inline]
    pub fn name_end(&self) -> Option<usize> {
        let c = self.peek();
        if !(c.is_ascii_alphabetic() || c == b'_') {
            return None;
        }
        let rest = &self.b[self.pos + 1..];
        let n = rest
            .iter()
            .position(|&c| !is_ident_char(c))
            .unwrap_or(rest.len());
        Some(self.pos + 1 + n)
    }

    /// Consumes a name.
    #[inline]
    pub fn ident(&mut self) -> Option<Ident> {
        let end = self.name_end()?;
        let start = self.pos;
        self.pos = end;
        Some(Ident {
            name: self.src[start..end].to_owned(),
            span: Span::new(start, end),
        })
    }

    /// Consumes `string = ${ "\"" ~ (!("\"" | "\n") ~ ANY)* ~ "\"" }`; returns the text
    /// between the quotes and the span with them.
    pub fn string(&mut self) -> Option<(String, Span)> {
        if self.peek() != b'"' {
            return None;
        }
        let start = self.pos;
        let rest = &self.b[start + 1..];
        let n = rest.iter().position(|&c| c == b'"' || c == b'\n')?;
        if rest[n] != b'"' {
            return None;
        }
        let text = self.src[start + 1..start + 1 + n].to_owned();
        self.pos = start + n + 2;
        Some((text, Span::new(start, self.pos)))
    }

    /// Consumes `number = @{ ASCII_DIGIT+ ~ ("." ~ ASCII_DIGIT+)? ~ (^"e" ~ ("+" | "-")? ~
    /// ASCII_DIGIT+)? }`; returns its text.
    pub fn number(&mut self) -> Option<&'s str> {
        let start = self.pos;
        let digits = |b: &[u8], at: usize| {
            b[at.min(b.len())..]
                .iter()
                .take_while(|c| c.is_ascii_digit())
                .count()
        };
        let mut end = start + digits(self.b, start);
        if end == start {
            return None;
        }
        if self.b.get(end) == Some(&b'.') {
            let n = digits(self.b, end + 1);
            if n > 0 {
                end += 1 + n;
            }
        }
        if matches!(self.b.get(end), Some(b'e' | b'E')) {
            let sign = usize::from(matches!(self.b.get(end + 1), Some(b'+' | b'-')));
            let n = digits(self.b, end + 1 + sign);
            if n > 0 {
                end += 1 + sign + n;
            }
        }
        self.pos = end;
        Some(&self.src[start..end])
    }

    /// Runs one alternative of an ordered choice: on failure the cursor goes back to
    /// where it was. Nothing is tried once the parse has bailed.
    #[inline]
    pub fn attempt<T>(&mut self, f: impl FnOnce(&mut Self) -> Option<T>) -> Option<T> {
        if self.bail {
            return None;
        }
        let (start, parens, braces) = (self.pos, self.parens, self.braces);
        let r = f(self);
        if r.is_none() {
            (self.pos, self.parens, self.braces) = (start, parens, braces);
        }
        r
    }

    /// The later iterations of `x*` (or `x+`): each after a skip, and undone, skip
    /// included, when `x` fails (pest's `repeat(sequence(skip ~ x))`).
    #[inline]
    pub fn more<T>(&mut self, out: &mut Vec<T>, mut f: impl FnMut(&mut Self) -> Option<T>) {
        loop {
            let save = self.pos;
            self.skip();
            match self.attempt(&mut f) {
                Some(v) => out.push(v),
                None => {
                    self.pos = save;
                    return;
                }
            }
        }
    }

    /// `x*`: the first try right here (the enclosing sequence has skipped already), the
    /// later ones as [`Cursor::more`].
    #[inline]
    pub fn many<T>(&mut self, mut f: impl FnMut(&mut Self) -> Option<T>) -> Vec<T> {
        let mut out = Vec::new();
        if let Some(v) = self.attempt(&mut f) {
            out.push(v);
            self.more(&mut out, f);
        }
        out
    }

    /// `x ~ ("," ~ x)*`: one `x`, then more after commas (the caller matches a trailing
    /// `","?` and the closing bracket).
    pub fn comma_list<T>(&mut self, mut f: impl FnMut(&mut Self) -> Option<T>) -> Option<Vec<T>> {
        let first = f(self)?;
        let mut out = Vec::with_capacity(4);
        out.push(first);
        self.skip();
        // The first `"," ~ x` is tried right after that skip, later ones after their own
        // skip; a failed try goes back to where it started.
        let mut save = self.pos;
        while !self.bail && self.eat(b',') {
            self.skip();
            match self.attempt(&mut f) {
                Some(v) => out.push(v),
                None => break,
            }
            save = self.pos;
            self.skip();
        }
        self.pos = save;
        Some(out)
    }

    /// True when the next token after whitespace and comments at `at` is `(`; used for
    /// the `has_parens` flags, whose parentheses may enclose nothing.
    #[must_use]
    pub fn paren_follows(src: &str, at: usize) -> bool {
        let mut c = Cursor::new(src);
        c.pos = at;
        c.skip();
        c.peek() == b'('
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skip_matches_the_grammar() {
        let mut c = Cursor::new("  // line\n /* block */\t x");
        c.skip();
        assert_eq!(c.peek(), b'x');
        // An unterminated block comment is not skipped.
        let mut c = Cursor::new(" /* open");
        c.skip();
        assert_eq!(c.pos, 1);
        let mut c = Cursor::new("/*/ x");
        c.skip();
        assert_eq!(c.pos, 0);
    }

    #[test]
    fn tokens() {
        let mut c = Cursor::new("1.5e3deg");
        assert_eq!(c.number(), Some("1.5e3"));
        assert_eq!(c.ident().map(|i| i.name), Some("deg".to_owned()));
        let mut c = Cursor::new("1..2");
        assert_eq!(c.number(), Some("1"));
        let mut c = Cursor::new("2e+x");
        assert_eq!(c.number(), Some("2"));
        assert!(Cursor::new("letx").keyword("let").is_none());
        assert!(Cursor::new("let x").keyword("let").is_some());
        let mut c = Cursor::new("\"a.kin\" ");
        assert_eq!(c.string().map(|s| s.0), Some("a.kin".to_owned()));
        assert!(Cursor::new("\"a\nb\"").string().is_none());
        assert!(Cursor::paren_follows("x // c\n (", 1));
        assert!(!Cursor::paren_follows("x // (\n", 1));
    }
}

//! Where the cursor is, for completion: the text being typed is usually not a whole
//! item yet (the parser keeps none of it), so this reads the tokens before the cursor:
//! the item it is in (its header: `pose NAME on SKELETON`), the brace and parenthesis
//! depth, and the last words.

/// A token before the cursor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tok<'s> {
    /// Its text.
    pub text: &'s str,
    /// Byte offset of its start.
    pub start: usize,
    /// True when it is the first token on its line.
    pub first: bool,
}

/// What the cursor is in.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Context<'s> {
    /// The word being typed (letters, digits, `_`, `-`), possibly empty.
    pub partial: &'s str,
    /// Where it starts.
    pub partial_start: usize,
    /// A number written right before the partial word, no space between (`30de`).
    pub after_number: bool,
    /// The tokens of the current top-level item up to the cursor (without `partial`).
    pub item: Vec<Tok<'s>>,
    /// Brace depth at the cursor.
    pub depth: usize,
    /// For each open parenthesis, the index of its token in `item`.
    pub parens: Vec<usize>,
}

impl<'s> Context<'s> {
    /// The `n`-th token before the partial word (0 = the last).
    #[must_use]
    pub fn back(&self, n: usize) -> Option<&Tok<'s>> {
        self.item.iter().rev().nth(n)
    }

    /// The item's keyword (`pose`, `animation`, ...).
    #[must_use]
    pub fn item_keyword(&self) -> Option<&'s str> {
        self.item.first().map(|t| t.text)
    }

    /// The word after `word` in the item's header (before its first `{`).
    #[must_use]
    pub fn header_after(&self, word: &str) -> Option<&'s str> {
        let header = self.item.iter().take_while(|t| t.text != "{");
        let mut it = header.skip_while(|t| t.text != word);
        it.next()?;
        it.next().map(|t| t.text).filter(|t| is_word(t))
    }

    /// True when the partial word starts its line.
    #[must_use]
    pub fn at_line_start(&self, src: &str) -> bool {
        let line = src[..self.partial_start]
            .rfind(['\n', '\r'])
            .map_or(0, |i| i + 1);
        src[line..self.partial_start].trim().is_empty()
    }
}

const TOP: [&str; 6] = ["import", "let", "skeleton", "pose", "solve", "animation"];

fn word_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// True for a name-like token.
#[must_use]
pub fn is_word(t: &str) -> bool {
    t.chars()
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_')
}

/// The context at byte `offset` of `src`.
#[must_use]
pub fn at(src: &str, offset: usize) -> Context<'_> {
    let mut offset = offset.min(src.len());
    while !src.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &src[..offset];
    // The partial word: word characters and inner hyphens (`in-ou`, `catmull-r`).
    let start = before
        .char_indices()
        .rev()
        .take_while(|(_, c)| word_char(*c) || *c == '-')
        .last()
        .map_or(offset, |(i, _)| i);
    let start = start
        + before[start..]
            .find(|c: char| c != '-')
            .unwrap_or(before.len() - start);
    let partial = &src[start..offset];
    let lead_digits = partial.chars().take_while(char::is_ascii_digit).count();
    let mut ctx = Context {
        partial,
        partial_start: start,
        after_number: lead_digits > 0,
        ..Context::default()
    };
    if ctx.after_number {
        // `30de`: the unit is the part after the digits.
        let cut = partial
            .char_indices()
            .find(|(_, c)| c.is_alphabetic())
            .map_or(partial.len(), |(i, _)| i);
        ctx.partial = &partial[cut..];
        ctx.partial_start = start + cut;
    }
    scan(&src[..start], &mut ctx);
    ctx
}

/// Reads the tokens of `src` (the text before the partial word) into `ctx`.
fn scan<'s>(src: &'s str, ctx: &mut Context<'s>) {
    let b = src.as_bytes();
    let mut i = 0;
    let mut first = true;
    while i < b.len() {
        let c = b[i];
        if c == b'\n' || c == b'\r' {
            first = true;
            i += 1;
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else if src[i..].starts_with("//") {
            i = src[i..].find('\n').map_or(b.len(), |n| i + n);
        } else if src[i..].starts_with("/*") {
            i = src[i + 2..].find("*/").map_or(b.len(), |n| i + n + 4);
        } else if c == b'"' {
            let end = src[i + 1..]
                .find(['"', '\n'])
                .map_or(b.len(), |n| i + n + 2);
            push(ctx, &src[i..end.min(b.len())], i, &mut first);
            i = end;
        } else if let Some(ch) = src[i..].chars().next().filter(|c| word_char(*c)) {
            let len = src[i..]
                .char_indices()
                .find(|(k, c)| {
                    !(word_char(*c)
                        || (*c == '-' && src[i + k + 1..].starts_with(|d: char| d.is_alphabetic())))
                })
                .map_or(src.len() - i, |(k, _)| k);
            let _ = ch;
            push(ctx, &src[i..i + len], i, &mut first);
            i += len;
        } else {
            let len = src[i..].chars().next().map_or(1, char::len_utf8);
            let t = &src[i..i + len];
            match t {
                "{" => ctx.depth += 1,
                "}" => ctx.depth = ctx.depth.saturating_sub(1),
                "(" => ctx.parens.push(ctx.item.len()),
                ")" => {
                    ctx.parens.pop();
                }
                _ => {}
            }
            push(ctx, t, i, &mut first);
            i += len;
        }
    }
}

fn push<'s>(ctx: &mut Context<'s>, text: &'s str, start: usize, first: &mut bool) {
    // A top-level keyword at depth 0 starts a new item.
    if ctx.depth == 0 && TOP.contains(&text) {
        ctx.item.clear();
        ctx.parens.clear();
    }
    ctx.item.push(Tok {
        text,
        start,
        first: *first,
    });
    *first = false;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_words_items_and_depths() {
        let src = "skeleton s { root r }\npose p on s {\n  kn";
        let c = at(src, src.len());
        assert_eq!(c.partial, "kn");
        assert_eq!(c.item_keyword(), Some("pose"));
        assert_eq!(c.header_after("on"), Some("s"));
        assert_eq!(c.depth, 1);
        assert!(c.at_line_start(src));
        let c = at("x = 30de", 8);
        assert!(c.after_number);
        assert_eq!(c.partial, "de");
        let c = at("  0s: p ease in-ou", 18);
        assert_eq!(c.partial, "in-ou");
        assert_eq!(c.back(0).map(|t| t.text), Some("ease"));
        let src = "solve s from p using dls(max_iters: 3, ";
        let c = at(src, src.len());
        let open = c.parens.last().copied().unwrap_or(0);
        assert_eq!(c.item[open - 1].text, "dls");
        let c = at("// pose\n/* { */ let", 19);
        assert_eq!((c.depth, c.partial), (0, "let"));
    }
}

//! A hand-written recursive-descent parser for `grammar/kinema.pest`: the fast path.
//!
//! pest stays the grammar of record and the source of every syntax diagnostic; this
//! parser only makes the common case, a script that parses, cheaper: on the bench script
//! of `benches/lang.rs`, parsing and lowering take 5.7x fewer instructions (callgrind:
//! about 100 a byte, syntax tree included, against pest's 560).
//! Each rule is transliterated with PEG semantics: ordered choice with backtracking,
//! greedy repetition undone to its last success, and pest's implicit whitespace
//! (`skip`) between the elements of a sequence, so that the AST, spans included, is the
//! one `parser.rs` lowers from pest's tree. Where pest's lowering would report an error
//! (an unknown unit, an expression too deep), or where the input does not parse, this
//! parser gives up (`None`) and the caller runs pest for the diagnostic.
//!
//! `tests/lang_descent.rs`, `tests/lang_props.rs` and the fuzz target `parse_diff` check
//! the two parsers against each other on every script and on mutated and random input.

mod anim;
mod body;
mod cursor;
mod expr;
mod items;
mod tokens;

pub(crate) use cursor::Cursor;

use crate::lang::ast::File;

/// Parses `src` into its AST, or `None` when pest must decide (a syntax error, an error
/// of the lowering, or nesting past the limits of [`crate::lang::syntax::prescan`], which this
/// parser enforces as it goes, so that its recursion stays bounded).
#[must_use]
pub fn parse(src: &str) -> Option<File> {
    let mut c = Cursor::new(src);
    items::file(&mut c)
}

/// Parses the one item that starts at `start` and ends with `src` (the caller cuts the
/// text after the item off), or `None` when it does not parse or pest must decide. Spans
/// are offsets into `src`, so into the whole file. Used by
/// [`crate::lang::syntax::recover`] to parse the items of a file that does not parse.
#[must_use]
pub fn parse_item(src: &str, start: usize) -> Option<crate::lang::ast::Item> {
    let mut c = Cursor::new(src);
    c.pos = start;
    c.skip();
    let item = items::item(&mut c)?;
    c.skip();
    (c.at_end() && !c.bail).then_some(item)
}

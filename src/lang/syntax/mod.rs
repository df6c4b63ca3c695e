//! Syntax: takes a script's text and hands on its spanned syntax tree ([`ast::File`]).
//! Two parsers build the same tree: the hand-written recursive descent ([`descent`]), the
//! fast path, and pest ([`pest`], `grammar/kinema.pest`), the grammar of record and the
//! source of every syntax diagnostic.
//!
//! | file | holds |
//! | --- | --- |
//! | `span.rs` | byte spans and spanned names |
//! | `ast/` | the syntax tree: items (`items.rs`) and expressions (`expr.rs`) |
//! | `descent/` | the fast parser |
//! | `pest/` | pest's parser, the lowering of its tree, its syntax diagnostics |
//! | `prescan.rs`, `limits.rs` | nesting limits, checked before pest runs, and the big stack |
//! | `explain.rs` | syntax errors inside a known construct, in the construct's words |
//! | `recover.rs` | recovery in a file that does not parse: every syntax error, every item that parses |
//! | `comments.rs` | comments, which the tree leaves out, for the formatter |

pub mod ast;
pub mod comments;
pub mod descent;
pub(crate) mod explain;
pub mod keywords;
pub mod limits;
pub mod pest;
pub mod prescan;
pub mod recover;
pub mod span;

pub use pest::parse_with_pest;

use crate::lang::diag::LangError;
use ast::File;

/// Parses one file into its AST.
///
/// The hand-written recursive descent ([`crate::lang::syntax::descent`]) parses first; when it
/// gives up, nesting is checked ([`prescan::check_nesting`]) and pest parses and reports.
/// Either needs about a kilobyte of stack per nesting level, so call this on a big stack
/// ([`crate::lang::syntax::limits::on_big_stack`]) as the `lang` API functions do.
///
/// # Errors
/// One `kinema::syntax` or `kinema::nesting` diagnostic (a parse stops at its first
/// syntax error).
pub fn parse(src: &str) -> Result<File, Box<LangError>> {
    // The fast path enforces the pre-scan's limits itself; pest's path runs the pre-scan.
    match descent::parse(src) {
        Some(file) => Ok(file),
        None => parse_with_pest(src),
    }
}

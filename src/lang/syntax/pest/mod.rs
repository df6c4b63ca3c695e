//! The pest path: `grammar/kinema.pest` parses, and its parse tree is lowered into the
//! spanned AST. Nothing from pest leaves this module. The files depend one way:
//! `grammar` (generated parser, pair helpers) <- `expr` <- `body` (pose bodies, goals,
//! `using`) <- `anim` <- `items` <- this entry point; `error` turns pest's failures into
//! diagnostics.

mod anim;
mod body;
mod error;
mod expr;
pub(crate) mod grammar;
mod items;

use pest::Parser as _;

use crate::lang::diag::LangError;
use crate::lang::syntax::ast::File;
use crate::lang::syntax::prescan;
use grammar::{KinemaParser, Rule, span_of};

/// Parses one file with pest alone, as [`crate::lang::syntax::parse`] does when the fast
/// recursive descent ([`crate::lang::syntax::descent`]) gives up. Public so that tests can
/// compare the two.
///
/// # Errors
/// As [`crate::lang::syntax::parse`].
pub fn parse_with_pest(src: &str) -> Result<File, Box<LangError>> {
    prescan::check_nesting(src)?;
    let mut pairs = KinemaParser::parse(Rule::file, src).map_err(|_| detailed_error(src))?;
    let Some(file) = pairs.next() else {
        unreachable!("rule `file` always yields one pair")
    };
    let span = span_of(&file);
    let mut items = Vec::new();
    for p in file.into_inner() {
        if let Some(item) = items::item(p)? {
            items.push(item);
        }
    }
    Ok(File { items, span })
}

/// Serialises the detailed re-parse: pest's error-detail switch is process-wide.
static DETAIL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Parses `src` again with pest's error detail on (the literal tokens it expected), which
/// the fast first parse leaves off, and builds the syntax diagnostic from it.
fn detailed_error(src: &str) -> Box<LangError> {
    let guard = DETAIL.lock();
    pest::set_error_detail(true);
    let result = KinemaParser::parse(Rule::file, src);
    pest::set_error_detail(false);
    drop(guard);
    match result {
        Err(e) => Box::new(error::from_pest(&e, src)),
        Ok(_) => unreachable!("a parse that failed once fails again"),
    }
}

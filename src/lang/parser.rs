//! The pest parser and the lowering of its parse tree into the spanned AST
//! ([`crate::lang::ast`]). Nothing from pest leaves this module and its children
//! (`parse_expr`, `parse_items`, `syntax_error`).

use pest::Parser as _;
use pest::iterators::Pair;

use crate::lang::ast::{File, Ident, Span};
use crate::lang::diag::LangError;
use crate::lang::prescan;

/// The generated parser for `grammar/kinema.pest`.
#[derive(pest_derive::Parser)]
#[grammar = "../grammar/kinema.pest"]
pub struct KinemaParser;

pub(crate) type P<'i> = Pair<'i, Rule>;

/// Parses one file into its AST.
///
/// The hand-written recursive descent ([`crate::lang::descent`]) parses first; when it
/// gives up, nesting is checked ([`prescan::check_nesting`]) and pest parses and reports.
/// Either needs about a kilobyte of stack per nesting level, so call this on a big stack
/// ([`crate::lang::limits::on_big_stack`]) as the `lang` API functions do.
///
/// # Errors
/// One `kinema::syntax` or `kinema::nesting` diagnostic (a parse stops at its first
/// syntax error).
pub fn parse(src: &str) -> Result<File, Box<LangError>> {
    // The fast path enforces the pre-scan's limits itself; pest's path runs the pre-scan.
    match crate::lang::descent::parse(src) {
        Some(file) => Ok(file),
        None => parse_with_pest(src),
    }
}

/// Parses one file with pest alone, as [`parse`] does when the fast recursive descent
/// ([`crate::lang::descent`]) gives up. Public so that tests can compare the two.
///
/// # Errors
/// As [`parse`].
pub fn parse_with_pest(src: &str) -> Result<File, Box<LangError>> {
    prescan::check_nesting(src)?;
    let mut pairs = KinemaParser::parse(Rule::file, src).map_err(|_| detailed_error(src))?;
    let Some(file) = pairs.next() else {
        unreachable!("rule `file` always yields one pair")
    };
    let span = span_of(&file);
    let mut items = Vec::new();
    for p in file.into_inner() {
        if let Some(item) = crate::lang::parse_items::item(p)? {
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
        Err(e) => Box::new(crate::lang::syntax_error::from_pest(&e, src)),
        Ok(_) => unreachable!("a parse that failed once fails again"),
    }
}

/// The byte span of a pair.
pub(crate) fn span_of(p: &P<'_>) -> Span {
    let s = p.as_span();
    Span::new(s.start(), s.end())
}

/// An identifier pair as an [`Ident`].
pub(crate) fn ident(p: &P<'_>) -> Ident {
    Ident {
        name: p.as_str().to_owned(),
        span: span_of(p),
    }
}

/// True for the keyword rules, which carry no information past parsing.
pub(crate) fn is_keyword(rule: Rule) -> bool {
    use Rule::*;
    matches!(
        rule,
        kw_import
            | kw_let
            | kw_skeleton
            | kw_root
            | kw_joint
            | kw_effector
            | kw_at
            | kw_rest
            | kw_limits
            | kw_swing
            | kw_twist
            | kw_hinge
            | kw_universal
            | kw_gimbal
            | kw_free
            | kw_translational
            | kw_pose
            | kw_on
            | kw_from
            | kw_solve
            | kw_ik
            | kw_orient
            | kw_weight
            | kw_tolerance
            | kw_chain
            | kw_using
            | kw_animation
            | kw_fps
            | kw_loop
            | kw_clamp
            | kw_interpolate
            | kw_ease
            | kw_pin
            | kw_during
            | kw_blend
            | kw_path
            | kw_quat
            | kw_rot
            | kw_euler
            | kw_cubic_bezier
            | kw_generate
    )
}

/// The children of a pair without its keyword pairs.
pub(crate) fn children<'i>(p: P<'i>) -> impl Iterator<Item = P<'i>> {
    p.into_inner().filter(|c| !is_keyword(c.as_rule()))
}

/// Takes the next child; the grammar guarantees it exists.
pub(crate) fn next<'i>(it: &mut impl Iterator<Item = P<'i>>, rule: &str) -> P<'i> {
    match it.next() {
        Some(p) => p,
        None => unreachable!("grammar rule `{rule}` has fewer children than the parser expects"),
    }
}

//! The Kinema language, in the order a script travels through it:
//!
//! | room | takes | hands on |
//! | --- | --- | --- |
//! | [`syntax`] | source text | the spanned syntax tree ([`ast`]), by the fast parser or pest |
//! | [`check`] | syntax trees, imports, generators ([`source`]) | a resolved [`check::program::Program`], or diagnostics |
//! | [`eval`] | a program | a [`crate::model::Model`]: skeletons, poses, solves, sampled animations |
//! | [`fmt`] | a syntax tree and its comments | canonical source text |
//! | [`emit`] | a program (checked, or built from a model) | its syntax tree, printed by [`fmt`] |
//!
//! At the top: [`diag`] (every diagnostic the language reports), [`report`] (their
//! rendering; [`long_lines`] cuts long source lines first), [`suggest`] (did-you-mean),
//! [`source`] (where files come from) and the public API functions (`api.rs`), which run
//! each room on a big stack.

pub mod check;
pub mod diag;
pub mod diag_codes;
pub mod emit;
pub mod eval;
pub mod fmt;
pub mod index;
pub mod long_lines;
pub mod position;
pub mod report;
pub mod report_json;
pub mod script_text;
pub mod source;
pub mod style;
pub mod suggest;
pub mod syntax;

mod api;

/// The IK methods a `using` accepts and their parameters: the checker's one table, read by
/// the REPL's `:compare` and completion too.
#[cfg(test)]
mod reference_doc;

/// The functions an expression may call, with their arity `(min, max)` (the checker's
/// table; docs/language.md lists them).
#[cfg(test)]
pub(crate) fn check_expr_functions() -> &'static [(&'static str, usize, usize)] {
    &check::FUNCTIONS
}
pub use diag::LangError;
pub use report::{Diagnostic, Diagnostics, SourceFile, render, source_file};
pub use syntax::ast;

pub use api::{
    RENDER_WIDTH, check_file, check_file_with, check_source, check_with, eval_source,
    eval_source_with, format_source, load_file, load_file_with, load_file_with_fps, parse_source,
    render_diagnostics,
};

//! The Kinema language: parser, AST, checker, formatter, diagnostics and evaluator.
//!
//! | file | holds |
//! | --- | --- |
//! | `grammar/kinema.pest` | the grammar |
//! | `parser.rs`, `parse_*.rs`, `syntax_error.rs`, `prescan.rs` | source -> [`ast`] with pest |
//! | `descent/` | the same, hand-written: the fast path for scripts that parse |
//! | `ast*.rs` | the spanned syntax tree |
//! | `diag.rs`, `report.rs` | diagnostics and their rendering |
//! | `limits.rs` | nesting limits and the big-stack worker |

pub mod ast;
pub mod ast_expr;
pub mod ast_items;
pub mod descent;
pub mod diag;
pub mod limits;
mod parse_anim;
mod parse_expr;
mod parse_items;
pub mod parser;
pub mod prescan;
pub mod report;
mod syntax_error;

/// The IK methods a `using` accepts and their parameters: the checker's one table, read by
/// the REPL's `:compare` and completion too.
pub(crate) use check_pose::METHODS as IK_METHODS;
#[cfg(test)]
mod reference_doc;

/// The functions an expression may call, with their arity `(min, max)` (the checker's
/// table; docs/language.md lists them).
#[cfg(test)]
pub(crate) fn check_expr_functions() -> &'static [(&'static str, usize, usize)] {
    &check_expr::FUNCTIONS
}
pub use diag::LangError;
pub use report::{Diagnostic, Diagnostics, SourceFile, render, source_file};
mod api;
mod check;
mod check_anim;
mod check_expr;
mod check_generate;
mod check_pose;
mod check_skeleton;
pub mod comments;
pub mod fmt;
mod fmt_expr;
pub mod program;
pub mod source;
pub mod suggest;
pub mod value;

pub use api::{
    RENDER_WIDTH, check_file, check_file_with, check_source, check_with, eval_source,
    eval_source_with, format_source, load_file, load_file_with, load_file_with_fps, parse_source,
    render_diagnostics,
};
pub mod eval;
pub mod eval_backend;
pub mod eval_core;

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

pub use diag::LangError;
pub use report::{Diagnostic, Diagnostics, SourceFile, render, source_file};
mod api;
mod check;
mod check_anim;
mod check_anim_tracks;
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
mod eval_warn;

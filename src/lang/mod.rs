//! The Kinema language, in the order a script travels through it:
//!
//! | room | takes | hands on |
//! | --- | --- | --- |
//! | [`syntax`] | source text | the spanned syntax tree ([`ast`]), by the fast parser or pest |
//! | [`check`] | syntax trees, imports, generators ([`source`]) | a resolved [`check::program::Program`], or diagnostics |
//! | [`eval`] | a program | a [`crate::model::Model`]: skeletons, poses, solves, sampled animations |
//! | [`fmt`] | a syntax tree and its comments | canonical source text |
//!
//! At the top: [`diag`] (every diagnostic the language reports), [`report`] (their
//! rendering), [`suggest`] (did-you-mean), [`source`] (where files come from) and the
//! public API functions (`api.rs`), which run each room on a big stack.

pub mod check;
pub mod diag;
pub mod eval;
pub mod fmt;
pub mod position;
pub mod report;
pub mod report_json;
pub mod script_text;
pub mod source;
pub mod style;
pub mod suggest;
pub mod syntax;

mod api;

pub use diag::LangError;
pub use report::{Diagnostic, Diagnostics, SourceFile, render, source_file};
pub use syntax::ast;

pub use api::{
    RENDER_WIDTH, check_file, check_file_with, check_source, check_with, eval_source,
    eval_source_with, format_source, load_file, load_file_with, load_file_with_fps, parse_source,
    render_diagnostics,
};

//! The `lang` facade: what the CLI, the REPL and tests call.
//!
//! Every function runs its work on a thread with a big stack
//! ([`crate::lang::syntax::limits::on_big_stack`]), so no script can overflow the stack.

use std::path::Path;

use crate::lang::ast::File;
use crate::lang::check::program::Program;
use crate::lang::report::{Diagnostic, Diagnostics, source_file};
use crate::lang::source::{FsLoader, Loader};

/// Width at which [`render_diagnostics`] wraps (the UI tests use it too).
pub const RENDER_WIDTH: usize = 100;

/// Parses `src` (shown as `name` in diagnostics) into its AST.
///
/// # Errors
/// The syntax (or nesting) diagnostic.
pub fn parse_source(name: &str, src: &str) -> Result<File, Diagnostics> {
    crate::lang::syntax::limits::on_big_stack(|| {
        crate::lang::syntax::parse(src).map_err(|e| Diagnostics {
            items: vec![Diagnostic::new(*e, source_file(name, src))],
        })
    })
}

/// Checks `src` as if it were the file at `path` (imports resolve relative to it through
/// `loader`). Returns the checked program and every diagnostic, errors and warnings.
#[must_use]
pub fn check_with(path: &Path, src: &str, loader: &dyn Loader) -> (Program, Diagnostics) {
    crate::lang::syntax::limits::on_big_stack(|| {
        crate::lang::check::check_program(path, src, loader)
    })
}

/// Checks `src` named `name`; imports are read from disk relative to `name`.
///
/// # Errors
/// All diagnostics (warnings included) when there is at least one error.
pub fn check_source(name: &str, src: &str) -> Result<(Program, Vec<Diagnostic>), Diagnostics> {
    split(check_with(Path::new(name), src, &FsLoader))
}

/// Reads and checks the file at `path` and its imports.
///
/// # Errors
/// All diagnostics when there is at least one error; a file that cannot be read is a
/// `kinema::read` diagnostic.
pub fn check_file(path: &Path) -> Result<(Program, Vec<Diagnostic>), Diagnostics> {
    check_file_with(path, &FsLoader)
}

/// Reads and checks the file at `path`; imports and generators go through `loader`.
///
/// # Errors
/// As [`check_file`].
pub fn check_file_with(
    path: &Path,
    loader: &dyn Loader,
) -> Result<(Program, Vec<Diagnostic>), Diagnostics> {
    match crate::files::read_source(path) {
        Ok(src) => split(check_with(path, &src, loader)),
        Err(e) => Err(unreadable(path, &e)),
    }
}

/// A `kinema::read` diagnostic for a main file that cannot be read or is not UTF-8.
pub(crate) fn unreadable(path: &Path, e: &std::io::Error) -> Diagnostics {
    let name = path.display().to_string();
    let help = (e.kind() == std::io::ErrorKind::InvalidData && e.to_string().contains("UTF-8"))
        .then(|| "save the script as UTF-8 (with or without a byte-order mark)".to_owned());
    let err = crate::lang::LangError::Read {
        path: name.clone(),
        reason: e.to_string(),
        help,
    };
    Diagnostics {
        items: vec![Diagnostic::new(err, source_file(&name, ""))],
    }
}

fn split(
    (program, diags): (Program, Diagnostics),
) -> Result<(Program, Vec<Diagnostic>), Diagnostics> {
    if diags.has_errors() {
        Err(diags)
    } else {
        Ok((program, diags.items))
    }
}

/// Formats `src` canonically (comments kept).
///
/// # Errors
/// The syntax diagnostic when `src` does not parse.
pub fn format_source(src: &str) -> Result<String, Diagnostics> {
    crate::lang::syntax::limits::on_big_stack(|| match crate::lang::syntax::parse(src) {
        Ok(ast) => Ok(crate::lang::fmt::format_file(&ast, src)),
        Err(e) => Err(Diagnostics {
            items: vec![Diagnostic::new(*e, source_file("<input>", src))],
        }),
    })
}

/// Renders diagnostics as plain text (no colour) at [`RENDER_WIDTH`] columns, ending
/// with a summary line such as `2 errors, 1 warning`.
#[must_use]
pub fn render_diagnostics(diags: &[Diagnostic]) -> String {
    crate::lang::report::render(diags, RENDER_WIDTH)
}

/// Checks and evaluates `src` (named `name`, imports read from disk relative to it) with
/// `backend` for solves and animations. On success, the model and the warnings.
///
/// # Errors
/// All diagnostics (warnings included) when checking or evaluation fails.
pub fn eval_source_with(
    name: &str,
    src: &str,
    loader: &dyn Loader,
    backend: &dyn crate::lang::eval::backend::Backend,
) -> Result<(crate::model::Model, Vec<Diagnostic>), Diagnostics> {
    crate::lang::syntax::limits::on_big_stack(|| {
        let (program, diags) = crate::lang::check::check_program(Path::new(name), src, loader);
        if diags.has_errors() {
            return Err(diags);
        }
        match crate::lang::eval::evaluate(&program, backend) {
            Ok(model) => {
                let mut all = diags.items;
                // A cancelled run's result is thrown away: no need to look for warnings.
                if !backend.is_cancelled() {
                    all.extend(crate::lang::eval::eval_warnings(&program, &model));
                }
                Ok((model, all))
            }
            Err(mut e) => {
                let mut all = diags.items;
                all.append(&mut e.items);
                Err(Diagnostics { items: all })
            }
        }
    })
}

/// Checks and evaluates `src` with this build's [`CoreBackend`](crate::lang::eval::backend::CoreBackend).
///
/// # Errors
/// As [`eval_source_with`].
pub fn eval_source(
    name: &str,
    src: &str,
) -> Result<(crate::model::Model, Vec<Diagnostic>), Diagnostics> {
    eval_source_with(
        name,
        src,
        &FsLoader,
        &crate::lang::eval::backend::CoreBackend::default(),
    )
}

/// Reads, checks and evaluates the file at `path` and its imports.
///
/// # Errors
/// All diagnostics when the file cannot be read, checked or evaluated.
pub fn load_file(path: &Path) -> Result<(crate::model::Model, Vec<Diagnostic>), Diagnostics> {
    match crate::files::read_source(path) {
        Ok(src) => eval_source(&path.display().to_string(), &src),
        Err(e) => Err(unreadable(path, &e)),
    }
}

/// Reads, checks and evaluates the file at `path`, sampling animations at `fps` when given
/// (overriding the scripts' own `fps`).
///
/// # Errors
/// As [`load_file`].
pub fn load_file_with_fps(
    path: &Path,
    fps: Option<f64>,
) -> Result<(crate::model::Model, Vec<Diagnostic>), Diagnostics> {
    load_file_with(path, fps, &FsLoader)
}

/// Reads, checks and evaluates the file at `path` (animations sampled at `fps` when given);
/// imports and generators go through `loader`.
///
/// # Errors
/// As [`load_file`].
pub fn load_file_with(
    path: &Path,
    fps: Option<f64>,
    loader: &dyn Loader,
) -> Result<(crate::model::Model, Vec<Diagnostic>), Diagnostics> {
    let backend = crate::lang::eval::backend::CoreBackend::with_fps(fps);
    match crate::files::read_source(path) {
        Ok(src) => eval_source_with(&path.display().to_string(), &src, loader, &backend),
        Err(e) => Err(unreadable(path, &e)),
    }
}

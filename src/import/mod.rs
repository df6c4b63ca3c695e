//! `kinema import` without its arguments: a glTF (`.gltf`, `.glb`) or BVH file read by
//! [`crate::export::read_file`], turned into a program ([`imported_program`]), written by
//! the language's one emitter ([`crate::lang::emit::script`]) and checked
//! ([`crate::lang::check_source`]). Only a script that checks is handed on; the CLI writes
//! it atomically. A file that cannot be read becomes [`import_diagnostic`].
//!
//! This layer sits above both `export` and `lang`: the export layer never uses the language
//! (STYLE.md, layering).

mod diagnostic;
mod program;
#[cfg(test)]
mod tests;

pub use diagnostic::{diagnostic_text, emit_diagnostic, import_diagnostic};
pub use program::{ImportEmitError, ImportSummary, imported_program};

use std::path::Path;

use crate::export::{BvhReadOptions, ImportError, read_file};
use crate::lang;
use crate::lang::emit::{EmitError, script};

/// Why no script was made.
#[derive(Debug)]
pub enum ImportFailure {
    /// The input file could not be read or imported (its diagnostic names the position).
    Input(ImportError),
    /// The import holds nothing a script can carry.
    Emit(ImportEmitError),
    /// The generated script does not check: a bug of the writer.
    Internal(Vec<lang::Diagnostic>),
}

/// A checked script: its formatted text, what it holds, and the checker's warnings.
#[derive(Debug)]
pub struct ImportedScript {
    /// The formatted `.kin` source.
    pub text: String,
    /// Counts for the summary line.
    pub summary: ImportSummary,
    /// The importer's notes (also comments in the text).
    pub notes: Vec<String>,
    /// What the script does not carry exactly as the file has it (also among the notes).
    pub lossy: Vec<String>,
    /// Warnings of the check (gimbal lock near keys, say).
    pub warnings: Vec<lang::Diagnostic>,
}

/// The script of `imported` (read from the file called `source`), not yet checked.
///
/// # Errors
/// [`ImportEmitError`] when there is nothing to write or a number is not finite.
pub fn imported_text(
    imported: &crate::export::Imported,
    source: &str,
    reduce: Option<f64>,
) -> Result<(String, ImportSummary), ImportEmitError> {
    let (program, options, summary) = imported_program(imported, source, reduce)?;
    let text = script(&program, &options).map_err(|e| match e {
        EmitError::NonFinite { what } => ImportEmitError::NonFinite { what },
    })?;
    Ok((text, summary))
}

/// Everything `kinema import` does but the write: reads `file`, writes the script text and
/// checks it as the file `output_name`.
///
/// # Errors
/// [`ImportFailure`]; never a panic, whatever the file holds.
pub fn import_script(
    file: &Path,
    output_name: &str,
    bvh: &BvhReadOptions,
    reduce: Option<f64>,
) -> Result<ImportedScript, ImportFailure> {
    let imported = read_file(file, bvh).map_err(ImportFailure::Input)?;
    let (text, summary) =
        imported_text(&imported, &file_label(file), reduce).map_err(ImportFailure::Emit)?;
    // The skeletons and frames are written: let them go before the check, which holds the
    // script's syntax tree and program at once (the peak of an import).
    let crate::export::Imported { notes, lossy, .. } = imported;
    let (_, warnings) =
        lang::check_source(output_name, &text).map_err(|d| ImportFailure::Internal(d.items))?;
    Ok(ImportedScript {
        text,
        summary,
        notes,
        lossy,
        warnings,
    })
}

/// The checked `.kin` text of `imported` (read from `source`, checked as the file `output`),
/// one key per frame, made as `kinema import` makes it: for the commands that write a motion
/// as a script (`kinema cleanup`, `kinema retarget`).
///
/// # Errors
/// [`ImportFailure::Emit`] when there is nothing to write, [`ImportFailure::Internal`]
/// (a bug) when the script does not check.
pub fn checked_text(
    imported: &crate::export::Imported,
    source: &Path,
    output: &Path,
) -> Result<String, ImportFailure> {
    let (text, _) =
        imported_text(imported, &file_label(source), None).map_err(ImportFailure::Emit)?;
    lang::check_source(&output.display().to_string(), &text)
        .map_err(|d| ImportFailure::Internal(d.items))?;
    Ok(text)
}

/// The name a script's comments give the file it was imported from: its file name.
fn file_label(file: &Path) -> String {
    file.file_name().map_or_else(
        || file.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

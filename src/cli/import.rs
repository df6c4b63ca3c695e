//! `kinema import FILE -o OUT.kin [--reduce TOL]`: reads a glTF (`.gltf`, `.glb`) or BVH file
//! with [`crate::export::read_file`] and writes its skeletons and animations as a formatted
//! `.kin` script.
//!
//! The script text comes from [`kin_source`], is formatted with
//! [`lang::format_source`] and checked with [`lang::check_source`]; only a script that checks
//! is written, atomically ([`crate::export::write_atomic`]): on any error the output file is
//! not created or changed. A malformed input file is a diagnostic with its position (line and
//! column, JSON path or byte offset) and exit code 1; never a panic.

use std::io::Write as _;

use crate::plural::count;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::kin_emit::{KinEmitError, KinOptions, KinSummary, kin_source};
use super::script::print_diagnostics;
use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::export::{
    BvhPositions, BvhReadOptions, FilePosition, ImportError, read_file, write_atomic,
};
use crate::lang;

/// Most warnings of the check printed in full (mocap takes can warn on every key).
const MAX_WARNINGS_SHOWN: usize = 5;

/// Arguments of `kinema import`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "Example: kinema import take.bvh -o take.kin --scale 0.01 --reduce 0.001")]
pub struct ImportArgs {
    /// The file to import: `.glb`, `.gltf` or `.bvh`.
    pub file: PathBuf,
    /// The `.kin` script to write.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Keep only the keys needed to reproduce every frame's world joint positions within TOL
    /// metres (linear interpolation between keys); default: one key per frame.
    #[arg(long, value_name = "TOL")]
    pub reduce: Option<f64>,
    /// BVH: metres per file unit (0.01 for centimetres, 0.0254 for inches).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// BVH: the file comes from a Z-up tool (+Z up, -Y forward); it is turned to +Y up.
    #[arg(long)]
    pub z_up: bool,
    /// BVH: how position channels combine with a joint's OFFSET.
    #[arg(long, value_name = "READING", default_value = BvhPositions::Replace.name(), value_parser = bvh_positions())]
    pub bvh_positions: BvhPositions,
}

/// The values of `--bvh-positions`, from [`BvhPositions::TABLE`].
fn bvh_positions() -> impl clap::builder::TypedValueParser<Value = BvhPositions> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser as _};
    PossibleValuesParser::new(
        BvhPositions::TABLE
            .iter()
            .map(|(name, _, help)| PossibleValue::new(*name).help(*help)),
    )
    .map(|name| BvhPositions::from_name(&name).unwrap_or_default())
}

/// Why `kinema import` wrote nothing.
#[derive(Debug)]
pub enum ImportFailure {
    /// The input file could not be read or imported (its diagnostic names the position).
    Input(ImportError),
    /// The import holds nothing a script can carry.
    Emit(KinEmitError),
    /// The generated script does not format or check: a bug of the writer.
    Internal(Vec<lang::Diagnostic>),
}

impl ImportFailure {
    /// The process exit code: 2 for a file that cannot be read or has an unknown
    /// extension, 1 for everything else.
    #[must_use]
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Input(ImportError::Io { .. } | ImportError::UnknownFormat { .. }) => EXIT_USAGE,
            _ => EXIT_SCRIPT_ERROR,
        }
    }
}

/// A checked script: its formatted text, what it holds, and the checker's warnings.
#[derive(Debug)]
pub struct ImportedScript {
    /// The formatted `.kin` source.
    pub text: String,
    /// Counts for the summary line.
    pub summary: KinSummary,
    /// The importer's notes (also comments in the text).
    pub notes: Vec<String>,
    /// What the script does not carry exactly as the file has it (also among the notes).
    pub lossy: Vec<String>,
    /// Warnings of the check (gimbal lock near keys, say).
    pub warnings: Vec<lang::Diagnostic>,
}

/// Everything `kinema import` does but the write: reads `file`, writes the script text,
/// formats it and checks it as the file `output_name`.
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
    let kin = KinOptions {
        source: file.file_name().map_or_else(
            || file.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        ),
        reduce,
    };
    let (src, summary) = kin_source(&imported, &kin).map_err(ImportFailure::Emit)?;
    let text = lang::format_source(&src).map_err(|d| ImportFailure::Internal(d.items))?;
    let (_, warnings) =
        lang::check_source(output_name, &text).map_err(|d| ImportFailure::Internal(d.items))?;
    Ok(ImportedScript {
        text,
        summary,
        notes: imported.notes,
        lossy: imported.lossy,
        warnings,
    })
}

/// `kinema import FILE -o OUT.kin`. 85 lines: the checks, the import and the write, each
/// with its message, in the order the user meets them.
#[must_use]
pub fn import(args: &ImportArgs) -> ExitCode {
    if let Some(tol) = args.reduce
        && !(tol.is_finite() && tol >= 0.0)
    {
        eprintln!("error: --reduce takes a tolerance in metres, 0 or more, got {tol}");
        return ExitCode::from(EXIT_USAGE);
    }
    if !(args.scale.is_finite() && args.scale > 0.0) {
        eprintln!(
            "error: --scale takes a positive number of metres per file unit, got {}",
            args.scale
        );
        return ExitCode::from(EXIT_USAGE);
    }
    if args.output.extension().is_none_or(|e| e != "kin") {
        eprintln!(
            "error: the output `{}` must be a `.kin` script",
            args.output.display()
        );
        return ExitCode::from(EXIT_USAGE);
    }
    let bvh = BvhReadOptions {
        scale: args.scale,
        z_up: args.z_up,
        positions: args.bvh_positions,
    };
    let name = args.output.display().to_string();
    let script = match import_script(&args.file, &name, &bvh, args.reduce) {
        Ok(s) => s,
        Err(failure) => {
            match &failure {
                ImportFailure::Input(e) => eprint!("{}", import_diagnostic(&args.file, e)),
                ImportFailure::Emit(e) => {
                    eprintln!("error: cannot import `{}`: {e}", args.file.display());
                }
                ImportFailure::Internal(d) => {
                    print_diagnostics(d);
                    eprintln!(
                        "error: the script made from `{}` does not check (a bug in `kinema import`); nothing was written",
                        args.file.display()
                    );
                }
            }
            return ExitCode::from(failure.exit_code());
        }
    };
    print_some_warnings(&script.warnings);
    for l in &script.lossy {
        eprintln!("note: {l}");
    }
    let inputs = crate::files::Inputs::new();
    inputs.record_path(&args.file);
    for buffer in crate::export::buffer_files(&args.file) {
        inputs.record_path(&buffer);
    }
    if let Err(e) = inputs.check_writable(&args.output) {
        eprintln!("error: cannot write `{name}`: {e}");
        return ExitCode::from(EXIT_USAGE);
    }
    if let Err(e) = write_atomic(&args.output, script.text.as_bytes()) {
        eprintln!("error: cannot write `{name}`: {e}");
        return ExitCode::from(EXIT_USAGE);
    }
    // A closed stdout (`| head`) is no reason to fail or panic: the file is written.
    let mut stdout = std::io::stdout();
    let s = &script.summary;
    let _ = writeln!(
        stdout,
        "wrote {name}: {}, {}, {}; {}, {} for {}",
        count(s.skeletons, "skeleton"),
        count(s.joints, "joint"),
        count(s.effectors, "effector"),
        count(s.animations, "animation"),
        count(s.keys, "key"),
        count(s.frames, "frame")
    );
    if !script.notes.is_empty() {
        let _ = writeln!(
            stdout,
            "{} from the importer (guessed joint types, renamed joints) are comments in the script",
            count(script.notes.len(), "note")
        );
    }
    ExitCode::SUCCESS
}

fn print_some_warnings(warnings: &[lang::Diagnostic]) {
    let shown = warnings.len().min(MAX_WARNINGS_SHOWN);
    print_diagnostics(&warnings[..shown]);
    if warnings.len() > shown {
        eprintln!("... and {} more warnings", warnings.len() - shown);
    }
}

/// The diagnostic of a failed import: the error with its position as `file:line:column`
/// (text formats, with the line shown and a caret under the column), `file: at PATH` (glTF
/// structure) or `file: byte N` (GLB).
#[must_use]
pub fn import_diagnostic(file: &Path, e: &ImportError) -> String {
    let name = file.display();
    let mut out = format!("error[kinema::import]: cannot import `{name}`: {e}\n");
    match e.position() {
        Some(FilePosition::LineColumn { line, column }) => {
            out.push_str(&format!("  --> {name}:{line}:{column}\n"));
            let binary = file
                .extension()
                .is_some_and(|x| x.eq_ignore_ascii_case("glb"));
            if let Some(text) = source_line(file, *line).filter(|_| !binary) {
                let gutter = line.to_string().len();
                let caret = " ".repeat(column.saturating_sub(1).min(text.chars().count()));
                out.push_str(&format!("{:gutter$} |\n", ""));
                out.push_str(&format!("{line} | {text}\n"));
                out.push_str(&format!("{:gutter$} | {caret}^\n", ""));
            }
        }
        Some(FilePosition::JsonPath(p)) => out.push_str(&format!("  --> {name}: at {p}\n")),
        Some(FilePosition::ByteOffset(b)) => out.push_str(&format!("  --> {name}: byte {b}\n")),
        Some(FilePosition::EndOfFile) => out.push_str(&format!("  --> {name}: end of file\n")),
        None => {}
    }
    out
}

/// Line `line` (1-based) of a text file, tabs as spaces, at most 200 characters.
fn source_line(file: &Path, line: usize) -> Option<String> {
    let bytes = crate::files::read_bytes(file, crate::files::MAX_DATA_BYTES).ok()?;
    let text = String::from_utf8_lossy(&bytes);
    let l = text.lines().nth(line.checked_sub(1)?)?;
    Some(l.replace('\t', " ").chars().take(200).collect())
}

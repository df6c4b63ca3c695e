//! `kinema import FILE -o OUT.kin [--reduce TOL]`: the arguments, the messages and the
//! atomic write ([`crate::export::write_atomic`]) of the import that [`crate::import`] runs
//! (read the file, write the script with the language's emitter, check it): on any error
//! the output file is not created or changed. A malformed input file is a diagnostic with
//! its position ([`crate::import::import_diagnostic`]) and exit code 1; never a panic.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::script::print_diagnostics;
use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::export::{BvhPositions, BvhReadOptions, ImportError, write_atomic};
pub use crate::import::import_diagnostic;
use crate::import::{ImportFailure, ImportedScript, import_script};
use crate::lang;
use crate::plural::count;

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

/// The process exit code of a failed import: 2 for a file that cannot be read or has an
/// unknown extension, 1 for everything else.
#[must_use]
pub fn exit_code(failure: &ImportFailure) -> u8 {
    match failure {
        ImportFailure::Input(ImportError::Io { .. } | ImportError::UnknownFormat { .. }) => {
            EXIT_USAGE
        }
        _ => EXIT_SCRIPT_ERROR,
    }
}

/// The BVH reading options of valid arguments, or the exit code after saying which is not.
fn read_options(args: &ImportArgs) -> Result<BvhReadOptions, ExitCode> {
    if let Some(tol) = args.reduce
        && !(tol.is_finite() && tol >= 0.0)
    {
        eprintln!("error: --reduce takes a tolerance in metres, 0 or more, got {tol}");
        return Err(ExitCode::from(EXIT_USAGE));
    }
    if !(args.scale.is_finite() && args.scale > 0.0) {
        eprintln!(
            "error: --scale takes a positive number of metres per file unit, got {}",
            args.scale
        );
        return Err(ExitCode::from(EXIT_USAGE));
    }
    if args.output.extension().is_none_or(|e| e != "kin") {
        eprintln!(
            "error: the output `{}` must be a `.kin` script",
            args.output.display()
        );
        return Err(ExitCode::from(EXIT_USAGE));
    }
    Ok(BvhReadOptions {
        scale: args.scale,
        z_up: args.z_up,
        positions: args.bvh_positions,
    })
}

/// Prints why `file` was not imported.
fn print_failure(file: &Path, failure: &ImportFailure) {
    match failure {
        ImportFailure::Input(e) => eprint!("{}", import_diagnostic(file, e)),
        ImportFailure::Emit(e) => {
            eprint!(
                "{}",
                crate::import::emit_diagnostic(&file.display().to_string(), e)
            );
        }
        ImportFailure::Internal(d) => {
            print_diagnostics(d);
            eprintln!(
                "error: the script made from `{}` does not check (a bug in `kinema import`); nothing was written",
                file.display()
            );
        }
    }
}

/// `kinema import FILE -o OUT.kin`: the checks, the import and the write, each with its
/// message, in the order the user meets them.
#[must_use]
pub fn import(args: &ImportArgs) -> ExitCode {
    let bvh = match read_options(args) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let name = args.output.display().to_string();
    let script = match import_script(&args.file, &name, &bvh, args.reduce) {
        Ok(s) => s,
        Err(failure) => {
            print_failure(&args.file, &failure);
            return ExitCode::from(exit_code(&failure));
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
    print_written(&name, &script);
    ExitCode::SUCCESS
}

/// The summary of a written import on stdout; a closed stdout (`| head`) is no reason to
/// fail or panic: the file is written.
fn print_written(name: &str, script: &ImportedScript) {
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
    if s.poses > 0 {
        let _ = writeln!(
            stdout,
            "the file's nodes are posed off the skin's bind pose (the rest): kept as {}",
            count(s.poses, "pose")
        );
    }
    if !script.notes.is_empty() {
        let _ = writeln!(
            stdout,
            "{} from the importer (guessed joint types, renamed joints) {} in the script",
            count(script.notes.len(), "note"),
            if script.notes.len() == 1 {
                "is a comment"
            } else {
                "are comments"
            }
        );
    }
}

fn print_some_warnings(warnings: &[lang::Diagnostic]) {
    let shown = warnings.len().min(MAX_WARNINGS_SHOWN);
    print_diagnostics(&warnings[..shown]);
    if warnings.len() > shown {
        eprintln!("... and {} more warnings", warnings.len() - shown);
    }
}

//! Loading a script for the CLI: `.kin` through the language; diagnostics go to stderr.

use std::path::Path;
use std::process::ExitCode;

use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::lang::{self, Diagnostic, Diagnostics};
use crate::model::Model;

/// Where scripts may read from, besides their own folder: `--allow-path DIR`, repeatable,
/// and the `KINEMA_PATH` variable.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ReadArgs {
    /// Let scripts import, generate from and load modules in DIR (and below), besides their
    /// own folder; repeatable. `KINEMA_PATH` (colon-separated) adds more.
    #[arg(long = "allow-path", value_name = "DIR")]
    pub allow_path: Vec<std::path::PathBuf>,
}

impl ReadArgs {
    /// The allowed folders: the flags', then `KINEMA_PATH`'s.
    #[must_use]
    pub fn folders(&self) -> Vec<std::path::PathBuf> {
        crate::files::allowed_folders(&self.allow_path)
    }

    /// A loader reading inside these folders (and each script's own).
    #[must_use]
    pub fn loader(&self) -> crate::script::ScriptLoader {
        crate::script::ScriptLoader::with_allowed(self.folders())
    }
}

/// Why a script could not be turned into a model.
pub enum LoadFailure {
    /// Errors in the script (exit 1).
    Script,
    /// The file could not be read, or has an unsupported kind (exit 2).
    Usage,
}

impl LoadFailure {
    /// The process exit code.
    #[must_use]
    pub fn exit_code(&self) -> ExitCode {
        match self {
            Self::Script => ExitCode::from(EXIT_SCRIPT_ERROR),
            Self::Usage => ExitCode::from(EXIT_USAGE),
        }
    }
}

/// Prints warnings (or all diagnostics) to stderr.
pub fn print_diagnostics(diags: &[Diagnostic]) {
    if !diags.is_empty() {
        eprint!("{}", lang::render_diagnostics(diags));
    }
}

fn readable(path: &Path) -> Result<(), LoadFailure> {
    if !path.is_file() {
        let why = if path.exists() {
            "not a regular file"
        } else {
            "no such file"
        };
        eprintln!("error: cannot read `{}`: {why}", path.display());
        return Err(LoadFailure::Usage);
    }
    Ok(())
}

/// Checks and evaluates the script at `path`, printing its diagnostics; `fps` overrides the
/// animations' sampling rate. Every file read is recorded in `loader`'s inputs, the script
/// included.
///
/// # Errors
/// [`LoadFailure`] after printing why.
pub fn load_model(
    path: &Path,
    fps: Option<f64>,
    args: &[(String, String)],
    loader: &crate::script::ScriptLoader,
) -> Result<Model, LoadFailure> {
    readable(path)?;
    loader.inputs().record_path(path);
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "kin" => {
            let result = lang::load_file_with(path, fps, loader);
            finish(result)
        }
        "rhai" => {
            let mut script_args = Vec::with_capacity(args.len());
            for (k, v) in args {
                match crate::script::parse_arg(&format!("{k}={v}")) {
                    Ok(a) => script_args.push(a),
                    Err(e) => {
                        eprint!("{}", e.render_plain(lang::RENDER_WIDTH));
                        return Err(LoadFailure::Usage);
                    }
                }
            }
            let scope = crate::files::ReadScope::for_script(
                path,
                crate::lang::source::Loader::allowed_folders(loader),
            );
            let run = crate::script::Runner::with_stderr_echo().run_file_in(
                path,
                &script_args,
                &scope,
                Some(loader.inputs()),
            );
            match run {
                Ok(out) => Ok(out.model),
                Err(e) => {
                    eprint!("{}", e.render_plain(lang::RENDER_WIDTH));
                    Err(LoadFailure::Script)
                }
            }
        }
        other => {
            eprintln!(
                "error: `{}`: unknown script kind `.{other}`\n  help: Kinema runs `.kin` scripts (and `.rhai` generators)",
                path.display()
            );
            Err(LoadFailure::Usage)
        }
    }
}

fn finish(result: Result<(Model, Vec<Diagnostic>), Diagnostics>) -> Result<Model, LoadFailure> {
    match result {
        Ok((model, warnings)) => {
            print_diagnostics(&warnings);
            Ok(model)
        }
        Err(diags) => {
            print_diagnostics(&diags.items);
            Err(LoadFailure::Script)
        }
    }
}

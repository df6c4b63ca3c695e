//! Loading a script for the CLI ([`crate::script::load_file`]) with its diagnostics printed
//! to stderr in the `--message-format`, and the `--allow-path` folders.

use std::path::Path;
use std::process::ExitCode;

use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::lang::{self, Diagnostic};
use crate::model::Model;
use crate::script::LoadError;

/// Where scripts may read from, besides their own folder: `--allow-path DIR`, repeatable,
/// and the `KINEMA_PATH` variable.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ReadArgs {
    /// Let scripts import, generate from and load modules in DIR (and below), besides their
    /// own folder; repeatable. `KINEMA_PATH` (colon-separated) adds more.
    #[arg(long = crate::batch::FLAG_ALLOW_PATH, value_name = "DIR")]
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

/// How diagnostics are printed (`--message-format`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum MessageFormat {
    /// Rendered for people: colour on a terminal (`NO_COLOR`, `CLICOLOR_FORCE`), the
    /// terminal's width, ASCII art when `TERM=dumb`.
    #[default]
    Human,
    /// One JSON object per diagnostic per line (schema: `docs/diagnostic.schema.json`).
    Json,
}

/// The format this run prints in (one command per process).
static FORMAT: std::sync::OnceLock<MessageFormat> = std::sync::OnceLock::new();

/// Sets the format for the rest of the run.
pub fn set_message_format(format: MessageFormat) {
    let _ = FORMAT.set(format);
}

fn message_format() -> MessageFormat {
    FORMAT.get().copied().unwrap_or_default()
}

/// Prints warnings (or all diagnostics) to stderr, rendered or as JSON lines.
pub fn print_diagnostics(diags: &[Diagnostic]) {
    if diags.is_empty() {
        return;
    }
    match message_format() {
        MessageFormat::Human => eprint!(
            "{}",
            lang::report::render_styled(diags, lang::style::Style::for_stderr())
        ),
        MessageFormat::Json => eprint!("{}", lang::report_json::json_lines(diags)),
    }
}

/// Says `FILE: ok` on stderr (not in JSON, where stderr holds only JSON lines).
pub fn print_ok(path: &Path) {
    if message_format() == MessageFormat::Human {
        eprintln!("{}: ok", path.display());
    }
}

/// Whether `path` is `-`, standard input.
#[must_use]
pub fn is_stdin(path: &Path) -> bool {
    path == Path::new(crate::files::STDIN)
}

/// The name diagnostics give a script read from standard input.
pub const STDIN_NAME: &str = "<stdin>";

/// The script at `path`, or standard input for `-`.
///
/// # Errors
/// [`LoadFailure::Usage`] after printing why it cannot be read.
pub fn read_script(path: &Path) -> Result<String, LoadFailure> {
    let read = if is_stdin(path) {
        crate::files::read_stdin_source()
    } else {
        readable(path)?;
        crate::files::read_source(path)
    };
    read.map_err(|e| {
        let name = if is_stdin(path) {
            "standard input".to_string()
        } else {
            format!("`{}`", path.display())
        };
        eprintln!("error: cannot read {name}: {e}");
        LoadFailure::Usage
    })
}

fn readable(path: &Path) -> Result<(), LoadFailure> {
    crate::script::check_regular_file(path).map_err(|e| {
        eprintln!("error: {e}");
        LoadFailure::Usage
    })
}

/// Checks and evaluates the script at `path` ([`crate::script::load_file`], standard input
/// for `-`), printing its diagnostics; `fps` overrides the animations' sampling rate;
/// `command` names the command in messages. Every file read is recorded in `loader`'s
/// inputs, the script included.
///
/// # Errors
/// [`LoadFailure`] after printing why.
pub fn load_model(
    path: &Path,
    command: &str,
    fps: Option<f64>,
    args: &[(String, String)],
    loader: &crate::script::ScriptLoader,
) -> Result<Model, LoadFailure> {
    let loaded = if is_stdin(path) {
        // `-`: a `.kin` script on standard input; imports resolve from the working folder.
        let src = read_script(path)?;
        let backend = crate::lang::eval::backend::CoreBackend::with_fps(fps);
        let loader = crate::script::ScriptLoader::default();
        crate::script::from_lang(lang::eval_source_with(STDIN_NAME, &src, &loader, &backend))
    } else {
        let runner = crate::script::Runner::with_stderr_echo();
        crate::script::load_file(path, command, fps, args, loader, &runner)
    };
    match loaded {
        Ok(loaded) => {
            print_diagnostics(&loaded.warnings);
            for finding in &loaded.gimbal {
                eprintln!("warning[kinema::gimbal_lock]: {}", finding.message());
            }
            Ok(loaded.model)
        }
        Err(e) => Err(print_load_error(&e)),
    }
}

/// Prints why a script gave no model; its [`LoadFailure`].
fn print_load_error(e: &LoadError) -> LoadFailure {
    match e {
        LoadError::Script(diags) => print_diagnostics(&diags.items),
        LoadError::Arg(e) | LoadError::Generator(e) => {
            eprint!("{}", e.render_plain(lang::RENDER_WIDTH));
        }
        LoadError::Unreadable { .. } | LoadError::Kind(_) => eprintln!("error: {e}"),
    }
    if e.is_usage() {
        LoadFailure::Usage
    } else {
        LoadFailure::Script
    }
}

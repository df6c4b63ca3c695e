//! `kinema render FILE [-o out.svg] [--pose P | --anim A --time T]`: loads the script into a
//! REPL session (whose loader then knows the inputs) and prints or writes what
//! [`crate::render::model_svg`] draws.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::files::FileKind;
use crate::render::{RenderChoice, model_svg};
use crate::repl::ReplState;

/// The SVG of `file` in the chosen pose, loaded into `state`.
///
/// # Errors
/// The exit code (1: errors in the script, 2: usage) and the text to print.
fn render_in(
    state: &mut ReplState,
    file: &Path,
    choice: &RenderChoice,
) -> Result<String, (u8, String)> {
    crate::files::accept(file, "render", &[FileKind::Script, FileKind::Generator])
        .map_err(|m| (EXIT_USAGE, format!("error: {m}\n")))?;
    state.load(file).map_err(|t| (EXIT_SCRIPT_ERROR, t))?;
    model_svg(state.model(), choice).map_err(|e| {
        let code = if e.is_unknown_name() {
            EXIT_USAGE
        } else {
            EXIT_SCRIPT_ERROR
        };
        (code, format!("error: {e}\n"))
    })
}

fn write_svg(path: &Path, text: &str) -> std::io::Result<()> {
    crate::export::write_atomic(path, text.as_bytes()).map_err(|e| match e {
        crate::export::ExportError::Io { source, .. } => source,
        other => std::io::Error::other(other.to_string()),
    })
}

/// Runs `kinema render`: writes the SVG to `out` (atomically, never over the script or
/// one of its inputs) or prints it; scripts may also read the `allowed` folders.
#[must_use]
pub fn run_render(
    file: &Path,
    out: Option<&PathBuf>,
    choice: &RenderChoice,
    allowed: Vec<PathBuf>,
) -> ExitCode {
    let mut state = ReplState::with_allowed(allowed);
    let text = match render_in(&mut state, file, choice) {
        Ok(text) => text,
        Err((code, text)) => {
            eprint!("{text}");
            return ExitCode::from(code);
        }
    };
    let Some(path) = out else {
        out!("{text}");
        return ExitCode::SUCCESS;
    };
    let written = state.check_writable(path, true).and_then(|()| {
        crate::files::output_kind(path, "render", FileKind::Svg)
            .map_err(|m| std::io::Error::new(std::io::ErrorKind::InvalidInput, m))?;
        write_svg(path, &text)
    });
    super::stdout::write_outcome(path, written, &format!("wrote {}", path.display()))
}

//! `kinema repl [FILE]` and `kinema render FILE [-o out.svg] [--pose P | --anim A --time T]`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::pose::Pose;
use crate::render::{RenderOptions, svg};
use crate::repl::ReplState;
use crate::repl::bake::blend;

/// Which pose `kinema render` draws.
#[derive(Debug, Clone, PartialEq)]
pub enum RenderChoice {
    /// The first skeleton at rest.
    Rest,
    /// A named pose.
    Pose(String),
    /// An animation at a time (seconds), interpolated between its baked frames.
    Anim(String, f64),
}

/// The SVG for `file` in the chosen pose.
///
/// # Errors
/// Rendered diagnostics (exit code 1) or a usage message (exit code 2).
pub fn render_file(file: &Path, choice: &RenderChoice) -> Result<String, (u8, String)> {
    render_in(&mut ReplState::new(), file, choice)
}

/// As [`render_file`], loading `file` into `state` (whose loader then knows the inputs).
///
/// # Errors
/// As [`render_file`].
pub fn render_in(
    state: &mut ReplState,
    file: &Path,
    choice: &RenderChoice,
) -> Result<String, (u8, String)> {
    state.load(file).map_err(|t| (EXIT_SCRIPT_ERROR, t))?;
    let model = state.model();
    let names = |v: Vec<&str>| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    let (skeleton, pose, title): (_, Pose, String) = match choice {
        RenderChoice::Rest => {
            let s = model.skeletons.first().ok_or((
                EXIT_SCRIPT_ERROR,
                "error: the script defines no skeleton\n".to_string(),
            ))?;
            (s, Pose::rest(s), format!("{}: rest", s.name()))
        }
        RenderChoice::Pose(name) => {
            let p = model.find_pose(name).ok_or_else(|| {
                (
                    EXIT_USAGE,
                    format!(
                        "error: no pose `{name}` (poses: {})\n",
                        names(model.poses.iter().map(|p| p.name.as_str()).collect())
                    ),
                )
            })?;
            let s = model.skeleton(p.skeleton).ok_or((
                EXIT_SCRIPT_ERROR,
                "error: the pose has no skeleton\n".to_string(),
            ))?;
            (s, p.pose.clone(), format!("{}: {name}", s.name()))
        }
        RenderChoice::Anim(name, t) => {
            let a = model.find_animation(name).ok_or_else(|| {
                (
                    EXIT_USAGE,
                    format!(
                        "error: no animation `{name}` (animations: {})\n",
                        names(model.animations.iter().map(|a| a.name.as_str()).collect())
                    ),
                )
            })?;
            let s = model.skeleton(a.skeleton).ok_or((
                EXIT_SCRIPT_ERROR,
                "error: the animation has no skeleton\n".to_string(),
            ))?;
            let pose = frame_at(&a.times, &a.frames, *t).ok_or((
                EXIT_SCRIPT_ERROR,
                format!("error: animation `{name}` has no frames\n"),
            ))?;
            (s, pose, format!("{}: {name} at {t}s", s.name()))
        }
    };
    Ok(svg(
        skeleton,
        &pose,
        &RenderOptions {
            title: Some(title),
            ..RenderOptions::default()
        },
    ))
}

/// The pose at `t` (clamped to the frames), interpolated between the two nearest frames.
fn frame_at(times: &[f64], frames: &[Pose], t: f64) -> Option<Pose> {
    let first = frames.first()?;
    let i = times.iter().position(|&x| x > t);
    match i {
        Some(0) => Some(first.clone()),
        None => frames.last().cloned(),
        Some(i) => {
            let (t0, t1) = (*times.get(i - 1)?, *times.get(i)?);
            let (a, b) = (frames.get(i - 1)?, frames.get(i)?);
            let u = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
            Some(blend(a, b, u))
        }
    }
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
    match render_in(&mut state, file, choice) {
        Ok(text) => match out {
            Some(path) => match state
                .check_writable(path, true)
                .and_then(|()| write_svg(path, &text))
            {
                Ok(()) => {
                    eprintln!("wrote {}", path.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: cannot write `{}`: {e}", path.display());
                    ExitCode::from(EXIT_USAGE)
                }
            },
            None => {
                out!("{text}");
                ExitCode::SUCCESS
            }
        },
        Err((code, text)) => {
            eprint!("{text}");
            ExitCode::from(code)
        }
    }
}

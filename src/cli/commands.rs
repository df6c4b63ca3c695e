//! `kinema check`, `eval`, `fmt` and `run`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::script::{ReadArgs, load_model, print_diagnostics};
use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::lang;
use crate::model::Model;

/// Arguments of `kinema check`.
#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// The script.
    pub file: PathBuf,
    /// Folders scripts may read besides their own.
    #[command(flatten)]
    pub read: ReadArgs,
}

/// Arguments of `kinema eval`.
#[derive(Debug, Clone, clap::Args)]
pub struct EvalArgs {
    /// The script.
    pub file: PathBuf,
    /// Print world-space results as JSON (the only output format).
    #[arg(long)]
    pub json: bool,
    /// Sampling rate of animations, frames per second (overrides the script's `fps`).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Add pin drift and IK goal error metrics.
    #[arg(long)]
    pub metrics: bool,
    /// Arguments for a Rhai generator: `--arg name=value` (repeatable).
    #[arg(long = "arg", value_parser = parse_key_value)]
    pub args: Vec<(String, String)>,
    /// Folders scripts may read besides their own.
    #[command(flatten)]
    pub read: ReadArgs,
}

/// Arguments of `kinema fmt`.
#[derive(Debug, Clone, clap::Args)]
pub struct FmtArgs {
    /// The script.
    pub file: PathBuf,
    /// Exit 1 (and print nothing) when the file is not formatted canonically.
    #[arg(long)]
    pub check: bool,
}

/// Arguments of `kinema run`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// The script (`.kin` or `.rhai`).
    pub file: PathBuf,
    /// Output file; the format follows the extension (`.glb`, `.gltf`, `.bvh`).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Export only this animation.
    #[arg(long)]
    pub anim: Option<String>,
    /// Export this pose as a static scene.
    #[arg(long)]
    pub pose: Option<String>,
    /// Bake animations at this rate (frames per second) into LINEAR keys.
    #[arg(long)]
    pub bake: Option<f64>,
    /// Sampling rate of animations, frames per second (overrides the script's `fps`).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Arguments for a Rhai generator: `--arg name=value` (repeatable).
    #[arg(long = "arg", value_parser = parse_key_value)]
    pub args: Vec<(String, String)>,
    /// Folders scripts may read besides their own.
    #[command(flatten)]
    pub read: ReadArgs,
    /// Keep running: rewrite OUT on every change of the script or a file it reads (`.kin`).
    #[arg(long, requires = "output")]
    pub watch: bool,
}

/// Parses `name=value`.
///
/// # Errors
/// A message when there is no `=` or the name is empty.
pub fn parse_key_value(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_string(), v.to_string())),
        _ => Err(format!("expected NAME=VALUE, got `{s}`")),
    }
}

fn valid_fps(fps: Option<f64>) -> Result<(), ExitCode> {
    match fps {
        Some(f) if !(f.is_finite() && f > 0.0 && f <= 10_000.0) => {
            eprintln!(
                "error: --fps must be a positive number of frames per second up to 10000, got {f}"
            );
            Err(ExitCode::from(EXIT_USAGE))
        }
        _ => Ok(()),
    }
}

/// `kinema check FILE`: diagnostics only.
#[must_use]
pub fn check(args: &CheckArgs) -> ExitCode {
    let path = &args.file;
    if path.extension().is_some_and(|e| e == "kin") {
        if !path.is_file() {
            let why = if path.exists() {
                "not a regular file"
            } else {
                "no such file"
            };
            eprintln!("error: cannot read `{}`: {why}", path.display());
            return ExitCode::from(EXIT_USAGE);
        }
        return match lang::check_file_with(path, &args.read.loader()) {
            Ok((_, warnings)) => {
                print_diagnostics(&warnings);
                eprintln!("{}: ok", path.display());
                ExitCode::SUCCESS
            }
            Err(diags) => {
                print_diagnostics(&diags.items);
                ExitCode::from(EXIT_SCRIPT_ERROR)
            }
        };
    }
    match load_model(path, None, &[], &args.read.loader()) {
        Ok(_) => {
            eprintln!("{}: ok", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => e.exit_code(),
    }
}

/// `kinema eval FILE --json [--fps N] [--metrics]`.
#[must_use]
pub fn eval(args: &EvalArgs) -> ExitCode {
    if let Err(code) = valid_fps(args.fps) {
        return code;
    }
    let model = match load_model(&args.file, args.fps, &args.args, &args.read.loader()) {
        Ok(m) => m,
        Err(e) => return e.exit_code(),
    };
    let doc = super::json::model_json(&model, args.metrics);
    match serde_json::to_string_pretty(&doc) {
        Ok(text) => {
            outln!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write JSON: {e}");
            ExitCode::from(EXIT_USAGE)
        }
    }
}

/// `kinema fmt FILE [--check]`.
#[must_use]
pub fn fmt(args: &FmtArgs) -> ExitCode {
    let src = match crate::files::read_source(&args.file) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: cannot read `{}`: {e}", args.file.display());
            return ExitCode::from(EXIT_USAGE);
        }
    };
    match lang::format_source(&src) {
        Ok(formatted) if args.check => {
            if formatted == src {
                ExitCode::SUCCESS
            } else {
                eprintln!(
                    "{}: not formatted (run `kinema fmt {}`)",
                    args.file.display(),
                    args.file.display()
                );
                ExitCode::from(EXIT_SCRIPT_ERROR)
            }
        }
        Ok(formatted) => {
            out!("{formatted}");
            ExitCode::SUCCESS
        }
        Err(diags) => {
            print_diagnostics(&diags.items);
            ExitCode::from(EXIT_SCRIPT_ERROR)
        }
    }
}

/// A one-screen summary of a model.
#[must_use]
pub fn summary(model: &Model) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    for s in &model.skeletons {
        let _ = writeln!(
            out,
            "skeleton {}: {} joints, {} effectors, {} DOF",
            s.name(),
            s.len(),
            s.effectors().len(),
            s.q_len()
        );
    }
    for p in &model.poses {
        let skel = model.skeleton(p.skeleton).map_or("?", |s| s.name());
        match &p.solve {
            Some(r) => {
                let _ = writeln!(
                    out,
                    "pose {} on {skel}: solved by {} ({}, {} iterations, error {:.2e} m)",
                    p.name,
                    r.method,
                    if r.converged {
                        "converged"
                    } else {
                        "not converged"
                    },
                    r.iterations,
                    r.position_error
                );
            }
            None => {
                let _ = writeln!(out, "pose {} on {skel}", p.name);
            }
        }
    }
    for a in &model.animations {
        let skel = model.skeleton(a.skeleton).map_or("?", |s| s.name());
        let dur = a.times.last().copied().unwrap_or(0.0) - a.times.first().copied().unwrap_or(0.0);
        let _ = writeln!(
            out,
            "animation {} on {skel}: {:.3} s, {} frames at {} fps",
            a.name,
            dur,
            a.frames.len(),
            a.fps
        );
        for p in &a.pins {
            let _ = writeln!(
                out,
                "  pin {} {:.3}..{:.3} s: drift {:.2e} m (without the pin {:.2e} m)",
                p.effector, p.range[0], p.range[1], p.drift_max, p.drift_max_without
            );
        }
    }
    out
}

/// `kinema run FILE [-o OUT]`: evaluate, print a summary, write OUT.
#[must_use]
pub fn run(args: &RunArgs) -> ExitCode {
    if let Err(code) = valid_fps(args.fps).and(valid_fps(args.bake)) {
        return code;
    }
    if args.watch {
        return super::preview_cmd::run_watch(args, &export_options(args));
    }
    let loader = args.read.loader();
    let model = match load_model(&args.file, args.fps, &args.args, &loader) {
        Ok(m) => m,
        Err(e) => return e.exit_code(),
    };
    out!("{}", summary(&model));
    if let Some(out) = &args.output {
        if let Err(e) = loader.inputs().check_writable(out) {
            eprintln!("error: cannot write `{}`: {e}", out.display());
            return ExitCode::from(EXIT_USAGE);
        }
        return write_output(&model, out, args);
    }
    ExitCode::SUCCESS
}

/// The export options `run` takes from its flags.
fn export_options(args: &RunArgs) -> crate::export::ExportOptions {
    crate::export::ExportOptions {
        animation: args.anim.clone(),
        pose: args.pose.clone(),
        bake_fps: args.bake,
        ..crate::export::ExportOptions::default()
    }
}

fn write_output(model: &Model, out: &Path, args: &RunArgs) -> ExitCode {
    match crate::export::write_model(model, out, &export_options(args)) {
        Ok(()) => {
            outln!("wrote {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write `{}`: {e}", out.display());
            ExitCode::from(EXIT_USAGE)
        }
    }
}

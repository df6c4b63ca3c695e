//! `kinema check`, `eval`, `fmt` and `run`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::script::{
    MessageFormat, ReadArgs, load_model, print_diagnostics, print_ok, set_message_format,
};
use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::lang;
use crate::model::Model;

/// Arguments of `kinema check`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    after_help = "Example: kinema check scripts/arm.kin   (or `- < arm.kin` for standard input)"
)]
pub struct CheckArgs {
    /// The script (`.kin` or `.rhai`; `-` reads a `.kin` script from standard input).
    pub file: PathBuf,
    /// How diagnostics are printed: `human` or `json` (one object a line on stderr).
    #[arg(long, value_enum, default_value_t = MessageFormat::Human)]
    pub message_format: MessageFormat,
    /// Folders scripts may read besides their own.
    #[command(flatten)]
    pub read: ReadArgs,
}

/// Arguments of `kinema eval`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "Example: kinema eval scripts/arm.kin --json | jq '.poses[0]'")]
pub struct EvalArgs {
    /// The script (`.kin` or `.rhai`; `-` reads a `.kin` script from standard input).
    pub file: PathBuf,
    /// How diagnostics are printed: `human` or `json` (one object a line on stderr).
    #[arg(long, value_enum, default_value_t = MessageFormat::Human)]
    pub message_format: MessageFormat,
    /// Print world-space results as JSON (without it: a readable summary of the same).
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
#[command(
    after_help = "Example: kinema fmt --write scripts/arm.kin   (`kinema fmt --check` in CI)"
)]
pub struct FmtArgs {
    /// The script (`-` reads it from standard input and prints the result).
    pub file: PathBuf,
    /// Exit 1 (and print nothing) when the file is not formatted canonically.
    #[arg(long, conflicts_with = "write")]
    pub check: bool,
    /// Rewrite the file in place (atomically) instead of printing it.
    #[arg(short, long)]
    pub write: bool,
}

/// Arguments of `kinema run`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "Example: kinema run scripts/walk.kin -o walk.glb --bake 30")]
pub struct RunArgs {
    /// The script (`.kin` or `.rhai`; `-` reads a `.kin` script from standard input).
    pub file: PathBuf,
    /// How diagnostics are printed: `human` or `json` (one object a line on stderr).
    #[arg(long = crate::batch::FLAG_MESSAGE_FORMAT, value_enum, default_value_t = MessageFormat::Human)]
    pub message_format: MessageFormat,
    /// Output file; the format follows the extension (`.glb`, `.gltf`, `.bvh`).
    #[arg(short, long = crate::batch::FLAG_OUTPUT)]
    pub output: Option<PathBuf>,
    /// Export only this animation.
    #[arg(long = crate::export::FLAG_ANIM, value_name = "NAME")]
    pub anim: Option<String>,
    /// Export this pose as a static scene.
    #[arg(long = crate::export::FLAG_POSE, value_name = "NAME")]
    pub pose: Option<String>,
    /// Bake animations at this rate (frames per second) into LINEAR keys.
    #[arg(long = crate::export::FLAG_BAKE, value_name = "FPS")]
    pub bake: Option<f64>,
    /// Sampling rate of animations, frames per second (overrides the script's `fps`).
    #[arg(long = crate::batch::FLAG_FPS)]
    pub fps: Option<f64>,
    /// Arguments for a Rhai generator: `--arg name=value` (repeatable).
    #[arg(long = crate::batch::FLAG_ARG, value_parser = parse_key_value)]
    pub args: Vec<(String, String)>,
    /// Folders scripts may read besides their own.
    #[command(flatten)]
    pub read: ReadArgs,
    /// Keep running: rewrite OUT on every change of the script or a file it reads (`.kin`).
    #[arg(long = crate::batch::FLAG_WATCH, requires = "output")]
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
        Some(f) if !crate::export::fps_fits(f) => {
            eprintln!(
                "error: --fps and --bake take a positive number of frames per second from {} to {}, got {f}",
                crate::export::MIN_FPS,
                crate::export::MAX_FPS
            );
            Err(ExitCode::from(EXIT_USAGE))
        }
        _ => Ok(()),
    }
}

/// `kinema check FILE`: diagnostics only; the script is evaluated (solves run, animations
/// bake) but nothing is written.
#[must_use]
pub fn check(args: &CheckArgs) -> ExitCode {
    set_message_format(args.message_format);
    let path = &args.file;
    // Checking evaluates too (solves and bakes, nothing written), so that what `check`
    // accepts runs: a solver that cannot take a chain is only known when it is asked.
    match load_model(path, "check", None, &[], &args.read.loader()) {
        Ok(_) => {
            if super::script::is_stdin(path) {
                print_ok(Path::new(super::script::STDIN_NAME));
            } else {
                print_ok(path);
            }
            ExitCode::SUCCESS
        }
        Err(e) => e.exit_code(),
    }
}

/// `kinema eval FILE --json [--fps N] [--metrics]`.
#[must_use]
pub fn eval(args: &EvalArgs) -> ExitCode {
    set_message_format(args.message_format);
    if let Err(code) = valid_fps(args.fps) {
        return code;
    }
    let model = match load_model(
        &args.file,
        "eval",
        args.fps,
        &args.args,
        &args.read.loader(),
    ) {
        Ok(m) => m,
        Err(e) => return e.exit_code(),
    };
    if let Some(at) = crate::report::first_non_finite_world(&model) {
        eprintln!(
            "error: {at}: its world position or rotation is not a finite number (the offsets \
             and coordinates up the chain add up past 1.8e308); nothing was printed"
        );
        return ExitCode::from(EXIT_SCRIPT_ERROR);
    }
    if !args.json {
        out!("{}", crate::report::eval_text(&model, args.metrics));
        return ExitCode::SUCCESS;
    }
    let doc = crate::report::model_json(&model, args.metrics);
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

/// `kinema fmt FILE [--check | --write]`.
#[must_use]
pub fn fmt(args: &FmtArgs) -> ExitCode {
    let stdin = super::script::is_stdin(&args.file);
    if stdin && args.write {
        eprintln!("error: `--write` needs a file; `kinema fmt -` prints the formatted script");
        return ExitCode::from(EXIT_USAGE);
    }
    if !stdin
        && let Err(message) =
            crate::files::accept(&args.file, "fmt", &[crate::files::FileKind::Script])
    {
        eprintln!("error: {message}");
        return ExitCode::from(EXIT_USAGE);
    }
    let Ok(src) = super::script::read_script(&args.file) else {
        return ExitCode::from(EXIT_USAGE);
    };
    match lang::format_source(&src) {
        Ok(formatted) if args.check => check_formatted(args, stdin, formatted == src),
        Ok(formatted) if args.write => write_formatted(&args.file, &src, &formatted),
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

/// `kinema fmt --check`: exit 1, saying how to fix it, when the text is not canonical.
fn check_formatted(args: &FmtArgs, stdin: bool, canonical: bool) -> ExitCode {
    if canonical {
        return ExitCode::SUCCESS;
    }
    let name = args.file.display();
    let fix = if stdin {
        "kinema fmt - prints it formatted".to_string()
    } else {
        format!("run `kinema fmt --write {name}` to format it")
    };
    eprintln!("{name}: not formatted ({fix})");
    ExitCode::from(EXIT_SCRIPT_ERROR)
}

/// `kinema fmt --write`: rewrites `file` atomically unless it is already canonical.
fn write_formatted(file: &Path, src: &str, formatted: &str) -> ExitCode {
    if formatted == src {
        eprintln!("{}: already formatted", file.display());
        return ExitCode::SUCCESS;
    }
    let written = crate::export::write_atomic(file, formatted.as_bytes());
    super::stdout::write_outcome(file, written, &format!("{}: formatted", file.display()))
}

/// `kinema run FILE [-o OUT]`: evaluate, print a summary, write OUT.
#[must_use]
pub fn run(args: &RunArgs) -> ExitCode {
    set_message_format(args.message_format);
    if let Err(code) = valid_fps(args.fps).and(valid_fps(args.bake)) {
        return code;
    }
    if args.watch {
        return super::preview_cmd::run_watch(args, &export_options(args));
    }
    let loader = args.read.loader();
    let model = match load_model(&args.file, "run", args.fps, &args.args, &loader) {
        Ok(m) => m,
        Err(e) => return e.exit_code(),
    };
    out!("{}", crate::report::summary(&model));
    if let Some(out) = &args.output {
        if let Err(e) = loader.inputs().check_writable(out) {
            eprintln!("error: cannot write `{}`: {e}", out.display());
            return ExitCode::from(EXIT_USAGE);
        }
        return write_output(&model, out, args);
    }
    eprintln!(
        "nothing was written: add `-o FILE` to export (`kinema run {} -o out.glb`; .glb, .gltf or .bvh)",
        args.file.display()
    );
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
    match crate::export::export_model(model, out, &export_options(args)) {
        Ok(written) => {
            outln!("{written}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write `{}`: {e}", out.display());
            ExitCode::from(if e.blames_input() {
                EXIT_SCRIPT_ERROR
            } else {
                EXIT_USAGE
            })
        }
    }
}

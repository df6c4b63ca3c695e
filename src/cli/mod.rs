//! The command-line interface: argument parsing (clap) and one file per subcommand, each
//! mapping its arguments to a library call, its messages and an exit code. The work is in
//! the library ([`crate::report`], [`crate::render::model_svg`], [`crate::script::load_file`],
//! [`crate::import`], ...); `tests/tidy.rs` holds these files to that (no kinematics, no long
//! functions, no behaviour for library types).
//!
//! Exit codes: 0 success, 1 errors in a script or input file, 2 usage or I/O errors.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[macro_use]
mod stdout;
mod batch_cmd;
mod cleanup;
mod commands;
pub mod ik_bench;
pub mod import;
mod motion_in;
mod preview_cmd;
mod render_cmd;
mod retarget_cmd;
mod script;

/// Kinema: skeletons, poses, inverse kinematics and keyframe animation from text scripts.
#[derive(Debug, Parser)]
#[command(
    name = "kinema",
    version,
    about,
    long_about = None,
    after_help = "Example: kinema run scripts/walk.kin -o walk.glb   (`kinema repl scripts/arm.kin` to try things)"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Frame budget: the most joint-frames (frames times joints) one sampling may produce
    /// (default 10000000). Checked before anything is allocated, in every command.
    #[arg(long, global = true, value_name = "N",
          value_parser = clap::value_parser!(u64).range(1..))]
    max_frames: Option<u64>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Checks a script (evaluating its solves and animations, writing nothing) and prints its diagnostics.
    Check(commands::CheckArgs),
    /// Evaluates a script and prints world-space results as JSON.
    Eval(commands::EvalArgs),
    /// Prints a script in canonical form (or checks that it is).
    Fmt(commands::FmtArgs),
    /// Evaluates a script, prints a summary and writes an output file.
    Run(commands::RunArgs),
    /// Reads a glTF (.glb, .gltf) or BVH file and writes its skeletons and animations as a `.kin` script.
    Import(import::ImportArgs),
    /// Finds foot contacts in a motion, pins them, solves and writes the cleaned motion, with the foot skate before and after.
    Cleanup(cleanup::CleanupArgs),
    /// Moves a motion (.bvh, .glb, .gltf) onto the skeleton of a script, feet re-pinned, and writes it.
    Retarget(retarget_cmd::RetargetArgs),
    /// Runs IK solvers on an `ik-cases/1` file and prints success and speed per set.
    IkBench(ik_bench::IkBenchArgs),
    /// Serves a live preview of a script in the browser, reloaded on every save.
    Preview(preview_cmd::PreviewArgs),
    /// Runs the language server (LSP over stdin and stdout) for editors.
    #[command(
        after_help = "Example: kinema lsp   (editors start it: editors/vscode/, editors/nvim.lua)"
    )]
    Lsp,
    /// Runs a jobs file's inputs on every core (or one shard of them), with progress and a report.
    Batch(batch_cmd::BatchArgs),
    /// Opens the interactive REPL, loading FILE first when given.
    #[command(after_help = "Example: kinema repl scripts/arm.kin   (then `:help`)")]
    Repl {
        /// A `.kin` script to load.
        file: Option<std::path::PathBuf>,
        /// Folders scripts may read besides their own.
        #[command(flatten)]
        read: script::ReadArgs,
    },
    /// Draws a skeleton as SVG: front, side and top views.
    #[command(after_help = "Example: kinema render scripts/arm.kin --pose reach -o reach.svg")]
    Render {
        /// The `.kin` script.
        file: std::path::PathBuf,
        /// Output file (default: standard output).
        #[arg(short, long)]
        output: Option<std::path::PathBuf>,
        /// A named pose (default: the first skeleton at rest).
        #[arg(long, conflicts_with = "anim")]
        pose: Option<String>,
        /// An animation, drawn at `--time`.
        #[arg(long, requires = "time")]
        anim: Option<String>,
        /// Time in seconds for `--anim`.
        #[arg(long, requires = "anim")]
        time: Option<f64>,
        /// Folders scripts may read besides their own.
        #[command(flatten)]
        read: script::ReadArgs,
    },
}

/// Exit code for errors in a script or an input file.
pub const EXIT_SCRIPT_ERROR: u8 = 1;
/// Exit code for usage and I/O errors.
pub const EXIT_USAGE: u8 = 2;

/// Parses the process arguments and runs the command.
#[must_use]
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { EXIT_USAGE } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    if let Some(n) = cli.max_frames {
        crate::anim::set_max_joint_frames(n);
    }
    match cli.command {
        Command::Check(args) => commands::check(&args),
        Command::Eval(args) => commands::eval(&args),
        Command::Fmt(args) => commands::fmt(&args),
        Command::Run(args) => commands::run(&args),
        Command::Preview(args) => preview_cmd::preview(&args),
        Command::Lsp => crate::lsp::run_stdio(),
        Command::IkBench(args) => ik_bench::run(&args),
        Command::Import(args) => import::import(&args),
        Command::Cleanup(args) => cleanup::cleanup(&args),
        Command::Retarget(args) => retarget_cmd::retarget_cmd(&args),
        Command::Batch(args) => batch_cmd::batch(&args),
        Command::Repl { file, read } => {
            crate::repl::run_interactive(file.as_deref(), read.folders())
        }
        Command::Render {
            file,
            output,
            pose,
            anim,
            time,
            read,
        } => {
            if let Some(t) = time.filter(|t| !t.is_finite()) {
                eprintln!("error: --time must be a finite number of seconds, got {t}");
                return ExitCode::from(EXIT_USAGE);
            }
            let choice = match (pose, anim, time) {
                (Some(p), _, _) => crate::render::RenderChoice::Pose(p),
                (None, Some(a), Some(t)) => crate::render::RenderChoice::Anim(a, t),
                _ => crate::render::RenderChoice::Rest,
            };
            render_cmd::run_render(&file, output.as_ref(), &choice, read.folders())
        }
    }
}

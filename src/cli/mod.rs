//! The command-line interface: argument parsing (clap) and one file per subcommand.
//!
//! Exit codes: 0 success, 1 errors in a script or input file, 2 usage or I/O errors.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod commands;
pub mod ik_bench;
pub mod json;
mod script;

/// Kinema: skeletons, poses, inverse kinematics and keyframe animation from text scripts.
#[derive(Debug, Parser)]
#[command(name = "kinema", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Checks a script and prints its diagnostics.
    Check(commands::CheckArgs),
    /// Evaluates a script and prints world-space results as JSON.
    Eval(commands::EvalArgs),
    /// Prints a script in canonical form (or checks that it is).
    Fmt(commands::FmtArgs),
    /// Evaluates a script, prints a summary and writes an output file.
    Run(commands::RunArgs),
    /// Runs IK solvers on an `ik-cases/1` file and prints success and speed per set.
    IkBench(ik_bench::IkBenchArgs),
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
    match cli.command {
        Command::Check(args) => commands::check(&args),
        Command::Eval(args) => commands::eval(&args),
        Command::Fmt(args) => commands::fmt(&args),
        Command::Run(args) => commands::run(&args),
        Command::IkBench(args) => ik_bench::run(&args),
    }
}

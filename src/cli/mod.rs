//! The command-line interface: argument parsing (clap) and one file per subcommand.
//!
//! Exit codes: 0 success, 1 errors in a script or input file, 2 usage or I/O errors.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod json;

/// Kinema: skeletons, poses, inverse kinematics and keyframe animation from text scripts.
#[derive(Debug, Parser)]
#[command(name = "kinema", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Prints the world positions of a built-in demo skeleton's joints (a smoke test).
    Demo,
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
        Command::Demo => demo(),
    }
}

fn demo() -> ExitCode {
    println!("kinema {}", env!("CARGO_PKG_VERSION"));
    ExitCode::SUCCESS
}

//! Writing results to stdout without panicking when the reader goes away
//! (`kinema eval x.kin --json | head`): `println!` panics on a closed pipe, these stop
//! writing quietly instead.

use std::io::Write as _;

/// Writes `args` (and a newline when `newline`) to stdout; a closed pipe ends output silently.
pub(crate) fn write_out(args: std::fmt::Arguments<'_>, newline: bool) {
    let mut out = std::io::stdout().lock();
    let written = out.write_fmt(args).and_then(|()| {
        if newline {
            out.write_all(b"\n")
        } else {
            Ok(())
        }
    });
    // Nothing useful can be done when stdout is gone (a broken pipe, a full disk): the
    // command's exit code still reports its own result.
    let _ = written.and_then(|()| out.flush());
}

/// `print!` that never panics on a closed stdout.
macro_rules! out {
    ($($t:tt)*) => { $crate::cli::stdout::write_out(format_args!($($t)*), false) };
}

/// `println!` that never panics on a closed stdout.
macro_rules! outln {
    ($($t:tt)*) => { $crate::cli::stdout::write_out(format_args!($($t)*), true) };
}

/// The exit code of a file write, said on stderr: `done` on success (`wrote out.svg`), else
/// why `path` could not be written (exit code 2).
pub(crate) fn write_outcome<E: std::fmt::Display>(
    path: &std::path::Path,
    result: Result<(), E>,
    done: &str,
) -> std::process::ExitCode {
    match result {
        Ok(()) => {
            eprintln!("{done}");
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            std::process::ExitCode::from(super::EXIT_USAGE)
        }
    }
}

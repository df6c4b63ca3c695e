//! `kinema preview FILE` and `kinema run FILE -o OUT --watch`: argument checks and printing;
//! the work is in `crate::preview`.

use std::net::IpAddr;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::SystemTime;

use super::commands::RunArgs;
use super::script::{ReadArgs, print_diagnostics};
use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::export::ExportOptions;
use crate::preview::run_watch::clock;
use crate::preview::{Build, Preview, PreviewOptions, RebuildLine};

/// The port `kinema preview` listens on unless `--port` says otherwise.
pub const DEFAULT_PORT: u16 = 7878;

/// Arguments of `kinema preview`.
#[derive(Debug, Clone, clap::Args)]
pub struct PreviewArgs {
    /// The `.kin` script.
    pub file: PathBuf,
    /// The port to listen on; 0 picks a free one.
    #[arg(long, default_value_t = DEFAULT_PORT)]
    pub port: u16,
    /// The address to listen on (default 127.0.0.1, loopback only). Another address makes
    /// the page reachable from the network.
    #[arg(long)]
    pub host: Option<IpAddr>,
    /// Open the page in the default browser.
    #[arg(long)]
    pub open: bool,
    /// Sampling rate of animations, frames per second (overrides the script's `fps`).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Folders scripts may read besides their own.
    #[command(flatten)]
    pub read: ReadArgs,
}

/// Watching works on `.kin` scripts: they name every file they read.
fn watchable(path: &Path) -> Result<(), ExitCode> {
    if !path.is_file() {
        eprintln!("error: cannot read `{}`: no such file", path.display());
        return Err(ExitCode::from(EXIT_USAGE));
    }
    if path.extension().is_none_or(|e| e != "kin") {
        eprintln!(
            "error: `{}`: watching needs a `.kin` script\n  help: a `.kin` script can run a Rhai generator with `skeleton S = generate \"gen.rhai\"`",
            path.display()
        );
        return Err(ExitCode::from(EXIT_USAGE));
    }
    Ok(())
}

fn report_build(b: &Build) {
    let clock = clock(SystemTime::now());
    let ms = b.elapsed.as_secs_f64() * 1e3;
    print_diagnostics(&b.diagnostics);
    if let Some(e) = &b.export_error {
        eprintln!("error: cannot export: {e}");
    }
    if b.is_ok() {
        outln!("[{clock}] rebuilt in {ms:.1} ms");
    } else {
        outln!("[{clock}] script has errors ({ms:.1} ms): keeping the last good model");
    }
}

/// `kinema preview FILE [--port N] [--host H] [--open]`.
#[must_use]
pub fn preview(args: &PreviewArgs) -> ExitCode {
    if let Err(code) = watchable(&args.file) {
        return code;
    }
    let preview = match Preview::bind(PreviewOptions {
        script: args.file.clone(),
        host: args.host,
        port: args.port,
        fps: args.fps,
        allowed: args.read.folders(),
    }) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot listen on port {}: {e}", args.port);
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let url = match preview.url() {
        Ok(u) => u,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    outln!("preview of {} at {url}", args.file.display());
    if args.open
        && let Err(e) = crate::preview::open_in_browser(&url)
    {
        eprintln!("warning: {e}; open {url} yourself");
    }
    match preview.run(&mut |b| report_build(b)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_USAGE)
        }
    }
}

/// `kinema run FILE -o OUT --watch`.
#[must_use]
pub fn run_watch(args: &RunArgs, options: &ExportOptions) -> ExitCode {
    if let Err(code) = watchable(&args.file) {
        return code;
    }
    let Some(out) = &args.output else {
        eprintln!("error: --watch needs -o OUT");
        return ExitCode::from(EXIT_USAGE);
    };
    let mut report = |line: RebuildLine<'_>| match line {
        RebuildLine::Wrote {
            clock,
            out,
            elapsed,
            warnings,
        } => {
            print_diagnostics(warnings);
            outln!(
                "[{clock}] wrote {} in {:.1} ms",
                out.display(),
                elapsed.as_secs_f64() * 1e3
            );
        }
        RebuildLine::Kept {
            clock,
            out,
            diagnostics,
            error,
        } => {
            print_diagnostics(diagnostics);
            if let Some(e) = error {
                eprintln!("error: {e}");
            }
            outln!("[{clock}] errors: kept {}", out.display());
        }
    };
    match crate::preview::run_watch(
        &args.file,
        out,
        args.fps,
        options,
        &args.read.folders(),
        &mut report,
    ) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: cannot watch `{}`: {e}", args.file.display());
            ExitCode::from(EXIT_SCRIPT_ERROR)
        }
    }
}

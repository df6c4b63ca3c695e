//! `kinema ik-bench CASES.json`: the arguments, one call into [`crate::ik::cases`] (which
//! reads, runs, judges and reports), and the exit code.

use std::path::PathBuf;
use std::process::ExitCode;

use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::ik::Method;
use crate::ik::cases::{self, CasesError, CasesFile, MAX_REPEAT};

/// Arguments of `kinema ik-bench`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    after_help = "Every goal is solved to 0.9 of the file's success tolerances (position and \
orientation), so that a solve that stops meets the criterion, which is judged with `<`; the \
table's `solved to:` line says what was asked.\n\n\
Example: kinema ik-bench cases.json --methods dls,ccd --param dls.max_step=0.2"
)]
pub struct IkBenchArgs {
    /// The cases file (format `ik-cases/1`, see docs/ik-cases.md).
    pub cases: PathBuf,
    /// Comma-separated methods to run (default: all). One of: dls, dls-fixed, jt, pinv,
    /// wpinv, ccd, fabrik, two-bone.
    #[arg(long, value_delimiter = ',')]
    pub methods: Option<Vec<String>>,
    /// Print the results as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write the per-case results file (docs/ik-cases.md) for the `--method` solver.
    #[arg(long)]
    pub raw: Option<PathBuf>,
    /// The method whose per-case results `--raw` writes (default: dls).
    #[arg(long)]
    pub method: Option<String>,
    /// A solver parameter from the table of docs/language.md ("IK methods and their
    /// parameters"), in SI units (m, rad) or as a direction `(x, y, z)`; repeatable, or
    /// comma-separated. `METHOD.NAME=VALUE` sets it for one method (which must run);
    /// `NAME=VALUE` for every method run, refused unless each of them has it. `tolerance`
    /// replaces 0.9 of the criterion as the goals' position tolerance; `max_iters` is
    /// refused (the budget is the file's `max_iterations`, which the judge counts). The
    /// task-priority solver of multi-goal sets takes none.
    #[arg(long = "param", value_name = "[METHOD.]NAME=VALUE")]
    pub param: Vec<String>,
    /// Solve every case this many times (from the same start; the solvers are
    /// deterministic) and record the median time, to filter out a loaded machine's noise
    /// (1 to 10000).
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
}

/// Runs `kinema ik-bench`.
#[must_use]
pub fn run(args: &IkBenchArgs) -> ExitCode {
    match run_inner(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(code)
        }
    }
}

fn method_named(name: &str) -> Result<Method, (u8, String)> {
    Method::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        (
            EXIT_USAGE,
            format!(
                "unknown method `{name}`; expected one of {}",
                names.join(", ")
            ),
        )
    })
}

/// The methods to show and the one `--raw` writes, after checking `--repeat`.
fn methods_of(args: &IkBenchArgs) -> Result<(Vec<Method>, Method), (u8, String)> {
    if !(1..=MAX_REPEAT).contains(&args.repeat) {
        return Err((
            EXIT_USAGE,
            format!(
                "--repeat must be 1 to {MAX_REPEAT} (solves per case), got {}",
                args.repeat
            ),
        ));
    }
    let methods: Vec<Method> = match &args.methods {
        Some(list) => list
            .iter()
            .map(|s| s.trim())
            .filter(|s| !s.is_empty())
            .map(method_named)
            .collect::<Result<_, _>>()?,
        None => Method::ALL.to_vec(),
    };
    let raw_method = method_named(args.method.as_deref().unwrap_or("dls"))?;
    Ok((methods, raw_method))
}

/// The exit code and message of a cases file that cannot be read or is invalid.
fn input(e: CasesError) -> (u8, String) {
    match e {
        CasesError::Read { .. } => (EXIT_USAGE, e.to_string()),
        CasesError::Invalid(_) => (EXIT_SCRIPT_ERROR, e.to_string()),
    }
}

fn run_inner(args: &IkBenchArgs) -> Result<(), (u8, String)> {
    let (methods, raw_method) = methods_of(args)?;
    let mut run_methods = methods.clone();
    if args.raw.is_some() && !run_methods.contains(&raw_method) {
        run_methods.push(raw_method);
    }
    let configs = cases::method_configs(&run_methods, &args.param).map_err(|e| (EXIT_USAGE, e))?;
    let file = CasesFile::load(&args.cases).map_err(input)?;
    if let Some(raw) = &args.raw {
        let inputs = crate::files::Inputs::new();
        inputs.record_path(&args.cases);
        inputs
            .check_writable(raw)
            .map_err(|e| (EXIT_USAGE, format!("cannot write `{}`: {e}", raw.display())))?;
    }
    let results = cases::run_configs(&file, &configs, args.repeat).map_err(input)?;
    let shown: Vec<&cases::SetResult> = results
        .iter()
        .filter(|r| methods.contains(&r.method))
        .collect();
    if args.json {
        let text = serde_json::to_string_pretty(&cases::report::summary(&shown))
            .map_err(|e| (EXIT_USAGE, e.to_string()))?;
        outln!("{text}");
    } else {
        out!(
            "{}",
            cases::report::table(&shown, &file.criterion(), args.repeat)
        );
    }
    match &args.raw {
        Some(path) => write_raw(
            path,
            &cases::report::raw(&results, raw_method, &file.criterion()),
        ),
        None => Ok(()),
    }
}

/// Writes the per-case results file atomically.
fn write_raw(path: &std::path::Path, doc: &serde_json::Value) -> Result<(), (u8, String)> {
    let text = serde_json::to_string_pretty(doc).map_err(|e| (EXIT_USAGE, e.to_string()))?;
    crate::export::write_atomic(path, text.as_bytes()).map_err(|e| {
        let why = match e {
            crate::export::ExportError::Io { source, .. } => source.to_string(),
            other => other.to_string(),
        };
        (
            EXIT_USAGE,
            format!("cannot write `{}`: {why}", path.display()),
        )
    })
}

//! `kinema batch JOBS.toml [-j N] [--report OUT.json] [--shard I/N] [--force]` and
//! `kinema batch --merge R1.json R2.json ..`: argument parsing and exit codes; the work is in
//! `crate::batch`.

use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::process::ExitCode;

use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::batch::{self, BatchOptions, ProgressMode, Shard};

/// Arguments of `kinema batch`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    after_help = "Example: kinema batch jobs.toml -j 8 --report report.json   (on a Slurm array: --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)"
)]
pub struct BatchArgs {
    /// The jobs file (TOML): `[[job]]` tables with `inputs`, `output` and `run = { .. }`.
    #[arg(required_unless_present = "merge", conflicts_with = "merge")]
    pub jobs_file: Option<PathBuf>,
    /// Worker threads (default: the available cores).
    #[arg(short = 'j', long = "jobs", value_name = "N",
          value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Write a JSON report (per job: input, output, status, time, frames, pins' drift).
    #[arg(long, value_name = "OUT.json")]
    pub report: Option<PathBuf>,
    /// Run only the I-th of N slices of the job list (I from 0), e.g. a job array's task.
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Redo every job, even when its output is newer than its input and the jobs file.
    #[arg(long)]
    pub force: bool,
    /// Merge shards' reports into one (written to `--report`, else printed).
    #[arg(long, value_name = "REPORT", num_args = 1..)]
    pub merge: Vec<PathBuf>,
}

fn write_report(path: &std::path::Path, value: &serde_json::Value) -> Result<(), ExitCode> {
    let text = serde_json::to_string_pretty(value).map_err(|e| {
        eprintln!("error: cannot write the report: {e}");
        ExitCode::from(EXIT_USAGE)
    })?;
    crate::export::write_atomic(path, format!("{text}\n").as_bytes()).map_err(|e| {
        eprintln!("error: cannot write `{}`: {e}", path.display());
        ExitCode::from(EXIT_USAGE)
    })
}

/// The jobs file at `path`, read and planned, or the exit code after its errors.
fn planned(path: &std::path::Path) -> Result<(batch::JobsFile, Vec<batch::PlannedJob>), ExitCode> {
    let text = crate::files::read_source(path).map_err(|e| {
        eprintln!("error: cannot read `{}`: {e}", path.display());
        ExitCode::from(EXIT_USAGE)
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path.display().to_string();
    batch::read_jobs(&name, &text, dir)
        .and_then(|file| batch::plan(&file).map(|jobs| (file, jobs)))
        .map_err(|errors| {
            eprint!("{}", batch::render_all(&errors, crate::lang::RENDER_WIDTH));
            ExitCode::from(EXIT_SCRIPT_ERROR)
        })
}

/// `kinema batch`.
#[must_use]
pub fn batch(args: &BatchArgs) -> ExitCode {
    if !args.merge.is_empty() {
        return merge(args);
    }
    let Some(path) = &args.jobs_file else {
        eprintln!("error: name a jobs file (`kinema batch jobs.toml`) or `--merge` reports");
        return ExitCode::from(EXIT_USAGE);
    };
    let (file, jobs) = match planned(path) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let name = path.display().to_string();
    let options = BatchOptions {
        threads: args.threads.map(usize::from),
        shard: args.shard.unwrap_or(Shard::ALL),
        force: args.force,
        progress: if std::io::stderr().is_terminal() {
            ProgressMode::Bar
        } else {
            ProgressMode::Lines
        },
    };
    let run = match batch::run_batch(&file, path, &jobs, &options) {
        Ok(run) => run,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    if let Some(out) = &args.report
        && let Err(code) = write_report(out, &batch::report_json(&run, &name))
    {
        return code;
    }
    if run.failed() > 0 {
        ExitCode::from(EXIT_SCRIPT_ERROR)
    } else {
        ExitCode::SUCCESS
    }
}

/// The reports named by `--merge`, each with its path, or the exit code after the first
/// that cannot be read.
fn read_reports(paths: &[PathBuf]) -> Result<Vec<(String, serde_json::Value)>, ExitCode> {
    let mut reports = Vec::new();
    for path in paths {
        // Through the bounded reader as every other input: `--merge /dev/zero` read forever.
        let parsed = crate::files::read_bytes(path, crate::files::MAX_DATA_BYTES)
            .and_then(crate::files::utf8)
            .map_err(|e| e.to_string())
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).map_err(|e| e.to_string()));
        match parsed {
            Ok(v) => reports.push((path.display().to_string(), v)),
            Err(e) => {
                eprintln!("error: cannot read the report `{}`: {e}", path.display());
                return Err(ExitCode::from(EXIT_USAGE));
            }
        }
    }
    Ok(reports)
}

/// `kinema batch --merge R1 R2 ..`.
fn merge(args: &BatchArgs) -> ExitCode {
    let reports = match read_reports(&args.merge) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let merged = match batch::merge_reports(&reports) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let s = &merged["summary"];
    eprintln!(
        "merged {} reports: {} jobs of {}: {} ok, {} failed, {} skipped",
        reports.len(),
        merged["jobs"].as_array().map_or(0, Vec::len),
        merged["jobs_total"],
        s["ok"],
        s["failed"],
        s["skipped"]
    );
    let missing = merged["missing_shards"].as_array().map_or(0, Vec::len);
    if missing > 0 {
        eprintln!(
            "warning: shards {} have no report",
            merged["missing_shards"]
        );
    }
    match &args.report {
        Some(out) => {
            if let Err(code) = write_report(out, &merged) {
                return code;
            }
        }
        None => outln!(
            "{}",
            serde_json::to_string_pretty(&merged).unwrap_or_default()
        ),
    }
    if s["failed"].as_u64().unwrap_or(0) > 0 || missing > 0 {
        ExitCode::from(EXIT_SCRIPT_ERROR)
    } else {
        ExitCode::SUCCESS
    }
}

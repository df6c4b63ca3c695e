//! `kinema batch`: a jobs file's inputs processed on every core, and as the shards of a
//! cluster's job array (Slurm, Kubernetes indexed Jobs), with a report per run.
//!
//! | file | idea |
//! | --- | --- |
//! | `jobs_file.rs` | reading the TOML jobs file, every problem a spanned diagnostic |
//! | `kinds.rs` | the table of job kinds ([`JOB_KINDS`]): name, option table, action |
//! | `options.rs` | the one table of `kinema run`'s options ([`RUN_OPTIONS`]) |
//! | `run_job.rs` | the `run` job: evaluate and export, diagnostics collected |
//! | `pattern.rs` | output patterns (`out/{stem}.glb`) |
//! | `plan.rs` | the job list (globs expanded, outputs named) and shards `I/N` |
//! | `execute.rs` | the rayon pool, skipping up-to-date outputs, failures recorded |
//! | `progress.rs` | the progress bar or one line per job |
//! | `report.rs` | the JSON report and merging shards' reports |
//! | `diag.rs` | [`JobsFileError`] |
//!
//! A layer above the exporters and the script runner, below the CLI (which only parses the
//! arguments).

mod diag;
mod execute;
mod jobs_file;
mod kinds;
mod options;
mod pattern;
mod plan;
mod progress;
mod report;
mod run_job;

pub use diag::{JobsFileError, render_all};
pub use execute::{BatchOptions, BatchRun, JobRecord, JobStatus, run_batch};
pub use jobs_file::{JobSpec, JobsFile, read_jobs};
pub use kinds::{JOB_KINDS, JobAction, JobDone, JobFailure, JobKind, JobOutput, OptionValues};
pub use options::{
    DiagnosticFormat, FLAG_ALLOW_PATH, FLAG_ARG, FLAG_FPS, FLAG_MESSAGE_FORMAT, FLAG_OUTPUT,
    FLAG_WATCH, InBatch, OptionValue, RUN_OPTIONS, RunOption, RunSettings, run_option,
};
pub use pattern::PLACEHOLDERS;
pub use plan::{PlannedJob, Shard, plan};
pub use progress::{ProgressMode, job_line, summary};
pub use report::{REPORT_FORMAT, merge_reports, report_json};

//! Running the job list: a rayon pool of `-j` threads, each job's output written atomically,
//! up-to-date outputs skipped, a failing (even panicking) job recorded while the others go on.

use std::path::Path;
use std::time::{Instant, SystemTime};

use rayon::prelude::*;

use super::jobs_file::JobsFile;
use super::kinds::{JobAction, JobDone, JobFailure};
use super::plan::{PlannedJob, Shard};
use super::progress::{Progress, ProgressMode};

/// How a batch runs.
#[derive(Debug, Clone)]
pub struct BatchOptions {
    /// Worker threads (`-j`); `None`: the available cores.
    pub threads: Option<usize>,
    /// Which slice of the job list this process runs.
    pub shard: Shard,
    /// Redo outputs that are up to date.
    pub force: bool,
    /// A progress bar (a terminal), one line per job (a pipe, a log), or nothing.
    pub progress: ProgressMode,
}

/// What became of one job.
#[derive(Debug, Clone, PartialEq)]
pub enum JobStatus {
    /// Written.
    Done(JobDone),
    /// Its output was newer than its input and the jobs file.
    Skipped,
    /// Failed, with its diagnostics.
    Failed(JobFailure),
}

/// One job's record, for the log and the report.
#[derive(Debug, Clone, PartialEq)]
pub struct JobRecord {
    /// The job.
    pub planned: PlannedJob,
    /// Its kind's name.
    pub kind: &'static str,
    /// What happened.
    pub status: JobStatus,
    /// Wall-clock time it took, seconds.
    pub seconds: f64,
}

/// A finished batch (one shard of it).
#[derive(Debug, Clone, PartialEq)]
pub struct BatchRun {
    /// The shard run.
    pub shard: Shard,
    /// Jobs in the whole list (all shards).
    pub jobs_total: usize,
    /// This shard's jobs, in list order.
    pub records: Vec<JobRecord>,
    /// Threads used.
    pub threads: usize,
    /// Wall-clock time, seconds.
    pub seconds: f64,
}

impl BatchRun {
    /// Jobs that failed.
    #[must_use]
    pub fn failed(&self) -> usize {
        self.records
            .iter()
            .filter(|r| matches!(r.status, JobStatus::Failed(_)))
            .count()
    }
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// Whether `output` is newer than `input` and the jobs file (at `jobs_path`).
fn up_to_date(job: &PlannedJob, jobs_path: &Path) -> bool {
    let Some(out) = modified(&job.output) else {
        return false;
    };
    [job.input.as_path(), jobs_path]
        .iter()
        .all(|p| modified(p).is_some_and(|t| out > t))
}

fn run_one(action: &dyn JobAction, job: &PlannedJob) -> JobStatus {
    if let Some(parent) = job.output.parent()
        && !parent.as_os_str().is_empty()
        && let Err(e) = std::fs::create_dir_all(parent)
    {
        return JobStatus::Failed(JobFailure {
            status: 2,
            diagnostics: format!("error: cannot create `{}`: {e}\n", parent.display()),
        });
    }
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        action.run(&job.input, &job.output)
    }));
    match outcome {
        Ok(Ok(done)) => JobStatus::Done(done),
        Ok(Err(failure)) => JobStatus::Failed(failure),
        Err(_) => JobStatus::Failed(JobFailure {
            status: 101,
            diagnostics:
                "error: internal error: the job panicked (a bug: please report it with its input)\n"
                    .into(),
        }),
    }
}

/// Runs this shard of `jobs` (planned from `file`, read from `jobs_path`).
///
/// # Errors
/// A message when the thread pool cannot be made.
pub fn run_batch(
    file: &JobsFile,
    jobs_path: &Path,
    jobs: &[PlannedJob],
    options: &BatchOptions,
) -> Result<BatchRun, String> {
    let threads = options
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from))
        .max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("kinema-batch-{i}"))
        .build()
        .map_err(|e| format!("cannot start {threads} worker threads: {e}"))?;
    let actions: Vec<Box<dyn JobAction>> = file
        .jobs
        .iter()
        .map(|j| (j.kind.prepare)(&j.values))
        .collect();
    let kinds: Vec<&'static str> = file.jobs.iter().map(|j| j.kind.name).collect();
    let mine: Vec<&PlannedJob> = jobs.iter().filter(|j| options.shard.takes(j.id)).collect();
    let progress = Progress::new(mine.len(), options.progress);
    let started = Instant::now();
    let records: Vec<JobRecord> = pool.install(|| {
        mine.par_iter()
            .with_max_len(1)
            .map(|job| {
                let t0 = Instant::now();
                let status = if !options.force && up_to_date(job, jobs_path) {
                    JobStatus::Skipped
                } else {
                    match actions.get(job.job) {
                        Some(action) => run_one(action.as_ref(), job),
                        None => JobStatus::Failed(JobFailure {
                            status: 2,
                            diagnostics: "error: the job's table is missing\n".into(),
                        }),
                    }
                };
                let record = JobRecord {
                    planned: (*job).clone(),
                    kind: kinds.get(job.job).copied().unwrap_or("run"),
                    status,
                    seconds: t0.elapsed().as_secs_f64(),
                };
                progress.finish_job(&record);
                record
            })
            .collect()
    });
    let run = BatchRun {
        shard: options.shard,
        jobs_total: jobs.len(),
        records,
        threads,
        seconds: started.elapsed().as_secs_f64(),
    };
    progress.finish(&run);
    Ok(run)
}

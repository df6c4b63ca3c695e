//! Running the job list: a rayon pool of `-j` threads, each job's output written atomically,
//! up-to-date outputs skipped, a failing (even panicking) job recorded while the others go on.
//!
//! An atomic write ends by flushing the file to disk before renaming it into place
//! (`export/atomic.rs`), and that flush waits on the device: a 60 s walk's `.glb` spent some
//! 14 ms of its 85 ms job in `fsync` on the development machine. So a worker only stages
//! its job's output ([`crate::export::Staged`]: written beside the destination, nothing
//! replaced) and hands it to one of `-j` publishing threads, which flush and rename it and
//! only then count the job done; the worker computes the next job meanwhile. The publishing
//! threads use no CPU to speak of, a job's record still says whether its output was
//! published, and a run killed at any point leaves every destination whole (the old file
//! or the new one) and at most temporaries, removed by the next write once stale.

use std::path::Path;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Mutex, PoisonError};
use std::time::{Instant, SystemTime};

use rayon::prelude::*;

use super::jobs_file::JobsFile;
use super::kinds::{JobAction, JobDone, JobFailure, JobOutput};
use super::plan::{PlannedJob, Shard};
use super::progress::{Progress, ProgressMode};
use crate::export::Staged;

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

fn run_one(action: &dyn JobAction, job: &PlannedJob) -> (JobStatus, Option<Staged>) {
    if let Some(parent) = job.output.parent()
        && !parent.as_os_str().is_empty()
        && let Err(e) = std::fs::create_dir_all(parent)
    {
        let failure = JobFailure {
            status: 2,
            diagnostics: format!("error: cannot create `{}`: {e}\n", parent.display()),
        };
        return (JobStatus::Failed(failure), None);
    }
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        action.run(&job.input, &job.output)
    }));
    match outcome {
        Ok(Ok(JobOutput { done, staged })) => (JobStatus::Done(done), Some(staged)),
        Ok(Err(failure)) => (JobStatus::Failed(failure), None),
        Err(_) => {
            let failure = JobFailure {
                status: 101,
                diagnostics: "error: internal error: the job panicked (a bug: please report it with its input)\n"
                    .into(),
            };
            (JobStatus::Failed(failure), None)
        }
    }
}

/// A job the worker is through with, on its way to a publishing thread.
struct Finished {
    /// Its place in this shard's list.
    position: usize,
    record: JobRecord,
    /// Its output, to publish (`None`: skipped or failed).
    staged: Option<Staged>,
    started: Instant,
}

impl Finished {
    /// Publishes the output (a failure to do so fails the job, status 2 as any I/O error)
    /// and times the job from its start to its output's publication.
    fn publish(self) -> (usize, JobRecord) {
        let Self {
            position,
            mut record,
            staged,
            started,
        } = self;
        if let Some(staged) = staged
            && let Err(e) = staged.publish()
        {
            record.status = JobStatus::Failed(JobFailure {
                status: 2,
                diagnostics: format!(
                    "error: cannot write `{}`: {e}\n",
                    record.planned.output.display()
                ),
            });
        }
        record.seconds = started.elapsed().as_secs_f64();
        (position, record)
    }
}

/// The publishing threads' side: jobs from the workers, records out.
struct Publisher<'a> {
    queue: Mutex<Receiver<Finished>>,
    records: Mutex<Vec<(usize, JobRecord)>>,
    progress: &'a Progress,
}

impl Publisher<'_> {
    fn done(&self, finished: Finished) {
        let (position, record) = finished.publish();
        self.progress.finish_job(&record);
        self.records
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push((position, record));
    }

    /// One publishing thread: until every worker's sender is gone.
    fn serve(&self) {
        loop {
            let next = self
                .queue
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .recv();
            match next {
                Ok(finished) => self.done(finished),
                Err(_) => break,
            }
        }
    }
}

/// Hands `finished` to the publishing threads, or publishes it here when there are none.
fn hand_over(to: Option<&SyncSender<Finished>>, publisher: &Publisher<'_>, finished: Finished) {
    let Some(tx) = to else {
        return publisher.done(finished);
    };
    if let Err(std::sync::mpsc::SendError(finished)) = tx.send(finished) {
        publisher.done(finished);
    }
}

/// Runs the job at `position` of the shard with its kind's action (`actions`, `kinds`: one
/// per table of the file), or skips it when its outputs are up to date; the record's time is
/// set when it is published.
fn run_job(
    position: usize,
    job: &PlannedJob,
    jobs_path: &Path,
    options: &BatchOptions,
    actions: &[Box<dyn JobAction>],
    kinds: &[&'static str],
) -> Finished {
    let t0 = Instant::now();
    let (status, staged) = if !options.force && up_to_date(job, jobs_path) {
        (JobStatus::Skipped, None)
    } else {
        match actions.get(job.job) {
            Some(action) => run_one(action.as_ref(), job),
            None => (
                JobStatus::Failed(JobFailure {
                    status: 2,
                    diagnostics: "error: the job's table is missing\n".into(),
                }),
                None,
            ),
        }
    };
    let record = JobRecord {
        planned: job.clone(),
        kind: kinds.get(job.job).copied().unwrap_or("run"),
        status,
        seconds: 0.0,
    };
    Finished {
        position,
        record,
        staged,
        started: t0,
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
    let (tx, rx) = sync_channel::<Finished>(threads);
    let publisher = Publisher {
        queue: Mutex::new(rx),
        records: Mutex::new(Vec::with_capacity(mine.len())),
        progress: &progress,
    };
    std::thread::scope(|scope| {
        let publishing = (0..threads)
            .filter(|i| {
                std::thread::Builder::new()
                    .name(format!("kinema-publish-{i}"))
                    .spawn_scoped(scope, || publisher.serve())
                    .is_ok()
            })
            .count();
        // Without a publishing thread (the system refused them all), workers publish.
        let to = (publishing > 0).then_some(tx);
        pool.install(|| {
            mine.par_iter()
                .enumerate()
                .with_max_len(1)
                .for_each(|(position, job)| {
                    let finished = run_job(position, job, jobs_path, options, &actions, &kinds);
                    hand_over(to.as_ref(), &publisher, finished);
                });
        });
        // The last sender goes: each publishing thread ends once the queue is empty.
        drop(to);
    });
    let mut published = publisher
        .records
        .into_inner()
        .unwrap_or_else(PoisonError::into_inner);
    published.sort_by_key(|(position, _)| *position);
    let records: Vec<JobRecord> = published.into_iter().map(|(_, r)| r).collect();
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_that_cannot_be_published_fails_its_job() {
        let dir = tempfile::tempdir().unwrap();
        let output = dir.path().join("out.glb");
        // Staged while the name is free (staging refuses a folder up front), then taken.
        let staged = crate::export::Staged::one(&output, b"glb").unwrap();
        crate::export::block_renames_onto(&output);
        let planned = PlannedJob {
            id: 0,
            job: 0,
            input_rel: "in.kin".into(),
            input: dir.path().join("in.kin"),
            output_rel: "out.glb".into(),
            output: output.clone(),
        };
        let finished = Finished {
            position: 3,
            record: JobRecord {
                planned,
                kind: "run",
                status: JobStatus::Done(JobDone::default()),
                seconds: 0.0,
            },
            staged: Some(staged),
            started: Instant::now(),
        };
        let (position, record) = finished.publish();
        assert_eq!(position, 3);
        let JobStatus::Failed(failure) = record.status else {
            panic!("{:?}", record.status);
        };
        assert_eq!(failure.status, 2);
        assert!(
            failure.diagnostics.contains("cannot write"),
            "{}",
            failure.diagnostics
        );
    }
}

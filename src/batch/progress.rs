//! Progress of a batch: on a terminal an indicatif bar (jobs done, failed, skipped, ETA,
//! jobs and frames per second), elsewhere one line per job on stderr, so that a log of a
//! cluster task reads line by line. A failed job's diagnostics are printed in either case.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use super::execute::{BatchRun, JobRecord, JobStatus};

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgressMode {
    /// An indicatif bar on stderr (a terminal); failures and warnings printed above it.
    Bar,
    /// One line per job on stderr, and a summary line.
    Lines,
    /// Nothing (a library caller, a benchmark).
    Silent,
}

/// Counts and the bar, shared by the worker threads.
pub struct Progress {
    mode: ProgressMode,
    bar: Option<ProgressBar>,
    failed: AtomicUsize,
    skipped: AtomicUsize,
    frames: AtomicUsize,
    started: Instant,
}

/// The one line a job gets in a log.
#[must_use]
pub fn job_line(record: &JobRecord) -> String {
    let p = &record.planned;
    let (input, output) = (p.input_rel.display(), p.output_rel.display());
    match &record.status {
        JobStatus::Done(done) => format!(
            "ok      {input} -> {output} ({}, {:.2} s)",
            crate::plural::count(done.frames, "frame"),
            record.seconds
        ),
        JobStatus::Skipped => format!("skipped {input} -> {output} (up to date)"),
        JobStatus::Failed(f) => format!("FAILED  {input} -> {output} (exit status {})", f.status),
    }
}

impl Progress {
    /// Progress over `len` jobs, shown as `mode` says.
    #[must_use]
    pub fn new(len: usize, mode: ProgressMode) -> Self {
        let bar = (mode == ProgressMode::Bar).then(|| {
            let b = ProgressBar::new(len as u64);
            let style = ProgressStyle::with_template(
                "{elapsed_precise} {wide_bar} {pos}/{len} jobs, {per_sec}, ETA {eta} {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            b.set_style(style);
            b
        });
        Self {
            mode,
            bar,
            failed: AtomicUsize::new(0),
            skipped: AtomicUsize::new(0),
            frames: AtomicUsize::new(0),
            started: Instant::now(),
        }
    }

    /// Records a finished job: a line (or the bar's step), and a failure's diagnostics.
    pub fn finish_job(&self, record: &JobRecord) {
        match &record.status {
            JobStatus::Done(d) => {
                self.frames.fetch_add(d.frames, Ordering::Relaxed);
            }
            JobStatus::Skipped => {
                self.skipped.fetch_add(1, Ordering::Relaxed);
            }
            JobStatus::Failed(_) => {
                self.failed.fetch_add(1, Ordering::Relaxed);
            }
        }
        if self.mode == ProgressMode::Silent {
            return;
        }
        let mut text = job_line(record);
        if let JobStatus::Done(d) = &record.status
            && !d.warnings.is_empty()
        {
            text.push('\n');
            text.push_str(d.warnings.trim_end());
        }
        if let JobStatus::Failed(f) = &record.status {
            text.push('\n');
            text.push_str(f.diagnostics.trim_end());
        }
        match &self.bar {
            Some(bar) => {
                if text.contains('\n') {
                    bar.println(&text);
                }
                bar.set_message(self.counts());
                bar.inc(1);
            }
            None => eprintln!("{text}"),
        }
    }

    fn counts(&self) -> String {
        let secs = self.started.elapsed().as_secs_f64().max(1e-9);
        format!(
            "({} failed, {} skipped, {:.0} frames/s)",
            self.failed.load(Ordering::Relaxed),
            self.skipped.load(Ordering::Relaxed),
            self.frames.load(Ordering::Relaxed) as f64 / secs
        )
    }

    /// Ends the bar and prints the summary line.
    pub fn finish(&self, run: &BatchRun) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        if self.mode != ProgressMode::Silent {
            eprintln!("{}", summary(run));
        }
    }
}

/// `batch: 50 jobs (shard 0/1): 49 written, 1 failed, 0 skipped in 3.2 s ...`.
#[must_use]
pub fn summary(run: &BatchRun) -> String {
    let (mut done, mut skipped, mut failed, mut frames) = (0, 0, 0, 0);
    for r in &run.records {
        match &r.status {
            JobStatus::Done(d) => {
                done += 1;
                frames += d.frames;
            }
            JobStatus::Skipped => skipped += 1,
            JobStatus::Failed(_) => failed += 1,
        }
    }
    let secs = run.seconds.max(1e-9);
    format!(
        "batch: {} (shard {}/{} of {}): {done} written, {failed} failed, {skipped} skipped in {:.2} s on {} ({:.1} jobs/s, {:.0} frames/s)",
        crate::plural::count(run.records.len(), "job"),
        run.shard.index,
        run.shard.count,
        run.jobs_total,
        run.seconds,
        crate::plural::count(run.threads, "thread"),
        (done + failed) as f64 / secs,
        frames as f64 / secs
    )
}

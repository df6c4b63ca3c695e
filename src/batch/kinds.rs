//! The table of job kinds ([`JOB_KINDS`]): what a job can do with each input. A kind is its
//! name (the key of the job's table, `[job.run]`), its option table (the same table its CLI
//! command's flags are named from) and how it is prepared and run; adding a command to
//! `kinema batch` is one entry here.

use std::path::{Path, PathBuf};

use super::options::{DiagnosticFormat, RUN_OPTIONS, RunOption};

/// One option's value as the jobs file gave it, checked against its [`RunOption`].
#[derive(Debug, Clone, PartialEq)]
pub enum OptionSetting {
    /// A string.
    Text(String),
    /// A number (frames per second, checked positive and at most the export's maximum).
    Number(f64),
    /// A table of strings.
    NameValues(Vec<(String, String)>),
    /// Folders, resolved against the jobs file's folder.
    Folders(Vec<PathBuf>),
    /// A diagnostic format.
    Format(DiagnosticFormat),
    /// A boolean.
    Flag(bool),
}

/// The options one job set, by name (each name at most once: TOML refuses duplicates).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OptionValues {
    /// `(option name, value)`.
    pub values: Vec<(&'static str, OptionSetting)>,
}

impl OptionValues {
    fn get(&self, name: &str) -> Option<&OptionSetting> {
        self.values.iter().find(|(n, _)| *n == name).map(|(_, v)| v)
    }

    /// A string option.
    #[must_use]
    pub fn text(&self, name: &str) -> Option<String> {
        match self.get(name) {
            Some(OptionSetting::Text(s)) => Some(s.clone()),
            _ => None,
        }
    }

    /// A number option.
    #[must_use]
    pub fn number(&self, name: &str) -> Option<f64> {
        match self.get(name) {
            Some(OptionSetting::Number(x)) => Some(*x),
            _ => None,
        }
    }

    /// A table-of-strings option (empty when unset).
    #[must_use]
    pub fn name_values(&self, name: &str) -> Vec<(String, String)> {
        match self.get(name) {
            Some(OptionSetting::NameValues(v)) => v.clone(),
            _ => Vec::new(),
        }
    }

    /// A folders option (empty when unset).
    #[must_use]
    pub fn folders(&self, name: &str) -> Vec<PathBuf> {
        match self.get(name) {
            Some(OptionSetting::Folders(v)) => v.clone(),
            _ => Vec::new(),
        }
    }

    /// The diagnostic format (human when unset).
    #[must_use]
    pub fn format(&self, name: &str) -> DiagnosticFormat {
        match self.get(name) {
            Some(OptionSetting::Format(f)) => *f,
            _ => DiagnosticFormat::Human,
        }
    }
}

/// What a job that succeeded wrote and measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JobDone {
    /// Frames written, over all exported animations.
    pub frames: usize,
    /// Every pin of the exported animations, as the model measured it.
    pub pins: Vec<crate::model::PinMetric>,
    /// Warnings, rendered in the job's diagnostic format (empty without any).
    pub warnings: String,
    /// The files written (a `.gltf` and its `.bin`, or one file).
    pub files: Vec<PathBuf>,
}

/// Why a job failed.
#[derive(Debug, Clone, PartialEq)]
pub struct JobFailure {
    /// The exit status the same command would have had alone (1: the input's errors; 2:
    /// usage or I/O).
    pub status: u8,
    /// Its diagnostics, rendered in the job's diagnostic format.
    pub diagnostics: String,
}

/// A job that succeeded, its output written beside the destination but not yet published:
/// the runner publishes it (`batch/execute.rs`) on a thread that waits on the disk, so that
/// the worker goes on to the next job meanwhile.
#[derive(Debug)]
pub struct JobOutput {
    /// What it wrote and measured.
    pub done: JobDone,
    /// Its files, to publish.
    pub staged: crate::export::Staged,
}

/// What a prepared job does with one input.
pub trait JobAction: Send + Sync {
    /// Reads `input` and stages `output` (nothing is written over any file before the
    /// returned [`JobOutput::staged`] is published; on failure nothing is left).
    ///
    /// # Errors
    /// The job's failure, with its diagnostics and exit status.
    fn run(&self, input: &Path, output: &Path) -> Result<JobOutput, JobFailure>;
}

/// A kind of job.
pub struct JobKind {
    /// The key of its table in a job (`run`).
    pub name: &'static str,
    /// One line of help.
    pub help: &'static str,
    /// Its options: the same table its command's flags are named from.
    pub options: &'static [RunOption],
    /// Makes the action from the job's options (already checked against `options`).
    pub prepare: fn(&OptionValues) -> Box<dyn JobAction>,
}

impl std::fmt::Debug for JobKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JobKind").field("name", &self.name).finish()
    }
}

/// Every job kind.
pub const JOB_KINDS: &[JobKind] = &[JobKind {
    name: "run",
    help: "evaluate a script (`.kin` or `.rhai`) and export it, as `kinema run FILE -o OUT`",
    options: RUN_OPTIONS,
    prepare: super::run_job::prepare,
}];

/// The kind named `name`.
#[must_use]
pub fn job_kind(name: &str) -> Option<&'static JobKind> {
    JOB_KINDS.iter().find(|k| k.name == name)
}

//! The one table of `kinema run`'s options ([`RUN_OPTIONS`]): the CLI's flags take their names
//! from it (`src/cli/commands.rs`) and a jobs file's `[job.run]` table is read against it, so
//! a flag `run` accepts is a key a job accepts, under the same name, and a key not in the
//! table is an error (`tests/batch_options.rs` holds the CLI and the table together).

use std::path::PathBuf;

/// What an option's value is, in a jobs file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OptionValue {
    /// A string (`anim = "walk"`).
    Text,
    /// A positive number of frames per second, at most [`crate::export::MAX_FPS`].
    Fps,
    /// A table of strings (`arg = { legs = "12" }`), the CLI's repeatable `--arg NAME=VALUE`.
    NameValues,
    /// An array of folders, relative to the jobs file (`allow-path = ["../lib"]`).
    Folders,
    /// `"human"` or `"json"`: how the job's diagnostics are written in the log and report.
    MessageFormat,
    /// A boolean flag.
    Flag,
}

/// How a jobs file takes a `run` option.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InBatch {
    /// A key of the job's `run` table.
    Key,
    /// The job's `output` pattern (`output = "out/{stem}.glb"`), one file per input.
    OutputPattern,
    /// Not taken, for this reason (shown as the diagnostic's help).
    Refused(&'static str),
}

/// One option of `kinema run`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunOption {
    /// The flag's long name (`--fps`) and the jobs file's key (`fps`).
    pub name: &'static str,
    /// Its value in a jobs file.
    pub value: OptionValue,
    /// How a jobs file takes it.
    pub in_batch: InBatch,
    /// One line of help.
    pub help: &'static str,
}

/// `--message-format`.
pub const FLAG_MESSAGE_FORMAT: &str = "message-format";
/// `--output` (`-o`).
pub const FLAG_OUTPUT: &str = "output";
/// `--fps`.
pub const FLAG_FPS: &str = "fps";
/// `--arg NAME=VALUE`.
pub const FLAG_ARG: &str = "arg";
/// `--allow-path DIR`.
pub const FLAG_ALLOW_PATH: &str = "allow-path";
/// `--watch`.
pub const FLAG_WATCH: &str = "watch";

/// Every option of `kinema run` (its positional FILE is the job's input).
pub const RUN_OPTIONS: &[RunOption] = &[
    RunOption {
        name: FLAG_MESSAGE_FORMAT,
        value: OptionValue::MessageFormat,
        in_batch: InBatch::Key,
        help: "how diagnostics are written: `human` or `json`",
    },
    RunOption {
        name: FLAG_OUTPUT,
        value: OptionValue::Text,
        in_batch: InBatch::OutputPattern,
        help: "the output file; in a jobs file a pattern such as `out/{stem}.glb`",
    },
    RunOption {
        name: crate::export::FLAG_ANIM,
        value: OptionValue::Text,
        in_batch: InBatch::Key,
        help: "export only this animation",
    },
    RunOption {
        name: crate::export::FLAG_POSE,
        value: OptionValue::Text,
        in_batch: InBatch::Key,
        help: "export this pose as a static scene",
    },
    RunOption {
        name: crate::export::FLAG_BAKE,
        value: OptionValue::Fps,
        in_batch: InBatch::Key,
        help: "resample animations at this rate (frames per second) into LINEAR keys",
    },
    RunOption {
        name: FLAG_FPS,
        value: OptionValue::Fps,
        in_batch: InBatch::Key,
        help: "sampling rate of animations, frames per second (overrides the script's `fps`)",
    },
    RunOption {
        name: FLAG_ARG,
        value: OptionValue::NameValues,
        in_batch: InBatch::Key,
        help: "arguments of a Rhai generator: `arg = { legs = \"12\" }`",
    },
    RunOption {
        name: FLAG_ALLOW_PATH,
        value: OptionValue::Folders,
        in_batch: InBatch::Key,
        help: "folders scripts may read besides their own (relative to the jobs file)",
    },
    RunOption {
        name: FLAG_WATCH,
        value: OptionValue::Flag,
        in_batch: InBatch::Refused(
            "a batch writes each output once; run `kinema batch` again to redo what changed \
             (outputs newer than their inputs are skipped)",
        ),
        help: "keep running and rewrite the output on every change",
    },
];

/// The entry of `name`, if `run` has such an option.
#[must_use]
pub fn run_option(name: &str) -> Option<&'static RunOption> {
    RUN_OPTIONS.iter().find(|o| o.name == name)
}

/// How a job's diagnostics are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DiagnosticFormat {
    /// Rendered as text (no colour: it goes to a log and a report).
    #[default]
    Human,
    /// One JSON object per diagnostic per line (`docs/diagnostic.schema.json`).
    Json,
}

/// A `run` job's options, read from its table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunSettings {
    /// `message-format`.
    pub message_format: DiagnosticFormat,
    /// `anim`.
    pub anim: Option<String>,
    /// `pose`.
    pub pose: Option<String>,
    /// `bake` (frames per second).
    pub bake: Option<f64>,
    /// `fps` (frames per second).
    pub fps: Option<f64>,
    /// `arg`, in the table's order.
    pub args: Vec<(String, String)>,
    /// `allow-path`, resolved against the jobs file's folder.
    pub allow_path: Vec<PathBuf>,
}

impl RunSettings {
    /// The export options these settings ask for.
    #[must_use]
    pub fn export_options(&self) -> crate::export::ExportOptions {
        crate::export::ExportOptions {
            animation: self.anim.clone(),
            pose: self.pose.clone(),
            bake_fps: self.bake,
            ..crate::export::ExportOptions::default()
        }
    }
}

//! The `run` job: what `kinema run FILE -o OUT` does, with its diagnostics collected for the
//! log and the report instead of printed, so that jobs running side by side do not mix them.

use std::path::{Path, PathBuf};

use super::kinds::{JobAction, JobDone, JobFailure, JobOutput, OptionValues};
use super::options::{
    DiagnosticFormat, FLAG_ALLOW_PATH, FLAG_ARG, FLAG_FPS, FLAG_MESSAGE_FORMAT, RunSettings,
};
use crate::lang::{self, Diagnostic};
use crate::model::Model;
use crate::script::LoadError;

/// Exit status of errors in the input (as `kinema run`).
const STATUS_INPUT: u8 = 1;
/// Exit status of usage and I/O errors (as `kinema run`).
const STATUS_USAGE: u8 = 2;

/// The `run` kind's [`super::kinds::JobKind::prepare`].
pub(super) fn prepare(values: &OptionValues) -> Box<dyn JobAction> {
    Box::new(RunJob {
        settings: RunSettings {
            message_format: values.format(FLAG_MESSAGE_FORMAT),
            anim: values.text(crate::export::FLAG_ANIM),
            pose: values.text(crate::export::FLAG_POSE),
            bake: values.number(crate::export::FLAG_BAKE),
            fps: values.number(FLAG_FPS),
            args: values.name_values(FLAG_ARG),
            allow_path: values.folders(FLAG_ALLOW_PATH),
        },
    })
}

/// A prepared `run` job.
#[derive(Debug, Clone)]
pub struct RunJob {
    /// Its options.
    pub settings: RunSettings,
}

impl RunJob {
    fn render(&self, diags: &[Diagnostic]) -> String {
        if diags.is_empty() {
            return String::new();
        }
        match self.settings.message_format {
            DiagnosticFormat::Human => lang::report::render(diags, lang::RENDER_WIDTH),
            DiagnosticFormat::Json => lang::report_json::json_lines(diags),
        }
    }

    fn usage(message: String) -> JobFailure {
        JobFailure {
            status: STATUS_USAGE,
            diagnostics: format!("error: {message}\n"),
        }
    }

    /// Evaluates the script at `input` ([`crate::script::load_file`], as `kinema run`);
    /// warnings are returned rendered.
    fn load(
        &self,
        input: &Path,
        loader: &crate::script::ScriptLoader,
    ) -> Result<(Model, String), JobFailure> {
        let runner = crate::script::Runner::default();
        let args = &self.settings.args;
        let loaded =
            crate::script::load_file(input, "run", self.settings.fps, args, loader, &runner)
                .map_err(|e| self.failure(&e))?;
        let mut warnings = self.render(&loaded.warnings);
        for finding in &loaded.gimbal {
            warnings.push_str(&format!(
                "warning[kinema::gimbal_lock]: {}\n",
                finding.message()
            ));
        }
        Ok((loaded.model, warnings))
    }

    /// Why the script gave no model, rendered as `kinema run` prints it.
    fn failure(&self, e: &LoadError) -> JobFailure {
        let diagnostics = match e {
            LoadError::Script(diags) => self.render(&diags.items),
            LoadError::Arg(e) | LoadError::Generator(e) => e.render_plain(lang::RENDER_WIDTH),
            LoadError::Unreadable { .. } | LoadError::Kind(_) => format!("error: {e}\n"),
        };
        JobFailure {
            status: if e.is_usage() {
                STATUS_USAGE
            } else {
                STATUS_INPUT
            },
            diagnostics,
        }
    }
}

impl JobAction for RunJob {
    fn run(&self, input: &Path, output: &Path) -> Result<JobOutput, JobFailure> {
        for fps in [self.settings.fps, self.settings.bake]
            .into_iter()
            .flatten()
        {
            if !crate::export::fps_fits(fps) {
                return Err(Self::usage(format!(
                    "fps and bake take a positive number of frames per second from {} to {}, got {fps}",
                    crate::export::MIN_FPS,
                    crate::export::MAX_FPS
                )));
            }
        }
        let loader = crate::script::ScriptLoader::with_allowed(crate::files::allowed_folders(
            &self.settings.allow_path,
        ));
        let (model, warnings) = self.load(input, &loader)?;
        if let Err(e) = loader.inputs().check_writable(output) {
            return Err(Self::usage(format!(
                "cannot write `{}`: {e}",
                output.display()
            )));
        }
        let (written, staged) =
            crate::export::stage_export(&model, output, &self.settings.export_options()).map_err(
                |e| JobFailure {
                    status: if e.blames_input() {
                        STATUS_INPUT
                    } else {
                        STATUS_USAGE
                    },
                    diagnostics: format!("error: cannot write `{}`: {e}\n", output.display()),
                },
            )?;
        let frames = written.animations.iter().map(|(_, n)| n).sum();
        let exported: Vec<&str> = written.animations.iter().map(|(n, _)| n.as_str()).collect();
        let pins = model
            .animations
            .iter()
            .filter(|a| exported.contains(&a.name.as_str()))
            .flat_map(|a| &a.pins)
            .cloned()
            .collect();
        let done = JobDone {
            frames,
            pins,
            warnings,
            files: written
                .files
                .into_iter()
                .map(|(p, _)| p)
                .collect::<Vec<PathBuf>>(),
        };
        Ok(JobOutput { done, staged })
    }
}

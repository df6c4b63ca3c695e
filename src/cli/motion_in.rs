//! The flags and the error printing `kinema cleanup` and `kinema retarget` share: how an input
//! motion is read ([`MotionInArgs`]) and a [`MotionError`] shown with its exit code
//! ([`fail`]). The jobs themselves are [`crate::motion`].

use std::path::Path;
use std::process::ExitCode;

use super::import::import_diagnostic;
use super::script::print_diagnostics;
use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::anim::{CONTACT_PARAMS, ContactParams};
use crate::motion::{Done, MotionError, MotionJob, MotionReadOptions};

/// How an input motion is read.
#[derive(Debug, Clone, clap::Args)]
pub struct MotionInArgs {
    /// BVH input: metres per file unit (0.01 for centimetres).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// BVH input: the file comes from a Z-up tool; it is turned to +Y up.
    #[arg(long)]
    pub z_up: bool,
    /// Folders a `.kin` input may read besides its own.
    #[command(flatten)]
    pub read: super::script::ReadArgs,
}

impl MotionInArgs {
    /// The library's job: `file`'s animation `anim` read with these flags, into `output`.
    #[must_use]
    pub fn job(&self, file: &Path, output: &Path, anim: Option<&str>) -> MotionJob {
        MotionJob {
            file: file.to_owned(),
            output: output.to_owned(),
            anim: anim.map(str::to_owned),
            read: MotionReadOptions {
                scale: self.scale,
                z_up: self.z_up,
                allowed: self.read.folders(),
            },
        }
    }
}

/// How foot contacts are found and pinned: one flag per row of [`CONTACT_PARAMS`] (`kinema
/// cleanup` and `kinema retarget`, whose re-pinned contacts are found with them).
#[derive(Debug, Clone, clap::Args)]
pub struct ContactArgs {
    /// Contact: at most this far above the foot's lowest height, metres (default 0.02).
    #[arg(long, value_name = "M")]
    pub height: Option<f64>,
    /// Contact: horizontal speed at most this, metres per second (default 0.3).
    #[arg(long, value_name = "M/S")]
    pub speed: Option<f64>,
    /// Ramp of each pin in and out, seconds (default 0.1).
    #[arg(long, value_name = "S")]
    pub blend: Option<f64>,
    /// Contacts and gaps inside one shorter than this are noise, seconds (default 0.04).
    #[arg(long, value_name = "S")]
    pub min_duration: Option<f64>,
}

impl ContactArgs {
    /// The flag's value for each row of [`CONTACT_PARAMS`].
    fn param(&self, name: &str) -> Option<f64> {
        match name {
            "height" => self.height,
            "speed" => self.speed,
            "blend" => self.blend,
            "min_duration" => self.min_duration,
            _ => None,
        }
    }

    /// The contact parameters: the table's defaults, then each flag given, checked against
    /// the table's range.
    ///
    /// # Errors
    /// The flag and the range it is outside.
    pub fn params(&self) -> Result<ContactParams, String> {
        let mut params = ContactParams::default();
        for spec in CONTACT_PARAMS {
            if let Some(v) = self.param(spec.name) {
                params
                    .set(spec.name, v)
                    .map_err(|e| format!("--{}: {e}", spec.name.replace('_', "-")))?;
            }
        }
        Ok(params)
    }
}

/// A job's outcome on the terminal: its warnings, notes, report and the file written, or
/// its error; the exit code.
#[must_use]
pub fn finish<T>(outcome: Result<Done<T>, MotionError>, output: &Path) -> ExitCode {
    match outcome {
        Ok(done) => {
            print_diagnostics(&done.warnings);
            for n in &done.notes {
                eprintln!("{n}");
            }
            outln!("{}", done.report);
            outln!("wrote {}", output.display());
            ExitCode::SUCCESS
        }
        Err(e) => fail(&e),
    }
}

/// Prints `e` and returns its exit code: 2 for the invocation's faults, 1 for an input's.
#[must_use]
pub fn fail(e: &MotionError) -> ExitCode {
    match e {
        MotionError::Usage(m) | MotionError::Input(m) => eprintln!("error: {m}"),
        MotionError::Script(d) => print_diagnostics(d),
        MotionError::Generator(text) => eprint!("{text}"),
        MotionError::Import { path, error } => eprint!("{}", import_diagnostic(path, error)),
    }
    ExitCode::from(if e.is_usage() {
        EXIT_USAGE
    } else {
        EXIT_SCRIPT_ERROR
    })
}

//! `kinema cleanup IN -o OUT [--feet A,B] [--height H] [--speed S]`: the flags, one call to
//! the job ([`crate::motion::cleanup`]: import, find and pin the contacts, solve, write) and
//! its report or error on the terminal.

use std::path::PathBuf;
use std::process::ExitCode;

use super::EXIT_USAGE;
use super::motion_in::finish;
use crate::anim::{CONTACT_PARAMS, ContactParams};
use crate::motion::CleanupJob;

/// Arguments of `kinema cleanup`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    after_help = "Example: kinema cleanup take.bvh -o clean.bvh --feet l_ankle_end,r_ankle_end --speed 0.3"
)]
pub struct CleanupArgs {
    /// The motion to clean: `.bvh`, `.glb`, `.gltf`, or a `.kin` script (its first animation,
    /// or `--anim`).
    pub file: PathBuf,
    /// Where to write the cleaned motion: `.glb`, `.gltf`, `.bvh` or `.kin`.
    #[arg(short, long)]
    pub output: PathBuf,
    /// The feet (joints or effectors), comma-separated; default: found from the names
    /// (a sole effector, else the lowest End Site of an ankle such as `LeftFoot`).
    #[arg(long, value_delimiter = ',', value_name = "A,B")]
    pub feet: Vec<String>,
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
    /// The animation to clean (default: the first).
    #[arg(long)]
    pub anim: Option<String>,
    /// How the input is read (BVH scale and axes; folders a script may read).
    #[command(flatten)]
    pub input: super::motion_in::MotionInArgs,
}

impl CleanupArgs {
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
    fn params(&self) -> Result<ContactParams, String> {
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

/// `kinema cleanup`.
#[must_use]
pub fn cleanup(args: &CleanupArgs) -> ExitCode {
    let params = match args.params() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let job = CleanupJob {
        motion: args
            .input
            .job(&args.file, &args.output, args.anim.as_deref()),
        feet: args.feet.clone(),
        params,
    };
    finish(crate::motion::cleanup(&job), &args.output)
}

//! `kinema cleanup IN -o OUT [--feet A,B] [--height H] [--speed S]`: the flags, one call to
//! the job ([`crate::motion::cleanup`]: import, find and pin the contacts, solve, write) and
//! its report or error on the terminal.

use std::path::PathBuf;
use std::process::ExitCode;

use super::EXIT_USAGE;
use super::motion_in::finish;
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
    /// How contacts are found and pinned.
    #[command(flatten)]
    pub contact: super::motion_in::ContactArgs,
    /// The animation to clean (default: the first).
    #[arg(long)]
    pub anim: Option<String>,
    /// How the input is read (BVH scale and axes; folders a script may read).
    #[command(flatten)]
    pub input: super::motion_in::MotionInArgs,
}

/// `kinema cleanup`.
#[must_use]
pub fn cleanup(args: &CleanupArgs) -> ExitCode {
    let params = match args.contact.params() {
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

//! `kinema retarget IN --onto RIG.kin [--map MAP.toml] -o OUT`: the flags (the rows of
//! [`crate::retarget::RETARGET_OPTIONS`] and the contact parameters, besides the input and the rig), one call to the
//! job ([`crate::motion::retarget`]: the motion moved onto the rig's skeleton, feet re-pinned,
//! written) and its report or error on the terminal.

use std::path::PathBuf;
use std::process::ExitCode;

use super::motion_in::{ContactArgs, MotionInArgs, finish};
use crate::motion::RetargetJob;

/// Arguments of `kinema retarget`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "Example: kinema retarget take.bvh --onto scripts/humanoid.kin -o walk.glb")]
pub struct RetargetArgs {
    /// The motion: `.bvh`, `.glb`, `.gltf` (or a `.kin` script's animation).
    pub file: PathBuf,
    /// The `.kin` script whose skeleton takes the motion (its first, or `--skeleton`).
    #[arg(long, value_name = "RIG.kin")]
    pub onto: PathBuf,
    /// The skeleton of `--onto` to use (default: the first).
    #[arg(long)]
    pub skeleton: Option<String>,
    /// A map file: `target_joint = "source_joint"` lines (TOML); joints it does not name are
    /// matched by name.
    #[arg(long, value_name = "MAP.toml")]
    pub map: Option<PathBuf>,
    /// Where to write the motion: `.glb`, `.gltf`, `.bvh` or `.kin`.
    #[arg(short, long)]
    pub output: PathBuf,
    /// The animation to move (default: the first).
    #[arg(long)]
    pub anim: Option<String>,
    /// How the input is read.
    #[command(flatten)]
    pub input: MotionInArgs,
    /// How the source's foot contacts are found (they are re-pinned on the target).
    #[command(flatten)]
    pub contact: ContactArgs,
}

/// `kinema retarget`.
#[must_use]
pub fn retarget_cmd(args: &RetargetArgs) -> ExitCode {
    let contacts = match args.contact.params() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(super::EXIT_USAGE);
        }
    };
    let job = RetargetJob {
        motion: args
            .input
            .job(&args.file, &args.output, args.anim.as_deref()),
        onto: args.onto.clone(),
        skeleton: args.skeleton.clone(),
        map: args.map.clone(),
        contacts,
    };
    finish(crate::motion::retarget(&job), &args.output)
}

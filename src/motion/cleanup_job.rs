//! [`cleanup`]: `kinema cleanup`'s job. Loads the motion, resolves the feet (named, or found
//! from the skeleton's names), finds and pins their contacts and solves
//! ([`crate::anim::clean_up`]), checks the output may be written, writes it, and returns
//! the report of what was found and measured ([`Cleaned::report`]).

use super::{Done, MotionError, MotionJob, MotionOut, output_kind, write_motion};
use crate::anim::{Cleaned, ContactParams, clean_up, frame_clip, resolve_feet};

/// What to clean and how.
#[derive(Debug, Clone)]
pub struct CleanupJob {
    /// The motion to clean and where the cleaned one goes.
    pub motion: MotionJob,
    /// The feet (joints or effectors); empty: found from the names.
    pub feet: Vec<String>,
    /// Contact detection settings.
    pub params: ContactParams,
}

/// A finished cleanup: what was found and measured; its report is [`Cleaned::report`].
pub type CleanupDone = Done<Cleaned>;

/// Runs the cleanup `job` and writes its output (nothing is written on an error).
///
/// # Errors
/// [`MotionError`]: a bad output name, an input that cannot be loaded, feet that are not
/// there, a motion that cannot be baked, an output that cannot be written.
pub fn cleanup(job: &CleanupJob) -> Result<CleanupDone, MotionError> {
    let kind = output_kind(&job.motion.output)?;
    let motion = job.motion.load("cleanup")?;
    let (skeleton, animation) = (&motion.skeleton, &motion.animation);
    let feet = resolve_feet(skeleton, &job.feet).map_err(MotionError::Input)?;
    let cleaned = frame_clip(
        skeleton,
        &animation.name,
        &animation.times,
        &animation.frames,
    )
    .and_then(|clip| clean_up(skeleton, &clip, animation.fps, &feet, &job.params))
    .map_err(|e| {
        MotionError::Input(format!("cannot clean `{}`: {e}", job.motion.file.display()))
    })?;
    let report = cleaned.report(&job.params, animation.fps);
    let out = MotionOut {
        path: &job.motion.output,
        kind,
        source: &job.motion.file,
        inputs: &motion.inputs,
    };
    write_motion(&out, skeleton, &animation.name, &cleaned.baked)?;
    Ok(Done {
        result: cleaned,
        report,
        warnings: motion.warnings,
        notes: motion.notes,
    })
}

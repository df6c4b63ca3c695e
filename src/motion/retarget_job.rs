//! [`retarget`]: `kinema retarget`'s job. Loads the motion and the rig script, reads the map
//! file (joints it does not name are matched by name), moves the motion onto the rig with
//! its feet re-pinned ([`crate::retarget::retarget`]), writes it and returns the report
//! ([`Retargeted::report`]).

use std::path::{Path, PathBuf};

use super::load::load_script;
use super::{Done, MotionError, MotionJob, MotionOut, output_kind, write_motion};
use crate::anim::ContactParams;
use crate::files::Inputs;
use crate::lang::Diagnostic;
use crate::retarget::{JointMap, Retargeted};
use crate::skeleton::Skeleton;

/// What to move onto what.
#[derive(Debug, Clone)]
pub struct RetargetJob {
    /// The motion to move and where the result goes (its read options read the rig too).
    pub motion: MotionJob,
    /// The script whose skeleton takes the motion.
    pub onto: PathBuf,
    /// The skeleton of `onto` to use (default: the first).
    pub skeleton: Option<String>,
    /// A map file: `target_joint = "source_joint"` lines.
    pub map: Option<PathBuf>,
    /// How the source's contacts are found and the target's pinned.
    pub contacts: ContactParams,
}

/// A finished retarget: what was moved and measured; its report is
/// [`Retargeted::report`].
pub type RetargetDone = Done<Retargeted>;

/// The skeleton `name` (default: the first) of the rig script `onto`.
fn rig(job: &RetargetJob) -> Result<(Skeleton, Vec<Diagnostic>, Vec<String>), MotionError> {
    let loader = job.motion.read.loader();
    let (model, warnings, notes) = load_script(&job.onto, "retarget", &loader)?;
    let found = match &job.skeleton {
        Some(name) => model.skeletons.iter().find(|s| s.name() == name),
        None => model.skeletons.first(),
    };
    let Some(found) = found else {
        let names: Vec<&str> = model.skeletons.iter().map(Skeleton::name).collect();
        return Err(MotionError::Input(format!(
            "`{}` has no skeleton{} (it has: {})",
            job.onto.display(),
            job.skeleton
                .as_ref()
                .map_or(String::new(), |n| format!(" `{n}`")),
            if names.is_empty() {
                "none".to_owned()
            } else {
                names.join(", ")
            }
        )));
    };
    Ok((found.clone(), warnings, notes))
}

/// The joint pairs of the map file `path` (recorded in `inputs`), or none without one.
fn map_pairs(
    path: Option<&Path>,
    source: &Skeleton,
    target: &Skeleton,
    inputs: &Inputs,
) -> Result<Vec<(crate::skeleton::JointId, crate::skeleton::JointId)>, MotionError> {
    let Some(path) = path else {
        return Ok(Vec::new());
    };
    inputs.record_path(path);
    let bytes = crate::files::read_bytes(path, crate::files::MAX_DATA_BYTES)
        .map_err(|e| MotionError::Usage(format!("cannot read `{}`: {e}", path.display())))?;
    JointMap::parse_map(&String::from_utf8_lossy(&bytes), source, target)
        .map_err(|e| MotionError::Input(format!("`{}`: {e}", path.display())))
}

/// Runs the retarget `job` and writes its output (nothing is written on an error).
///
/// # Errors
/// [`MotionError`]: a bad output name, an input, rig or map file that cannot be loaded,
/// feet the names do not tell, an output that cannot be written.
pub fn retarget(job: &RetargetJob) -> Result<RetargetDone, MotionError> {
    let kind = output_kind(&job.motion.output)?;
    let mut motion = job.motion.load("retarget")?;
    let (target, warnings, notes) = rig(job)?;
    motion.warnings.extend(warnings);
    motion.notes.extend(notes);
    motion.inputs.record_path(&job.onto);
    let explicit = map_pairs(
        job.map.as_deref(),
        &motion.skeleton,
        &target,
        &motion.inputs,
    )?;
    let map = JointMap::by_names(&motion.skeleton, &target, &explicit);
    let anim = &motion.animation;
    let done = crate::retarget::retarget(
        &motion.skeleton,
        &anim.times,
        &anim.frames,
        anim.fps,
        &target,
        &map,
        &job.contacts,
    )
    .map_err(|e| {
        MotionError::Input(format!(
            "cannot retarget `{}` onto `{}`: {e}\n  help: name the feet `l_ankle`/`r_ankle` (or `LeftFoot`, `foot.L`), or map the joints with `--map`",
            job.motion.file.display(),
            target.name()
        ))
    })?;
    let report = done.report(&target);
    let out = MotionOut {
        path: &job.motion.output,
        kind,
        source: &job.motion.file,
        inputs: &motion.inputs,
    };
    write_motion(&out, &target, &anim.name, &done.baked)?;
    Ok(Done {
        result: done,
        report,
        warnings: motion.warnings,
        notes: motion.notes,
    })
}

//! Imported motion ([`Imported`]: skeletons and keyed poses from a glTF or BVH file) as the
//! [`Program`] the emitter writes: one skeleton per file skeleton, one animation per take
//! with a key per kept frame (`interpolate * linear` or `step`, as the file keys), keying
//! only the joints that leave their rest, and the importer's notes as comments (above the
//! joint a note names, else at the top).

use std::collections::HashMap;

use crate::export::{Imported, ImportedAnimation, Interpolation, NamedItem, point_positions};
use crate::fk::WorldTransforms;
use crate::lang::ast::InterpMode;
use crate::lang::check::program::Program;
use crate::lang::emit::{
    EmitOptions, FileName, JointNote, keyed_animation, moving_joints, pose_def, skeleton_def,
};
use crate::model::NamedPose;
use crate::pose::Pose;
use crate::skeleton::{JointKind, Skeleton};

/// What the script holds, for the command's summary line.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ImportSummary {
    /// Skeletons written.
    pub skeletons: usize,
    /// Joints written, over all skeletons.
    pub joints: usize,
    /// Effectors written, over all skeletons.
    pub effectors: usize,
    /// Poses written (a glTF file's node state off its bind pose).
    pub poses: usize,
    /// Animations written.
    pub animations: usize,
    /// Keys written, over all animations.
    pub keys: usize,
    /// Frames in the file, over all animations.
    pub frames: usize,
}

/// Why an import holds nothing a script can carry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImportEmitError {
    /// The file holds no skeleton.
    #[error("the file holds no skeleton to import")]
    NoSkeleton,
    /// A number read from the file is NaN or infinite.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Where, e.g. `animation walk, key 3`.
        what: String,
    },
    /// A rest, pose or frame that no script could hold: a joint past f64 from the origin, or
    /// a translation past the f32 that glTF holds ([`crate::report::first_unfit`]).
    #[error("{what}")]
    Unfit {
        /// Where and why, e.g. `animation `walk`, frame 3: joint `hips`: its translation ...`.
        what: String,
    },
    /// An animation's frame rate is not a finite number of at least
    /// [`crate::export::MIN_FPS`] frames per second.
    #[error(
        "animation `{name}` has the frame rate {fps}, not a number of at least {min} frames per second",
        min = crate::export::MIN_FPS
    )]
    FrameRate {
        /// The animation.
        name: String,
        /// Its rate, frames per second.
        fps: f64,
    },
    /// A skeleton has more joints than a script may declare
    /// ([`crate::report::MAX_SKIN_JOINTS`], what a glTF skin addresses).
    #[error(
        "skeleton `{name}` has {joints} joints; a Kinema skeleton has at most {max} (the joints a glTF skin addresses)",
        max = crate::report::MAX_SKIN_JOINTS
    )]
    TooManyJoints {
        /// The skeleton, as the importer names it.
        name: String,
        /// Its joints.
        joints: usize,
    },
    /// An animation refers to a skeleton the import does not have.
    #[error("animation `{name}` refers to a missing skeleton")]
    MissingSkeleton {
        /// The animation.
        name: String,
    },
    /// An animation lasts so long that sampling it at its rate would exceed the frame
    /// budget, so its script would not check (`kinema::frame_budget`) nor run.
    #[error("animation `{name}`{}: {budget}", .key.as_deref().unwrap_or(""))]
    FrameBudget {
        /// The animation.
        name: String,
        /// Where it is in the file and the key that takes it past the budget
        /// (` (animations[0] `a` in the file), key 1 at 3e38 s`), or empty.
        key: Option<String>,
        /// That key's position in the file (`animations[0].samplers[0].input (accessor 0),
        /// key 1 (channels[0])`), when the file says where its keys are.
        at: Option<String>,
        /// What it asks of the budget, and the hint.
        budget: crate::anim::FrameBudgetError,
    },
}

impl ImportEmitError {
    /// Where in the file the problem is, when the file says (a glTF key's JSON path).
    #[must_use]
    pub fn position(&self) -> Option<&str> {
        match self {
            Self::FrameBudget { at, .. } => at.as_deref(),
            _ => None,
        }
    }
}

/// Backticked names in an importer note (`` `Leg_L` is `Leg.L` in the file ``).
fn quoted_names(note: &str) -> Vec<&str> {
    note.split('`').skip(1).step_by(2).collect()
}

/// The program of `imported`, the comments to write with it, and its counts. `source` is
/// the file's name (for the header), `reduce` the `--reduce` tolerance in metres.
///
/// # Errors
/// [`ImportEmitError`] when there is nothing to write or a take is malformed.
pub fn imported_program(
    imported: &Imported,
    source: &str,
    reduce: Option<f64>,
) -> Result<(Program, EmitOptions, ImportSummary), ImportEmitError> {
    if imported.skeletons.is_empty() {
        return Err(ImportEmitError::NoSkeleton);
    }
    let mut options = options(imported, source);
    let renamed = file_names(imported);
    let mut summary = ImportSummary::default();
    let mut program = Program::default();
    skeleton_defs(imported, &renamed, &mut program, &mut summary)?;
    for p in &imported.poses {
        let Some(s) = imported.skeletons.get(p.skeleton.0) else {
            return Err(ImportEmitError::MissingSkeleton {
                name: p.name.clone(),
            });
        };
        check_pose(p)?;
        far_from_origin(s, [&p.pose], &format!("pose `{}`", p.name), Held::Pose)?;
        program
            .poses
            .push(pose_def(&p.name, p.skeleton.0, s, &p.pose));
        summary.poses += 1;
    }
    for a in &imported.animations {
        let Some(s) = imported.skeletons.get(a.skeleton.0) else {
            return Err(ImportEmitError::MissingSkeleton {
                name: a.name.clone(),
            });
        };
        if a.times.is_empty() || a.frames.is_empty() {
            options.header.push(format!(
                "Animation `{}` has no keys in the file: not written.",
                a.name
            ));
            continue;
        }
        check_take(a, s)?;
        far_from_origin(s, &a.frames, &take_label(a), Held::Take(a))?;
        let kept = kept_frames(s, a, reduce);
        let keys: Vec<(f64, &Pose)> = kept
            .iter()
            .filter_map(|&k| Some((*a.times.get(k)?, a.frames.get(k)?)))
            .collect();
        let joints = moving_joints(s, keys.iter().map(|(_, p)| *p));
        let mode = interp_mode(a.interpolation);
        let name = renamed
            .get(&(a.skeleton.0, NamedItem::Animation, a.name.as_str()))
            .copied()
            .unwrap_or(&a.name);
        let mut def = keyed_animation(name, a.skeleton.0, s, Some(a.fps), &keys, mode, &joints);
        // Joints keyed otherwise than the animation's default (glTF STEP and LINEAR channels
        // in one animation): `interpolate JOINT step|linear`.
        def.interp = joints
            .iter()
            .filter_map(|&id| {
                let own = a.joint_mode(id.index());
                let mode = joint_interp_mode(own, s.joint(id).kind());
                (own != a.interpolation).then_some((id.index(), mode))
            })
            .collect();
        program.animations.push(def);
        summary.animations += 1;
        summary.keys += keys.len();
        summary.frames += a.times.len().min(a.frames.len());
    }
    Ok((program, options, summary))
}

/// The names in the file of the skeletons and animations the importer renamed, by
/// skeleton, item and the importer's name (an index: a file of 50,000 renamed skeletons).
type FileNames<'i> = HashMap<(usize, NamedItem, &'i str), &'i str>;

fn file_names(imported: &Imported) -> FileNames<'_> {
    imported
        .renamed
        .iter()
        .filter(|r| r.item != NamedItem::Point)
        .map(|r| ((r.skeleton.0, r.item, r.name.as_str()), r.file.as_str()))
        .collect()
}

/// `animation `walk``, and where it is in the file when the file says: `animation `walk`
/// (animations[2] `walk.001` in the file)`.
fn take_label(a: &ImportedAnimation) -> String {
    match &a.source {
        Some(src) => format!("animation `{}` ({} in the file)", a.name, src.label()),
        None => format!("animation `{}`", a.name),
    }
}

/// The skeletons of `imported` into `program` (and counted in `summary`), each under the
/// name the file gives it when the importer changed that: the emitter makes the file's
/// name an identifier and says so, in one place.
fn skeleton_defs(
    imported: &Imported,
    renamed: &FileNames<'_>,
    program: &mut Program,
    summary: &mut ImportSummary,
) -> Result<(), ImportEmitError> {
    for (si, s) in imported.skeletons.iter().enumerate() {
        if s.len() > crate::report::MAX_SKIN_JOINTS {
            return Err(ImportEmitError::TooManyJoints {
                name: s.name().to_owned(),
                joints: s.len(),
            });
        }
        far_from_origin(
            s,
            [&Pose::rest(s)],
            &format!("the rest of skeleton `{}`", s.name()),
            Held::Rest,
        )?;
        let mut def = skeleton_def(s);
        if let Some(file) = renamed.get(&(si, NamedItem::Skeleton, s.name())) {
            def.name = (*file).to_owned();
        }
        program.skeletons.push(def);
        summary.skeletons += 1;
        summary.joints += s.len();
        summary.effectors += s.effectors().len();
    }
    Ok(())
}

/// What [`far_from_origin`] is given.
#[derive(Clone, Copy)]
enum Held<'a> {
    /// The skeleton's rest: its world positions must fit the files too.
    Rest,
    /// A pose.
    Pose,
    /// A take's frames, named by number (and where the file holds the frame's key, when it
    /// says).
    Take(&'a ImportedAnimation),
}

/// Refuses poses of `s` that no script could hold ([`crate::report::first_unfit`], the
/// checker's rule): a joint past f64 from the origin (each offset and coordinate finite,
/// their sum along a chain not: BVH `OFFSET 0 1e308 0` twice), or a translation past the
/// f32 that glTF holds (`OFFSET 0 1e39 0`); `check` would refuse the script written. Said of
/// the file, not written.
fn far_from_origin<'a>(
    s: &Skeleton,
    poses: impl IntoIterator<Item = &'a Pose>,
    what: &str,
    held: Held<'_>,
) -> Result<(), ImportEmitError> {
    let mut world = crate::fk::WorldTransforms::new(s);
    let unfit = poses.into_iter().enumerate().find_map(|(k, pose)| {
        crate::report::first_unfit(s, pose, &mut world, matches!(held, Held::Rest)).map(|u| (k, u))
    });
    let Some((k, (point, why))) = unfit else {
        return Ok(());
    };
    let frame = match held {
        Held::Take(a) => format!(
            ", frame {}{}",
            k + 1,
            a.source
                .as_ref()
                .and_then(|src| src.key_path(k))
                .map(|p| format!(" (at {p})"))
                .unwrap_or_default()
        ),
        Held::Rest | Held::Pose => String::new(),
    };
    // A world transform that is not a number (a NaN in the file, or a sum past f64) is the
    // file's non-finite number; a finite one past f32 is what no script holds.
    if why == crate::report::Unfit::World {
        let kind = match point {
            crate::skeleton::PointId::Joint(_) => "joint",
            crate::skeleton::PointId::Effector(_) => "effector",
        };
        return Err(ImportEmitError::NonFinite {
            what: format!(
                "{what}{frame}: the world position of {kind} `{}` (its offsets and coordinates \
                 add up past {} m)",
                crate::report::point_name(s, point),
                why.bound()
            ),
        });
    }
    let what = format!(
        "{what}{frame}: {}",
        crate::report::unfit_message(s, point, why)
    );
    Err(ImportEmitError::Unfit { what })
}

/// A pose that can be written: every coordinate and rotation finite.
fn check_pose(p: &NamedPose) -> Result<(), ImportEmitError> {
    let finite = p.pose.coords_all().iter().all(|x| x.is_finite())
        && p.pose.rotations_all().iter().all(|q| q.is_finite());
    if finite {
        Ok(())
    } else {
        Err(ImportEmitError::NonFinite {
            what: format!("pose `{}`", p.name),
        })
    }
}

/// A take that can be written: a frame rate above zero, and a key range whose sampling
/// fits in the frame budget. The checker refuses what sampling cannot afford; say so here,
/// of the file, rather than write a script that does not check (a key time of 3e8 s, say).
fn check_take(a: &ImportedAnimation, s: &Skeleton) -> Result<(), ImportEmitError> {
    // The checker's own floor (`fps` below MIN_FPS is refused); too high a rate is the
    // frame budget's, below.
    if !(a.fps.is_finite() && a.fps >= crate::export::MIN_FPS) {
        return Err(ImportEmitError::FrameRate {
            name: a.name.clone(),
            fps: a.fps,
        });
    }
    let fits = |end: f64| {
        let first = a.times.first().copied().unwrap_or(end);
        crate::anim::check_joint_frames(crate::anim::grid_frames(first, end, a.fps), s.len())
    };
    if let Some(&last) = a.times.last()
        && let Err(budget) = fits(last)
    {
        // The first key whose frames from the first key on are past the budget: the one
        // to look at in the file (a key time of 3e38 s in a mutated file, say).
        let k = a.times.partition_point(|&t| fits(t).is_ok());
        let t = a.times.get(k).copied().unwrap_or(last);
        let first = a.times.first().copied().unwrap_or(t);
        let key = a.source.as_ref().map(|src| {
            format!(
                " ({} in the file), key {k} at {} s{}",
                src.label(),
                seconds(t),
                if first == 0.0 {
                    String::new()
                } else {
                    format!(" ({} s after its first key)", seconds(t - first))
                }
            )
        });
        return Err(ImportEmitError::FrameBudget {
            name: a.name.clone(),
            key,
            at: a.source.as_ref().and_then(|src| src.key_path(k)),
            budget,
        });
    }
    Ok(())
}

/// A time in seconds as a message shows it: `e` notation from 1e9 s on (`3.000e38`, not 39
/// digits).
fn seconds(t: f64) -> String {
    if t.abs() >= 1e9 {
        format!("{t:.3e}")
    } else {
        format!("{t}")
    }
}

/// The language's interpolation mode of an imported one (STEP, or linear for the rest).
fn interp_mode(i: Interpolation) -> InterpMode {
    if i == Interpolation::Step {
        InterpMode::Step
    } else {
        InterpMode::Linear
    }
}

/// The mode a joint of kind `kind` is written with when it interpolates as `i` says, in
/// its own `interpolate JOINT MODE` line: what [`interp_mode`] says, but `slerp` for a
/// free joint, whose rotation the language does not interpolate `linear` (the importer's
/// [`Interpolation::Linear`] is slerp for rotations, see [`crate::export::interpolate_pose`]).
fn joint_interp_mode(i: Interpolation, kind: &JointKind) -> InterpMode {
    match (interp_mode(i), kind) {
        (InterpMode::Linear, JointKind::Free) => InterpMode::Slerp,
        (mode, _) => mode,
    }
}

/// The header (with the notes that name no joint), the notes above joints, and the file's
/// names of the joints the importer renamed. A note about one skeleton
/// ([`Imported::note_skeleton`]) goes on the joint of that skeleton it names, not on a
/// joint of the same name in another; a rename is said at its joint by the emitter, with
/// the identifier the script writes ([`FileName`]).
fn options(imported: &Imported, source: &str) -> EmitOptions {
    let mut options = EmitOptions {
        header: vec![
            format!("Imported by `kinema import` from {source}."),
            "Lengths in metres, angles in radians, rotations quat(w, x, y, z) relative to each joint's rest.".to_owned(),
        ],
        ..EmitOptions::default()
    };
    let mut stated = vec![false; imported.notes.len()];
    for r in &imported.renamed {
        if let Some(slot) = r.note.and_then(|i| stated.get_mut(i)) {
            *slot = true;
        }
        if r.item == NamedItem::Point {
            options.file_names.push(FileName {
                skeleton: r.skeleton.0,
                joint: r.name.clone(),
                file: r.file.clone(),
                why: r.why.says("joint"),
            });
        }
    }
    // The first skeleton with each joint or effector name, found once: each note asked
    // every skeleton, and a skeleton without the name computed the edit distance to each
    // of its names for an error's suggestions (a 100-skin crowd with a note per skin and
    // joint took seconds).
    let mut first: HashMap<&str, usize> = HashMap::new();
    for (si, s) in imported.skeletons.iter().enumerate() {
        let names = s.joints().iter().map(|j| j.name());
        for n in names.chain(s.effectors().iter().map(|e| e.name())) {
            first.entry(n).or_insert(si);
        }
    }
    for (i, note) in imported.notes.iter().enumerate() {
        if stated[i] {
            continue;
        }
        let own = imported.note_skeleton(i);
        let target = quoted_names(note).into_iter().find_map(|n| {
            let si = match own {
                Some(s) => imported
                    .skeletons
                    .get(s.0)
                    .is_some_and(|sk| sk.has_point(n))
                    .then_some(s.0)?,
                None => *first.get(n)?,
            };
            Some((si, n))
        });
        match target {
            Some((skeleton, joint)) => options.notes.push(JointNote {
                skeleton,
                joint: joint.to_owned(),
                text: note.clone(),
            }),
            None => options.header.push(format!("Note: {note}")),
        }
    }
    options
}

/// The frames to key: all of them, or those [`ImportedAnimation::reduce`] keeps (LINEAR animations), or
/// those that differ from the last kept one by more than the tolerance (STEP animations,
/// which hold each key until the next).
fn kept_frames(s: &Skeleton, a: &ImportedAnimation, reduce: Option<f64>) -> Vec<usize> {
    let n = a.times.len().min(a.frames.len());
    let Some(tol) = reduce else {
        return (0..n).collect();
    };
    if a.interpolation != Interpolation::Step {
        return a.reduce(s, tol);
    }
    let mut world = WorldTransforms::new(s);
    let mut points = |p: &Pose| point_positions(s, p, &mut world);
    let mut keep = Vec::new();
    let mut last: Option<Vec<glam::DVec3>> = None;
    for (k, frame) in a.frames.iter().take(n).enumerate() {
        let p = points(frame);
        let moved = last
            .as_ref()
            .is_none_or(|l| l.iter().zip(&p).any(|(a, b)| (*a - *b).length() > tol));
        if moved {
            keep.push(k);
            last = Some(p);
        }
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn notes_name_their_joints() {
        assert_eq!(
            quoted_names("`Leg.L` is named `Leg_L` (rules)"),
            vec!["Leg.L", "Leg_L"]
        );
        assert!(quoted_names("no names").is_empty());
    }
}

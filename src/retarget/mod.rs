//! Retargeting: a motion of one skeleton moved onto another.
//!
//! | file | idea |
//! | --- | --- |
//! | `joint_map.rs` | [`JointMap`]: which source joint drives each target joint (names, map files) |
//! | `transfer.rs` | [`Transfer`]: world-space rotations relative to each rest, rest alignment |
//! | `project.rs` | a wanted local rotation onto a joint's degrees of freedom |
//! | `options.rs` | [`RETARGET_OPTIONS`]: the one table of options, the CLI's flags and the language's |
//! | `report.rs` | [`Retargeted::report`]: what was matched and measured, as text |
//! | this file | [`retarget`]: the whole job, root motion scaled, feet re-pinned |
//!
//! The job: each frame's rotations are transferred ([`Transfer`]); the root's position is
//! scaled by the ratio of leg lengths ([`leg_length`]: the root's rest height above the
//! lowest foot point at rest, +Y up) about the floor (the lowest height the source's feet
//! reach), so a longer-legged target takes longer strides and stands on the same floor;
//! then the source's foot contacts ([`crate::anim::find_contacts`], found on the source) are
//! pinned on the target's feet at the same times, where the target's feet are at their mean
//! position over each contact, and the pins are solved per frame ([`crate::anim::bake`]).
//! The feet on both sides come from the names ([`crate::anim::find_feet`]).

mod joint_map;
mod options;
mod project;
mod report;
mod transfer;

pub use joint_map::JointMap;
pub use options::{
    RETARGET_OPTIONS, RetargetOptionKind, RetargetOptionSpec, RetargetOptions, flag_of,
    option_list, option_names, option_spec,
};
pub use project::{coords_for_rotation, local_rotation};
pub use transfer::Transfer;

use crate::anim::{
    AnimError, Baked, ContactParams, Extrapolation, FootContacts, FootSkate, IkFrameSolver, bake,
    contact_tracks, find_contacts, find_feet, foot_skate, frame_clip, pin_point, point_paths,
};
use crate::fk::{WorldTransforms, forward};
use crate::pose::Pose;
use crate::skeleton::{JointId, PointId, Skeleton};

/// Why a retarget cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RetargetError {
    /// A skeleton whose feet the names do not tell.
    #[error("{0}")]
    NoFeet(String),
    /// A skeleton whose root is not above its feet.
    #[error(
        "skeleton `{skeleton}`: its root is not above its feet at rest (leg length {length} m)"
    )]
    NoLegs {
        /// The skeleton.
        skeleton: String,
        /// The height found (m).
        length: f64,
    },
    /// A bad line in a map file.
    #[error("map file, line {line}: {message}")]
    MapFile {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Baking the re-pinned motion failed.
    #[error(transparent)]
    Anim(#[from] AnimError),
}

/// A motion moved onto the target skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct Retargeted {
    /// The target's frames, feet re-pinned, at the source's frame times.
    pub baked: Baked,
    /// Target leg length / source leg length: the root motion's scale.
    pub scale: f64,
    /// Target joints driven by a source joint.
    pub matched: usize,
    /// The source's contacts, per source foot.
    pub source_contacts: Vec<FootContacts>,
    /// The same contacts on the target's feet (positions: the target's).
    pub contacts: Vec<FootContacts>,
    /// Each target foot's skate over its contacts, after re-pinning.
    pub skate: Vec<FootSkate>,
}

/// The leg length of `skeleton` (m): its root's rest height above the lowest of its feet
/// ([`find_feet`]) at rest.
///
/// # Errors
/// [`RetargetError::NoFeet`], or [`RetargetError::NoLegs`] when the root is not above them.
pub fn leg_length(skeleton: &Skeleton) -> Result<f64, RetargetError> {
    let feet = find_feet(skeleton).map_err(RetargetError::NoFeet)?;
    let world = WorldTransforms::compute(skeleton, &Pose::rest(skeleton));
    let root = world.position(PointId::Joint(JointId::ROOT)).y;
    let lowest = feet
        .iter()
        .map(|f| world.position(*f).y)
        .fold(f64::INFINITY, f64::min);
    let length = root - lowest;
    if length > 1e-6 && length.is_finite() {
        Ok(length)
    } else {
        Err(RetargetError::NoLegs {
            skeleton: skeleton.name().to_owned(),
            length,
        })
    }
}

/// Moves the motion `frames` (at `times`, s, sampled at `fps`) of `source` onto `target`
/// with the joint pairs `map` (see the module docs); contacts found with `params`.
///
/// # Errors
/// [`RetargetError`]: feet not found by name, or a bake error.
pub fn retarget(
    source: &Skeleton,
    times: &[f64],
    frames: &[Pose],
    fps: f64,
    target: &Skeleton,
    map: &JointMap,
    params: &ContactParams,
) -> Result<Retargeted, RetargetError> {
    let source_feet = find_feet(source).map_err(RetargetError::NoFeet)?;
    let target_feet = find_feet(target).map_err(RetargetError::NoFeet)?;
    let scale = leg_length(target)? / leg_length(source)?;
    let floor = point_paths(source, frames, &source_feet)
        .iter()
        .flatten()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min);
    let floor = if floor.is_finite() { floor } else { 0.0 };
    let transfer = Transfer::new(source, target, map, scale, floor);
    let mut world = WorldTransforms::new(source);
    let raw: Vec<Pose> = frames
        .iter()
        .map(|f| {
            forward(source, f, &mut world);
            let mut out = Pose::rest(target);
            transfer.frame(target, map, &world, &mut out);
            out
        })
        .collect();
    // The source's frames hold no loop: a contact at either end goes on beyond it.
    let ends = Extrapolation::Clamp;
    let source_contacts = find_contacts(source, times, frames, &source_feet, params, ends);
    let paths = point_paths(target, &raw, &target_feet);
    let contacts: Vec<FootContacts> = source_contacts
        .iter()
        .zip(&target_feet)
        .zip(&paths)
        .map(|((c, &foot), path)| FootContacts {
            effector: foot,
            effector_name: target.point_name(foot).to_owned(),
            floor: path.iter().map(|p| p.y).fold(f64::INFINITY, f64::min),
            intervals: c
                .intervals
                .iter()
                .map(|iv| {
                    let mut iv = *iv;
                    let last = iv.last.min(path.len() - 1);
                    iv.position = pin_point(path, iv.first.min(last), last, ends);
                    iv
                })
                .collect(),
        })
        .collect();
    let clip = frame_clip(target, "retargeted", times, &raw)?;
    let tracks = contact_tracks(target, &contacts, params)?;
    let baked = bake(target, &clip, fps, &tracks, &mut IkFrameSolver::default())?;
    let skate = point_paths(target, &baked.frames, &target_feet)
        .iter()
        .zip(&contacts)
        .map(|(p, c)| foot_skate(p, &c.intervals))
        .collect();
    Ok(Retargeted {
        baked,
        scale,
        matched: map.len(),
        source_contacts,
        contacts,
        skate,
    })
}

//! Footskate cleanup, the whole job: find each foot's contacts in a motion, pin the foot over
//! each, solve the pins per frame and measure the skate before and after
//! ([`clean_up`]); and which points of a skeleton are its feet ([`find_feet`]).

use super::{
    AnimError, Baked, Clip, ClipBuilder, ContactParams, Extrapolation, FootContacts, FootSkate,
    IkFrameSolver, Interpolation, RotationInterpolation, bake, bake_plain, contact_tracks,
    find_contacts, foot_skate, largest_step, point_paths,
};
use crate::fk::WorldTransforms;
use crate::pose::Pose;
use crate::skeleton::{PointId, Side, Skeleton, body_part};

/// A cleaned motion and what the cleanup found and measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Cleaned {
    /// The cleaned frames (the input's frame grid), with the bake's pin metrics.
    pub baked: Baked,
    /// The contacts found, one entry per foot in the order given.
    pub contacts: Vec<FootContacts>,
    /// Each foot's skate over its contacts in the input motion.
    pub skate_before: Vec<FootSkate>,
    /// The same in the cleaned motion.
    pub skate_after: Vec<FootSkate>,
    /// The input's largest frame-to-frame step of any joint or effector (m).
    pub step_before: f64,
    /// The cleaned motion's (m): above `step_before` would be a pop.
    pub step_after: f64,
}

/// Cleans foot skate from `clip` sampled at `fps`: finds the contacts of each of `feet`
/// ([`find_contacts`] on the interpolated frames), pins each one ([`contact_tracks`]),
/// bakes with the pins solved per frame ([`bake`], [`IkFrameSolver`]) and measures the skate
/// of each foot over its contacts ([`foot_skate`]) before and after.
///
/// # Errors
/// As [`bake`].
pub fn clean_up(
    skeleton: &Skeleton,
    clip: &Clip,
    fps: f64,
    feet: &[PointId],
    params: &ContactParams,
) -> Result<Cleaned, AnimError> {
    let plain = bake_plain(skeleton, clip, fps)?;
    let contacts = find_contacts(
        skeleton,
        &plain.times,
        &plain.frames,
        feet,
        params,
        clip.extrapolation(),
    );
    let tracks = contact_tracks(skeleton, &contacts, params)?;
    let baked = bake(skeleton, clip, fps, &tracks, &mut IkFrameSolver::default())?;
    let skates = |frames: &[Pose]| -> Vec<FootSkate> {
        point_paths(skeleton, frames, feet)
            .iter()
            .zip(&contacts)
            .map(|(path, c)| foot_skate(path, &c.intervals))
            .collect()
    };
    Ok(Cleaned {
        skate_before: skates(&plain.frames),
        skate_after: skates(&baked.frames),
        step_before: largest_step(skeleton, &plain.frames),
        step_after: largest_step(skeleton, &baked.frames),
        contacts,
        baked,
    })
}

/// A clip keyed at every frame of a sampled motion (`times` in s, strictly increasing, one
/// pose each), linear between them (slerp for rotations), clamped: the clip of an imported
/// take, which reproduces its frames exactly at their times.
///
/// # Errors
/// [`AnimError`] for times that do not increase, or poses of another skeleton.
pub fn frame_clip(
    skeleton: &Skeleton,
    name: &str,
    times: &[f64],
    frames: &[Pose],
) -> Result<Clip, AnimError> {
    let mut b = ClipBuilder::new(skeleton, name);
    b.set_extrapolation(Extrapolation::Clamp);
    b.set_default_interpolation(Interpolation::Linear);
    b.set_default_rotation_interpolation(RotationInterpolation::Slerp);
    for (t, pose) in times.iter().zip(frames) {
        b.key_pose(*t, pose)?;
    }
    b.build()
}

/// The feet of a humanoid, left then right, found from its names ([`crate::skeleton::body_part`]):
/// per side, an effector that reads as a sole; else the lowest effector (at rest) below the
/// joint that reads as an ankle (a BVH `End Site`, imported as `ANKLE_end`); else that ankle
/// joint itself.
///
/// # Errors
/// A sentence naming the side that has no foot, for the caller's diagnostic (its hint: name
/// the feet).
pub fn find_feet(skeleton: &Skeleton) -> Result<Vec<PointId>, String> {
    let world = WorldTransforms::compute(skeleton, &Pose::rest(skeleton));
    let mut feet = Vec::new();
    for side in [Side::Left, Side::Right] {
        let sole = skeleton
            .effectors()
            .iter()
            .enumerate()
            .find(|(_, e)| body_part(e.name()) == Some((side, "sole")));
        let point = if let Some((i, _)) = sole {
            Some(PointId::Effector(crate::skeleton::EffectorId::from_index(
                i,
            )))
        } else {
            skeleton
                .joint_ids()
                .find(|&j| body_part(skeleton.joint(j).name()) == Some((side, "ankle")))
                .map(|ankle| {
                    let below = (0..skeleton.effectors().len())
                        .map(crate::skeleton::EffectorId::from_index)
                        .filter(|&e| skeleton.effector(e).joint() == ankle)
                        .map(PointId::Effector)
                        .min_by(|a, b| world.position(*a).y.total_cmp(&world.position(*b).y));
                    below.unwrap_or(PointId::Joint(ankle))
                })
        };
        match point {
            Some(p) => feet.push(p),
            None => {
                let side = if side == Side::Left { "left" } else { "right" };
                return Err(format!(
                    "skeleton `{}` has no joint or effector that reads as a {side} foot \
                     (an ankle such as `l_ankle`, `LeftFoot`, `foot.L`, or a sole `l_sole`)",
                    skeleton.name()
                ));
            }
        }
    }
    Ok(feet)
}

/// The feet named by `names` (joints or effectors), or found from the skeleton's names
/// ([`find_feet`]) when `names` is empty.
///
/// # Errors
/// A sentence for the caller's diagnostic, with a `help:` line: the closest names for a
/// name that is not there, or how to name the feet.
pub fn resolve_feet(skeleton: &Skeleton, names: &[String]) -> Result<Vec<PointId>, String> {
    if names.is_empty() {
        return find_feet(skeleton).map_err(|e| {
            format!("{e}\n  help: name the feet: `--feet LEFT,RIGHT` (joints or effectors)")
        });
    }
    names
        .iter()
        .map(|n| {
            skeleton.find_point(n).map_err(|_| {
                let all = skeleton
                    .joints()
                    .iter()
                    .map(|j| j.name().to_owned())
                    .chain(skeleton.effectors().iter().map(|e| e.name().to_owned()))
                    .collect::<Vec<_>>();
                let near = crate::skeleton::closest_names(n, all.iter().map(String::as_str));
                let hint = if near.is_empty() {
                    String::new()
                } else {
                    format!("\n  help: did you mean `{}`?", near.join("`, `"))
                };
                format!(
                    "skeleton `{}` has no joint or effector `{n}`{hint}",
                    skeleton.name()
                )
            })
        })
        .collect()
}

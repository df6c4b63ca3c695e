//! Which pose of a model `kinema render` draws: the first skeleton at rest, a named pose, or
//! an animation at a time, interpolated between its two nearest baked frames.

use thiserror::Error;

use super::{RenderOptions, svg};
use crate::export::interpolate_pose;
use crate::model::{Model, SkeletonIndex};
use crate::pose::Pose;
use crate::skeleton::Skeleton;

/// Which pose of a model to draw.
#[derive(Debug, Clone, PartialEq)]
pub enum RenderChoice {
    /// The first skeleton at rest.
    Rest,
    /// A named pose.
    Pose(String),
    /// An animation at a time (seconds), interpolated between its baked frames.
    Anim(String, f64),
}

/// Why a [`RenderChoice`] names nothing in a model.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ChoiceError {
    /// [`RenderChoice::Rest`] of a model without skeletons.
    #[error("the script defines no skeleton")]
    NoSkeleton,
    /// No pose of that name.
    #[error("no pose `{name}` (poses: {known})")]
    UnknownPose {
        /// The name asked for.
        name: String,
        /// The model's poses, comma-separated, or `none`.
        known: String,
    },
    /// No animation of that name.
    #[error("no animation `{name}` (animations: {known})")]
    UnknownAnimation {
        /// The name asked for.
        name: String,
        /// The model's animations, comma-separated, or `none`.
        known: String,
    },
    /// A pose or an animation whose skeleton index is not in the model (a broken model).
    #[error("the {what} has no skeleton")]
    MissingSkeleton {
        /// `pose` or `animation`.
        what: &'static str,
    },
    /// An animation baked to no frames.
    #[error("animation `{name}` has no frames")]
    NoFrames {
        /// The animation.
        name: String,
    },
}

impl ChoiceError {
    /// Whether the choice itself (a name given on the command line) is wrong, rather than
    /// the model: the CLI's usage errors.
    #[must_use]
    pub fn is_unknown_name(&self) -> bool {
        matches!(
            self,
            Self::UnknownPose { .. } | Self::UnknownAnimation { .. }
        )
    }
}

fn names<'a>(v: impl Iterator<Item = &'a str>) -> String {
    let list: Vec<&str> = v.collect();
    if list.is_empty() {
        "none".to_string()
    } else {
        list.join(", ")
    }
}

/// The skeleton a pose or an animation (`what`) of `model` names.
fn skeleton_of<'m>(
    model: &'m Model,
    index: SkeletonIndex,
    what: &'static str,
) -> Result<&'m Skeleton, ChoiceError> {
    model
        .skeleton(index)
        .ok_or(ChoiceError::MissingSkeleton { what })
}

/// The SVG of `model` in the chosen pose, titled `skeleton: what`.
///
/// # Errors
/// [`ChoiceError`] when the choice names nothing in the model or the model has nothing to
/// draw.
pub fn model_svg(model: &Model, choice: &RenderChoice) -> Result<String, ChoiceError> {
    let (skeleton, pose, title) = match choice {
        RenderChoice::Rest => {
            let s = model.skeletons.first().ok_or(ChoiceError::NoSkeleton)?;
            (s, Pose::rest(s), format!("{}: rest", s.name()))
        }
        RenderChoice::Pose(name) => {
            let p = model
                .find_pose(name)
                .ok_or_else(|| ChoiceError::UnknownPose {
                    name: name.clone(),
                    known: names(model.poses.iter().map(|p| p.name.as_str())),
                })?;
            let s = skeleton_of(model, p.skeleton, "pose")?;
            (s, p.pose.clone(), format!("{}: {name}", s.name()))
        }
        RenderChoice::Anim(name, t) => {
            let a = model.find_animation(name).ok_or_else(|| {
                let known = names(model.animations.iter().map(|a| a.name.as_str()));
                ChoiceError::UnknownAnimation {
                    name: name.clone(),
                    known,
                }
            })?;
            let s = skeleton_of(model, a.skeleton, "animation")?;
            let pose = pose_at(&a.times, &a.frames, *t)
                .ok_or_else(|| ChoiceError::NoFrames { name: name.clone() })?;
            (s, pose, format!("{}: {name} at {t}s", s.name()))
        }
    };
    let options = RenderOptions {
        title: Some(title),
        balance: balance(model, skeleton, &pose, choice),
        ..RenderOptions::default()
    };
    Ok(svg(skeleton, &pose, &options))
}

/// The centre of mass of `pose` when the model has the skeleton's masses, with the support
/// points of the chosen pose's balanced solve, if any.
fn balance(
    model: &Model,
    skeleton: &crate::skeleton::Skeleton,
    pose: &Pose,
    choice: &RenderChoice,
) -> Option<super::RenderBalance> {
    let index = model.find_skeleton(skeleton.name())?;
    let masses = model.masses_of(index)?;
    let m = crate::ik::balance::MassModel::new(skeleton, &masses.segments).ok()?;
    let com_world = m.com(&crate::fk::WorldTransforms::compute(skeleton, pose));
    let support_world = match choice {
        RenderChoice::Pose(name) => model
            .find_pose(name)
            .and_then(|p| p.solve.as_ref()?.balance.as_ref())
            .map(|b| b.support_world.clone())
            .unwrap_or_default(),
        _ => Vec::new(),
    };
    Some(super::RenderBalance {
        com_world,
        support_world,
    })
}

/// The pose at `t` seconds of frames sampled at `times` (ascending): clamped to the first and
/// last frame, between two frames interpolated as the glTF LINEAR sampler does
/// ([`interpolate_pose`]). `None` when there are no frames.
#[must_use]
pub fn pose_at(times: &[f64], frames: &[Pose], t: f64) -> Option<Pose> {
    let first = frames.first()?;
    match times.iter().position(|&x| x > t) {
        Some(0) => Some(first.clone()),
        None => frames.last().cloned(),
        Some(i) => {
            let (t0, t1) = (*times.get(i - 1)?, *times.get(i)?);
            let (a, b) = (frames.get(i - 1)?, frames.get(i)?);
            let u = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
            Some(interpolate_pose(a, b, u))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{BakedAnimation, NamedPose};

    fn bent(s: &Skeleton, angle: f64) -> Pose {
        let mut pose = Pose::rest(s);
        pose.set_coords(s, s.find("j0").unwrap(), &[angle]).unwrap();
        pose
    }

    fn angle(s: &Skeleton, pose: &Pose) -> f64 {
        pose.coords(s, s.find("j0").unwrap())[0]
    }

    #[test]
    fn pose_at_clamps_and_interpolates() {
        let s = crate::rigs::hinge_chain(2, 0.5).unwrap();
        let frames = [bent(&s, 0.0), bent(&s, 1.0), bent(&s, 3.0)];
        let times = [0.0, 1.0, 2.0];
        let at = |t| angle(&s, &pose_at(&times, &frames, t).unwrap());
        assert!((at(-5.0) - 0.0).abs() < 1e-12, "before the first frame");
        assert!((at(0.25) - 0.25).abs() < 1e-12);
        assert!((at(1.5) - 2.0).abs() < 1e-12);
        assert!((at(9.0) - 3.0).abs() < 1e-12, "after the last frame");
        assert!(pose_at(&[], &[], 0.0).is_none());
    }

    fn model() -> Model {
        let s = crate::rigs::hinge_chain(2, 0.5).unwrap();
        let pose = bent(&s, 0.5);
        let frames = vec![bent(&s, 0.0), bent(&s, 1.0)];
        Model {
            masses: vec![],
            poses: vec![NamedPose {
                name: "bent".into(),
                skeleton: SkeletonIndex(0),
                pose,
                solve: None,
            }],
            animations: vec![BakedAnimation {
                name: "wave".into(),
                skeleton: SkeletonIndex(0),
                fps: 1.0,
                times: vec![0.0, 1.0],
                frames,
                pins: vec![],
                goals: vec![],
                contacts: vec![],
                balance: Vec::new(),
            }],
            skeletons: vec![s],
        }
    }

    #[test]
    fn each_choice_draws_its_title() {
        let m = model();
        let rest = model_svg(&m, &RenderChoice::Rest).unwrap();
        assert!(rest.contains("chain2: rest"));
        let pose = model_svg(&m, &RenderChoice::Pose("bent".into())).unwrap();
        assert!(pose.contains("chain2: bent"));
        let anim = model_svg(&m, &RenderChoice::Anim("wave".into(), 0.5)).unwrap();
        assert!(anim.contains("chain2: wave at 0.5s"));
        assert_ne!(rest, pose);
    }

    #[test]
    fn unknown_names_list_the_known_ones() {
        let m = model();
        let e = model_svg(&m, &RenderChoice::Pose("nope".into())).unwrap_err();
        assert_eq!(e.to_string(), "no pose `nope` (poses: bent)");
        assert!(e.is_unknown_name());
        let e = model_svg(&m, &RenderChoice::Anim("nope".into(), 0.0)).unwrap_err();
        assert_eq!(e.to_string(), "no animation `nope` (animations: wave)");
        let e = model_svg(&Model::default(), &RenderChoice::Rest).unwrap_err();
        assert_eq!(e, ChoiceError::NoSkeleton);
        assert!(!e.is_unknown_name());
    }
}

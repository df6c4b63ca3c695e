//! The world transforms a report prints are finite, and the local transforms the files
//! write fit their numbers, or nothing is printed or written.
//!
//! A script's offsets and coordinates are each finite, but their sums along a chain need
//! not be: a root at `(0, 1e308, 0)` with a child `1e308` above it puts the child at
//! `y = inf`, which `eval --json` wrote as `null` and `eval` as `inf` (exit 0). And glTF
//! holds f32 (CONVENTIONS.md, Files): a joint slid `1e39` m from its parent is finite but
//! no glTF node or channel can hold it. [`first_unfit`] finds either, the one rule that the
//! checker (`lang::check`), the evaluator and the importer ask of every pose, so that what
//! `kinema check` passes `eval` prints and `run` writes; the exports still check what they
//! write, number by number.

use crate::fk::{WorldTransforms, forward, local_trs};
use crate::model::Model;
use crate::pose::Pose;
use crate::skeleton::{PointId, Skeleton};

/// The largest magnitude a file holds: glTF stores f32 (about 3.4e38).
pub const FILE_MAX: f64 = f32::MAX as f64;

/// The most joints a skeleton may have: a glTF skin addresses its joints with 16-bit
/// indices (`JOINTS_0` as unsigned short). The one limit that the checker
/// (`lang/check/fits.rs`), the glTF writer and the importer ask.
pub const MAX_SKIN_JOINTS: usize = u16::MAX as usize;

/// Why a point of a pose can be neither printed nor written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unfit {
    /// Its world position or rotation is not a finite number: the offsets and coordinates
    /// up the chain add up past f64 (1.8e308).
    World,
    /// Its local translation (its offset plus its slide, in the parent's frame) has a
    /// component past [`FILE_MAX`]: no glTF node or channel holds it.
    Local,
    /// At rest, it lies farther than [`FILE_MAX`] from the origin: the glTF skin's inverse
    /// bind matrix and the body mesh cannot hold it.
    Rest,
}

impl Unfit {
    /// The bound it passes, for messages: `1.8e308` or `3.4e38`.
    #[must_use]
    pub fn bound(self) -> String {
        match self {
            Unfit::World => format!("{:.1e}", f64::MAX),
            Unfit::Local | Unfit::Rest => format!("{FILE_MAX:.1e}"),
        }
    }
}

/// The name of point `p` of `s` (empty for a handle of another skeleton).
#[must_use]
pub fn point_name(s: &Skeleton, p: PointId) -> &str {
    match p {
        PointId::Joint(id) => s.get(id).map_or("", |j| j.name()),
        PointId::Effector(id) => s.effectors().get(id.index()).map_or("", |e| e.name()),
    }
}

/// What is wrong with point `p` of `s`, said for messages: "joint `a`: its world position
/// ... add up past 1.8e308 m".
#[must_use]
pub fn unfit_message(s: &Skeleton, p: PointId, why: Unfit) -> String {
    let kind = match p {
        PointId::Joint(_) => "joint",
        PointId::Effector(_) => "effector",
    };
    let name = point_name(s, p);
    let what = match why {
        Unfit::World => format!(
            "its world position or rotation is not a finite number (the offsets and coordinates \
             up the chain add up past {} m)",
            why.bound()
        ),
        Unfit::Local => format!(
            "its translation from its parent is past {} m, the largest number a glTF file holds",
            why.bound()
        ),
        Unfit::Rest => format!(
            "it rests farther than {} m from the origin, the largest number a glTF file holds",
            why.bound()
        ),
    };
    format!("{kind} `{name}`: {what}")
}

/// The first point of `s` (joints in depth-first order, then effectors) that `pose` leaves
/// unfit to print or write, and why; `None` when every point fits. `at_rest`: `pose` is the
/// skeleton's rest, whose world positions the glTF skin and mesh hold too ([`Unfit::Rest`]).
/// `world` is the caller's buffer ([`WorldTransforms::new`]), left holding the pose's
/// transforms.
pub fn first_unfit(
    s: &Skeleton,
    pose: &Pose,
    world: &mut WorldTransforms,
    at_rest: bool,
) -> Option<(PointId, Unfit)> {
    forward(s, pose, world);
    let fits = |x: f64| (x as f32).is_finite();
    let why = |p: PointId, local: glam::DVec3| {
        let w = world.point(p);
        if !(w.translation.is_finite() && w.matrix3.is_finite()) {
            Some(Unfit::World)
        } else if !local.to_array().into_iter().all(fits) {
            Some(Unfit::Local)
        } else if at_rest && !(w.translation.length() <= FILE_MAX) {
            Some(Unfit::Rest)
        } else {
            None
        }
    };
    let joints = s.joint_ids().find_map(|id| {
        let (local, _) = local_trs(s.joint(id), pose);
        let p = PointId::Joint(id);
        why(p, local).map(|u| (p, u))
    });
    joints.or_else(|| {
        (0..s.effectors().len()).find_map(|k| {
            let p = PointId::Effector(s.effector_id(k)?);
            why(p, s.effectors()[k].offset()).map(|u| (p, u))
        })
    })
}

/// The first place of `model` that cannot be printed or written ([`first_unfit`]): a
/// skeleton's rest, a pose or a sampled frame, said as "skeleton `t` at rest: joint `a`:
/// ..." or "animation `w` at 0.5 s: ...", or `None`. What a Rhai generator's model is asked
/// (a `.kin` script's is asked by the checker and the evaluator, with spans).
#[must_use]
pub fn first_unfit_model(model: &Model) -> Option<String> {
    for s in &model.skeletons {
        let mut world = WorldTransforms::new(s);
        if let Some((at, why)) = first_unfit(s, &Pose::rest(s), &mut world, true) {
            let what = unfit_message(s, at, why);
            return Some(format!("skeleton `{}` at rest: {what}", s.name()));
        }
    }
    for p in &model.poses {
        let Some(s) = model.skeleton(p.skeleton) else {
            continue;
        };
        let mut world = WorldTransforms::new(s);
        if let Some((at, why)) = first_unfit(s, &p.pose, &mut world, false) {
            return Some(format!("pose `{}`: {}", p.name, unfit_message(s, at, why)));
        }
    }
    for a in &model.animations {
        let Some(s) = model.skeleton(a.skeleton) else {
            continue;
        };
        let mut world = WorldTransforms::new(s);
        for (k, pose) in a.frames.iter().enumerate() {
            if let Some((at, why)) = first_unfit(s, pose, &mut world, false) {
                let t = a.times.get(k).copied().unwrap_or(f64::NAN);
                let what = unfit_message(s, at, why);
                return Some(format!("animation `{}` at {t} s: {what}", a.name));
            }
        }
    }
    None
}

/// The first joint or effector whose world position or rotation is not finite in a pose
/// or an animation frame of `model`, said as "pose `p`: joint `a`", or `None`.
#[must_use]
pub fn first_non_finite_world(model: &Model) -> Option<String> {
    for p in &model.poses {
        let Some(s) = model.skeleton(p.skeleton) else {
            continue;
        };
        if let Some((_, point)) = first_non_finite_pose(s, [&p.pose]) {
            return Some(format!("pose `{}`: {point}", p.name));
        }
    }
    for a in &model.animations {
        let Some(s) = model.skeleton(a.skeleton) else {
            continue;
        };
        if let Some((k, point)) = first_non_finite_pose(s, &a.frames) {
            let t = a.times.get(k).copied().unwrap_or(f64::NAN);
            return Some(format!("animation `{}` at {t} s: {point}", a.name));
        }
    }
    None
}

/// The first of `poses` (its index) in which a joint or effector of `s` has a world
/// transform that is not finite, with the point named ("joint `a`"), or `None`. What the
/// importer asks of a file's rest, poses and frames before it writes a script `eval` would
/// refuse.
pub fn first_non_finite_pose<'a>(
    s: &Skeleton,
    poses: impl IntoIterator<Item = &'a Pose>,
) -> Option<(usize, String)> {
    let mut world = WorldTransforms::new(s);
    poses
        .into_iter()
        .enumerate()
        .find_map(|(k, pose)| Some((k, non_finite_point(s, pose, &mut world)?)))
}

/// The first point of `s` whose world transform in `pose` is not finite, named.
fn non_finite_point(s: &Skeleton, pose: &Pose, world: &mut WorldTransforms) -> Option<String> {
    forward(s, pose, world);
    let bad = |p: PointId| !(world.position(p).is_finite() && world.rotation(p).is_finite());
    if let Some(id) = s.joint_ids().find(|&id| bad(PointId::Joint(id))) {
        return Some(format!("joint `{}`", s.joint(id).name()));
    }
    (0..s.effectors().len())
        .filter_map(|k| s.effector_id(k).map(|id| (k, id)))
        .find(|&(_, id)| bad(PointId::Effector(id)))
        .map(|(k, _)| format!("effector `{}`", s.effectors()[k].name()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::{JointDef, JointKind, SkeletonBuilder};
    use glam::DVec3;

    fn model_of(offset: f64) -> Model {
        let mut b = SkeletonBuilder::new("t");
        let r = b.add_root("r", DVec3::new(0.0, offset, 0.0)).unwrap();
        b.add_joint(
            r,
            JointDef::new("a", JointKind::Hinge { axis: DVec3::X }, DVec3::Y * offset),
        )
        .unwrap();
        let s = b.build().unwrap();
        let pose = Pose::rest(&s);
        Model {
            skeletons: vec![s],
            poses: vec![crate::model::NamedPose {
                name: "p".into(),
                skeleton: crate::model::SkeletonIndex(0),
                pose,
                solve: None,
            }],
            ..Default::default()
        }
    }

    #[test]
    fn first_unfit_finds_what_no_file_holds() {
        let at = |offset: f64, at_rest: bool| {
            let m = model_of(offset);
            let s = &m.skeletons[0];
            let mut world = WorldTransforms::new(s);
            first_unfit(s, &m.poses[0].pose, &mut world, at_rest)
                .map(|(p, why)| (point_name(s, p).to_owned(), why))
        };
        assert_eq!(at(1.0, true), None);
        // 1e39 m from the parent: finite, past f32, at the root already.
        assert_eq!(at(1e39, false), Some(("r".to_owned(), Unfit::Local)));
        // Each offset fits f32; `a` rests at 6e38 m, which only the rest must not.
        assert_eq!(at(3e38, true), Some(("a".to_owned(), Unfit::Rest)));
        assert_eq!(at(3e38, false), None);
        let m = model_of(3e38);
        let s = &m.skeletons[0];
        assert!(
            unfit_message(
                s,
                PointId::Joint(crate::skeleton::JointId::ROOT),
                Unfit::Local
            )
            .starts_with("joint `r`: its translation from its parent is past 3.4e38 m")
        );
        assert!(
            first_unfit_model(&m).is_some_and(|w| w.starts_with("skeleton `t` at rest: joint `a`"))
        );
    }

    #[test]
    fn finite_parts_that_sum_past_f64_are_found() {
        assert_eq!(first_non_finite_world(&model_of(1.0)), None);
        assert_eq!(
            first_non_finite_world(&model_of(1e308)).as_deref(),
            Some("pose `p`: joint `a`")
        );
    }
}

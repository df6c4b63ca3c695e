//! The world transforms a report prints are finite, or the report is not printed.
//!
//! A script's offsets and coordinates are each finite, but their sums along a chain need
//! not be: a root at `(0, 1e308, 0)` with a child `1e308` above it puts the child at
//! `y = inf`, which `eval --json` wrote as `null` and `eval` as `inf` (exit 0). The
//! exports refuse such a model by their own checks of what they write; `eval` asks this.

use crate::fk::{WorldTransforms, forward};
use crate::model::Model;
use crate::pose::Pose;
use crate::skeleton::{PointId, Skeleton};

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
    fn finite_parts_that_sum_past_f64_are_found() {
        assert_eq!(first_non_finite_world(&model_of(1.0)), None);
        assert_eq!(
            first_non_finite_world(&model_of(1e308)).as_deref(),
            Some("pose `p`: joint `a`")
        );
    }
}

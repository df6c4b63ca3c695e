//! What the importers produce: built skeletons and keyed poses, independent of the language,
//! so the `.kin` writer (in the CLI) and any other consumer can turn them into a script or a
//! [`Model`].

use std::collections::HashSet;

use crate::fk::{WorldTransforms, forward};
use crate::model::{BakedAnimation, Model, SkeletonIndex};
use crate::pose::Pose;
use crate::skeleton::{Skeleton, validate_name};

use super::channels::Interpolation;
use super::sampling::{interpolate_pose, resample};

/// An animation read from a file: one pose per key time.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedAnimation {
    /// Name (sanitised to Kinema's name rules).
    pub name: String,
    /// The skeleton it animates, an index into [`Imported::skeletons`].
    pub skeleton: SkeletonIndex,
    /// The file's frame rate (BVH `Frame Time`), or the rate guessed from the key spacing
    /// (glTF), in frames per second.
    pub fps: f64,
    /// Key times in seconds, strictly increasing.
    pub times: Vec<f64>,
    /// One pose per key.
    pub frames: Vec<Pose>,
    /// How the file interpolates between the keys: [`Interpolation::Step`] when every glTF
    /// channel was STEP, else [`Interpolation::Linear`] (CUBICSPLINE channels are sampled at
    /// their keys and at the keys of the other channels, exactly).
    pub interpolation: Interpolation,
}

impl ImportedAnimation {
    /// Whether the keys sit on the frame grid `t_0 + k / fps` (to 1e-6 s).
    #[must_use]
    pub fn is_uniform(&self) -> bool {
        let t0 = self.times.first().copied().unwrap_or(0.0);
        self.times
            .iter()
            .enumerate()
            .all(|(k, t)| (t - (t0 + k as f64 / self.fps)).abs() < 1e-6)
    }

    /// The animation as baked frames at its rate (resampled if its keys are not uniform).
    #[must_use]
    pub fn to_baked(&self) -> BakedAnimation {
        let baked = BakedAnimation {
            name: self.name.clone(),
            skeleton: self.skeleton,
            fps: self.fps,
            times: self.times.clone(),
            frames: self.frames.clone(),
            pins: Vec::new(),
            goals: Vec::new(),
        };
        if self.is_uniform() || self.interpolation == Interpolation::Step {
            return baked;
        }
        // Imported joints carry one rotation each: the rotation slots count the joints.
        let joints = self.frames.first().map_or(1, |p| p.rotations_all().len());
        resample(&baked, self.fps, joints).unwrap_or(baked)
    }
}

/// The result of an import.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Imported {
    /// The skeletons, built and validated.
    pub skeletons: Vec<Skeleton>,
    /// The animations.
    pub animations: Vec<ImportedAnimation>,
    /// What the importer guessed, renamed or dropped, one sentence each (joint-type guesses,
    /// names changed to fit the name rules, unsupported channels), for the user to read.
    pub notes: Vec<String>,
}

impl Imported {
    /// The imported data as a [`Model`]: the skeletons, and each animation baked at its rate.
    #[must_use]
    pub fn to_model(&self) -> Model {
        Model {
            skeletons: self.skeletons.clone(),
            poses: Vec::new(),
            animations: self
                .animations
                .iter()
                .map(ImportedAnimation::to_baked)
                .collect(),
        }
    }
}

/// The indices of the frames to keep so that linear interpolation between kept frames
/// (plain coordinates linearly, quaternions by slerp) reproduces every dropped frame's world
/// joint and effector positions within `tolerance` metres (`--reduce TOL`). The first and
/// last frames are always kept. Greedy: each kept frame reaches as far as the tolerance
/// allows.
#[must_use]
pub fn reduce_keys(
    skeleton: &Skeleton,
    times: &[f64],
    frames: &[Pose],
    tolerance: f64,
) -> Vec<usize> {
    let n = times.len().min(frames.len());
    if n <= 2 {
        return (0..n).collect();
    }
    let mut world = WorldTransforms::new(skeleton);
    let positions = |pose: &Pose, world: &mut WorldTransforms| {
        forward(skeleton, pose, world);
        world
            .joints()
            .iter()
            .chain(world.effectors())
            .map(|w| w.translation)
            .collect::<Vec<_>>()
    };
    let reference: Vec<_> = frames[..n]
        .iter()
        .map(|p| positions(p, &mut world))
        .collect();
    let fits = |i: usize, j: usize, world: &mut WorldTransforms| {
        (i + 1..j).all(|k| {
            let u = (times[k] - times[i]) / (times[j] - times[i]);
            let p = positions(&interpolate_pose(&frames[i], &frames[j], u), world);
            p.iter()
                .zip(&reference[k])
                .all(|(a, b)| (*a - *b).length() <= tolerance)
        })
    };
    let mut keep = vec![0];
    let mut i = 0;
    while i < n - 1 {
        let mut j = i + 1;
        while j + 1 < n && fits(i, j + 1, &mut world) {
            j += 1;
        }
        keep.push(j);
        i = j;
    }
    keep
}

/// Makes `raw` a valid Kinema name not in `used` (white space, control characters and
/// `[ ] . : /` become `_`, at most 63 bytes, `_2`, `_3`, ... against clashes), records it in
/// `used`, and notes the change when the name had to change.
pub(super) fn unique_name(
    raw: &str,
    used: &mut HashSet<String>,
    notes: &mut Vec<String>,
) -> String {
    let mut base: String = raw
        .chars()
        .map(|c| {
            if c.is_whitespace() || c.is_control() || matches!(c, '[' | ']' | '.' | ':' | '/') {
                '_'
            } else {
                c
            }
        })
        .collect();
    if base.is_empty() {
        base = "joint".into();
    }
    let cut = |s: &str, max: usize| {
        let mut end = s.len().min(max);
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        s[..end].to_string()
    };
    base = cut(&base, 63);
    let mut name = base.clone();
    let mut k = 2;
    while used.contains(&name) || validate_name(&name).is_err() {
        let suffix = format!("_{k}");
        name = format!("{}{suffix}", cut(&base, 63 - suffix.len()));
        k += 1;
    }
    if name != raw {
        notes.push(format!("`{raw}` is named `{name}` (Kinema's name rules)"));
    }
    used.insert(name.clone());
    name
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::skeleton::{JointDef, JointKind, SkeletonBuilder};
    use glam::DVec3;

    #[test]
    fn linear_motion_reduces_to_its_ends() {
        let mut b = SkeletonBuilder::new("s");
        let r = b.add_root("root", DVec3::ZERO).unwrap();
        b.add_joint(
            r,
            JointDef::new("j", JointKind::Hinge { axis: DVec3::Z }, DVec3::X),
        )
        .unwrap();
        let s = b.build().unwrap();
        let root = s.find("root").unwrap();
        let times: Vec<f64> = (0..10).map(|k| k as f64 / 10.0).collect();
        let frames: Vec<Pose> = times
            .iter()
            .map(|t| {
                let mut p = Pose::rest(&s);
                p.set_coords(&s, root, &[*t, 0.0, 0.0]).unwrap();
                p
            })
            .collect();
        assert_eq!(reduce_keys(&s, &times, &frames, 1e-9), vec![0, 9]);
        // A bend in the middle must be kept.
        let mut bent = frames.clone();
        bent[5].set_coords(&s, root, &[0.5, 0.3, 0.0]).unwrap();
        let kept = reduce_keys(&s, &times, &bent, 1e-3);
        assert!(kept.contains(&5), "{kept:?}");
    }
}

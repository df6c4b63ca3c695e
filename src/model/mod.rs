//! The evaluated model: what a `.kin` script or a Rhai generator produces and what the
//! exporters, the REPL and the CLI consume. It sits above the kinematics core and animation,
//! below the language, so exporters never depend on the language.
//!
//! Skeletons, poses and animations are addressed by typed indices; names are kept for
//! files and diagnostics.

use crate::pose::Pose;
use crate::skeleton::Skeleton;

/// Index of a skeleton in a [`Model`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SkeletonIndex(pub usize);

/// A named pose of one skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPose {
    /// The pose's name in the script.
    pub name: String,
    /// The skeleton it poses.
    pub skeleton: SkeletonIndex,
    /// Joint coordinates.
    pub pose: Pose,
}

/// A sampled animation: one pose per frame at `times` (seconds, strictly increasing), the
/// baked form that every reader shows the same way (CONVENTIONS.md, Files).
#[derive(Debug, Clone, PartialEq)]
pub struct BakedAnimation {
    /// The animation's name.
    pub name: String,
    /// The skeleton it animates.
    pub skeleton: SkeletonIndex,
    /// Sampling rate in frames per second.
    pub fps: f64,
    /// Frame times in seconds, `t_k = k / fps` and the last key included.
    pub times: Vec<f64>,
    /// One pose per frame.
    pub frames: Vec<Pose>,
}

/// Everything a script defines, evaluated.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Model {
    /// Skeletons in declaration order.
    pub skeletons: Vec<Skeleton>,
    /// Poses in declaration order.
    pub poses: Vec<NamedPose>,
    /// Animations, sampled.
    pub animations: Vec<BakedAnimation>,
}

impl Model {
    /// The skeleton at `index`, if any.
    #[must_use]
    pub fn skeleton(&self, index: SkeletonIndex) -> Option<&Skeleton> {
        self.skeletons.get(index.0)
    }

    /// Looks a skeleton up by name.
    #[must_use]
    pub fn find_skeleton(&self, name: &str) -> Option<SkeletonIndex> {
        self.skeletons
            .iter()
            .position(|s| s.name() == name)
            .map(SkeletonIndex)
    }

    /// Looks a pose up by name.
    #[must_use]
    pub fn find_pose(&self, name: &str) -> Option<&NamedPose> {
        self.poses.iter().find(|p| p.name == name)
    }

    /// Looks an animation up by name.
    #[must_use]
    pub fn find_animation(&self, name: &str) -> Option<&BakedAnimation> {
        self.animations.iter().find(|a| a.name == name)
    }
}

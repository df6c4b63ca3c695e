//! The evaluated model: what a `.kin` script or a Rhai generator produces and what the
//! exporters, the REPL and the CLI consume. It sits above the kinematics core and animation,
//! below the language, so exporters never depend on the language.
//!
//! Skeletons, poses and animations are addressed by typed indices; names are kept for
//! files and diagnostics.

mod gimbal;

pub use gimbal::{GimbalFinding, LockSite};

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
    /// The IK solves that produced the pose (`solve P2 from P1 { ik ... }`), if any.
    pub solve: Option<SolveSummary>,
}

/// What an IK solve reported, kept with the pose it produced (CONVENTIONS.md: every solver
/// returns a report, never only a pose).
#[derive(Debug, Clone, PartialEq)]
pub struct SolveSummary {
    /// The solver's name (`dls`, `ccd`, ...).
    pub method: String,
    /// Whether every goal was met within its tolerance.
    pub converged: bool,
    /// Iterations used.
    pub iterations: usize,
    /// Final position error, metres (the largest over the goals).
    pub position_error: f64,
    /// Final orientation error, radians (0 without orientation goals).
    pub orientation_error: f64,
    /// Why the solver stopped (`tolerance`, `max_iterations`, `stalled`, `unreachable`).
    pub stop_reason: String,
    /// The centre of mass and its distance from the support, for a solve with `balance`.
    pub balance: Option<BalanceSummary>,
}

/// Where a solve's balance ended: the centre of mass and its ground projection's distance
/// from the support (CONVENTIONS.md: +Y up, the ground is the XZ plane).
#[derive(Debug, Clone, PartialEq)]
pub struct BalanceSummary {
    /// The centre of mass, world space (metres).
    pub com: glam::DVec3,
    /// Distance of its ground projection from the support polygon or point (metres; 0
    /// inside the polygon).
    pub distance: f64,
    /// Whether the distance is within the balance's tolerance.
    pub met: bool,
    /// The support points where the solve left them, world space (metres): the support
    /// polygon is the convex hull of their ground projections (one point for `balance over
    /// (x, y, z)`).
    pub support_world: Vec<glam::DVec3>,
}

/// Drift of a pinned effector over its declared range (where the pin's weight is 1),
/// measured on the sampled frames, with the pin and without it (the numbers that show the
/// foot-sliding fix): the bake's measure, named by its animation.
#[derive(Debug, Clone, PartialEq)]
pub struct PinMetric {
    /// The animation.
    pub animation: String,
    /// What the bake measured.
    pub held: crate::anim::PinDrift,
}

/// A contact found by `pin A, B auto(..)` and pinned: an interval where the effector is low
/// and slow in the motion the keys make ([`crate::anim::find_contacts`]). Its pin is a goal
/// at the interval's mean position, measured among [`BakedAnimation::goals`].
#[derive(Debug, Clone, PartialEq)]
pub struct ContactMetric {
    /// The animation.
    pub animation: String,
    /// The effector.
    pub effector: String,
    /// Times of the first and last contact frame, seconds.
    pub range: [f64; 2],
    /// Frames in the interval.
    pub frames: usize,
}

impl std::fmt::Display for ContactMetric {
    /// `l_sole 0.000..0.533 s: 33 frames (found by `pin .. auto`, pinned)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [a, b] = self.range;
        let frames = crate::plural::count(self.frames, "frame");
        write!(
            f,
            "{} {a:.3}..{b:.3} s: {frames} (found by `pin .. auto`, pinned)",
            self.effector
        )
    }
}

impl PinMetric {
    /// The model's form of a bake's pin drift, named by its animation.
    #[must_use]
    pub fn of(animation: &str, p: &crate::anim::PinDrift) -> Self {
        Self {
            animation: animation.to_owned(),
            held: p.clone(),
        }
    }
}

/// The worst error of an IK goal over its declared range, measured on the sampled frames:
/// the bake's measure, named by its animation.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalMetric {
    /// The animation.
    pub animation: String,
    /// What the bake measured.
    pub reached: crate::anim::GoalError,
}

impl GoalMetric {
    /// The model's form of a bake's goal error, named by its animation.
    #[must_use]
    pub fn of(animation: &str, g: &crate::anim::GoalError) -> Self {
        Self {
            animation: animation.to_owned(),
            reached: g.clone(),
        }
    }
}

/// How well an animation's `balance over .. during` held: the CoM's ground projection's
/// distance from the support, measured on the sampled frames of its range.
#[derive(Debug, Clone, PartialEq)]
pub struct BalanceMetric {
    /// The animation.
    pub animation: String,
    /// What the bake measured.
    pub held: crate::anim::BalanceDrift,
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
    /// Pin drift per pinned effector (empty without pins).
    pub pins: Vec<PinMetric>,
    /// Worst error per IK goal (empty without goals).
    pub goals: Vec<GoalMetric>,
    /// The contacts `pin A, B auto(..)` found and pinned (empty without such a pin).
    pub contacts: Vec<ContactMetric>,
    /// How each `balance over .. during` held (empty without one).
    pub balance: Vec<BalanceMetric>,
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
    /// Segment masses of the skeletons that declare them (`mass` on joints), for the centre
    /// of mass (REPL `:com`, `kinema render`).
    pub masses: Vec<SkeletonMasses>,
}

/// The segment masses of one skeleton, as [`crate::ik::balance::MassModel::new`] takes them.
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonMasses {
    /// The skeleton.
    pub skeleton: SkeletonIndex,
    /// `(joint, mass in kg, centre in the joint's frame or None for the segment's midpoint)`.
    pub segments: Vec<(crate::skeleton::JointId, f64, Option<glam::DVec3>)>,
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

    /// The skeleton named `name`, if any.
    #[must_use]
    pub fn skeleton_named(&self, name: &str) -> Option<&Skeleton> {
        self.skeletons.iter().find(|s| s.name() == name)
    }

    /// Looks a pose up by name.
    #[must_use]
    pub fn find_pose(&self, name: &str) -> Option<&NamedPose> {
        self.poses.iter().find(|p| p.name == name)
    }

    /// The segment masses of skeleton `index`, if it declares any.
    #[must_use]
    pub fn masses_of(&self, index: SkeletonIndex) -> Option<&SkeletonMasses> {
        self.masses.iter().find(|m| m.skeleton == index)
    }

    /// Looks an animation up by name.
    #[must_use]
    pub fn find_animation(&self, name: &str) -> Option<&BakedAnimation> {
        self.animations.iter().find(|a| a.name == name)
    }
}

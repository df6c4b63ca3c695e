//! The seam between the evaluator and the layers that solve IK goals and bake
//! animations. The evaluator lowers a `solve` or an `animation` into core types (a
//! [`SolveRequest`], a [`BakeRequest`]) and hands it to a [`Backend`].
//!
//! [`CoreBackend`] (in `core_backend.rs`) implements it over `crate::ik` and `crate::anim`;
//! tests can plug in their own.

use glam::{DQuat, DVec3};

use crate::ik::{GoalTerms, Movable};
use crate::lang::ast::InterpMode;
use crate::lang::check::program::{SolverSpec, Timed};
use crate::model::{BakedAnimation, SkeletonIndex, SolveSummary};
use crate::pose::Pose;
use crate::skeleton::{JointId, PointId, Skeleton};

/// An IK goal in core terms.
#[derive(Clone, Debug)]
pub struct GoalRequest {
    /// The point that should reach the target.
    pub effector: PointId,
    /// Target position, world space (metres); for a path, its keys `(seconds, position)`.
    pub target: TargetRequest,
    /// Target orientation, world space.
    pub orient: Option<DQuat>,
    /// Relative weight (>= 0, default 1).
    pub weight: f64,
    /// Position tolerance (metres), if given.
    pub tolerance: Option<f64>,
    /// Top joint of the chain that may move (`None` = the whole path to the root).
    pub chain_from: Option<JointId>,
    /// Priority level (0 first; solves only).
    pub priority: u32,
}

impl GoalRequest {
    /// Its weight, tolerance and chain as the IK layer's [`GoalTerms`], what a plain goal
    /// and a task of the priority solver both take; what it leaves out keeps the default
    /// (the orientation tolerance, the path below the root).
    #[must_use]
    pub fn terms(&self) -> GoalTerms {
        let mut terms = GoalTerms {
            weight: self.weight,
            ..GoalTerms::default()
        };
        if let Some(tol) = self.tolerance {
            terms.position_tolerance = tol;
        }
        if let Some(from) = self.chain_from {
            terms.movable = Movable::Chain { from };
        }
        terms
    }
}

/// `balance over ..` lowered: the skeleton's segment masses and the support.
#[derive(Clone, Debug)]
pub struct BalanceRequest {
    /// `(joint, mass in kg, centre in the joint's frame or None for the midpoint)`, as
    /// [`crate::ik::balance::MassModel::new`] takes them.
    pub masses: Vec<(JointId, f64, Option<DVec3>)>,
    /// Where the centre of mass must stay.
    pub support: crate::ik::balance::Support,
    /// Weight within its level (> 0).
    pub weight: f64,
    /// Largest distance from the support that counts as met (metres), if given.
    pub tolerance: Option<f64>,
    /// Priority level (0 first).
    pub priority: u32,
}

/// Where a goal's target is.
#[derive(Clone, Debug, PartialEq)]
pub enum TargetRequest {
    /// A fixed point, world space (metres).
    Point(DVec3),
    /// A moving point: keys `(seconds, position)` and their interpolation.
    Path(InterpMode, Vec<(f64, DVec3)>),
}

/// `solve NAME from START { ik ... }` lowered.
#[derive(Clone, Debug)]
pub struct SolveRequest<'a> {
    /// The resulting pose's name.
    pub name: &'a str,
    /// The skeleton.
    pub skeleton: &'a Skeleton,
    /// The start pose (warm start).
    pub start: &'a Pose,
    /// The solver (`None` = the default, damped least squares).
    pub method: Option<&'a SolverSpec>,
    /// The goals, solved together.
    pub goals: Vec<GoalRequest>,
    /// The balance statement, if any.
    pub balance: Option<BalanceRequest>,
    /// Whether the task-priority solver runs the solve (a balance, or a priority other
    /// than 0; `method` is then `None`).
    pub prioritized: bool,
}

/// What one key of an animation sets.
#[derive(Clone, Debug)]
pub enum KeyRequest {
    /// A whole pose.
    Pose(Pose),
    /// Some joints: plain coordinates or rotations (`(joint, coords, rotation)`).
    Partial(Vec<(JointId, Vec<f64>, Option<DQuat>)>),
}

/// One keyframe lowered.
#[derive(Clone, Debug)]
pub struct KeyframeRequest {
    /// Time (seconds).
    pub time: f64,
    /// What it keys.
    pub value: KeyRequest,
    /// CSS easing of the segment arriving at this key.
    pub ease: Option<[f64; 4]>,
    /// Interpolation of the segment arriving at this key.
    pub interp: Option<InterpMode>,
}

/// `animation NAME on S { ... }` lowered.
#[derive(Clone, Debug)]
pub struct BakeRequest<'a> {
    /// The animation's name.
    pub name: &'a str,
    /// The skeleton's index in the model.
    pub skeleton_index: SkeletonIndex,
    /// The skeleton.
    pub skeleton: &'a Skeleton,
    /// Sampling rate (frames per second); the caller's `--fps` may override it.
    pub fps: Option<f64>,
    /// Cycle outside the key range (else clamp).
    pub looping: bool,
    /// Keys in strictly increasing time.
    pub keys: Vec<KeyframeRequest>,
    /// Default interpolation (`interpolate * MODE`).
    pub default_interp: Option<InterpMode>,
    /// Per-joint interpolation.
    pub interp: Vec<(JointId, InterpMode)>,
    /// IK goals over time ranges.
    pub ik: Vec<Timed<IkTrackRequest<'a>>>,
    /// Pinned points over time ranges (each keeps the world position it has at the range's
    /// start).
    pub pins: Vec<Timed<PointId>>,
    /// Effectors pinned over the contacts found in the keyed motion.
    pub auto_pins: Vec<AutoPinRequest>,
    /// The centre of mass kept over a support over time ranges ([`crate::anim::BalanceTrack`];
    /// the balance's weight and priority are unused: it is solved below the pins and goals).
    pub balance: Vec<Timed<BalanceRequest>>,
}

/// What `ik ... during t0..t1 [blend T]` holds, lowered.
#[derive(Clone, Debug)]
pub struct IkTrackRequest<'a> {
    /// The goal.
    pub goal: GoalRequest,
    /// Its solver (`None` = the default).
    pub method: Option<&'a SolverSpec>,
}

/// `pin A, B auto(..)` lowered: the contacts of each point are found in the motion the
/// keys make (without IK) and each is pinned ([`crate::anim::find_contacts`],
/// [`crate::anim::contact_tracks`]).
#[derive(Clone, Debug)]
pub struct AutoPinRequest {
    /// The points whose contacts are found.
    pub effectors: Vec<PointId>,
    /// The detection settings.
    pub params: crate::anim::ContactParams,
}

/// Solves IK goals and bakes animations for the evaluator.
pub trait Backend: Sync {
    /// Solves `req`, returning the pose and the solver's report.
    ///
    /// # Errors
    /// A message when the request cannot be solved at all (invalid input, or no solver).
    fn solve(&self, req: &SolveRequest<'_>) -> Result<(Pose, SolveSummary), String>;

    /// Samples `req` into frames.
    ///
    /// # Errors
    /// A message when the animation cannot be baked.
    fn bake(&self, req: &BakeRequest<'_>) -> Result<BakedAnimation, String>;

    /// Whether the work was cancelled (the REPL's Ctrl-C): the evaluator then stops at the
    /// item it is on. Never, by default.
    fn is_cancelled(&self) -> bool {
        false
    }
}

pub use crate::lang::eval::core_backend::CoreBackend;

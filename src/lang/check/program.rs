//! The checked program: every name resolved to an index, every value evaluated to SI
//! units. The checker produces it and the evaluator lowers it into the core's types.
//! Spans stay for diagnostics (`file` indexes [`Program::files`]).

use glam::{DQuat, DVec3};

use crate::lang::ast::{InterpMode, RotOrder, Span};
use crate::lang::report::SourceFile;

/// Where a definition is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Origin {
    /// Index into [`Program::files`].
    pub file: usize,
    /// Span in that file.
    pub span: Span,
}

/// A checked program (a file and everything it imports).
#[derive(Clone, Debug, Default)]
pub struct Program {
    /// The source files, the main file first.
    pub files: Vec<SourceFile>,
    /// Skeletons in declaration order.
    pub skeletons: Vec<SkeletonDef>,
    /// Poses (including solved ones) in declaration order.
    pub poses: Vec<PoseDef>,
    /// Animations in declaration order.
    pub animations: Vec<AnimationDef>,
}

/// A skeleton: joints in depth-first declaration order, parents before children.
#[derive(Clone, Debug)]
pub struct SkeletonDef {
    /// The skeleton's name.
    pub name: String,
    /// The joints; index 0 is the root.
    pub joints: Vec<JointDef>,
    /// Joint index by name (the first joint of a duplicated name).
    pub by_name: crate::skeleton::name_index::NameIndex,
    /// Where it is declared.
    pub origin: Origin,
}

impl SkeletonDef {
    /// Index of the joint called `name`.
    #[must_use]
    pub fn find(&self, name: &str) -> Option<usize> {
        self.by_name
            .find(name, |k| self.joints.get(k).map_or("", |j| j.name.as_str()))
    }

    /// True when `ancestor` is `joint` or on its path to the root.
    #[must_use]
    pub fn is_ancestor(&self, ancestor: usize, joint: usize) -> bool {
        std::iter::successors(Some(joint), |&i| self.joints.get(i).and_then(|d| d.parent))
            .any(|i| i == ancestor)
    }
}

/// One joint, root or effector.
#[derive(Clone, Debug)]
pub struct JointDef {
    /// Its name.
    pub name: String,
    /// Index of the parent joint (`None` for the root).
    pub parent: Option<usize>,
    /// Its motion.
    pub kind: JointKindDef,
    /// Offset from the parent, in the parent's frame (metres).
    pub offset_parent: DVec3,
    /// Rest orientation relative to the parent.
    pub rest: DQuat,
    /// Per-coordinate limits `[lo, hi]` (radians or metres), empty when unlimited.
    pub limits: Vec<(f64, f64)>,
    /// Swing cone half-angles of a free joint, about its local X and Z axes (radians; equal
    /// for a circular cone).
    pub swing: Option<(f64, f64)>,
    /// Twist range of a free joint about its local Y axis (radians).
    pub twist: Option<(f64, f64)>,
    /// `mass M [com at C]`: the mass of the segment the joint moves (kg, > 0) and its centre
    /// in the joint's frame (metres; `None` = the segment's midpoint,
    /// [`crate::ik::balance::MassModel::midpoint`]).
    pub mass: Option<(f64, Option<DVec3>)>,
    /// Where it is declared.
    pub origin: Origin,
}

/// The motion of a joint.
#[derive(Clone, Debug, PartialEq)]
pub enum JointKindDef {
    /// 6 DOF: position then orientation.
    Root,
    /// 1-3 orthonormal slide axes, in the joint's rest frame.
    Translational(Vec<DVec3>),
    /// One rotation axis (unit).
    Hinge(DVec3),
    /// Two perpendicular unit axes: `R(a1, q1) * R(a2, q2)`.
    Universal(DVec3, DVec3),
    /// Three Euler angles in an order.
    Gimbal(RotOrder),
    /// A ball joint.
    Free,
    /// A point fixed to its parent.
    Effector,
}

impl JointKindDef {
    /// Number of coordinates (the root counts 6, a free joint 3).
    #[must_use]
    pub fn dof(&self) -> usize {
        match self {
            JointKindDef::Root => 6,
            JointKindDef::Translational(a) => a.len(),
            JointKindDef::Hinge(_) => 1,
            JointKindDef::Universal(..) => 2,
            JointKindDef::Gimbal(_) | JointKindDef::Free => 3,
            JointKindDef::Effector => 0,
        }
    }

    /// The type's name as the language writes it.
    #[must_use]
    pub const fn name(&self) -> &'static str {
        match self {
            JointKindDef::Root => "root",
            JointKindDef::Translational(_) => "translational",
            JointKindDef::Hinge(_) => "hinge",
            JointKindDef::Universal(..) => "universal",
            JointKindDef::Gimbal(_) => "gimbal",
            JointKindDef::Free => "free",
            JointKindDef::Effector => "effector",
        }
    }
}

/// The value given to one joint.
#[derive(Clone, Debug, PartialEq)]
pub enum JointValue {
    /// Coordinates of a hinge (1), universal (2), gimbal (3) or translational (n) joint
    /// (radians or metres).
    Coords(Vec<f64>),
    /// The rotation of a free joint, relative to its rest.
    Rotation(DQuat),
    /// The root's position in the parent (world) frame (metres).
    RootPosition(DVec3),
    /// The root's orientation in world space.
    RootOrientation(DQuat),
}

/// A value for joint `joint`, with where it is written.
#[derive(Clone, Debug)]
pub struct Assigned {
    /// Joint index in the skeleton.
    pub joint: usize,
    /// The value.
    pub value: JointValue,
    /// Where it is written.
    pub origin: Origin,
}

/// A pose: a base and the joints it sets.
#[derive(Clone, Debug)]
pub struct PoseDef {
    /// The pose's name.
    pub name: String,
    /// Skeleton index.
    pub skeleton: usize,
    /// Pose it starts from (`None` = rest).
    pub base: Option<usize>,
    /// Joints set explicitly.
    pub values: Vec<Assigned>,
    /// IK goals that turn the base into this pose (`solve`), else empty.
    pub solve: Option<SolveDef>,
    /// Where it is declared.
    pub origin: Origin,
}

/// How a solve runs: the goals and the method.
#[derive(Clone, Debug)]
pub struct SolveDef {
    /// The solver for all goals (`None` = the default solver).
    pub method: Option<SolverSpec>,
    /// The goals, solved together.
    pub goals: Vec<GoalDef>,
    /// `balance over ..`: the centre of mass kept over the support, in the same stack.
    pub balance: Option<BalanceDef>,
}

impl SolveDef {
    /// Whether the solve needs the task-priority solver ([`crate::ik::PrioritySolver`]): a
    /// balance statement, or a goal with a priority other than 0.
    #[must_use]
    pub fn is_prioritized(&self) -> bool {
        self.balance.is_some() || self.goals.iter().any(|g| g.priority != 0)
    }
}

/// Where a balance statement keeps the centre of mass.
#[derive(Clone, Debug, PartialEq)]
pub enum SupportDef {
    /// Inside the convex hull of these points' ground projections (skeleton indices, as
    /// [`GoalDef::effector`]).
    Points(Vec<usize>),
    /// Above this world point (metres).
    Point(DVec3),
}

/// `balance over SUPPORT [weight W] [tolerance T] [priority N]`.
#[derive(Clone, Debug)]
pub struct BalanceDef {
    /// The support.
    pub support: SupportDef,
    /// Weight within its level (> 0, default 1).
    pub weight: f64,
    /// Largest distance of the CoM's ground projection from the support that counts as met
    /// (metres), if given.
    pub tolerance: Option<f64>,
    /// Priority level (0 first).
    pub priority: u32,
    /// Where it is written.
    pub origin: Origin,
}

/// `using METHOD(params)`, checked against the one table of methods and parameters
/// ([`crate::ik::params::METHODS`]).
pub type SolverSpec = crate::ik::MethodConfig;

/// Where an IK target is.
#[derive(Clone, Debug, PartialEq)]
pub enum TargetDef {
    /// A fixed point, world space (metres).
    Point(DVec3),
    /// A moving point: `(time s, position m)` keys, strictly increasing in time.
    Path {
        /// Interpolation between keys (default linear).
        mode: InterpMode,
        /// The keys.
        keys: Vec<(f64, DVec3)>,
    },
}

/// An IK goal.
#[derive(Clone, Debug)]
pub struct GoalDef {
    /// The joint or effector that should reach the target.
    pub effector: usize,
    /// The target position.
    pub target: TargetDef,
    /// The target orientation, world space.
    pub orient: Option<DQuat>,
    /// Relative weight (default 1).
    pub weight: f64,
    /// Position tolerance (metres), if given.
    pub tolerance: Option<f64>,
    /// Top joint of the chain that may move (`None` = the whole path to the root).
    pub chain_from: Option<usize>,
    /// Priority level (0, the default, first; solves only).
    pub priority: u32,
    /// Where it is written.
    pub origin: Origin,
}

/// An animation.
#[derive(Clone, Debug)]
pub struct AnimationDef {
    /// Its name.
    pub name: String,
    /// Skeleton index.
    pub skeleton: usize,
    /// Sampling rate (frames per second), if declared.
    pub fps: Option<f64>,
    /// Cycle outside the key range (else clamp).
    pub looping: bool,
    /// Keys in strictly increasing time.
    pub keys: Vec<KeyDef>,
    /// Default interpolation for every channel (`interpolate * MODE`).
    pub default_interp: Option<InterpMode>,
    /// Per-joint interpolation (`interpolate JOINT MODE`).
    pub interp: Vec<(usize, InterpMode)>,
    /// IK goals over time ranges.
    pub ik: Vec<Timed<IkTrackDef>>,
    /// Pinned effectors over time ranges.
    pub pins: Vec<Timed<PinDef>>,
    /// Effectors pinned over the contacts found in the motion (`pin A, B auto(..)`).
    pub auto_pins: Vec<AutoPinDef>,
    /// The centre of mass kept over a support over time ranges (`balance over .. during`;
    /// its weight and priority are the defaults: an animation's balance is solved below its
    /// pins and goals).
    pub balance: Vec<Timed<BalanceDef>>,
    /// Where it is declared.
    pub origin: Origin,
}

/// One keyframe.
#[derive(Clone, Debug)]
pub struct KeyDef {
    /// Time (seconds).
    pub time: f64,
    /// A whole pose (index into [`Program::poses`]) or some joints.
    pub value: KeyValueDef,
    /// Easing of the segment arriving at this key: CSS `cubic-bezier(x1, y1, x2, y2)`.
    pub ease: Option<[f64; 4]>,
    /// Interpolation of the segment arriving at this key.
    pub interp: Option<InterpMode>,
    /// Where it is written.
    pub origin: Origin,
}

/// What a key sets.
#[derive(Clone, Debug)]
pub enum KeyValueDef {
    /// Every joint, from a pose.
    Pose(usize),
    /// Every joint at rest (`0s: rest`).
    Rest,
    /// Only these joints.
    Partial(Vec<Assigned>),
}

/// What an `ik`, `pin` or `balance` statement of an animation holds (`what`) and the time
/// range it holds it over (`during t0..t1 [blend T]`), checked: the one timing of the AST's
/// [`Track`](crate::lang::ast::Track), which the evaluator's requests keep
/// ([`Timed::lower`]).
#[derive(Clone, Debug)]
pub struct Timed<T> {
    /// What is held.
    pub what: T,
    /// Start and end of the range (seconds).
    pub range: (f64, f64),
    /// Blend-in/out time inside each edge of the range (seconds; 0: none).
    pub blend: f64,
}

impl<T> Timed<T> {
    /// `f` of what is held, over the same range and blend (a record lowered one layer
    /// down).
    pub fn lower<'a, U>(&'a self, f: impl FnOnce(&'a T) -> U) -> Timed<U> {
        Timed {
            what: f(&self.what),
            range: self.range,
            blend: self.blend,
        }
    }
}

/// What `ik ... during t0..t1 [blend T]` holds.
#[derive(Clone, Debug)]
pub struct IkTrackDef {
    /// The goal.
    pub goal: GoalDef,
    /// The solver.
    pub method: Option<SolverSpec>,
}

/// `pin A, B auto(name: value, ...)`: each effector pinned over the intervals where it is
/// low and slow in the keyed motion ([`crate::anim::find_contacts`]).
#[derive(Clone, Debug)]
pub struct AutoPinDef {
    /// The effectors (skeleton point indices, as [`PinDef::effector`]).
    pub effectors: Vec<usize>,
    /// The detection settings: the table's defaults with the written ones set.
    pub params: crate::anim::ContactParams,
    /// Where it is written.
    pub origin: Origin,
}

/// What `pin EFF during t0..t1 [blend T]` holds.
#[derive(Clone, Debug)]
pub struct PinDef {
    /// The effector.
    pub effector: usize,
    /// Where it is written.
    pub origin: Origin,
}

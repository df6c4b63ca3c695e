//! Skeletons, poses, IK solves and animations in the Kinema AST.

use super::expr::{Axis, Expr, RotOrder};
use crate::lang::syntax::span::{Ident, Span};

/// `skeleton NAME { root ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    /// The skeleton's name.
    pub name: Ident,
    /// Its root joint (6 DOF: position, then orientation).
    pub root: Joint,
    /// Span of the item.
    pub span: Span,
}

/// A root, joint or effector declaration, with its children.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Its name, unique in the skeleton.
    pub name: Ident,
    /// Root, a moving joint, or an effector point.
    pub kind: JointKind,
    /// `at (x, y, z)`: offset from the parent, in the parent's frame (metres).
    pub offset: Option<Expr>,
    /// `rest ROT`: rest orientation relative to the parent.
    pub rest: Option<Expr>,
    /// `limits(...)`: per-coordinate ranges, or swing/twist for a free joint.
    pub limits: Option<Limits>,
    /// `mass M [com at (x, y, z)]`: the mass of the segment the joint moves.
    pub mass: Option<Mass>,
    /// Child joints and effectors in declaration order.
    pub children: Vec<Joint>,
    /// Whether a `{ }` body was written (kept so formatting round-trips).
    pub has_body: bool,
    /// Span of the declaration including its body.
    pub span: Span,
}

impl Joint {
    /// A declaration with no attributes, children or body yet.
    #[must_use]
    pub fn new(name: Ident, kind: JointKind, span: Span) -> Self {
        Joint {
            name,
            kind,
            offset: None,
            rest: None,
            limits: None,
            mass: None,
            children: Vec::new(),
            has_body: false,
            span,
        }
    }
}

/// What a declaration in a skeleton is.
#[derive(Clone, Debug, PartialEq)]
pub enum JointKind {
    /// `root NAME`: 6 DOF.
    Root,
    /// `joint NAME: TYPE`.
    Joint(JointType),
    /// `effector NAME`: a point fixed to its parent, no DOF.
    Effector,
}

/// A joint type with its parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct JointType {
    /// The type.
    pub kind: JointTypeKind,
    /// Span of the type, e.g. `hinge(x)`.
    pub span: Span,
}

/// The joint types of CONVENTIONS.md.
#[derive(Clone, Debug, PartialEq)]
pub enum JointTypeKind {
    /// `translational(a1[, a2[, a3]])`: 1-3 slide axes (metres).
    Translational(Vec<Axis>),
    /// `hinge(axis)`: one angle.
    Hinge(Axis),
    /// `universal(a1, a2)`: `R(a1, q1) * R(a2, q2)`.
    Universal(Axis, Axis),
    /// `gimbal(ORDER)`: three Euler angles.
    Gimbal(RotOrder, Span),
    /// `free`: a ball joint, a unit quaternion.
    Free,
}

impl JointTypeKind {
    /// The type's keyword.
    #[must_use]
    pub const fn keyword(&self) -> &'static str {
        match self {
            JointTypeKind::Translational(_) => "translational",
            JointTypeKind::Hinge(_) => "hinge",
            JointTypeKind::Universal(..) => "universal",
            JointTypeKind::Gimbal(..) => "gimbal",
            JointTypeKind::Free => "free",
        }
    }
}

/// `limits(...)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// The entries in order.
    pub items: Vec<LimitItem>,
    /// Span of `limits(...)`.
    pub span: Span,
}

/// One entry of `limits(...)`.
#[derive(Clone, Debug, PartialEq)]
pub enum LimitItem {
    /// `lo..hi` for the next coordinate.
    Range(Range),
    /// `swing: ANGLE`: cone half-angle of a free joint.
    Swing(Expr, Span),
    /// `twist: lo..hi`: twist range of a free joint.
    Twist(Range, Span),
}

/// `mass M [com at (x, y, z)]` on a root or joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Mass {
    /// The segment's mass (kg).
    pub value: Expr,
    /// `com at (x, y, z)`: the centre of the segment's mass in the joint's frame (metres);
    /// `None` = the segment's midpoint.
    pub com: Option<Expr>,
    /// Span of the attribute.
    pub span: Span,
}

/// `lo..hi`.
#[derive(Clone, Debug, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: Expr,
    /// Upper end.
    pub hi: Expr,
    /// Span of the range.
    pub span: Span,
}

/// `pose NAME on SKELETON [from rest|from POSE] { assignments }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// The pose's name.
    pub name: Ident,
    /// The skeleton it poses.
    pub skeleton: Ident,
    /// What unassigned joints take (`None` = rest, written as nothing).
    pub base: Option<PoseBase>,
    /// `joint = value` lines.
    pub body: PoseBody,
    /// Span of the item.
    pub span: Span,
}

/// `from rest` or `from POSE`.
#[derive(Clone, Debug, PartialEq)]
pub enum PoseBase {
    /// `from rest`.
    Rest(Span),
    /// `from OTHER`.
    Pose(Ident),
}

/// `{ joint = value ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseBody {
    /// The assignments in order.
    pub assignments: Vec<Assignment>,
    /// Span of the braces.
    pub span: Span,
}

/// `joint = value` or `root.position = (..)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Assignment {
    /// The joint.
    pub joint: Ident,
    /// `.position` / `.orientation` for a root.
    pub field: Option<Ident>,
    /// The value.
    pub value: Expr,
    /// Span of the line.
    pub span: Span,
}

/// `solve NAME from POSE [on SKELETON] [using M(..)] { ik ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Solve {
    /// The resulting pose's name.
    pub name: Ident,
    /// The start pose.
    pub from: Ident,
    /// Optional skeleton (must match the start pose's).
    pub skeleton: Option<Ident>,
    /// Default solver for the goals.
    pub using: Option<Using>,
    /// The goals, solved together.
    pub goals: Vec<Goal>,
    /// `balance over ...` statements, solved with the goals (the checker takes one).
    pub balance: Vec<Balance>,
    /// Span of the item.
    pub span: Span,
}

/// `balance over A, B [weight W] [tolerance T] [priority N]` or `balance over (x, y, z) ..`:
/// the centre of mass kept above the support polygon of points, or above a point.
#[derive(Clone, Debug, PartialEq)]
pub struct Balance {
    /// Where the centre of mass must stay.
    pub support: BalanceSupport,
    /// `weight`, `tolerance` and `priority` in the order written.
    pub options: Vec<GoalOption>,
    /// Span of the statement.
    pub span: Span,
}

/// The support of a [`Balance`].
#[derive(Clone, Debug, PartialEq)]
pub enum BalanceSupport {
    /// Inside the convex hull of these effectors' or joints' ground projections.
    Points(Vec<Ident>),
    /// Above this world point (an expression in parentheses, metres).
    Point(Expr),
}

/// `ik EFFECTOR -> TARGET [options]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Goal {
    /// The effector or joint that should reach the target.
    pub effector: Ident,
    /// The target position.
    pub target: Target,
    /// Options in the order written.
    pub options: Vec<GoalOption>,
    /// Span of the goal.
    pub span: Span,
}

/// A target position: fixed, or a path over time (animations only).
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A position in world space (metres).
    Point(Expr),
    /// `path [MODE] { t: (x, y, z) ... }`.
    Path(Path),
}

/// `path [MODE] { t: (x,y,z), ... }`: a moving target.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    /// Interpolation between the path keys (default linear).
    pub mode: Option<(InterpMode, Span)>,
    /// `(time, position)` keys.
    pub keys: Vec<(Expr, Expr)>,
    /// Span of the path.
    pub span: Span,
}

/// An option on an IK goal.
#[derive(Clone, Debug, PartialEq)]
pub enum GoalOption {
    /// `orient ROT`: target orientation in world space.
    Orient(Expr, Span),
    /// `weight W`: relative weight (>= 0).
    Weight(Expr, Span),
    /// `tolerance T`: position tolerance (metres).
    Tolerance(Expr, Span),
    /// `chain JOINT`: only joints from JOINT down to the effector move.
    Chain(Ident, Span),
    /// `using METHOD(params)`.
    Using(Using),
    /// `priority N`: the goal's level (0 first; a larger level acts in the null space of
    /// the smaller ones).
    Priority(Expr, Span),
}

/// The keywords of the goal options (`goal_opt` in grammar/kinema.pest), as
/// [`GoalOption::keyword`] names them.
pub const GOAL_OPTION_NAMES: [&str; 6] = [
    "orient",
    "weight",
    "tolerance",
    "chain",
    "using",
    "priority",
];

impl GoalOption {
    /// The option's keyword.
    #[must_use]
    pub const fn keyword(&self) -> &'static str {
        match self {
            GoalOption::Orient(..) => "orient",
            GoalOption::Weight(..) => "weight",
            GoalOption::Tolerance(..) => "tolerance",
            GoalOption::Chain(..) => "chain",
            GoalOption::Using(_) => "using",
            GoalOption::Priority(..) => "priority",
        }
    }

    /// Span of the option.
    #[must_use]
    pub fn span(&self) -> Span {
        match self {
            GoalOption::Orient(_, s)
            | GoalOption::Weight(_, s)
            | GoalOption::Tolerance(_, s)
            | GoalOption::Chain(_, s)
            | GoalOption::Priority(_, s) => *s,
            GoalOption::Using(u) => u.span,
        }
    }
}

/// `using METHOD(name: value, ...)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Using {
    /// The solver: `dls`, `ccd`, `fabrik`, ...
    pub method: Ident,
    /// Named parameters.
    pub params: Vec<(Ident, Expr)>,
    /// Whether parentheses were written.
    pub has_parens: bool,
    /// Span of the clause.
    pub span: Span,
}

/// `animation NAME on SKELETON { ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    /// The animation's name.
    pub name: Ident,
    /// The skeleton it animates.
    pub skeleton: Ident,
    /// Statements in order.
    pub stmts: Vec<AnimStmt>,
    /// `= retarget "FILE" (..)`: the keys come from a motion file (then the body is
    /// optional and holds no keys).
    pub source: Option<Box<Retarget>>,
    /// Span of the item.
    pub span: Span,
}

/// `= retarget "FILE" (name: value, ...)`: a motion file's animation moved onto the
/// animation's skeleton ([`crate::retarget::retarget`]); the options are rows of
/// [`crate::retarget::RETARGET_OPTIONS`] and [`crate::anim::CONTACT_PARAMS`].
#[derive(Clone, Debug, PartialEq)]
pub struct Retarget {
    /// The motion file's path as written, relative to this file.
    pub path: String,
    /// Span of the string literal.
    pub path_span: Span,
    /// The options in order.
    pub options: Vec<(Ident, RetargetValue)>,
    /// Whether parentheses were written.
    pub has_parens: bool,
    /// Span of `= retarget ... )`.
    pub span: Span,
}

/// The value of a retarget option: a string (a file, a name) or an expression.
#[derive(Clone, Debug, PartialEq)]
pub enum RetargetValue {
    /// A string literal's text (without quotes) and the literal's span.
    Text(String, Span),
    /// Anything else.
    Expr(Expr),
}

impl RetargetValue {
    /// The span of the value as written.
    #[must_use]
    pub fn span(&self) -> Span {
        match self {
            Self::Text(_, s) => *s,
            Self::Expr(e) => e.span,
        }
    }
}

/// A statement in an animation body.
#[derive(Clone, Debug, PartialEq)]
pub enum AnimStmt {
    /// `fps N`: sampling rate (frames per second), also the rate of `f` times.
    Fps(Expr, Span),
    /// `loop`: cycle outside the key range.
    Loop(Span),
    /// `clamp`: hold the end values outside the key range (the default).
    Clamp(Span),
    /// `interpolate JOINT|* MODE`.
    Interpolate {
        /// The joint, or `None` for `*` (every joint).
        joint: Option<Ident>,
        /// The interpolant.
        mode: InterpMode,
        /// Span of the mode name.
        mode_span: Span,
        /// Span of the statement.
        span: Span,
    },
    /// A keyframe.
    Key(Key),
    /// `ik ..`, `pin EFF` or `balance ..`, held `during t0..t1 [blend T]`.
    Track(Box<Track>),
    /// `pin EFF, EFF auto(name: value, ...)`: each effector pinned over the contacts found
    /// in the motion (low and slow: [`crate::anim::CONTACT_PARAMS`]).
    PinAuto {
        /// The effectors, at least one.
        effectors: Vec<Ident>,
        /// `name: value` parameters, in written order.
        params: Vec<(Ident, Expr)>,
        /// Span of the statement.
        span: Span,
    },
}

/// What `ik`, `pin` and `balance` in an animation share: something held over a time range
/// and faded in and out over a blend time. One node, so that every pass reads the range and
/// the blend in one place and only the held thing differs.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// What is held.
    pub what: Held,
    /// When it is active.
    pub during: Range,
    /// Blend-in/out time (for a balance, the ramp time inside each edge of the range).
    pub blend: Option<Expr>,
    /// Span of the statement.
    pub span: Span,
}

/// What a [`Track`] holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Held {
    /// `ik EFF -> TARGET [options]`: the goal.
    Ik(Goal),
    /// `pin EFF`: the effector that keeps its world position.
    Pin(Ident),
    /// `balance over A, B [tolerance T]`: on every frame of the range the centre of mass
    /// over the support, below the pins and goals ([`crate::anim::BalancePass`]); its span
    /// is the statement's.
    Balance(Balance),
}

/// `TIME: POSE` or `TIME: { partial pose }` with options.
#[derive(Clone, Debug, PartialEq)]
pub struct Key {
    /// Key time.
    pub time: Expr,
    /// What is keyed.
    pub value: KeyValue,
    /// `ease ...` for the segment arriving at this key.
    pub ease: Option<(Easing, Span)>,
    /// `interpolate MODE` for the segment arriving at this key.
    pub interp: Option<(InterpMode, Span)>,
    /// Span of the key.
    pub span: Span,
}

/// The value of a key.
#[derive(Clone, Debug, PartialEq)]
pub enum KeyValue {
    /// A named pose: keys every joint.
    Pose(Ident),
    /// `{ joint = value ... }`: keys only the listed joints.
    Partial(PoseBody),
}

/// The easings as written after `ease` (the last takes four numbers in parentheses).
pub const EASING_NAMES: [&str; 4] = ["in", "out", "in-out", "cubic-bezier"];

/// Easing of a segment.
#[derive(Clone, Debug, PartialEq)]
pub enum Easing {
    /// `in`: CSS ease-in `cubic-bezier(0.42, 0, 1, 1)`.
    In,
    /// `out`: CSS ease-out `cubic-bezier(0, 0, 0.58, 1)`.
    Out,
    /// `in-out`: CSS ease-in-out `cubic-bezier(0.42, 0, 0.58, 1)`.
    InOut,
    /// `cubic-bezier(x1, y1, x2, y2)` as in CSS.
    CubicBezier(Box<[Expr; 4]>),
}

/// An interpolant for a channel or a segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InterpMode {
    /// Hold the previous key's value.
    Step,
    /// Linear in the coordinates.
    Linear,
    /// Cubic Bezier with automatic handles.
    Bezier,
    /// Catmull-Rom (interpolating, C1).
    CatmullRom,
    /// Uniform cubic B-spline (approximating: does not pass through its keys).
    BSpline,
    /// Quaternion slerp, shortest arc.
    Slerp,
    /// Normalised linear quaternion interpolation.
    Nlerp,
    /// Spherical quadrangle (smooth quaternion spline).
    Squad,
    /// Per-angle Euler curves of a gimbal joint.
    Euler,
}

impl InterpMode {
    /// Every mode, in the grammar's order.
    pub const ALL: [InterpMode; 9] = [
        InterpMode::Step,
        InterpMode::Linear,
        InterpMode::Bezier,
        InterpMode::CatmullRom,
        InterpMode::BSpline,
        InterpMode::Slerp,
        InterpMode::Nlerp,
        InterpMode::Squad,
        InterpMode::Euler,
    ];

    /// The mode's name as written.
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            InterpMode::Step => "step",
            InterpMode::Linear => "linear",
            InterpMode::Bezier => "bezier",
            InterpMode::CatmullRom => "catmull-rom",
            InterpMode::BSpline => "bspline",
            InterpMode::Slerp => "slerp",
            InterpMode::Nlerp => "nlerp",
            InterpMode::Squad => "squad",
            InterpMode::Euler => "euler",
        }
    }

    /// Parses a mode name.
    #[must_use]
    pub fn parse(s: &str) -> Option<InterpMode> {
        InterpMode::ALL.into_iter().find(|m| m.as_str() == s)
    }

    /// True for the quaternion-only interpolants.
    #[must_use]
    pub const fn is_rotational(self) -> bool {
        matches!(
            self,
            InterpMode::Slerp | InterpMode::Nlerp | InterpMode::Squad
        )
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_goal_option_names_are_the_grammars() {
        let grammar = include_str!("../../../../grammar/kinema.pest");
        let line = grammar
            .lines()
            .find(|l| l.starts_with("goal_opt "))
            .unwrap_or_default();
        let rules: Vec<&str> = line
            .split(['{', '}', '|'])
            .skip(1)
            .map(str::trim)
            .filter_map(|r| r.strip_suffix("_opt"))
            .collect();
        assert_eq!(rules, super::GOAL_OPTION_NAMES);
    }
}

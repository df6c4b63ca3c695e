//! IK goals: what to move where, and which joints may move for it.

use glam::{DQuat, DVec3};

use crate::skeleton::{JointId, PointId};

/// Which joints a goal may move.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Movable {
    /// The chain from `from` (included) down to the effector's joint: `from` must be on the
    /// path from the root to the effector. Joints above `from` stay as they are.
    Chain {
        /// The first (top-most) joint that moves.
        from: JointId,
    },
    /// The whole path from the root to the effector. `include_root` adds the root's 6 DOF
    /// (translation and orientation) to the movable set; otherwise the path starts at the
    /// root's first child.
    PathToRoot {
        /// Whether the root joint itself moves.
        include_root: bool,
    },
}

/// How a goal takes part in a solve, whatever its target: how much it counts, when it is
/// reached and which joints it may move. [`IkGoal`] and
/// [`IkTask`](crate::ik::IkTask) both hold one; a task's plain goal
/// ([`IkProblem`](crate::ik::IkProblem) compiles tasks through it) copies it whole.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalTerms {
    /// Relative importance (>= 0; default 1). Rows of the goal are scaled by it; weight 0
    /// leaves the goal out of the solve, but the report still counts it: it is converged only
    /// if the goal happens to be within tolerance.
    pub weight: f64,
    /// Position tolerance (metres, default 1e-5): the goal is reached when the distance to
    /// the target is below it.
    pub position_tolerance: f64,
    /// Orientation or aiming tolerance (radians, default 1e-4), the angle of `R_target^T R`
    /// (of the aiming axis to the target direction for a look-at task).
    pub orientation_tolerance: f64,
    /// The joints the goal may move (default: the path from the root's first child).
    pub movable: Movable,
}

impl GoalTerms {
    /// Default position tolerance (metres).
    pub const DEFAULT_POSITION_TOLERANCE: f64 = 1e-5;
    /// Default orientation tolerance (radians).
    pub const DEFAULT_ORIENTATION_TOLERANCE: f64 = 1e-4;
}

impl Default for GoalTerms {
    /// Weight 1, the default tolerances, the path below the root movable.
    fn default() -> Self {
        Self {
            weight: 1.0,
            position_tolerance: Self::DEFAULT_POSITION_TOLERANCE,
            orientation_tolerance: Self::DEFAULT_ORIENTATION_TOLERANCE,
            movable: Movable::PathToRoot {
                include_root: false,
            },
        }
    }
}

/// The builders of a goal's [`GoalTerms`], written once for [`IkGoal`] and
/// [`IkTask`](crate::ik::IkTask): `IkGoal::position(tip, p).with_weight(2.0).from_joint(j)`.
pub trait WithGoalTerms: Sized {
    /// The goal's terms, to change.
    fn terms_mut(&mut self) -> &mut GoalTerms;

    /// The same goal with another weight.
    #[must_use]
    fn with_weight(mut self, weight: f64) -> Self {
        self.terms_mut().weight = weight;
        self
    }

    /// The same goal with other tolerances (metres, radians).
    #[must_use]
    fn with_tolerances(mut self, position: f64, orientation: f64) -> Self {
        let terms = self.terms_mut();
        terms.position_tolerance = position;
        terms.orientation_tolerance = orientation;
        self
    }

    /// The same goal with only the chain from `from` down to the effector movable.
    // A builder, named (before it moved into this trait) for the joint it starts from; the
    // lint expects `from_*` to construct.
    #[allow(clippy::wrong_self_convention)]
    #[must_use]
    fn from_joint(self, from: JointId) -> Self {
        self.with_movable(Movable::Chain { from })
    }

    /// The same goal with another movable set.
    #[must_use]
    fn with_movable(mut self, movable: Movable) -> Self {
        self.terms_mut().movable = movable;
        self
    }
}

/// One IK goal: move an effector (a joint origin or an effector point) to a target position,
/// optionally with a target orientation.
///
/// Several goals are solved together (their rows are stacked); a joint moved by several goals
/// serves all of them in the least-squares sense, weighted by its terms'
/// [`weight`](GoalTerms::weight).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkGoal {
    /// The point to move.
    pub effector: PointId,
    /// Target position, in world space (metres).
    pub target_world: DVec3,
    /// Target orientation of the effector's frame, in world space; `None` for a
    /// position-only goal.
    pub orientation_world: Option<DQuat>,
    /// Its weight, tolerances and movable joints.
    pub terms: GoalTerms,
}

impl IkGoal {
    /// A position goal for `effector` with the default [`GoalTerms`] (weight 1, the default
    /// tolerances, the whole path below the root movable).
    #[must_use]
    pub fn position(effector: PointId, target_world: DVec3) -> Self {
        Self {
            effector,
            target_world,
            orientation_world: None,
            terms: GoalTerms::default(),
        }
    }

    /// A position and orientation goal (see [`position`](Self::position)).
    #[must_use]
    pub fn pose(effector: PointId, target_world: DVec3, orientation_world: DQuat) -> Self {
        Self {
            orientation_world: Some(orientation_world),
            ..Self::position(effector, target_world)
        }
    }

    /// Number of rows the goal adds to the stacked Jacobian: 3, or 6 with an orientation.
    #[must_use]
    pub fn rows(&self) -> usize {
        if self.orientation_world.is_some() {
            6
        } else {
            3
        }
    }
}

impl WithGoalTerms for IkGoal {
    fn terms_mut(&mut self) -> &mut GoalTerms {
        &mut self.terms
    }
}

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

/// One IK goal: move an effector (a joint origin or an effector point) to a target position,
/// optionally with a target orientation.
///
/// Several goals are solved together (their rows are stacked); a joint moved by several goals
/// serves all of them in the least-squares sense, weighted by [`weight`](Self::weight).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkGoal {
    /// The point to move.
    pub effector: PointId,
    /// Target position, in world space (metres).
    pub target_world: DVec3,
    /// Target orientation of the effector's frame, in world space; `None` for a
    /// position-only goal.
    pub orientation_world: Option<DQuat>,
    /// Relative importance (>= 0; default 1). Rows of the goal are scaled by it; weight 0
    /// leaves the goal out of the solve, but the report still counts it: it is converged only
    /// if the goal happens to be within tolerance.
    pub weight: f64,
    /// Position tolerance (metres, default 1e-5): the goal is reached when the distance to
    /// the target is below it.
    pub position_tolerance: f64,
    /// Orientation tolerance (radians, default 1e-4), the angle of `R_target^T R`.
    pub orientation_tolerance: f64,
    /// The joints the goal may move.
    pub movable: Movable,
}

impl IkGoal {
    /// Default position tolerance (metres).
    pub const DEFAULT_POSITION_TOLERANCE: f64 = 1e-5;
    /// Default orientation tolerance (radians).
    pub const DEFAULT_ORIENTATION_TOLERANCE: f64 = 1e-4;

    /// A position goal for `effector`, moving the whole path below the root, weight 1 and
    /// the default tolerances.
    #[must_use]
    pub fn position(effector: PointId, target_world: DVec3) -> Self {
        Self {
            effector,
            target_world,
            orientation_world: None,
            weight: 1.0,
            position_tolerance: Self::DEFAULT_POSITION_TOLERANCE,
            orientation_tolerance: Self::DEFAULT_ORIENTATION_TOLERANCE,
            movable: Movable::PathToRoot {
                include_root: false,
            },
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

    /// The same goal with only the chain from `from` down to the effector movable.
    #[must_use]
    pub fn from_joint(mut self, from: JointId) -> Self {
        self.movable = Movable::Chain { from };
        self
    }

    /// The same goal with another weight.
    #[must_use]
    pub fn with_weight(mut self, weight: f64) -> Self {
        self.weight = weight;
        self
    }

    /// The same goal with other tolerances (metres, radians).
    #[must_use]
    pub fn with_tolerances(mut self, position: f64, orientation: f64) -> Self {
        self.position_tolerance = position;
        self.orientation_tolerance = orientation;
        self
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

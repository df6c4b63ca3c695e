//! [`IkTask`]: one goal of a task-priority solve.

use glam::{DQuat, DVec3};

use crate::ik::{GoalTerms, IkError, IkGoal, WithGoalTerms};
use crate::skeleton::PointId;

/// What a task asks of its effector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TaskTarget {
    /// Move the effector to a world position (metres): 3 rows.
    Position(DVec3),
    /// Turn the effector's frame to a world orientation: 3 rows.
    Orientation(DQuat),
    /// Both: 6 rows.
    Pose {
        /// World position (metres).
        position: DVec3,
        /// World orientation.
        orientation: DQuat,
    },
    /// Point the effector's local axis `axis_local` at a world point (metres): 3 rows of
    /// rank 2 (the twist about the axis is left free).
    LookAt {
        /// The world point to look at (metres).
        target: DVec3,
        /// The aiming axis in the effector's frame (any length > 0).
        axis_local: DVec3,
    },
}

/// One goal of a [`PrioritySolver`](super::PrioritySolver) solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkTask {
    /// The point that moves.
    pub effector: PointId,
    /// What it should reach.
    pub target: TaskTarget,
    /// Priority level: 0 (the default) is solved first; a larger level only uses the motion
    /// that leaves every smaller level unchanged (to first order).
    pub priority: u32,
    /// Its weight within its level, tolerances and movable joints.
    pub terms: GoalTerms,
}

impl IkTask {
    /// A task at level 0 with the default [`GoalTerms`] (weight 1, the default tolerances,
    /// the path below the root movable).
    #[must_use]
    pub fn new(effector: PointId, target: TaskTarget) -> Self {
        Self {
            effector,
            target,
            priority: 0,
            terms: GoalTerms::default(),
        }
    }

    /// A position task.
    #[must_use]
    pub fn position(effector: PointId, target_world: DVec3) -> Self {
        Self::new(effector, TaskTarget::Position(target_world))
    }

    /// An orientation task.
    #[must_use]
    pub fn orientation(effector: PointId, orientation_world: DQuat) -> Self {
        Self::new(effector, TaskTarget::Orientation(orientation_world))
    }

    /// A position and orientation task.
    #[must_use]
    pub fn pose(effector: PointId, position: DVec3, orientation: DQuat) -> Self {
        Self::new(
            effector,
            TaskTarget::Pose {
                position,
                orientation,
            },
        )
    }

    /// A look-at task: the effector's `axis_local` points at `target_world`.
    #[must_use]
    pub fn look_at(effector: PointId, target_world: DVec3, axis_local: DVec3) -> Self {
        Self::new(
            effector,
            TaskTarget::LookAt {
                target: target_world,
                axis_local,
            },
        )
    }

    /// The same task at another level (0 first).
    #[must_use]
    pub fn with_priority(mut self, priority: u32) -> Self {
        self.priority = priority;
        self
    }

    /// Number of rows the task adds: 3, or 6 for a pose.
    #[must_use]
    pub fn rows(&self) -> usize {
        match self.target {
            TaskTarget::Pose { .. } => 6,
            _ => 3,
        }
    }

    /// Whether the task has position rows (and a position error).
    #[must_use]
    pub fn has_position(&self) -> bool {
        matches!(
            self.target,
            TaskTarget::Position(_) | TaskTarget::Pose { .. }
        )
    }

    /// Whether the task has angular rows (an orientation or aiming error).
    #[must_use]
    pub fn has_angle(&self) -> bool {
        !matches!(self.target, TaskTarget::Position(_))
    }

    /// The plain goal that compiles this task's effector and movable set into an
    /// [`IkProblem`](crate::ik::IkProblem) (the solver computes its rows itself).
    pub(super) fn goal(&self) -> IkGoal {
        let p = match self.target {
            TaskTarget::Position(p) | TaskTarget::Pose { position: p, .. } => p,
            TaskTarget::LookAt { target, .. } => target,
            TaskTarget::Orientation(_) => DVec3::ZERO,
        };
        IkGoal {
            terms: self.terms,
            ..IkGoal::position(self.effector, p)
        }
    }

    /// Checks the numbers the goal check of [`IkProblem::new`](crate::ik::IkProblem::new)
    /// does not see: orientations, the aiming axis.
    ///
    /// # Errors
    /// [`IkError::NonFinite`] or [`IkError::InvalidGoal`] naming task `index`.
    pub(super) fn check(&self, index: usize) -> Result<(), IkError> {
        let bad = |what| IkError::InvalidGoal { goal: index, what };
        let nonfinite = |what| IkError::NonFinite { goal: index, what };
        match self.target {
            TaskTarget::Orientation(q) | TaskTarget::Pose { orientation: q, .. } => {
                if !q.is_finite() {
                    return Err(nonfinite("the target orientation"));
                }
                if q.length() < 1e-12 {
                    return Err(bad("the target orientation has zero length"));
                }
            }
            TaskTarget::LookAt { axis_local, .. } => {
                if !axis_local.is_finite() {
                    return Err(nonfinite("the aiming axis"));
                }
                if axis_local.length() < 1e-12 {
                    return Err(bad("the aiming axis has zero length"));
                }
            }
            TaskTarget::Position(_) => {}
        }
        Ok(())
    }
}

impl WithGoalTerms for IkTask {
    fn terms_mut(&mut self) -> &mut GoalTerms {
        &mut self.terms
    }
}

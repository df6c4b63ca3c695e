//! [`PriorityReport`]: what a task-priority solve reached, task by task.

/// One task's result, measured on the final pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskOutcome {
    /// Distance from the target (metres), for position and pose tasks.
    pub position_error: Option<f64>,
    /// Angle to the target orientation, or between the aiming axis and the direction to the
    /// look-at point (radians), for orientation, pose and look-at tasks.
    pub angle_error: Option<f64>,
    /// Whether every error of the task is within its tolerances.
    pub met: bool,
}

/// The result of a [`PrioritySolver`](super::PrioritySolver) solve. Not meeting a task is a
/// report, never an error.
#[derive(Debug, Clone, PartialEq)]
pub struct PriorityReport {
    /// Every task met.
    pub converged: bool,
    /// Iterations used (rejected trial steps included).
    pub iterations: usize,
    /// Random restarts used.
    pub restarts: usize,
    /// One outcome per task, in the order given.
    pub tasks: Vec<TaskOutcome>,
    /// Some joint ended at a limit that the remaining error pushes against.
    pub limited: bool,
    /// The balance task's result, when there is one.
    pub balance: Option<BalanceOutcome>,
}

/// The balance task's result, measured on the final pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalanceOutcome {
    /// The centre of mass, world space (metres).
    pub com: glam::DVec3,
    /// Distance of its ground projection from the support point or polygon (metres; 0
    /// inside the polygon).
    pub distance: f64,
    /// Whether the distance is within the task's tolerance.
    pub met: bool,
}

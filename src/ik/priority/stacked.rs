//! The stacked first try of a [`PrioritySolver`](super::PrioritySolver) solve: when the
//! goals do not conflict (a pose exists that meets every level at once, as for targets made
//! by FK of one pose), the priorities change nothing at the solution, and one weighted damped
//! least-squares problem over all the rows, `dq = Jᵀ (J Jᵀ + λ² I)⁻¹ e` with the adaptive
//! Levenberg-Marquardt damping of [`Dls`] (accept/reject on the total weighted error, the
//! active set of the limits, restarts inside them), converges quadratically at the cost of
//! one `m × m` Cholesky per iteration, where the nested null-space solve needs one per level
//! and damps each level against the others (Chan & Lawrence, "General inverse kinematics
//! with the error damped pseudoinverse", ICRA 1988; Sugihara, "Solvability-unconcerned
//! inverse kinematics by the Levenberg-Marquardt method", IEEE T-RO 27(5), 2011).
//!
//! Only when that solve does not meet every task (a conflict, where the priorities decide,
//! or a target out of reach) does the solver run the task-priority iteration from the
//! original start, so the priorities still hold whenever they matter.

use super::task::{IkTask, TaskTarget};
use crate::ik::{Dls, IkGoal};

/// The tasks as plain goals of one stacked problem, or `None` when some task has no plain
/// goal (orientation alone, look-at) and the stack must be solved level by level.
pub(super) fn stacked_goals(tasks: &[IkTask]) -> Option<Vec<IkGoal>> {
    tasks
        .iter()
        .map(|t| {
            let goal = match t.target {
                TaskTarget::Position(p) => IkGoal::position(t.effector, p),
                TaskTarget::Pose {
                    position,
                    orientation,
                } => IkGoal::pose(t.effector, position, orientation),
                TaskTarget::Orientation(_) | TaskTarget::LookAt { .. } => return None,
            };
            let mut goal = goal
                .with_weight(t.weight)
                .with_tolerances(t.position_tolerance, t.orientation_tolerance);
            goal.movable = t.movable;
            Some(goal)
        })
        .collect()
}

/// The damped least-squares solver of the stacked try, with the priority solver's budget
/// and seed.
pub(super) fn stacked_solver(max_iterations: usize, restarts: usize, seed: u64) -> Dls {
    Dls {
        max_iterations,
        restarts,
        seed,
        ..Dls::default()
    }
}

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
//! With a balance task, the balance is one more row of this stack, active only while the
//! CoM's ground projection is outside the support polygon (`balance_rows.rs`).
//!
//! Only when that solve does not meet every task (a conflict, where the priorities decide,
//! or a target out of reach) does the solver run the task-priority iteration from the
//! original start, so the priorities still hold whenever they matter.

use super::task::{IkTask, TaskTarget};
use crate::ik::dls::{MuSchedule, Units};
use crate::ik::{Dls, IkError, IkGoal, IkProblem, IkReport};
use crate::pose::Pose;
use crate::skeleton::Skeleton;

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
            Some(IkGoal {
                terms: t.terms,
                ..goal
            })
        })
        .collect()
}

/// The schedule of the stacked try's Levenberg-Marquardt factor `μ` (`λ² = μ (½ eᵀe + bias
/// L²)`, `ik/dls.rs`): with four pose goals (24 rows) from a far start, `½ eᵀe` is large and
/// Sugihara's `μ = 1` damps the first steps into gradient steps; starting at 0.1 and letting
/// it fall to 0.01 takes Gauss-Newton steps sooner. Measured on `benches/data/ik_whole_body.json`
/// (`kinema ik-bench`, iterations are deterministic): `humanoid_4goals` median iterations 8 to
/// 6 (mean 15.3 to 11.8) and 186 to 189 of 190 reachable cases met; `humanoid_balance` 11 to
/// 9 (mean 24.4 to 22.6), 179 to 180. The single-chain solves keep the default: there it
/// costs iterations (`tentacle40` mean 5.5 to 7.8).
///
/// Measured again with the stack as it is now (`benches/data/ik_whole_body.json`, median
/// iterations 6 and 7, 190 of 190 reachable cases met on both sets): no other schedule
/// takes fewer. Start 0.01, 0.03 or 0.3 (with a floor of 0.01 or 0.001), shrink factors
/// 0.25, 0.33 or 0.7, growth 2, 3 or 8, a step bound of 0.5 to 3 instead of 0.8, and
/// Nielsen's gain-ratio update (`μ ← μ max(1/3, 1 - (2ρ - 1)³)`, `ν` doubling on
/// rejection; Madsen, Nielsen & Tingleff, *Methods for non-linear least squares
/// problems*, 2004, §3.2) with starts 0.03 to 0.3 each kept the medians at 6 / 7 or
/// raised them, and most met one or two reachable cases fewer. The median case is six
/// near-quadratic Gauss-Newton steps from the rest pose; what it costs is the steps.
pub(super) const STACKED_MU: MuSchedule = MuSchedule {
    start: 0.1,
    min: 0.01,
};

/// Solves the stacked `goals` from `pose` (written back with the best pose found) with the
/// damped least-squares solver, the priority solver's budget and seed, and [`STACKED_MU`];
/// returns the report and the compiled problem, whose state is the answer's.
///
/// # Errors
/// As [`IkProblem::new`] and [`Dls`]'s solve.
pub(super) fn stacked_solve(
    skeleton: &Skeleton,
    pose: &mut Pose,
    goals: &[IkGoal],
    (max_iterations, restarts, seed): (usize, usize, u64),
) -> Result<(IkReport, IkProblem), IkError> {
    let mut dls = Dls::default();
    dls.iterations.max_iterations = max_iterations;
    dls.iterations.restarts = restarts;
    dls.iterations.seed = seed;
    let mut problem = IkProblem::new(skeleton, goals)?;
    // Slides in metres: in reach lengths, on held-out chains with slides and two or three
    // goals (random axes, 8 to 30 DOF) the stack met 1 to 2 cases in 40 fewer and took up to
    // twice the iterations (`StepRule::slides_in_reach_units`).
    // Orientation rows in radians, as the priority levels' thresholds are.
    let units = Units {
        slides: false,
        orientation: false,
    };
    let report = dls.solve_scheduled(&mut problem, pose, STACKED_MU, units)?;
    Ok((report, problem))
}

//! The [`IkSolver`] trait: one `solve` per solver config struct.

use super::{IkError, IkGoal, IkProblem, IkReport};
use crate::pose::Pose;
use crate::skeleton::Skeleton;

/// An IK solver: a config struct with defaults plus one solve method (STYLE.md item 9).
///
/// [`solve`](Self::solve) compiles the goals and solves once; to solve the same goal set
/// repeatedly (every frame, every case of a benchmark), compile an [`IkProblem`] once and call
/// [`solve_problem`](Self::solve_problem), which does not allocate for the iterative solvers.
pub trait IkSolver {
    /// A short name of the method (`dls`, `ccd`, ...).
    fn name(&self) -> &'static str;

    /// Solves a compiled problem from `pose`, writing the best pose found into `pose`.
    ///
    /// # Errors
    /// Invalid input only: a pose of another skeleton ([`IkError::PoseMismatch`]), an invalid
    /// setting ([`IkError::InvalidConfig`]), a problem this method cannot express
    /// ([`IkError::Unsupported`]). Not reaching a target is a report with `converged = false`.
    fn solve_problem(&self, problem: &mut IkProblem, pose: &mut Pose) -> Result<IkReport, IkError>;

    /// Compiles `goals` against `skeleton` and solves from `pose`.
    ///
    /// # Errors
    /// As [`IkProblem::new`] and [`solve_problem`](Self::solve_problem).
    fn solve(
        &self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        goals: &[IkGoal],
    ) -> Result<IkReport, IkError> {
        let mut problem = IkProblem::new(skeleton, goals)?;
        self.solve_problem(&mut problem, pose)
    }
}

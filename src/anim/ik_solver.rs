//! [`IkFrameSolver`]: the baker's per-frame solver over `crate::ik`'s damped least squares.
//!
//! Consecutive frames usually carry the same goals with moved targets, so the compiled
//! [`IkProblem`] is kept and only its targets are moved ([`IkProblem::set_target`]); it is
//! recompiled when the set of effectors or their weights changes. Joint limits, the active
//! set and adaptive damping are the IK layer's.

use crate::ik::{Dls, IkError, IkGoal, IkProblem, IkSolver, Movable};
use crate::pose::Pose;
use crate::skeleton::{PointId, Skeleton};

use super::{FrameGoal, FrameReport, FrameSolver};

/// A [`FrameSolver`] running [`Dls`] on the goals' paths to the root (the root itself stays
/// as the keys put it: limbs reach, the body follows the animation).
#[derive(Debug, Clone)]
pub struct IkFrameSolver {
    /// The solver (default: adaptive damping, 200 iterations, restarts on stalls).
    pub dls: Dls,
    /// Position tolerance per goal, metres.
    pub tolerance: f64,
    key: Vec<(PointId, u64)>,
    problem: Option<IkProblem>,
    goals: Vec<IkGoal>,
}

impl Default for IkFrameSolver {
    fn default() -> Self {
        Self { dls: Dls::default(), tolerance: 1e-6, key: Vec::new(), problem: None, goals: Vec::new() }
    }
}

impl FrameSolver for IkFrameSolver {
    type Error = IkError;

    fn solve_frame(&mut self, skeleton: &Skeleton, pose: &mut Pose, goals: &[FrameGoal]) -> Result<FrameReport, IkError> {
        if goals.is_empty() {
            return Ok(FrameReport { converged: true, iterations: 0, position_error: 0.0 });
        }
        let same = self.problem.is_some()
            && self.key.len() == goals.len()
            && self.key.iter().zip(goals).all(|(k, g)| k.0 == g.effector && k.1 == g.weight.to_bits());
        if same {
            if let Some(problem) = self.problem.as_mut() {
                for (i, g) in goals.iter().enumerate() {
                    problem.set_target(i, g.target_world, None)?;
                }
            }
        } else {
            self.goals = goals
                .iter()
                .map(|g| {
                    let mut goal = IkGoal::position(g.effector, g.target_world);
                    goal.weight = g.weight;
                    goal.position_tolerance = self.tolerance;
                    goal.movable = Movable::PathToRoot { include_root: false };
                    goal
                })
                .collect();
            self.problem = Some(IkProblem::new(skeleton, &self.goals)?);
            self.key = goals.iter().map(|g| (g.effector, g.weight.to_bits())).collect();
        }
        let Some(problem) = self.problem.as_mut() else {
            return Ok(FrameReport::default());
        };
        let report = self.dls.solve_problem(problem, pose)?;
        Ok(FrameReport { converged: report.converged, iterations: report.iterations, position_error: report.position_error })
    }
}

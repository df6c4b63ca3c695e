//! The Jacobian-transpose method, `dq = α Jᵀ e` (Wolovich & Elliott 1984), the cheap
//! baseline: steepest descent on `½ eᵀe`, with Buss's step `α = ⟨e, J Jᵀ e⟩ / |J Jᵀ e|²`
//! (Buss, *Introduction to Inverse Kinematics with Jacobian Transpose, Pseudoinverse and
//! Damped Least Squares methods*, 2004, §4), the step that minimises the linearised error.

use super::iterate::{Iterations, StepRule, run};
use super::linalg::{j_times, jt_times};
use super::problem::{Eval, IkProblem};
use super::{IkError, IkReport, IkSolver};
use crate::pose::Pose;

/// Jacobian-transpose solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JacobianTranspose {
    /// Iteration budget, restarts included (default 200), random restarts when a solve
    /// stalls (default 10) and iterations without 0.1 % progress that count as a stall
    /// (default 20).
    pub iterations: Iterations,
    /// Largest change of any coordinate in one iteration (radians or metres, default 0.2): the
    /// transpose keeps slides in metres (its `slides_in_reach_units`).
    pub max_step: f64,
}

impl Default for JacobianTranspose {
    fn default() -> Self {
        Self {
            iterations: Iterations {
                stall_iterations: 20,
                ..Iterations::default()
            },
            max_step: 0.2,
        }
    }
}

struct TransposeRule;

impl StepRule for TransposeRule {
    fn step(&mut self, p: &mut IkProblem, _eval: &Eval) -> bool {
        let (m, n) = (p.rows, p.dofs.len());
        jt_times(&p.jac, m, &p.err, &mut p.dq);
        j_times(&p.jac, m, &p.dq, &mut p.y);
        let num: f64 = p.err[..m].iter().zip(&p.y).map(|(a, b)| a * b).sum();
        let den: f64 = p.y[..m].iter().map(|v| v * v).sum();
        if !(den > 0.0) {
            return false;
        }
        let alpha = num / den;
        for v in &mut p.dq[..n] {
            *v *= alpha;
        }
        true
    }

    /// Metres: steepest descent depends on the metric, and in reach lengths the slide of
    /// `slider_arm` (`benches/data/ik_cases.json`, reach 2.5 m) took steps 6 times longer
    /// and the method met 64 % of the set instead of 89 %.
    fn slides_in_reach_units(&self) -> bool {
        false
    }
}

impl IkSolver for JacobianTranspose {
    fn name(&self) -> &'static str {
        "jt"
    }

    fn solve_problem(&self, problem: &mut IkProblem, pose: &mut Pose) -> Result<IkReport, IkError> {
        let budget = self.iterations.budget(self.max_step);
        run(problem, pose, &budget, &mut TransposeRule)
    }
}

//! Pseudo-inverse solvers: `dq = J⁺ e` from the SVD of `J` with a singular-value cut-off
//! (Whitney 1969; Buss 2004 §5), and the weighted pseudo-inverse
//! `dq = W⁻¹ Jᵀ (J W⁻¹ Jᵀ)⁻¹ e` with per-DOF weights `W` (a stiff joint has a large weight and
//! moves less), computed as `W^-½ (J W^-½)⁺ e` so that it stays defined at singularities.
//! The SVD uses nalgebra.

use nalgebra::DMatrix;

use super::iterate::{Iterations, StepRule, run};
use super::problem::{Eval, IkProblem};
use super::{IkError, IkReport, IkSolver};
use crate::pose::Pose;

/// Pseudo-inverse solver (SVD with a cut-off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PseudoInverse {
    /// Singular values below `cutoff · σ_max` are treated as zero (default 1e-3).
    pub cutoff: f64,
    /// Iteration budget, restarts included (default 200), random restarts when a solve
    /// stalls (default 30) and iterations without 0.1 % progress that count as a stall
    /// (default 8).
    pub iterations: Iterations,
    /// Largest change of any angle in one iteration (radians, default 0.2); a slide may move
    /// `max_step` times the chain's reach.
    pub max_step: f64,
}

impl Default for PseudoInverse {
    fn default() -> Self {
        Self {
            cutoff: 1e-3,
            iterations: Iterations {
                restarts: 30,
                stall_iterations: 8,
                ..Iterations::default()
            },
            max_step: 0.2,
        }
    }
}

/// Weighted pseudo-inverse solver: per-DOF weights (in the problem's DOF order,
/// [`IkProblem::dof_count`] entries; missing entries weigh 1).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WeightedPseudoInverse {
    /// Weight of each DOF (> 0; larger = stiffer).
    pub weights: Vec<f64>,
    /// The pseudo-inverse settings.
    pub base: PseudoInverse,
}

struct PinvRule<'a> {
    cutoff: f64,
    weights: &'a [f64],
}

impl StepRule for PinvRule<'_> {
    fn step(&mut self, p: &mut IkProblem, _eval: &Eval) -> bool {
        let (m, n) = (p.rows, p.dofs.len());
        let s = |d: usize| 1.0 / self.weights.get(d).copied().unwrap_or(1.0).sqrt();
        let mut j = DMatrix::from_column_slice(m, n, &p.jac);
        for d in 0..n {
            let sd = s(d);
            for r in 0..m {
                j[(r, d)] *= sd;
            }
        }
        let svd = j.svd(true, true);
        let smax = svd.singular_values.iter().fold(0.0f64, |a, v| a.max(*v));
        if !(smax > 0.0) {
            return false;
        }
        let (Some(u), Some(vt)) = (svd.u.as_ref(), svd.v_t.as_ref()) else {
            return false;
        };
        p.dq[..n].fill(0.0);
        for (k, &sigma) in svd.singular_values.iter().enumerate() {
            if sigma <= self.cutoff * smax {
                continue;
            }
            let c: f64 = (0..m).map(|r| u[(r, k)] * p.err[r]).sum::<f64>() / sigma;
            for d in 0..n {
                p.dq[d] += vt[(k, d)] * c;
            }
        }
        for d in 0..n {
            p.dq[d] *= s(d);
        }
        true
    }
}

fn check_cutoff(c: f64) -> Result<(), IkError> {
    if c.is_finite() && (0.0..1.0).contains(&c) {
        Ok(())
    } else {
        Err(IkError::InvalidConfig {
            name: "cutoff",
            why: "must lie in [0, 1)",
        })
    }
}

impl IkSolver for PseudoInverse {
    fn name(&self) -> &'static str {
        "pinv"
    }

    fn solve_problem(&self, problem: &mut IkProblem, pose: &mut Pose) -> Result<IkReport, IkError> {
        check_cutoff(self.cutoff)?;
        let mut rule = PinvRule {
            cutoff: self.cutoff,
            weights: &[],
        };
        run(
            problem,
            pose,
            &self.iterations.budget(self.max_step),
            &mut rule,
        )
    }
}

impl IkSolver for WeightedPseudoInverse {
    fn name(&self) -> &'static str {
        "wpinv"
    }

    fn solve_problem(&self, problem: &mut IkProblem, pose: &mut Pose) -> Result<IkReport, IkError> {
        check_cutoff(self.base.cutoff)?;
        if self.weights.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
            return Err(IkError::InvalidConfig {
                name: "weights",
                why: "every weight must be a positive finite number",
            });
        }
        let mut rule = PinvRule {
            cutoff: self.base.cutoff,
            weights: &self.weights,
        };
        let budget = self.base.iterations.budget(self.base.max_step);
        run(problem, pose, &budget, &mut rule)
    }
}

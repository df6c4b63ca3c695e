//! Damped least squares, `dq = Jᵀ (J Jᵀ + λ² I)⁻¹ e` (Wampler 1986; Nakamura & Hanafusa
//! 1986), with a fixed damping `λ = k L` (`L` the chain's reach, see [`Damping::Fixed`]) or
//! the adaptive Levenberg-Marquardt damping of Sugihara (2011), `λ² = ½ eᵀe + w̄`, which
//! damps hard far from the target (robust at singularities and for unreachable targets) and
//! vanishes near it (quadratic convergence), scaled by a Levenberg-Marquardt factor that
//! undoes steps which raise the cost (see [`MU_START`]). The default solver of Kinema.
//!
//! Only the `m x m` matrix `J Jᵀ + λ² I` (m = 3 or 6 per goal) is factorised (Cholesky), so
//! an iteration costs `O(m² n)`. An optional secondary objective pulls the joints toward the
//! start or rest pose in the null space of the task, `dq += (I - J⁺J) z` with the damped
//! pseudo-inverse `J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹` (Liégeois 1977).

use super::iterate::{Iterations, StepRule, run};
use super::linalg::{cholesky_solve, damped_normal_solve, damped_solve_fixed, j_times, jt_times};
use super::problem::{Eval, IkProblem};
use super::{IkError, IkReport, IkSolver};
use crate::math::rotvec_log;
use crate::pose::Pose;

/// How [`Dls`] damps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// A fixed damping `λ = k L`, `k` a fraction of the chain's reach bound `L` (the
    /// problem's length scale, as for `bias` below): `0.05` damps by 5 % of the reach. `λ`
    /// competes with the singular values of `J`, which the solver sees in metres per radian
    /// or per reach length (slides and orientation rows in reach lengths), of the order of
    /// `L`: `k` is the damping relative to the largest singular value a chain of that reach
    /// can have, and the step is the same at any scale. A `k` in metres (before) buried a
    /// millimetre arm's singular values (a held-out gimbal arm at mm scale: 0 % met) and
    /// vanished beside a kilometre one's.
    Fixed(f64),
    /// Sugihara's adaptive damping `λ² = ½ eᵀe + bias · L²`, with `L` the chain's reach bound
    /// (so `bias` is scale-free), times a Levenberg-Marquardt factor that grows when a step
    /// raises the cost (the step is then undone) and shrinks when one lowers it. Sugihara uses
    /// a bias of 1e-3 for metre-scale robots.
    Adaptive {
        /// The constant part of the damping, relative to the squared reach.
        bias: f64,
    },
}

/// What the null-space objective pulls toward.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NullSpaceTarget {
    /// The pose at the start of the solve.
    Start,
    /// The rest pose (all coordinates 0, rotations identity).
    Rest,
}

/// A secondary objective for redundant chains, executed in the null space of the goals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NullSpace {
    /// The pose to stay near.
    pub toward: NullSpaceTarget,
    /// Fraction of the distance to cover per iteration (0..1, e.g. 0.1).
    pub gain: f64,
}

/// Damped least-squares solver (the default). See the module docs for the method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dls {
    /// The damping rule.
    pub damping: Damping,
    /// Iteration budget, restarts included (default 200, the bench README's budget), random
    /// restarts when a solve stalls (default 30), also for a target out of reach whose error
    /// is not yet at its lower bound (a limit can trap the chain in a local minimum there
    /// too), and iterations without 0.1 % progress that count as a stall (default 8).
    pub iterations: Iterations,
    /// Largest change of any angle in one iteration (radians, default 0.8); a slide may move
    /// `max_step` times the chain's reach (`ik/iterate.rs`, `step_size`).
    pub max_step: f64,
    /// Optional secondary objective in the null space (default none).
    pub null_space: Option<NullSpace>,
}

impl Default for Dls {
    fn default() -> Self {
        Self {
            damping: Damping::Adaptive { bias: 1e-6 },
            iterations: Iterations {
                restarts: 30,
                stall_iterations: 8,
                ..Iterations::default()
            },
            max_step: 0.8,
            null_space: None,
        }
    }
}

impl Dls {
    /// DLS with a fixed damping `λ = k L` ([`Damping::Fixed`]: `k` a fraction of the reach)
    /// and otherwise default settings.
    #[must_use]
    pub fn fixed(k: f64) -> Self {
        Self {
            damping: Damping::Fixed(k),
            ..Self::default()
        }
    }

    /// [`solve_problem`](IkSolver::solve_problem) with another schedule of the adaptive
    /// damping's factor `μ`.
    /// `units`: whether the slides and the orientation rows are measured in reach lengths
    /// ([`StepRule::slides_in_reach_units`], [`StepRule::orientation_in_reach_units`]).
    pub(crate) fn solve_scheduled(
        &self,
        problem: &mut IkProblem,
        pose: &mut Pose,
        schedule: MuSchedule,
        units: Units,
    ) -> Result<IkReport, IkError> {
        self.check()?;
        let mut rule = DlsRule {
            damping: self.damping,
            null_space: self.null_space,
            mu: schedule.start,
            schedule,
            reach_units: units.slides,
            rot_reach_units: units.orientation,
        };
        let budget = self.iterations.budget(self.max_step);
        run(problem, pose, &budget, &mut rule)
    }

    fn check(&self) -> Result<(), IkError> {
        let ok = match self.damping {
            Damping::Fixed(k) => k.is_finite() && k >= 0.0,
            Damping::Adaptive { bias } => bias.is_finite() && bias >= 0.0,
        };
        if !ok {
            return Err(IkError::InvalidConfig {
                name: "damping",
                why: "must be a finite number >= 0",
            });
        }
        if let Some(ns) = self.null_space
            && !(ns.gain.is_finite() && (0.0..=1.0).contains(&ns.gain))
        {
            return Err(IkError::InvalidConfig {
                name: "null_space.gain",
                why: "must lie in [0, 1]",
            });
        }
        Ok(())
    }
}

/// The Levenberg-Marquardt schedule of the adaptive damping: `λ² = μ (½ eᵀe + bias L²)`.
/// A step that raises the cost is undone and `μ` grows by [`MU_UP`]; an accepted step that
/// lowers it shrinks `μ` by [`MU_DOWN`], down to [`MU_MIN`]. With `μ = 1` this is Sugihara's
/// rule; letting `μ` fall below 1 takes longer steps where the linear model is good, and
/// letting it grow is what makes a target beyond reach converge onto the reach boundary: there
/// the residual never vanishes, `J Jᵀ` is singular along the chain, and the only curvature of
/// the bending directions is the residual term `Σ eᵢ ∇²pᵢ` that Gauss-Newton ignores, so
/// Sugihara's `½ eᵀe` under-damps and the plain iteration oscillates (Nocedal & Wright,
/// *Numerical Optimization*, §10.3, large-residual problems).
const MU_START: f64 = 1.0;
/// Factor of `μ` after a step that lowered the cost.
const MU_DOWN: f64 = 0.5;
/// Factor of `μ` after a rejected step.
const MU_UP: f64 = 4.0;
/// Smallest `μ`.
const MU_MIN: f64 = 0.1;
/// Largest `μ` (the step is then negligible and the driver's stall rule takes over).
const MU_MAX: f64 = 1e12;

/// Where the Levenberg-Marquardt factor `μ` starts and how low it may fall: the defaults
/// ([`MU_START`], [`MU_MIN`]) for one chain; a caller with many rows whose first steps are
/// over-damped by `½ eᵀe` (the whole-body stack, `ik/priority/stacked.rs`) starts lower.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MuSchedule {
    pub(crate) start: f64,
    pub(crate) min: f64,
}

impl MuSchedule {
    pub(crate) const DEFAULT: Self = Self {
        start: MU_START,
        min: MU_MIN,
    };
}

/// What a damped least-squares solve measures in reach lengths (see [`solve_scheduled`]).
///
/// [`solve_scheduled`]: Dls::solve_scheduled
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Units {
    /// The slides' columns and steps.
    pub(crate) slides: bool,
    /// The orientation rows ([`IkProblem::load_in_reach_units`]).
    pub(crate) orientation: bool,
}

impl Units {
    /// Both in reach lengths: the step is the same at any scale (the solvers' default).
    pub(crate) const REACH: Self = Self {
        slides: true,
        orientation: true,
    };
}

struct DlsRule {
    damping: Damping,
    null_space: Option<NullSpace>,
    /// Levenberg-Marquardt multiplier of the adaptive damping.
    mu: f64,
    schedule: MuSchedule,
    /// See [`StepRule::slides_in_reach_units`].
    reach_units: bool,
    rot_reach_units: bool,
}

impl StepRule for DlsRule {
    fn slides_in_reach_units(&self) -> bool {
        self.reach_units
    }

    fn orientation_in_reach_units(&self) -> bool {
        self.rot_reach_units
    }

    fn step(&mut self, p: &mut IkProblem, eval: &Eval) -> bool {
        let m = p.rows;
        let l2 = p.length_scale * p.length_scale;
        let lambda2 = match self.damping {
            Damping::Fixed(k) => k * k * l2,
            Damping::Adaptive { bias } => self.mu * (0.5 * eval.cost + bias * l2),
        };
        // Fast paths on stack arrays for one position or pose goal; the factor is kept only
        // for the null-space step.
        let factor = self.null_space.is_some().then_some(&mut p.mat[..]);
        let fixed = match m {
            3 => Some(damped_solve_fixed::<3>(
                &p.jac, &p.err, lambda2, &mut p.y, factor,
            )),
            6 => Some(damped_solve_fixed::<6>(
                &p.jac, &p.err, lambda2, &mut p.y, factor,
            )),
            _ => None,
        };
        if fixed != Some(true) && !general_solve(p, m, lambda2, l2) {
            return false;
        }
        // `Jᵀ y` by the row groups when the general solve built them: an entry whose
        // products are all zero (a locked DOF's) may be `-0` for `+0`, which moves nothing.
        let grouped = p
            .groups
            .as_ref()
            .is_some_and(|g| g.jt_times(&p.jac, m, &p.y, &mut p.dq));
        if !grouped {
            jt_times(&p.jac, m, &p.y, &mut p.dq);
        }
        if let Some(ns) = self.null_space {
            null_space_step(p, ns, self.reach_units);
        }
        true
    }

    fn reject(&mut self) -> bool {
        if matches!(self.damping, Damping::Fixed(_)) {
            return false;
        }
        self.mu = (self.mu * MU_UP).min(MU_MAX);
        true
    }

    fn accept(&mut self) {
        self.mu = (self.mu * MU_DOWN).max(self.schedule.min);
    }

    fn reset(&mut self) {
        self.mu = self.schedule.start;
    }
}

/// `p.y = (J Jᵀ + λ² I)⁻¹ e` for any row count, the factor left in `p.mat`; singular
/// without damping (λ = 0 at a singularity), it is damped minimally (`1e-10 L²`) and
/// retried.
fn general_solve(p: &mut IkProblem, m: usize, lambda2: f64, l2: f64) -> bool {
    p.build_row_groups();
    let (jac, groups, cache) = (&p.jac, p.groups.as_ref(), &mut p.normal_cache);
    let solved = damped_normal_solve(
        m,
        (lambda2, Some(lambda2 + 1e-10 * l2)),
        // By the goals' row groups, the upper triangle the factor reads (bit for bit the
        // plain product's, `row_groups.rs`).
        |mat, delta| cache.fill_normal(groups, (jac, m), mat, (false, delta)),
        &mut p.mat,
        &p.err,
        &mut p.y,
    );
    if solved {
        cache.keep_factor();
    }
    solved
}

/// Adds `(I - J⁺J) z` to `p.dq`, `z` pulling toward the reference pose, with `p.mat` holding
/// the Cholesky factor of `J Jᵀ + λ² I`.
fn null_space_step(p: &mut IkProblem, ns: NullSpace, rule_reach_units: bool) {
    let (m, n) = (p.rows, p.dofs.len());
    // z into p.grad (free to reuse: the gradient was consumed by the active set).
    for d in 0..n {
        let dof = p.dofs[d];
        let z = match (dof.coord, dof.rotvec) {
            (Some(_), _) => {
                let reference = match ns.toward {
                    NullSpaceTarget::Start => p.start_x[d],
                    NullSpaceTarget::Rest => 0.0_f64.max(dof.lo).min(dof.hi),
                };
                reference - p.x[d]
            }
            (None, Some((w, k))) => {
                let reference = match ns.toward {
                    NullSpaceTarget::Start => p.start_rots[w],
                    NullSpaceTarget::Rest => glam::DQuat::IDENTITY,
                };
                rotvec_log(p.rots[w].conjugate() * reference)[k]
            }
            _ => 0.0,
        };
        // In the step's units: a slide's in reach lengths (`slide_columns_in_reach_units`).
        let unit = if dof.angular || !rule_reach_units {
            1.0
        } else {
            p.length_scale
        };
        p.grad[d] = if p.locked[d] { 0.0 } else { ns.gain * z / unit };
    }
    j_times(&p.jac, m, &p.grad, &mut p.y);
    cholesky_solve(&p.mat, m, &mut p.y);
    jt_times(&p.jac, m, &p.y, &mut p.tmp[..n]);
    for d in 0..n {
        p.dq[d] += p.grad[d] - p.tmp[d];
    }
}

impl IkSolver for Dls {
    fn name(&self) -> &'static str {
        match self.damping {
            Damping::Fixed(_) => "dls-fixed",
            Damping::Adaptive { .. } => "dls",
        }
    }

    fn solve_problem(&self, problem: &mut IkProblem, pose: &mut Pose) -> Result<IkReport, IkError> {
        self.solve_scheduled(problem, pose, MuSchedule::DEFAULT, Units::REACH)
    }
}

//! The per-frame IK interface the baker drives ([`FrameSolver`]), and
//! [`PositionDls`], a small position-only damped-least-squares solver that
//! implements it.
//!
//! The project's IK module (`crate::ik`, config-struct solvers with
//! `solve(&skeleton, &mut pose, &goals) -> Result<IkReport, IkError>`) plugs in by
//! implementing [`FrameSolver`] for its solvers: convert each [`FrameGoal`] into
//! an IK goal and the report into a [`FrameReport`]. Until then `PositionDls` is
//! the solver the baker, its tests and its benchmark use.

use glam::DVec3;

use crate::fk::{DofAxis, WorldTransforms, dof_axes, forward, point_jacobian_column};
use crate::pose::Pose;
use crate::skeleton::{JointId, MAX_JOINT_DOF, PointId, Skeleton};

/// One goal of one frame: put `effector` at `target_world`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameGoal {
    /// The point to move.
    pub effector: PointId,
    /// Where to put it, world space (metres).
    pub target_world: DVec3,
    /// Relative weight (> 0).
    pub weight: f64,
}

/// What a frame solve reported.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameReport {
    /// Every goal within the solver's tolerance.
    pub converged: bool,
    /// Iterations used.
    pub iterations: usize,
    /// Largest remaining position error over the goals (m).
    pub position_error: f64,
}

/// A solver the baker can call once per frame: move `pose` (warm-started with the
/// interpolated pose) toward `goals`, keep joint limits, report.
///
/// Not reaching a goal is a report with `converged = false`, not an error; an
/// `Err` is for input the solver cannot use at all.
pub trait FrameSolver {
    /// The solver's error for invalid input.
    type Error: std::fmt::Display;

    /// Solves one frame in place.
    ///
    /// # Errors
    /// Solver-specific, for invalid input.
    fn solve_frame(
        &mut self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        goals: &[FrameGoal],
    ) -> Result<FrameReport, Self::Error>;
}

/// A position-only damped least squares (Levenberg-Marquardt) solver over all
/// joints that carry the goals' effectors:
/// `dq = Jᵀ (J Jᵀ + λ² I)⁻¹ e` (Wampler 1986; Buss, "Introduction to inverse
/// kinematics with Jacobian transpose, pseudoinverse and damped least squares
/// methods", 2004, §5), with `λ` halved after a step that lowers the error and
/// multiplied by 10 (step undone) after one that does not. Limits are clamped
/// after every step. Buffers are owned by the solver and reused, so a bake does
/// not allocate per frame once they have grown.
#[derive(Debug, Clone)]
pub struct PositionDls {
    /// Initial damping `λ` (m).
    pub damping: f64,
    /// Iteration cap per frame.
    pub max_iters: usize,
    /// Converged when every goal is within this distance (m).
    pub tolerance: f64,
    /// Keep the root's six DOF out of the solve (the usual choice for limbs).
    pub lock_root: bool,
    world: Option<WorldTransforms>,
    backup: Option<Pose>,
    columns: Vec<usize>,
    chain: Vec<(JointId, usize)>,
    rhs: Vec<f64>,
    jacobian: Vec<f64>,
    error: Vec<f64>,
    system: Vec<f64>,
    dq: Vec<f64>,
}

impl Default for PositionDls {
    fn default() -> Self {
        Self {
            damping: 1e-2,
            max_iters: 50,
            tolerance: 1e-6,
            lock_root: true,
            world: None,
            backup: None,
            columns: Vec::new(),
            chain: Vec::new(),
            rhs: Vec::new(),
            jacobian: Vec::new(),
            error: Vec::new(),
            system: Vec::new(),
            dq: Vec::new(),
        }
    }
}

/// Error of [`PositionDls`]: a goal names a point outside the skeleton.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("IK goal {index} names a point that is not in the skeleton")]
pub struct UnknownGoalPoint {
    /// Index of the goal.
    pub index: usize,
}

impl PositionDls {
    /// Weighted errors into `self.error`; returns the largest unweighted distance.
    fn errors(&mut self, world: &WorldTransforms, goals: &[FrameGoal]) -> f64 {
        let mut worst: f64 = 0.0;
        for (g, goal) in goals.iter().enumerate() {
            let d = goal.target_world - world.position(goal.effector);
            worst = worst.max(d.length());
            let s = goal.weight.sqrt();
            self.error[3 * g..3 * g + 3].copy_from_slice(&(d * s).to_array());
        }
        worst
    }

    /// Sum of weighted squared errors.
    fn cost(&self) -> f64 {
        self.error.iter().map(|e| e * e).sum()
    }
}

impl FrameSolver for PositionDls {
    type Error = UnknownGoalPoint;

    fn solve_frame(
        &mut self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        goals: &[FrameGoal],
    ) -> Result<FrameReport, UnknownGoalPoint> {
        // Anchor joints of the goals, checked once.
        for (index, g) in goals.iter().enumerate() {
            let ok = match g.effector {
                PointId::Joint(j) => j.index() < skeleton.len(),
                PointId::Effector(e) => e.index() < skeleton.effectors().len(),
            };
            if !ok {
                return Err(UnknownGoalPoint { index });
            }
        }
        let mut world = self
            .world
            .take()
            .unwrap_or_else(|| WorldTransforms::new(skeleton));
        let mut backup = self.backup.take().unwrap_or_else(|| pose.clone());
        // Columns: DOF of joints that carry at least one goal.
        self.columns.clear();
        self.chain.clear();
        for id in skeleton.joint_ids() {
            if self.lock_root && id == JointId::ROOT {
                continue;
            }
            let carries = goals
                .iter()
                .any(|g| skeleton.is_ancestor_or_self(id, skeleton.point_anchor(g.effector).0));
            if carries {
                self.chain.push((id, self.columns.len()));
                self.columns.extend(skeleton.joint(id).q_range());
            }
        }
        let (m, n) = (3 * goals.len(), self.columns.len());
        self.error.resize(m, 0.0);
        self.jacobian.resize(m * n, 0.0);
        self.system.resize(m * m, 0.0);
        self.dq.resize(skeleton.q_len(), 0.0);
        forward(skeleton, pose, &mut world);
        let mut worst = self.errors(&world, goals);
        let mut cost = self.cost();
        let mut lambda = self.damping;
        let mut iterations = 0;
        let mut axes = [DofAxis {
            kind: crate::fk::DofKind::Translation,
            axis_world: DVec3::ZERO,
            origin_world: DVec3::ZERO,
        }; MAX_JOINT_DOF];
        while worst > self.tolerance && iterations < self.max_iters && n > 0 {
            iterations += 1;
            // Jacobian, column by column (joint by joint).
            self.jacobian.fill(0.0);
            for &(id, col) in &self.chain {
                let count = dof_axes(skeleton, pose, &world, id, &mut axes);
                for (k, axis) in axes.iter().take(count).enumerate() {
                    for (g, goal) in goals.iter().enumerate() {
                        let (anchor, _) = skeleton.point_anchor(goal.effector);
                        if !skeleton.is_ancestor_or_self(id, anchor) {
                            continue;
                        }
                        let s = goal.weight.sqrt();
                        let v = point_jacobian_column(axis, world.position(goal.effector)) * s;
                        for r in 0..3 {
                            self.jacobian[(3 * g + r) * n + col + k] = v[r];
                        }
                    }
                }
            }
            // (J Jᵀ + λ² I) y = e, by Cholesky.
            for r in 0..m {
                for c in 0..=r {
                    let mut sum: f64 = (0..n)
                        .map(|k| self.jacobian[r * n + k] * self.jacobian[c * n + k])
                        .sum();
                    if r == c {
                        sum += lambda * lambda;
                    }
                    self.system[r * m + c] = sum;
                }
            }
            self.rhs.clone_from(&self.error);
            if !cholesky_solve(&mut self.system, m, &mut self.rhs) {
                lambda *= 10.0;
                continue;
            }
            self.dq.fill(0.0);
            for (k, &q_index) in self.columns.iter().enumerate() {
                self.dq[q_index] = (0..m).map(|r| self.jacobian[r * n + k] * self.rhs[r]).sum();
            }
            backup.clone_from(pose);
            pose.apply_tangent_step(skeleton, &self.dq, 1.0);
            pose.clamp_to_limits(skeleton);
            forward(skeleton, pose, &mut world);
            let new_worst = self.errors(&world, goals);
            let new_cost = self.cost();
            if new_cost < cost {
                cost = new_cost;
                worst = new_worst;
                lambda = (lambda * 0.5).max(1e-6);
            } else {
                pose.clone_from(&backup);
                forward(skeleton, pose, &mut world);
                worst = self.errors(&world, goals);
                lambda *= 10.0;
                if lambda > 1e6 {
                    break;
                }
            }
        }
        self.world = Some(world);
        self.backup = Some(backup);
        Ok(FrameReport {
            converged: worst <= self.tolerance,
            iterations,
            position_error: worst,
        })
    }
}

/// Solves `A x = b` in place for a symmetric positive definite `m x m` matrix `A`
/// (row-major, lower triangle used and overwritten by its Cholesky factor).
fn cholesky_solve(a: &mut [f64], m: usize, b: &mut [f64]) -> bool {
    for j in 0..m {
        let mut d = a[j * m + j];
        for k in 0..j {
            d -= a[j * m + k] * a[j * m + k];
        }
        if !(d > 0.0) {
            return false;
        }
        let d = d.sqrt();
        a[j * m + j] = d;
        for i in j + 1..m {
            let mut s = a[i * m + j];
            for k in 0..j {
                s -= a[i * m + k] * a[j * m + k];
            }
            a[i * m + j] = s / d;
        }
    }
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * m + k] * b[k];
        }
        b[i] = s / a[i * m + i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..m {
            s -= a[k * m + i] * b[k];
        }
        b[i] = s / a[i * m + i];
    }
    b.iter().all(|x| x.is_finite())
}

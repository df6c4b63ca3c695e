//! [`PositionDls`]: a position-only damped-least-squares frame solver that keeps the limb as
//! close as the goals allow to the interpolated pose.
//!
//! # Why a reference objective
//! A position goal on a limb with a free (3-DOF) hip leaves the swivel of the knee about the
//! hip-foot line, and part of the ankle, in the null space of the task: every swivel angle
//! reaches the target. A solver that only drives the position error to zero keeps whatever
//! swivel its start had, and different starts (the previous frame, a fallback) land on
//! different swivels, so the knee pops; and where a goal blends out, the solution does not
//! return to the animation. This solver instead converges to the pose nearest the
//! animation among those that reach the targets:
//!
//! `min ½ ‖q − q_ref‖²  subject to  p(q) = target`,
//!
//! `q_ref` being the pose the baker hands in (the interpolated frame). Each iteration takes
//! the damped step that stays nearest `z = q_ref − q` while reducing the error `e`,
//!
//! `min ‖J dq − e‖² + λ² ‖dq − z‖²  ⇒  dq = z + Jᵀ (J Jᵀ + λ² I)⁻¹ (e − J z)`,
//!
//! the damped least squares of Wampler (1986) with the rest-pose secondary task of Liégeois
//! (1977) at full gain: for `λ → 0` it is `dq = J⁺ e + (I − J⁺ J) z` (Nakamura, *Advanced
//! Robotics: Redundancy and Optimization*, 1991, §4), a Gauss-Newton step on the problem's
//! KKT conditions, whose fixed points (`e = 0`, `z ∈ range(Jᵀ)`) are the constrained minima.
//! The solution is a function of the frame's targets and interpolated pose, not of the solve's
//! history, so it moves as smoothly as they do, and where a blended goal's target meets the
//! animated position the solution is the animation itself.
//!
//! `λ` follows Sugihara's adaptive rule (2011), `λ² = ½ eᵀe + λ₀²`. Limits are clamped after
//! every step, with an active set: a DOF at a limit whose step points outward gets a zero
//! column and the step is solved again. The solve is warm-started with the IK correction
//! predicted from the two frames before (extrapolated linearly) added to this frame's
//! interpolated pose, so most frames settle in one iteration; a solve from that start that
//! does not converge is done again from the previous frame's correction alone. Buffers are owned by the solver and reused: a bake does not allocate per frame
//! once they have grown.
//!
//! Goals are solved in an order that groups those on limbs sharing no moving joint (each
//! foot below a locked root), so that `J Jᵀ` is block-diagonal and is formed and factorised
//! block by block ([`super::block_cholesky`]).

use glam::DVec3;

use super::block_cholesky::{cholesky_blocks, cholesky_solve_blocks, normal_matrix_blocks};
use super::block_products::{BlockJacobian, j_times_blocks, jt_times_blocks};
use super::frame_solver::{FrameGoal, FrameReport, FrameSolver, UnknownGoalPoint};
use crate::fk::{
    DofAxis, DofKind, WorldTransforms, dof_axes, forward_joints, point_jacobian_column,
};
use crate::math::rotvec_log;
use crate::pose::Pose;
use crate::skeleton::{JointId, MAX_JOINT_DOF, PointId, Skeleton};

/// Shortest lever (m) of the metric: a rotation DOF whose axis passes within `ℓ` of the goal
/// effector it moves counts its deviation from the reference as `Δθ / ℓ`, i.e. stiffer the
/// nearer it is to the effector (`ℓ` at least this).
const MIN_LEVER: f64 = 0.05;

/// An accepted step no larger than `reference_tolerance` that leaves more than this share of
/// the error ends the solve (it has settled; see `iterate`).
const STALL_RATIO: f64 = 0.5;

/// A full step no larger than this many `reference_tolerance`s that lands within tolerance
/// ends the solve. Near its solution the iteration converges quadratically (a Gauss-Newton
/// step on both tasks, see the module docs): the next step is about `κ s²` for a step `s`,
/// and the walk's pinned frames measured `κ` between 5 and 20 per radian, so after a step of
/// `10 × 1e-4` the next would be 2e-5 at most, a fifth of `reference_tolerance`, and taking
/// it (a Jacobian and two factorisations, half a frame's solve) would change nothing a frame
/// shows.
const SETTLE_RATIO: f64 = 10.0;

/// How far inside its limits a coordinate starts a solve (rad or m).
const START_MARGIN: f64 = 0.05;

/// How far inside a limit the second start puts a coordinate that the first solve left on
/// it (rad or m).
const PROBE_DEPTH: f64 = 0.5;

/// A position-only damped least squares solver over all joints that carry the goals'
/// effectors, converging to the reaching pose nearest the interpolated one (see the module
/// docs for the method and its sources).
#[derive(Debug, Clone)]
pub struct PositionDls {
    /// The constant part `λ₀` of the adaptive damping (m); default 1e-3.
    pub damping: f64,
    /// Iteration cap per frame (default 50).
    pub max_iters: usize,
    /// Converged when every goal is within this distance (m); default 1e-6.
    pub tolerance: f64,
    /// Converged when, in addition, no coordinate still moves more than this toward the
    /// interpolated pose in one step (rad or m); default 1e-4 (a tenth of a millimetre at
    /// a metre's lever: settled far below what a frame shows).
    pub reference_tolerance: f64,
    /// Largest change of any coordinate in one step (rad or m); default 0.3.
    pub max_step: f64,
    /// Keep the root's six DOF out of the solve (the usual choice for limbs).
    pub lock_root: bool,
    /// Start each frame from its interpolated pose plus the correction predicted from the
    /// frames before (default true; see `apply_warm_start`). The result does not depend on
    /// it beyond the settle test's precision, only the iteration count does.
    pub warm_start: bool,
    world: Option<WorldTransforms>,
    reference: Option<Pose>,
    backup: Option<Pose>,
    probe: Option<Pose>,
    /// The previous frame's interpolated pose and solution, for the warm start.
    last: Option<(Pose, Pose)>,
    /// The same of the frame before it, and whether both solves converged: then the warm
    /// start extrapolates the correction (`apply_warm_start`).
    before_last: Option<(Pose, Pose)>,
    /// Whether the solves that `last` and `before_last` hold converged (each within
    /// `tolerance`).
    last_converged: (bool, bool),
    /// `world` holds the FK of the pose the last solve returned, for `pass_ids`.
    world_is_solution: bool,
    /// Pose `q` index of every column.
    columns: Vec<usize>,
    /// Joints carrying goals, with their first column.
    chain: Vec<(JointId, usize)>,
    chain_ids: Vec<JointId>,
    /// Every joint on a path from a goal's point to the root (the chain and the joints
    /// above it, the root included), parents first: all a solve reads of the FK.
    pass_ids: Vec<JointId>,
    /// Per chain joint, per goal: whether the joint moves the goal's effector.
    carries: Vec<bool>,
    /// The goals' effectors and root setting the chain was built for.
    chain_key: GoalsKey,
    /// Goal indices in solving order: those sharing a moving joint adjacent.
    order: Vec<usize>,
    /// The goals in that order (a reused buffer).
    ordered: Vec<FrameGoal>,
    /// The goals' effectors and root setting the order was made for.
    order_key: GoalsKey,
    /// Row ranges of the diagonal blocks of `J Jᵀ`, in solving order.
    blocks: Vec<(usize, usize)>,
    /// Per column, the row range of its block (its other rows are zero).
    col_rows: Vec<(usize, usize)>,
    /// Column-major `m x n` Jacobian.
    jacobian: Vec<f64>,
    /// The Jacobian and `toward` as linearised, before a solve scales and masks them.
    linearised: Vec<f64>,
    linearised_toward: Vec<f64>,
    locked: Vec<bool>,
    error: Vec<f64>,
    system: Vec<f64>,
    projector: Vec<f64>,
    projected: Vec<f64>,
    rhs: Vec<f64>,
    toward: Vec<f64>,
    lever: Vec<f64>,
    step: Vec<f64>,
    dq: Vec<f64>,
}

impl Default for PositionDls {
    fn default() -> Self {
        Self {
            damping: 1e-3,
            max_iters: 50,
            tolerance: 1e-6,
            reference_tolerance: 1e-4,
            max_step: 0.3,
            lock_root: true,
            warm_start: true,
            world: None,
            reference: None,
            backup: None,
            probe: None,
            last: None,
            before_last: None,
            last_converged: (false, false),
            world_is_solution: false,
            columns: Vec::new(),
            chain: Vec::new(),
            chain_ids: Vec::new(),
            pass_ids: Vec::new(),
            carries: Vec::new(),
            chain_key: GoalsKey::default(),
            order: Vec::new(),
            ordered: Vec::new(),
            order_key: GoalsKey::default(),
            blocks: Vec::new(),
            col_rows: Vec::new(),
            jacobian: Vec::new(),
            linearised: Vec::new(),
            linearised_toward: Vec::new(),
            locked: Vec::new(),
            error: Vec::new(),
            system: Vec::new(),
            projector: Vec::new(),
            projected: Vec::new(),
            rhs: Vec::new(),
            toward: Vec::new(),
            lever: Vec::new(),
            step: Vec::new(),
            dq: Vec::new(),
        }
    }
}

/// The work buffers of one solve, borrowed from the solver.
struct Work<'a> {
    skeleton: &'a Skeleton,
    goals: &'a [FrameGoal],
    world: &'a mut WorldTransforms,
    chain: &'a [(JointId, usize)],
    /// The chain's joints alone (parents first), for the partial forward pass.
    chain_ids: &'a [JointId],
    /// The joints whose transforms the solve reads (`PositionDls::pass_ids`).
    pass_ids: &'a [JointId],
    /// `carries[c * goals + g]`: chain joint `c` moves goal `g`'s effector.
    carries: &'a [bool],
    columns: &'a [usize],
    /// Row ranges of the diagonal blocks of `J Jᵀ`.
    blocks: &'a [(usize, usize)],
    /// Per column, its block's rows.
    col_rows: &'a [(usize, usize)],
    jacobian: &'a mut [f64],
    linearised: &'a mut [f64],
    linearised_toward: &'a mut [f64],
    locked: &'a mut [bool],
    error: &'a mut [f64],
    system: &'a mut [f64],
    projector: &'a mut [f64],
    projected: &'a mut [f64],
    rhs: &'a mut [f64],
    toward: &'a mut [f64],
    lever: &'a mut [f64],
    step: &'a mut [f64],
    /// The step in the pose's `q` layout.
    dq: &'a mut [f64],
}

impl Work<'_> {
    /// Weighted errors `√w (target − p)` into `error`; returns the largest unweighted
    /// distance and the weighted squared sum.
    fn errors(&mut self) -> (f64, f64) {
        let (mut worst, mut cost) = (0.0f64, 0.0);
        for (g, goal) in self.goals.iter().enumerate() {
            let d = goal.target_world - self.world.position(goal.effector);
            worst = worst.max(d.length());
            let s = goal.weight.sqrt();
            cost += goal.weight * d.length_squared();
            self.error[3 * g..3 * g + 3].copy_from_slice(&(d * s).to_array());
        }
        (worst, cost)
    }

    /// The weighted Jacobian of the goals at `pose` (column-major, 3 rows per goal), and
    /// `toward = q_ref − q` in the tangent coordinates of the columns.
    fn linearise(&mut self, pose: &Pose, reference: &Pose) {
        let (skeleton, m) = (self.skeleton, 3 * self.goals.len());
        self.jacobian.fill(0.0);
        let mut axes = [DofAxis {
            kind: DofKind::Translation,
            axis_world: DVec3::ZERO,
            origin_world: DVec3::ZERO,
        }; MAX_JOINT_DOF];
        for (c, &(id, col)) in self.chain.iter().enumerate() {
            let carries = self
                .carries
                .get(c * self.goals.len()..(c + 1) * self.goals.len())
                .unwrap_or(&[]);
            let count = dof_axes(skeleton, pose, self.world, id, &mut axes);
            for (k, axis) in axes.iter().take(count).enumerate() {
                let column = &mut self.jacobian[(col + k) * m..(col + k + 1) * m];
                let mut lever = f64::INFINITY;
                for ((g, goal), _) in self
                    .goals
                    .iter()
                    .enumerate()
                    .zip(carries)
                    .filter(|(_, c)| **c)
                {
                    let p = self.world.position(goal.effector);
                    lever = lever.min(p.distance(axis.origin_world));
                    let v = point_jacobian_column(axis, p) * goal.weight.sqrt();
                    column[3 * g..3 * g + 3].copy_from_slice(&v.to_array());
                }
                self.lever[col + k] = match axis.kind {
                    DofKind::Rotation if lever.is_finite() => lever.max(MIN_LEVER),
                    _ => 1.0,
                };
            }
            // Toward the reference: coordinates subtract, a rotation is `log(q⁻¹ q_ref)`,
            // the tangent of `q · exp(δ)` (Pose::apply_tangent_step).
            let (now, target) = (pose.coords(skeleton, id), reference.coords(skeleton, id));
            let n = now.len();
            for k in 0..n {
                self.toward[col + k] = target.get(k).copied().unwrap_or(0.0) - now[k];
            }
            if skeleton.joint(id).rot_slot().is_some() {
                let v = rotvec_log(
                    pose.rotation(skeleton, id).conjugate() * reference.rotation(skeleton, id),
                );
                self.toward[col + n..col + n + 3].copy_from_slice(&v.to_array());
            }
        }
    }

    /// `step = Jᵀ (J Jᵀ + λ² I)⁻¹ e + (I − Jᵀ (J Jᵀ + ε² I)⁻¹ J) z` with `z = toward`, the
    /// locked columns zeroed (their `z` too). Returns `false` if the damped system is not
    /// positive definite.
    fn solve(&mut self, lambda2: f64, eps2: f64) -> bool {
        let m = 3 * self.goals.len();
        for (d, &locked) in self.locked.iter().enumerate() {
            if locked {
                self.jacobian[d * m..(d + 1) * m].fill(0.0);
                self.toward[d] = 0.0;
            }
        }
        // The metric: `u = q / ℓ` per DOF (see `MIN_LEVER`), so columns scale by `ℓ`, the
        // pull toward the reference by `1 / ℓ`, and the step back by `ℓ`.
        // A column's rows outside its block are `+0` and stay so (`ℓ > 0`): only its block's
        // rows are scaled.
        for (d, (l, &(a, b))) in self.lever.iter().zip(self.col_rows).enumerate() {
            let (a, b) = (a.min(m), b.min(m));
            for v in &mut self.jacobian[d * m + a..d * m + b] {
                *v *= l;
            }
            self.toward[d] /= l;
        }
        normal_matrix_blocks(self.jacobian, m, self.col_rows, self.blocks, self.system);
        self.projector.copy_from_slice(self.system);
        for i in 0..m {
            self.system[i * m + i] += lambda2;
            self.projector[i * m + i] += eps2;
        }
        if !cholesky_blocks(self.system, m, self.blocks) {
            return false;
        }
        // The task: the damped step toward the targets.
        self.rhs.copy_from_slice(self.error);
        cholesky_solve_blocks(self.system, m, self.blocks, self.rhs);
        let blocked = BlockJacobian {
            jac: self.jacobian,
            m,
            col_rows: self.col_rows,
        };
        jt_times_blocks(blocked, self.rhs, self.step);
        // The secondary task, projected (all but exactly) onto the null space of J.
        if cholesky_blocks(self.projector, m, self.blocks) {
            j_times_blocks(blocked, self.toward, self.rhs);
            cholesky_solve_blocks(self.projector, m, self.blocks, self.rhs);
            jt_times_blocks(blocked, self.rhs, self.projected);
            for ((s, z), p) in self
                .step
                .iter_mut()
                .zip(self.toward.iter())
                .zip(self.projected.iter())
            {
                *s += z - p;
            }
        }
        for (s, l) in self.step.iter_mut().zip(self.lever.iter()) {
            *s *= l;
        }
        self.step.iter().all(|s| s.is_finite())
    }

    /// Keeps the Jacobian and `toward` that [`solve`](Self::solve) scales and masks, for a
    /// solve again at the same pose with more columns locked.
    fn keep_linearisation(&mut self) {
        self.linearised.copy_from_slice(self.jacobian);
        self.linearised_toward.copy_from_slice(self.toward);
    }

    /// The kept linearisation back ([`keep_linearisation`](Self::keep_linearisation)).
    fn restore_linearisation(&mut self) {
        self.jacobian.copy_from_slice(self.linearised);
        self.toward.copy_from_slice(self.linearised_toward);
    }

    /// The step at the current linearisation (damping `lambda2`, projector regularisation
    /// `eps2`), solved again up to twice with the DOF that it pushes out through a limit
    /// locked; returns `false` if a damped system is not positive definite.
    fn solve_locked(&mut self, pose: &Pose, lambda2: f64, eps2: f64) -> bool {
        self.keep_linearisation();
        self.locked.fill(false);
        let mut solved = self.solve(lambda2, eps2);
        for _ in 0..2 {
            if !solved || !self.lock_outward(pose) {
                break;
            }
            // The pose has not moved: the same linearisation, as it was before the solve
            // scaled and masked it.
            self.restore_linearisation();
            solved = self.solve(lambda2, eps2);
        }
        solved
    }

    /// Moves the chain by the step times `s`, inside the limits, and recomputes its FK.
    /// Only the chain moves: the other joints keep their (clamped) interpolated rotations
    /// bit for bit, which also lets the baker reuse their transforms.
    fn take_step(&mut self, pose: &mut Pose, s: f64) {
        // Every chain joint's entries are written; the step reads no other.
        for (k, &q_index) in self.columns.iter().enumerate() {
            if let Some(slot) = self.dq.get_mut(q_index) {
                *slot = self.step[k] * s;
            }
        }
        let chain_ids = self.chain_ids.iter().copied();
        pose.apply_tangent_step_to(self.skeleton, chain_ids.clone(), self.dq, 1.0);
        pose.clamp_joints_to_limits(self.skeleton, chain_ids);
        forward_joints(self.skeleton, pose, self.world, self.chain_ids);
    }

    /// Locks the unlocked plain DOF at a limit that the step pushes outward; returns
    /// whether any was.
    fn lock_outward(&mut self, pose: &Pose) -> bool {
        let (lo, hi) = (self.skeleton.coord_lo(), self.skeleton.coord_hi());
        let mut any = false;
        for &(id, col) in self.chain {
            let range = self.skeleton.joint(id).coord_range();
            for (k, c) in range.enumerate() {
                let d = col + k;
                let (Some(&x), Some(&l), Some(&h)) =
                    (pose.coords_all().get(c), lo.get(c), hi.get(c))
                else {
                    continue;
                };
                let s = self.step[d];
                if !self.locked[d] && ((x <= l && s < 0.0) || (x >= h && s > 0.0)) {
                    self.locked[d] = true;
                    any = true;
                }
            }
        }
        any
    }
}

impl PositionDls {
    /// Orders the goals so that those whose paths share a moving joint are adjacent, and
    /// records the blocks (kept while the goals' effectors stay the same). Two goals share
    /// a moving joint exactly when the topmost moving joint above them is the same one.
    fn order_goals(&mut self, skeleton: &Skeleton, goals: &[FrameGoal]) {
        if !self.order_key.refresh(self.lock_root, goals) {
            return;
        }
        let lock_root = self.lock_root;
        // Allocates, but only when the set of goals changes.
        let tops: Vec<JointId> = goals
            .iter()
            .map(|g| {
                let mut j = skeleton.point_anchor(g.effector).0;
                while let Some(p) = skeleton.joint(j).parent() {
                    if lock_root && p == JointId::ROOT {
                        break;
                    }
                    j = p;
                }
                j
            })
            .collect();
        let mut distinct: Vec<JointId> = Vec::new();
        for t in &tops {
            if !distinct.contains(t) {
                distinct.push(*t);
            }
        }
        self.order.clear();
        self.blocks.clear();
        for t in distinct {
            let a = self.order.len();
            self.order
                .extend((0..goals.len()).filter(|&g| tops.get(g) == Some(&t)));
            self.blocks.push((3 * a, 3 * self.order.len()));
        }
    }

    /// Collects the joints that carry at least one goal and their columns.
    fn build_chain(&mut self, skeleton: &Skeleton, goals: &[FrameGoal]) {
        if !self.chain_key.refresh(self.lock_root, goals) {
            return;
        }
        // Which goals each joint carries: walk up from every goal's anchor (allocates, but
        // only when the set of goals changes).
        let mut carries = vec![false; skeleton.len() * goals.len()];
        for (g, goal) in goals.iter().enumerate() {
            let mut cur = Some(skeleton.point_anchor(goal.effector).0);
            while let Some(j) = cur {
                if let Some(slot) = carries.get_mut(j.index() * goals.len() + g) {
                    *slot = true;
                }
                cur = skeleton.joint(j).parent();
            }
        }
        self.columns.clear();
        self.col_rows.clear();
        self.chain.clear();
        self.chain_ids.clear();
        self.pass_ids.clear();
        self.carries.clear();
        for id in skeleton.joint_ids() {
            let row = carries
                .get(id.index() * goals.len()..(id.index() + 1) * goals.len())
                .unwrap_or(&[]);
            if row.contains(&true) {
                self.pass_ids.push(id);
            }
            if self.lock_root && id == JointId::ROOT {
                continue;
            }
            if let Some(g) = row.iter().position(|c| *c) {
                let all = (0, 3 * goals.len());
                let rows = self
                    .blocks
                    .iter()
                    .copied()
                    .find(|&(a, b)| (a..b).contains(&(3 * g)))
                    .unwrap_or(all);
                self.chain.push((id, self.columns.len()));
                self.chain_ids.push(id);
                let before = self.columns.len();
                self.columns.extend(skeleton.joint(id).q_range());
                let added = self.columns.len() - before;
                self.col_rows.extend(std::iter::repeat_n(rows, added));
                self.carries.extend_from_slice(row);
            }
        }
    }

    /// Adds the correction this frame is predicted to need to `pose`, for the joints of the
    /// chain: the previous frame's (its solution relative to its interpolated pose), or, when
    /// `extrapolate` and the frame before it is known too, the two extrapolated linearly,
    /// `2 c₁ − c₂` (for a rotation `δ₁ (δ₂⁻¹ δ₁)`, `δ = a⁻¹ b`). The correction of a held
    /// foot changes smoothly from frame to frame, so the previous correction alone is off
    /// by its first difference (`O(h)` at frame step `h`) and the extrapolation by its
    /// second (`O(h²)`): most frames then settle in one step (`SETTLE_RATIO`) instead of two.
    ///
    /// The extrapolated start alone changed answers: on `scripts/lean_balance.kin` its
    /// solves stalled (`STALL_RATIO`) with the pins 2.2e-5 m off instead of 1.3e-6 m
    /// (5667277). So it is only a first try (`solve_ordered`): taken when the two frames
    /// before converged, and a solve from it that does not converge is done again from the
    /// previous correction alone, whose answer is then the frame's, as without the
    /// extrapolation. A converged answer is the reaching pose nearest the reference to the
    /// settle test's precision from either start.
    fn apply_warm_start(&self, skeleton: &Skeleton, pose: &mut Pose, extrapolate: bool) {
        let Some((last_ref, last_sol)) = self.last.as_ref().filter(|_| self.warm_start) else {
            return;
        };
        let before = self.before_last.as_ref().filter(|_| extrapolate);
        for &(id, _) in &self.chain {
            let range = skeleton.joint(id).coord_range();
            let coords = pose.coords_all_mut();
            for c in range {
                if let (Some(x), Some(a), Some(b)) = (
                    coords.get_mut(c),
                    last_ref.coords_all().get(c),
                    last_sol.coords_all().get(c),
                ) {
                    let c1 = b - a;
                    *x += match before
                        .and_then(|(r, s)| Some(s.coords_all().get(c)? - r.coords_all().get(c)?))
                    {
                        Some(c2) => c1 + (c1 - c2),
                        None => c1,
                    };
                }
            }
            if let Some(slot) = skeleton.joint(id).rot_slot() {
                let rots = pose.rotations_all_mut();
                if let (Some(r), Some(a), Some(b)) = (
                    rots.get_mut(slot),
                    last_ref.rotations_all().get(slot),
                    last_sol.rotations_all().get(slot),
                ) {
                    let d1 = a.conjugate() * *b;
                    let d = match before.and_then(|(r, s)| {
                        Some(
                            r.rotations_all().get(slot)?.conjugate()
                                * *s.rotations_all().get(slot)?,
                        )
                    }) {
                        Some(d2) => d1 * (d2.conjugate() * d1),
                        None => d1,
                    };
                    *r = (*r * d).normalize();
                }
            }
        }
        // The chain alone, as every step clamps it: the other joints keep their interpolated
        // values as in the first frame and in frames without goals, instead of being clamped
        // (and every free joint's swing-twist projected, a third of the frame's clamping
        // cost) only on warm-started frames.
        pose.clamp_joints_to_limits(skeleton, self.chain.iter().map(|&(id, _)| id));
    }

    /// Moves every chain coordinate that sits at a limit `START_MARGIN` inside it. A limb
    /// stretched straight against its knee limit is singular there: bending the knee changes
    /// the hip-foot distance only to second order, so a step computed at the limit never
    /// bends it again, and the ankle alone would have to shorten the leg. Started just
    /// inside, the knee's first-order effect is back and the solve picks the cheaper branch.
    fn start_inside_limits(&self, skeleton: &Skeleton, pose: &mut Pose) {
        let (lo, hi) = (skeleton.coord_lo(), skeleton.coord_hi());
        for &(id, _) in &self.chain {
            for c in skeleton.joint(id).coord_range() {
                let (Some(&l), Some(&h)) = (lo.get(c), hi.get(c)) else {
                    continue;
                };
                if let Some(x) = pose.coords_all_mut().get_mut(c)
                    && h - l > 4.0 * START_MARGIN
                {
                    *x = x.max(l + START_MARGIN).min(h - START_MARGIN);
                }
            }
        }
    }
}

/// What a cached structure was built for: the goals' effectors and the root setting.
#[derive(Debug, Clone, Default)]
struct GoalsKey {
    effectors: Vec<PointId>,
    root_locked: Option<bool>,
}

impl GoalsKey {
    /// Whether what was built for this key must be rebuilt for `goals` and `lock_root`; if
    /// so, they become the key.
    fn refresh(&mut self, lock_root: bool, goals: &[FrameGoal]) -> bool {
        let same = self.root_locked == Some(lock_root)
            && self.effectors.len() == goals.len()
            && self
                .effectors
                .iter()
                .zip(goals)
                .all(|(p, g)| *p == g.effector);
        if !same {
            self.effectors.clear();
            self.effectors.extend(goals.iter().map(|g| g.effector));
            self.root_locked = Some(lock_root);
        }
        !same
    }
}

/// Checks that every goal names a point of `skeleton`.
fn check_goals(skeleton: &Skeleton, goals: &[FrameGoal]) -> Result<(), UnknownGoalPoint> {
    for (index, g) in goals.iter().enumerate() {
        let ok = match g.effector {
            PointId::Joint(j) => j.index() < skeleton.len(),
            PointId::Effector(e) => e.index() < skeleton.effectors().len(),
        };
        if !ok {
            return Err(UnknownGoalPoint { index });
        }
    }
    Ok(())
}

/// Result of one run of the iteration.
struct Outcome {
    worst: f64,
    iterations: usize,
}

impl PositionDls {
    /// The solver's buffers, borrowed for one solve.
    fn work<'a>(
        &'a mut self,
        skeleton: &'a Skeleton,
        goals: &'a [FrameGoal],
        world: &'a mut WorldTransforms,
    ) -> Work<'a> {
        Work {
            skeleton,
            goals,
            world,
            chain: &self.chain,
            chain_ids: &self.chain_ids,
            pass_ids: &self.pass_ids,
            carries: &self.carries,
            columns: &self.columns,
            blocks: &self.blocks,
            col_rows: &self.col_rows,
            jacobian: &mut self.jacobian,
            linearised: &mut self.linearised,
            linearised_toward: &mut self.linearised_toward,
            locked: &mut self.locked,
            error: &mut self.error,
            system: &mut self.system,
            projector: &mut self.projector,
            projected: &mut self.projected,
            rhs: &mut self.rhs,
            toward: &mut self.toward,
            lever: &mut self.lever,
            step: &mut self.step,
            dq: &mut self.dq,
        }
    }

    /// Iterates from `pose` toward the goals and the reference (the buffers sized).
    fn iterate(
        &mut self,
        skeleton: &Skeleton,
        goals: &[FrameGoal],
        pose: &mut Pose,
        reference: &Pose,
        world: &mut WorldTransforms,
        backup: &mut Pose,
    ) -> Outcome {
        let n = self.columns.len();
        let (tolerance, reference_tolerance) = (self.tolerance, self.reference_tolerance);
        let (max_iters, max_step) = (self.max_iters, self.max_step);
        let lambda0 = self.damping * self.damping;
        let mut work = self.work(skeleton, goals, world);
        // Only the goals' paths to the root: the goals' points and the chain's axes are all
        // the solve reads, and the other limbs would be a third of a frame's FK.
        forward_joints(skeleton, pose, work.world, work.pass_ids);
        let (mut worst, mut cost) = work.errors();
        // The projector's regularisation: tiny, so that the secondary task leaks nothing
        // measurable into the goals' directions (a damped projector would bias the solution
        // by about `λ² (J Jᵀ)⁻¹ J z`), yet keeps the system definite at a singularity.
        let eps2 = 1e-12;
        let mut iterations = 0;
        // Step scale: halved after a step that moved away from the targets, regrown after
        // one that did not (a trust region on top of the step cap).
        let mut scale: f64 = 1.0;
        while iterations < max_iters && n > 0 {
            iterations += 1;
            work.linearise(pose, reference);
            if !work.solve_locked(pose, 0.5 * cost + lambda0, eps2) {
                break;
            }
            let largest = work.step.iter().fold(0.0f64, |a, s| a.max(s.abs()));
            if worst <= tolerance && largest <= reference_tolerance {
                break;
            }
            backup.clone_from(pose);
            work.take_step(pose, scale * (max_step / largest).min(1.0));
            let (new_worst, new_cost) = work.errors();
            // Accept a step that lowers the error, or any step near the targets (there the
            // step mostly moves along the solution set, toward the reference).
            if new_cost <= cost || new_worst <= 1e-3 {
                // Settled: a step this small that does not even halve the error is the
                // least-squares pose of targets no pose meets exactly (blended pins of one
                // rigid foot); the iterations left would change nothing a frame shows.
                let stalled = largest <= reference_tolerance && new_worst > STALL_RATIO * worst;
                // Converged: a full step this small that lands within tolerance. The next
                // step would only confirm it: after a full Gauss-Newton step toward both
                // tasks the next is of the order of its square (`SETTLE_RATIO`), so it would
                // pass the test above and not be taken.
                let settled = largest <= SETTLE_RATIO * reference_tolerance
                    && new_worst <= tolerance
                    && scale >= 1.0
                    && largest <= max_step;
                (worst, cost) = (new_worst, new_cost);
                scale = (scale * 2.0).min(1.0);
                if stalled || settled {
                    break;
                }
            } else {
                pose.clone_from(backup);
                forward_joints(skeleton, pose, work.world, work.chain_ids);
                (worst, cost) = work.errors();
                scale *= 0.5;
                if scale < 1e-6 {
                    break;
                }
            }
        }
        Outcome { worst, iterations }
    }

    /// The objective `Σ (Δq / ℓ)²` of `pose` relative to `reference`.
    fn distance(
        &mut self,
        skeleton: &Skeleton,
        goals: &[FrameGoal],
        pose: &Pose,
        reference: &Pose,
        world: &mut WorldTransforms,
    ) -> f64 {
        let mut work = self.work(skeleton, goals, world);
        forward_joints(skeleton, pose, work.world, work.pass_ids);
        work.linearise(pose, reference);
        work.toward
            .iter()
            .zip(work.lever.iter())
            .map(|(z, l)| (z / l) * (z / l))
            .sum()
    }

    /// Whether some chain coordinate of `pose` sits at one of its limits.
    fn at_a_limit(&self, skeleton: &Skeleton, pose: &Pose) -> bool {
        let (lo, hi) = (skeleton.coord_lo(), skeleton.coord_hi());
        self.chain.iter().any(|&(id, _)| {
            skeleton.joint(id).coord_range().any(|c| {
                match (pose.coords_all().get(c), lo.get(c), hi.get(c)) {
                    (Some(&x), Some(&l), Some(&h)) => x <= l || x >= h,
                    _ => false,
                }
            })
        })
    }

    /// `reference` with every chain coordinate that `solved` left at a limit moved
    /// `PROBE_DEPTH` inside it (at most to mid-range), written into `out`.
    fn probe_start(&self, skeleton: &Skeleton, solved: &Pose, reference: &Pose, out: &mut Pose) {
        out.clone_from(reference);
        let (lo, hi) = (skeleton.coord_lo(), skeleton.coord_hi());
        for &(id, _) in &self.chain {
            for c in skeleton.joint(id).coord_range() {
                let (Some(&x), Some(&l), Some(&h)) =
                    (solved.coords_all().get(c), lo.get(c), hi.get(c))
                else {
                    continue;
                };
                let mid = 0.5 * (l + h);
                if let Some(slot) = out.coords_all_mut().get_mut(c) {
                    if x <= l {
                        *slot = (l + PROBE_DEPTH).min(mid);
                    } else if x >= h {
                        *slot = (h - PROBE_DEPTH).max(mid);
                    }
                }
            }
        }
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
        self.world_is_solution = false;
        check_goals(skeleton, goals)?;
        self.order_goals(skeleton, goals);
        let mut ordered = std::mem::take(&mut self.ordered);
        ordered.clear();
        ordered.extend(self.order.iter().filter_map(|&g| goals.get(g).copied()));
        let report = self.solve_ordered(skeleton, pose, &ordered);
        self.ordered = ordered;
        Ok(report)
    }

    fn solved_transforms(&self) -> Option<(&WorldTransforms, &[JointId])> {
        match &self.world {
            Some(world) if self.world_is_solution => Some((world, &self.pass_ids)),
            _ => None,
        }
    }
}

impl PositionDls {
    /// [`FrameSolver::solve_frame`] on goals in solving order ([`Self::order_goals`]).
    fn solve_ordered(
        &mut self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        goals: &[FrameGoal],
    ) -> FrameReport {
        let mut world = self
            .world
            .take()
            .unwrap_or_else(|| WorldTransforms::new(skeleton));
        let mut reference = self.reference.take().unwrap_or_else(|| pose.clone());
        reference.clone_from(pose);
        let mut backup = self.backup.take().unwrap_or_else(|| pose.clone());
        let mut probe = self.probe.take().unwrap_or_else(|| pose.clone());
        self.build_chain(skeleton, goals);
        self.size_buffers(3 * goals.len(), skeleton.q_len());
        // The extrapolated start first, when the two frames before converged; a solve from
        // it that does not converge is done again from the previous correction alone (see
        // `apply_warm_start`).
        let extrapolate = self.last_converged == (true, true) && self.before_last.is_some();
        self.apply_warm_start(skeleton, pose, extrapolate);
        self.start_inside_limits(skeleton, pose);
        let mut best = self.iterate(skeleton, goals, pose, &reference, &mut world, &mut backup);
        if extrapolate && best.worst > self.tolerance {
            let spent = best.iterations;
            pose.clone_from(&reference);
            self.apply_warm_start(skeleton, pose, false);
            self.start_inside_limits(skeleton, pose);
            best = self.iterate(skeleton, goals, pose, &reference, &mut world, &mut backup);
            best.iterations += spent;
        }
        // `world` holds the FK of `pose` for the paths to the root (the iteration's last FK),
        // unless the second start below runs and loses.
        let mut world_is_solution = true;
        // A solution resting on a limit may be a local minimum that a bent limb beats (see
        // `start_inside_limits`): try once more from the reference with those coordinates
        // well inside, and keep the nearer of the two reaching poses.
        if self.at_a_limit(skeleton, pose) {
            let first = self.distance(skeleton, goals, pose, &reference, &mut world);
            self.probe_start(skeleton, pose, &reference, &mut probe);
            let other = self.iterate(
                skeleton,
                goals,
                &mut probe,
                &reference,
                &mut world,
                &mut backup,
            );
            let second = self.distance(skeleton, goals, &probe, &reference, &mut world);
            let ok = |o: &Outcome| o.worst <= self.tolerance;
            let iterations = best.iterations + other.iterations;
            if (ok(&other) && (!ok(&best) || second < first))
                || (!ok(&best) && other.worst < best.worst)
            {
                std::mem::swap(pose, &mut probe);
                best = other;
            } else {
                world_is_solution = false;
            }
            best.iterations = iterations;
        }
        let worst = best.worst;
        self.world = Some(world);
        self.world_is_solution = world_is_solution;
        self.backup = Some(backup);
        self.probe = Some(probe);
        self.remember_frame(&reference, pose, worst <= self.tolerance);
        self.reference = Some(reference);
        FrameReport {
            converged: worst <= self.tolerance,
            iterations: best.iterations,
            position_error: worst,
        }
    }

    /// Sizes the work buffers for `m` goal rows, the chain's columns and a pose of `q_len`
    /// coordinates (kept from frame to frame: no allocation once they are large enough).
    fn size_buffers(&mut self, m: usize, q_len: usize) {
        let n = self.columns.len();
        self.error.resize(m, 0.0);
        self.rhs.resize(m, 0.0);
        self.system.resize(m * m, 0.0);
        self.projector.resize(m * m, 0.0);
        self.projected.resize(n, 0.0);
        self.jacobian.resize(m * n, 0.0);
        self.linearised.resize(m * n, 0.0);
        self.linearised_toward.resize(n, 0.0);
        self.locked.resize(n, false);
        self.toward.resize(n, 0.0);
        self.lever.resize(n, 1.0);
        self.step.resize(n, 0.0);
        self.dq.resize(q_len, 0.0);
    }

    /// Keeps this frame's `reference` and solved `pose` (and whether it `converged`) for the
    /// next frame's warm start; the frame before the last takes the last's buffers.
    fn remember_frame(&mut self, reference: &Pose, pose: &Pose, converged: bool) {
        let mut last = match self.last.take() {
            Some(previous) => self.before_last.replace(previous),
            None => None,
        }
        .unwrap_or_else(|| (reference.clone(), pose.clone()));
        last.0.clone_from(reference);
        last.1.clone_from(pose);
        self.last = Some(last);
        self.last_converged = (converged, self.last_converged.0);
    }
}

#[cfg(test)]
#[path = "position_dls_tests.rs"]
mod tests;

//! [`IkProblem`]: goals compiled once into a flat chain of movable DOF, with every buffer a
//! solve needs (STYLE.md item 9: the caller owns the buffers; no allocation while iterating).
//!
//! The problem keeps the joints on the paths from the root to the goals' effectors, in
//! skeleton order (parents first). Joints outside a goal's movable set keep the local
//! transform they have in the pose at the start of the solve; movable ones are recomputed on
//! every forward pass, which also yields the world axis of every DOF, i.e. the columns of the
//! geometric Jacobian (Siciliano et al., *Robotics*, §3.1.3): `a × (p - o)` for a rotation,
//! `a` for a slide, and the axis itself in the angular rows.

use glam::{DAffine3, DMat3, DQuat, DVec3};

use super::row_groups::{NormalCache, RowGroups, dof_bits};
use super::{IkError, IkGoal, Movable};
use crate::math::euler::unit_axis;
use crate::math::{euler_to_mat, rotvec_exp, rotvec_log};
use crate::pose::Pose;
use crate::skeleton::fk_step::{StepMotion, rotate_principal};
use crate::skeleton::{JointId, JointKind, PointId, Skeleton, SwingTwist, joint_axis_rotation};

/// A joint of the compiled chain.
#[derive(Debug, Clone)]
pub(crate) struct ChainJoint {
    pub(crate) id: JointId,
    pub(crate) parent: Option<usize>,
    pub(crate) pre: DAffine3,
    pub(crate) pre_is_translation: bool,
    pub(crate) kind: JointKind,
    pub(crate) movable: bool,
    /// First DOF in the problem's DOF list (movable joints only).
    pub(crate) dof_start: usize,
    /// First plain coordinate in the pose.
    pub(crate) coord_start: usize,
    /// Quaternion slot in the pose (root and free joints).
    pub(crate) rot_slot: Option<usize>,
    /// Index into the working quaternions (movable root and free joints).
    pub(crate) work_rot: Option<usize>,
    /// `pre · M(q)` of a fixed joint, read from the pose when a solve starts.
    pub(crate) fixed_local: DAffine3,
    /// The motion as the FK pass specialises it at build time ([`StepMotion`]): hinges,
    /// universal and gimbal joints about principal axes take the column-rotation path.
    pub(crate) motion: StepMotion,
    /// Swing-twist limits of a movable free joint.
    pub(crate) swing_twist: Option<SwingTwist>,
}

/// One movable DOF.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Dof {
    /// Lower and upper limits (`∓∞` where unlimited).
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    /// Pose coordinate index for plain DOF; `None` for a rotation-vector component.
    pub(crate) coord: Option<usize>,
    /// For rotation-vector DOF: working quaternion index and component.
    pub(crate) rotvec: Option<(usize, usize)>,
    /// Whether the DOF is an angle (hinge, universal, gimbal, rotation vector).
    pub(crate) angular: bool,
}

/// The orientation rows' factor, in reach lengths per radian, for a target beyond reach: small,
/// so that the position is minimised first and the orientation turned as far as that point
/// allows. The position error's excess over the least error falls as its square: measured on
/// unreachable held-out pose cases of arms at mm, m and km scale (and `arm7_pose`), a factor of
/// 0.1 ended 1-4 % above the least error, 0.03 within 0.05 %, 0.01 within 0.01 %.
const BEYOND_REACH_ROT: f64 = 0.01;

/// A goal compiled against the chain.
#[derive(Debug, Clone)]
pub(crate) struct GoalRows {
    pub(crate) anchor: usize,
    pub(crate) offset_local: DVec3,
    pub(crate) target: DVec3,
    pub(crate) orientation: Option<DQuat>,
    pub(crate) weight: f64,
    pub(crate) pos_tol: f64,
    pub(crate) rot_tol: f64,
    pub(crate) row_start: usize,
    /// `affects[d]`: DOF `d` moves this goal's effector.
    pub(crate) affects: Vec<bool>,
    /// Chain index of the first movable joint on the goal's path (the base of its reach).
    pub(crate) base_joint: Option<usize>,
    /// Upper bound of the distance from the base point to the effector (∞ if unbounded).
    pub(crate) reach: f64,
    /// The base point in world space (fixed during a solve), set by `load`.
    pub(crate) base_world: DVec3,
    /// `max(0, |target - base_world| - reach)`: a lower bound of the position error (metres),
    /// positive when the target is provably out of reach; set by `load`.
    pub(crate) gap: f64,
    /// Factor of the orientation rows (set by `load`). In reach units (the Jacobian rules that
    /// see the slides in reach lengths: dls, dls-fixed, pinv, wpinv): the goal's reach `L` for
    /// a target within reach, so that a radian weighs as the arc it moves the effector through
    /// and the rows, metres and radians, keep one ratio at any scale (with a factor 1 a
    /// millimetre arm's position rows were a thousandth of its orientation rows and the
    /// damping buried them: held-out pose sets at mm and km scale met 30-40 % and 81-90 %, now
    /// 100 % and 99-100 %); `BEYOND_REACH_ROT · L` for a target beyond reach, where the bench
    /// judges the position alone and an orientation weighed as much pulls the effector off the
    /// closest point. Otherwise (the transpose, the sweeps, the task-priority solver, whose
    /// thresholds are in radians): 1 within reach, `pos_tol / rot_tol` (at most 1) beyond it.
    pub(crate) rot_weight: f64,
    /// Position and orientation of the effector after the last forward pass.
    pub(crate) pos: DVec3,
    pub(crate) rot: DMat3,
    /// Errors after the last evaluation (metres, radians).
    pub(crate) pos_err: f64,
    pub(crate) rot_err: f64,
}

/// Errors of one evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Eval {
    /// Weighted squared error `eᵀe`.
    pub(crate) cost: f64,
    pub(crate) max_pos: f64,
    pub(crate) max_rot: f64,
    pub(crate) converged: bool,
    /// Every goal is within its tolerances of its error's lower bound (`gap`): for a target
    /// out of reach, the pose is as close as any pose can be (within tolerance). Equals
    /// `converged` when every target is within reach.
    pub(crate) at_floor: bool,
}

/// Goals compiled against one skeleton: the movable DOF as a flat list, the stacked rows, and
/// the work buffers of every solver. Build it once per goal set with [`IkProblem::new`], move
/// the targets with [`IkProblem::set_target`], and solve it as often as needed with
/// [`IkSolver::solve_problem`](super::IkSolver::solve_problem).
#[derive(Debug, Clone)]
pub struct IkProblem {
    pub(crate) coord_len: usize,
    pub(crate) rot_len: usize,
    pub(crate) joints: Vec<ChainJoint>,
    /// The skeleton's name of each chain joint (for messages).
    pub(crate) names: Vec<String>,
    pub(crate) dofs: Vec<Dof>,
    pub(crate) goals: Vec<GoalRows>,
    pub(crate) rows: usize,
    /// Typical length of the problem (largest finite reach, else 1), for scale-free settings.
    pub(crate) length_scale: f64,
    // ---- working state ----
    /// Values of the plain DOF (rotation-vector entries are unused and stay 0).
    pub(crate) x: Vec<f64>,
    pub(crate) rots: Vec<DQuat>,
    pub(crate) start_x: Vec<f64>,
    pub(crate) start_rots: Vec<DQuat>,
    pub(crate) best_x: Vec<f64>,
    pub(crate) best_rots: Vec<DQuat>,
    /// The state before the last step, for undoing a rejected one.
    pub(crate) prev_x: Vec<f64>,
    pub(crate) prev_rots: Vec<DQuat>,
    pub(crate) frames: Vec<DAffine3>,
    pub(crate) axis: Vec<DVec3>,
    pub(crate) origin: Vec<DVec3>,
    pub(crate) rotational: Vec<bool>,
    /// Column-major Jacobian, `rows x n`.
    pub(crate) jac: Vec<f64>,
    /// `jac` is zero outside the goals' pattern (the rows of each goal in the columns of the
    /// DOF that move it), as built and as [`IkProblem::jacobian`] leaves it; whoever writes
    /// it otherwise (the balance stack's compact rows) clears the flag, and the next
    /// [`IkProblem::jacobian`] zeroes it whole again.
    pub(crate) jac_patterned: bool,
    /// Which DOF may be non-zero in which three rows of `jac` (the goals they move), for
    /// the normal matrix of the damped least-squares step (`ik/row_groups.rs`); built on
    /// first use ([`IkProblem::build_row_groups`]).
    pub(crate) groups: Option<RowGroups>,
    /// The last grouped `J Jᵀ`, for the active set's re-solves (`row_groups.rs`).
    pub(crate) normal_cache: NormalCache,
    pub(crate) err: Vec<f64>,
    pub(crate) dq: Vec<f64>,
    pub(crate) grad: Vec<f64>,
    pub(crate) locked: Vec<bool>,
    /// `rows x rows` scratch (normal matrix / its Cholesky factor) and two `rows` vectors.
    pub(crate) mat: Vec<f64>,
    pub(crate) y: Vec<f64>,
    pub(crate) tmp: Vec<f64>,
    pub(crate) rot_step: Vec<DVec3>,
    /// Per working quaternion: its swing-twist limits and its first DOF (`ik/limits.rs`).
    pub(crate) rot_limits: Vec<Option<(SwingTwist, usize)>>,
    /// Per working quaternion: the outward normals (local tangent space, orthonormal, zero
    /// when unused) of the swing-twist limits active in this iteration.
    pub(crate) rot_active: Vec<[DVec3; 2]>,
    /// Per working quaternion: the last rotation whose limit normals were computed, and
    /// those normals (`ik/limits.rs`, [`IkProblem::limit_normals`]).
    pub(crate) rot_normals: Vec<(DQuat, [DVec3; 2])>,
    /// Per working quaternion: the last rotation left as it was by the projection into its
    /// limits, and its swing-twist decomposition (`ik/limits.rs`).
    pub(crate) rot_split: Vec<(DQuat, (DVec3, f64))>,
    /// Whether any working quaternion has swing-twist limits.
    pub(crate) has_rot_limits: bool,
    /// When an iterative solve gives up early ([`Cancel`](super::Cancel)); never by default.
    pub(crate) cancel: super::Cancel,
}

impl IkProblem {
    /// Whether chain joint `ji` can move and moves goal `g`'s effector (its first DOF is on
    /// the goal's path): the joints a per-joint solver (CCD, FABRIK, two-bone) visits.
    pub(crate) fn moves_goal(&self, ji: usize, g: usize) -> bool {
        let j = &self.joints[ji];
        j.movable
            && self.goals[g]
                .affects
                .get(j.dof_start)
                .copied()
                .unwrap_or(false)
    }

    /// Compiles `goals` against `skeleton`.
    ///
    /// # Errors
    /// [`IkError::NoGoals`], [`IkError::UnknownPoint`], [`IkError::JointNotOnPath`],
    /// [`IkError::NonFinite`], [`IkError::InvalidGoal`].
    pub fn new(skeleton: &Skeleton, goals: &[IkGoal]) -> Result<Self, IkError> {
        if goals.is_empty() {
            return Err(IkError::NoGoals);
        }
        let paths = goals
            .iter()
            .enumerate()
            .map(|(g, goal)| GoalPath::of(skeleton, g, goal))
            .collect::<Result<Vec<_>, _>>()?;
        let chain = Chain::compile(skeleton, &paths);
        let mut compiled = Vec::with_capacity(goals.len());
        let mut rows = 0;
        for (goal, path) in goals.iter().zip(&paths) {
            compiled.push(chain.goal_rows(goal, path, rows));
            rows += goal.rows();
        }
        let length_scale = compiled
            .iter()
            .map(|g| g.reach)
            .filter(|r| r.is_finite() && *r > 1e-9)
            .fold(0.0f64, f64::max);
        let length_scale = if length_scale > 0.0 {
            length_scale
        } else {
            1.0
        };
        let (n, n_rot, nj) = (chain.dofs.len(), chain.n_rot, chain.joints.len());
        let mut rot_limits = vec![None; n_rot];
        for j in &chain.joints {
            if let (Some(w), Some(st)) = (j.work_rot, j.swing_twist) {
                rot_limits[w] = Some((st, j.dof_start));
            }
        }
        let has_rot_limits = rot_limits.iter().any(Option::is_some);
        Ok(Self {
            coord_len: skeleton.coord_len(),
            rot_len: skeleton.rot_len(),
            joints: chain.joints,
            names: chain.names,
            dofs: chain.dofs,
            goals: compiled,
            rows,
            length_scale,
            x: vec![0.0; n],
            rots: vec![DQuat::IDENTITY; n_rot],
            start_x: vec![0.0; n],
            start_rots: vec![DQuat::IDENTITY; n_rot],
            best_x: vec![0.0; n],
            best_rots: vec![DQuat::IDENTITY; n_rot],
            prev_x: vec![0.0; n],
            prev_rots: vec![DQuat::IDENTITY; n_rot],
            frames: vec![DAffine3::IDENTITY; nj],
            axis: vec![DVec3::ZERO; n],
            origin: vec![DVec3::ZERO; n],
            rotational: vec![false; n],
            jac: vec![0.0; rows * n],
            jac_patterned: true,
            groups: None,
            normal_cache: NormalCache::default(),
            err: vec![0.0; rows],
            dq: vec![0.0; n],
            grad: vec![0.0; n],
            locked: vec![false; n],
            mat: vec![0.0; rows * rows],
            y: vec![0.0; rows],
            tmp: vec![0.0; rows.max(n)],
            rot_step: vec![DVec3::ZERO; n_rot],
            rot_limits,
            rot_active: vec![[DVec3::ZERO; 2]; n_rot],
            rot_normals: vec![(DQuat::NAN, [DVec3::ZERO; 2]); n_rot],
            rot_split: vec![(DQuat::NAN, (DVec3::ZERO, 0.0)); n_rot],
            has_rot_limits,
            cancel: super::Cancel::never(),
        })
    }

    /// Number of movable DOF (columns of the Jacobian).
    #[must_use]
    pub fn dof_count(&self) -> usize {
        self.dofs.len()
    }

    /// Number of stacked rows (3 per position goal, 6 per pose goal).
    #[must_use]
    pub fn row_count(&self) -> usize {
        self.rows
    }

    /// Number of goals.
    #[must_use]
    pub fn goal_count(&self) -> usize {
        self.goals.len()
    }

    /// The skeleton joints whose DOF move, in chain order.
    pub fn movable_joints(&self) -> impl Iterator<Item = JointId> + '_ {
        self.joints.iter().filter(|j| j.movable).map(|j| j.id)
    }

    /// Upper bound of the distance goal `goal`'s movable chain can place its effector from the
    /// chain's base (the first movable joint's origin before its motion), metres; `∞` if a
    /// slide is unlimited.
    #[must_use]
    pub fn reach_bound(&self, goal: usize) -> Option<f64> {
        self.goals.get(goal).map(|g| g.reach)
    }

    /// Makes the iterative solves of this problem stop at `cancel` (checked every
    /// [`CHECK_EVERY`](super::CHECK_EVERY) iterations), with
    /// [`StopReason::Cancelled`](super::StopReason::Cancelled) and the best pose so far.
    pub fn set_cancel(&mut self, cancel: super::Cancel) {
        self.cancel = cancel;
    }

    /// Moves goal `goal`'s target (world space, metres) and orientation, keeping the rest of
    /// the compiled problem.
    ///
    /// # Errors
    /// [`IkError::GoalIndex`], [`IkError::NonFinite`], [`IkError::InvalidGoal`] (an orientation
    /// where the goal was compiled without one, or the reverse: recompile for that).
    pub fn set_target(
        &mut self,
        goal: usize,
        target_world: DVec3,
        orientation_world: Option<DQuat>,
    ) -> Result<(), IkError> {
        let count = self.goals.len();
        let g = self
            .goals
            .get_mut(goal)
            .ok_or(IkError::GoalIndex { index: goal, count })?;
        if !target_world.is_finite() {
            return Err(IkError::NonFinite {
                goal,
                what: "the target position",
            });
        }
        if g.orientation.is_some() != orientation_world.is_some() {
            return Err(IkError::InvalidGoal {
                goal,
                what: "set_target cannot add or remove an orientation target",
            });
        }
        if let Some(o) = orientation_world {
            if !o.is_finite() {
                return Err(IkError::NonFinite {
                    goal,
                    what: "the target orientation",
                });
            }
            if o.length() < 1e-12 {
                return Err(IkError::InvalidGoal {
                    goal,
                    what: "the target orientation has zero length",
                });
            }
            g.orientation = Some(o.normalize());
        }
        g.target = target_world;
        Ok(())
    }

    /// The stacked, weighted geometric Jacobian at `pose`, column-major
    /// (`row_count() x dof_count()`, `out[d * rows + r]`): per goal 3 position rows (world
    /// space, metres per unit of the DOF) and, with an orientation, 3 angular rows. Columns
    /// follow `q`'s order restricted to the movable joints; a rotation-vector DOF (root
    /// orientation, free joint) is the tangent step of
    /// [`Pose::apply_tangent_step`](crate::pose::Pose::apply_tangent_step).
    ///
    /// # Errors
    /// [`IkError::PoseMismatch`], or [`IkError::InvalidConfig`] when `out` has the wrong length.
    pub fn jacobian_at(&mut self, pose: &Pose, out: &mut [f64]) -> Result<(), IkError> {
        if out.len() != self.jac.len() {
            return Err(IkError::InvalidConfig {
                name: "out",
                why: "must hold row_count() * dof_count() numbers",
            });
        }
        self.load(pose)?;
        self.locked.fill(false);
        self.jacobian();
        out.copy_from_slice(&self.jac);
        Ok(())
    }

    /// Checks the pose's shape and reads the working state (and the fixed joints' transforms)
    /// from it; orientation rows in radians ([`Self::load_in_reach_units`]).
    pub(crate) fn load(&mut self, pose: &Pose) -> Result<(), IkError> {
        self.load_in_reach_units(pose, false)
    }

    /// [`Self::load`], with the orientation rows weighted in reach lengths when `reach_units`
    /// (the rules that see the slides in reach lengths, [`Self::slide_columns_in_reach_units`]):
    /// see [`GoalRows::rot_weight`].
    pub(crate) fn load_in_reach_units(
        &mut self,
        pose: &Pose,
        reach_units: bool,
    ) -> Result<(), IkError> {
        let (coords, rots) = (pose.coords_all(), pose.rotations_all());
        if coords.len() != self.coord_len || rots.len() != self.rot_len {
            return Err(IkError::PoseMismatch {
                expected: self.coord_len,
                got: coords.len(),
                expected_rot: self.rot_len,
                got_rot: rots.len(),
            });
        }
        for j in &mut self.joints {
            let n = j.kind.coord_count();
            let c = coords.get(j.coord_start..j.coord_start + n).unwrap_or(&[]);
            if j.movable {
                for (k, v) in c.iter().enumerate() {
                    // Start inside the limits: a pose given outside them is clamped.
                    let d = self.dofs[j.dof_start + k];
                    self.x[j.dof_start + k] = v.max(d.lo).min(d.hi);
                }
                if let (Some(w), Some(s)) = (j.work_rot, j.rot_slot) {
                    self.rots[w] = rots.get(s).copied().unwrap_or(DQuat::IDENTITY);
                }
            } else {
                let r = j
                    .rot_slot
                    .and_then(|s| rots.get(s).copied())
                    .unwrap_or(DQuat::IDENTITY);
                j.fixed_local = j.pre * j.kind.motion(c, r);
            }
        }
        self.project_rotations();
        self.start_x.copy_from_slice(&self.x);
        self.start_rots.copy_from_slice(&self.rots);
        self.forward();
        let length_scale = self.length_scale;
        for g in 0..self.goals.len() {
            let base = self.goals[g].base_joint.map_or(DVec3::ZERO, |b| {
                let j = &self.joints[b];
                let parent = j.parent.map_or(DAffine3::IDENTITY, |p| self.frames[p]);
                parent.transform_point3(j.pre.translation)
            });
            let goal = &mut self.goals[g];
            goal.base_world = base;
            goal.gap = if goal.weight > 0.0 {
                ((goal.target - base).length() - goal.reach * (1.0 + 1e-9)).max(0.0)
            } else {
                0.0
            };
            // In reach units a radian weighs as the goal's reach (a length): the rows are
            // then the same at any scale (see `rot_weight`).
            let arm = if goal.reach.is_finite() && goal.reach > 1e-9 {
                goal.reach
            } else {
                length_scale
            };
            goal.rot_weight = match (reach_units, goal.gap > 0.0) {
                (true, true) => BEYOND_REACH_ROT * arm,
                (true, false) => arm,
                (false, true) if goal.rot_tol > 0.0 => (goal.pos_tol / goal.rot_tol).min(1.0),
                (false, _) => 1.0,
            };
        }
        Ok(())
    }

    /// Writes the working state into `pose` (the movable joints only).
    pub(crate) fn store(&self, pose: &mut Pose) {
        let coords = pose.coords_all_mut();
        for (d, dof) in self.dofs.iter().enumerate() {
            if let Some(c) = dof.coord
                && let Some(slot) = coords.get_mut(c)
            {
                *slot = self.x[d];
            }
        }
        let rots = pose.rotations_all_mut();
        for j in &self.joints {
            if let (Some(w), Some(s)) = (j.work_rot, j.rot_slot)
                && let Some(slot) = rots.get_mut(s)
            {
                *slot = self.rots[w];
            }
        }
    }

    /// Saves the working state as the best so far.
    pub(crate) fn save_best(&mut self) {
        self.best_x.copy_from_slice(&self.x);
        self.best_rots.copy_from_slice(&self.rots);
    }

    /// Whether the working state is the best one bit for bit (its forward pass would give
    /// the same frames).
    pub(crate) fn at_best(&self) -> bool {
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        self.x.iter().zip(&self.best_x).all(|(a, b)| same(*a, *b))
            && self.rots.iter().zip(&self.best_rots).all(|(a, b)| {
                let (a, b) = (a.to_array(), b.to_array());
                a.iter().zip(&b).all(|(a, b)| same(*a, *b))
            })
    }

    /// Restores the best state.
    pub(crate) fn restore_best(&mut self) {
        self.x.copy_from_slice(&self.best_x);
        self.rots.copy_from_slice(&self.best_rots);
    }

    /// Saves the working state before a step ([`restore_prev`](Self::restore_prev) undoes it).
    pub(crate) fn save_prev(&mut self) {
        self.prev_x.copy_from_slice(&self.x);
        self.prev_rots.copy_from_slice(&self.rots);
    }

    /// Restores the state saved by [`save_prev`](Self::save_prev).
    pub(crate) fn restore_prev(&mut self) {
        self.x.copy_from_slice(&self.prev_x);
        self.rots.copy_from_slice(&self.prev_rots);
    }

    /// Restores the start state.
    pub(crate) fn restore_start(&mut self) {
        self.x.copy_from_slice(&self.start_x);
        self.rots.copy_from_slice(&self.start_rots);
    }

    /// Forward pass over the chain: frames, DOF axes, and the goals' effector poses.
    ///
    /// Why not [`fk::forward`](crate::fk::forward) plus [`fk::dof_axes`](crate::fk::dof_axes):
    /// this pass reads the solver's working state (DOF-indexed `x`, working quaternions),
    /// skips the joints off the goals' paths, reuses the cached local transform of fixed
    /// joints, and writes every DOF's world axis in the same visit, where the FK pass plus a
    /// separate axes pass would visit each joint twice on the solvers' hottest path
    /// (`benches/ik.rs`). The principal-axis fast path is the FK pass's own
    /// [`rotate_principal`].
    pub(crate) fn forward(&mut self) {
        self.forward_span(0, self.joints.len());
    }

    /// The forward pass over chain joints `lo..hi` only (and the effectors anchored there),
    /// for a sweep that changed joints from `lo` on and needs frames up to `hi`: the frames
    /// of joints before `lo` must be current. Chain joints are parents first, so a joint's
    /// descendants all come after it.
    pub(crate) fn forward_span(&mut self, lo: usize, hi: usize) {
        let (joints, frames, x, rots) = (&self.joints, &mut self.frames, &self.x, &self.rots);
        let (axes, origins, rotational) = (&mut self.axis, &mut self.origin, &mut self.rotational);
        let mut set = |d: usize, axis: DVec3, origin: DVec3, rot: bool| {
            axes[d] = axis;
            origins[d] = origin;
            rotational[d] = rot;
        };
        // The last frame computed stays in registers: a chain's next parent is usually it,
        // and reading it back right after the store stalls (as in `fk::forward`).
        let mut prev = (usize::MAX, DAffine3::IDENTITY);
        for (i, j) in joints.iter().enumerate().take(hi).skip(lo) {
            let parent = match j.parent {
                Some(p) if p == prev.0 => prev.1,
                Some(p) => frames[p],
                None => DAffine3::IDENTITY,
            };
            if !j.movable {
                frames[i] = parent * j.fixed_local;
                prev = (i, frames[i]);
                continue;
            }
            let frame = if j.pre_is_translation {
                DAffine3 {
                    matrix3: parent.matrix3,
                    translation: parent.transform_point3(j.pre.translation),
                }
            } else {
                parent * j.pre
            };
            frames[i] = moved_frame(j, frame, x, rots, &mut set);
            prev = (i, frames[i]);
        }
        for g in &mut self.goals {
            if (lo..hi).contains(&g.anchor) {
                let f = self.frames[g.anchor];
                g.pos = f.transform_point3(g.offset_local);
                g.rot = f.matrix3;
            }
        }
    }

    /// Fills the weighted error vector from the last forward pass and measures the errors.
    pub(crate) fn evaluate(&mut self) -> Eval {
        let mut cost = 0.0;
        let (mut max_pos, mut max_rot, mut converged) = (0.0f64, 0.0f64, true);
        let mut at_floor = true;
        for g in &mut self.goals {
            let e = g.target - g.pos;
            g.pos_err = e.length();
            let w = g.weight;
            let r0 = g.row_start;
            self.err[r0] = w * e.x;
            self.err[r0 + 1] = w * e.y;
            self.err[r0 + 2] = w * e.z;
            cost += w * w * e.length_squared();
            max_pos = max_pos.max(g.pos_err);
            // A goal of weight 0 is not solved for, but it is reached only if it is within
            // tolerance: the report never claims what did not happen.
            converged &= g.pos_err <= g.pos_tol;
            at_floor &= w == 0.0 || g.pos_err <= g.gap + g.pos_tol;
            if let Some(t) = g.orientation {
                let cur = DQuat::from_mat3(&g.rot);
                let v = rotvec_log(t * cur.conjugate());
                g.rot_err = v.length();
                let wr = w * g.rot_weight;
                self.err[r0 + 3] = wr * v.x;
                self.err[r0 + 4] = wr * v.y;
                self.err[r0 + 5] = wr * v.z;
                cost += wr * wr * v.length_squared();
                max_rot = max_rot.max(g.rot_err);
                let rot_ok = g.rot_err <= g.rot_tol;
                converged &= rot_ok;
                at_floor &= w == 0.0 || rot_ok;
            }
        }
        Eval {
            cost,
            max_pos,
            max_rot,
            converged,
            at_floor,
        }
    }

    /// Builds the row groups of [`jacobian`](Self::jacobian)'s pattern, once (only the
    /// damped least-squares step reads them).
    pub(crate) fn build_row_groups(&mut self) {
        if self.groups.is_none() {
            self.groups = Some(row_groups(&self.goals, &self.dofs, self.rows));
        }
    }

    /// Fills the weighted Jacobian (column-major, `rows x n`) from the last forward pass.
    /// Locked DOF get a zero column.
    pub(crate) fn jacobian(&mut self) {
        let m = self.rows;
        self.normal_cache.invalidate();
        // Only the goals' pattern is written below (a locked DOF's entries as zeros), the
        // rest is zero already: no `rows x n` fill per iteration (on `humanoid_4goals` 9 kB
        // a step) unless another writer left it dirty.
        if !self.jac_patterned {
            self.jac.fill(0.0);
            self.jac_patterned = true;
        }
        for g in &self.goals {
            let w = g.weight;
            let wr = w * g.rot_weight;
            let r0 = g.row_start;
            let has_rot = g.orientation.is_some();
            for d in 0..self.dofs.len() {
                if !g.affects[d] {
                    continue;
                }
                let col = &mut self.jac[d * m + r0..d * m + r0 + if has_rot { 6 } else { 3 }];
                if self.locked[d] {
                    col.fill(0.0);
                    continue;
                }
                let a = self.axis[d];
                if self.rotational[d] {
                    let v = a.cross(g.pos - self.origin[d]) * w;
                    col[0] = v.x;
                    col[1] = v.y;
                    col[2] = v.z;
                    if has_rot {
                        col[3] = a.x * wr;
                        col[4] = a.y * wr;
                        col[5] = a.z * wr;
                    }
                } else {
                    col[0] = a.x * w;
                    col[1] = a.y * w;
                    col[2] = a.z * w;
                    if has_rot {
                        col[3..6].fill(0.0);
                    }
                }
            }
        }
    }

    /// `grad = Jᵀ e` (the steepest-descent direction of `½ eᵀe`), with the current Jacobian.
    pub(crate) fn gradient(&mut self) {
        let m = self.rows;
        let n = self.dofs.len();
        // By the row groups once built (the DLS step builds them): the same non-zero sums,
        // and the sign of a zero one is not read (the active set compares with 0).
        if let Some(groups) = &self.groups
            && groups.jt_times(&self.jac, m, &self.err, &mut self.grad[..n])
        {
            return;
        }
        for d in 0..n {
            let col = &self.jac[d * m..d * m + m];
            self.grad[d] = col.iter().zip(&self.err).map(|(a, b)| a * b).sum();
        }
    }

    /// Locks the DOF that sit at a limit and whose descent direction points outside
    /// (the active set), from a Jacobian built without locks. Returns whether any changed.
    pub(crate) fn update_active_set(&mut self) -> bool {
        let mut changed = false;
        for d in 0..self.dofs.len() {
            let dof = self.dofs[d];
            let x = self.x[d];
            let g = self.grad[d];
            let lock = (x <= dof.lo && g < 0.0) || (x >= dof.hi && g > 0.0);
            if lock != self.locked[d] {
                changed = true;
            }
            self.locked[d] = lock;
        }
        if self.has_rot_limits {
            changed |= self.update_rot_active();
        }
        changed
    }

    /// Measures the slides of the Jacobian step in reach lengths (`L`, [`Self::length_scale`]):
    /// multiplies their columns by `L`, so that a step rule solves for `δq / L`, and
    /// [`Self::slide_steps_to_metres`] turns its answer back. A hinge's column is `w × r`,
    /// metres per radian, growing with the chain's size; a slide's is its unit direction
    /// whatever the size, so without this a damping or step bound in metres (Sugihara's
    /// `½ eᵀe`) starves the slides of a chain tens of metres long and over-drives a
    /// millimetre one. With it every column scales as `L` and the step is the same at any
    /// scale (Buss 2004, §9: weighting the joints as a change of variables).
    pub(crate) fn slide_columns_in_reach_units(&mut self) {
        let (m, l) = (self.rows, self.length_scale);
        for d in 0..self.dofs.len() {
            if !self.rotational[d] {
                self.jac[d * m..d * m + m].iter_mut().for_each(|v| *v *= l);
            }
        }
    }

    /// The slide entries of the step `dq` from reach lengths back to metres (see
    /// [`Self::slide_columns_in_reach_units`]).
    pub(crate) fn slide_steps_to_metres(&mut self) {
        let l = self.length_scale;
        for d in 0..self.dofs.len() {
            if !self.rotational[d] {
                self.dq[d] *= l;
            }
        }
    }

    /// Zeroes the Jacobian columns of locked DOF, and takes the active swing-twist normals
    /// out of the free joints' columns.
    pub(crate) fn zero_locked_columns(&mut self) {
        let m = self.rows;
        for d in 0..self.dofs.len() {
            if self.locked[d] && self.normal_cache.zero_column(d) {
                self.jac[d * m..d * m + m].fill(0.0);
            }
        }
        if self.has_rot_limits {
            for (lim, active) in self.rot_limits.iter().zip(&self.rot_active) {
                if let (Some((_, d0)), true) = (lim, *active != [DVec3::ZERO; 2]) {
                    for d in *d0..*d0 + 3 {
                        self.normal_cache.column_changed(d);
                    }
                }
            }
            self.project_active_columns();
        }
    }

    /// Applies `x += scale · dq` (rotation-vector DOF as `q · exp(δ)`), then clamps into the
    /// limits. Locked DOF do not move.
    pub(crate) fn apply_step(&mut self, scale: f64) {
        self.rot_step.fill(DVec3::ZERO);
        for d in 0..self.dofs.len() {
            let step = self.dq[d] * scale;
            if self.locked[d] || !step.is_finite() {
                continue;
            }
            let dof = self.dofs[d];
            match dof.rotvec {
                None => self.x[d] = (self.x[d] + step).max(dof.lo).min(dof.hi),
                Some((w, k)) => self.rot_step[w][k] += step,
            }
        }
        for (r, s) in self.rots.iter_mut().zip(&self.rot_step) {
            if *s != DVec3::ZERO {
                *r = (*r * rotvec_exp(*s)).normalize();
            }
        }
        self.project_rotations();
    }

    /// Whether some goal's target lies provably beyond its chain's reach (after `load`).
    pub(crate) fn beyond_reach(&self) -> bool {
        self.goals.iter().any(|g| g.gap > 0.0)
    }

    /// A lower bound of the cost `eᵀe` any pose can reach: `Σ w² gap²` (after `load`).
    pub(crate) fn cost_floor(&self) -> f64 {
        self.goals
            .iter()
            .map(|g| g.weight * g.weight * g.gap * g.gap)
            .sum()
    }
}

/// World frame of movable chain joint `j` whose frame before its motion is `frame`
/// (`W_parent · pre`): its motion `M(q)` read from the working state (`x` by DOF, `rots`
/// by working quaternion), and each of its DOF's world axis and origin passed to `set`
/// (`set(dof, axis, origin, rotational)`), the columns of the geometric Jacobian.
///
/// Joints about principal axes (the motion resolved at build time, [`StepMotion`]) rotate
/// two columns of the frame per angle ([`rotate_principal`]), and each DOF's world axis is
/// a column of the frame at the moment its rotation is applied: for `R = R_a(q0) R_b(q1)`
/// the axis of `q0` is `F e_a`, the first column rotated about, and the axis of `q1` is
/// `F R_a(q0) e_b`, a column after the first rotation (Siciliano et al. §3.1.3). Every
/// other joint takes [`general_moved_frame`].
#[inline(always)]
fn moved_frame(
    j: &ChainJoint,
    frame: DAffine3,
    x: &[f64],
    rots: &[DQuat],
    set: &mut impl FnMut(usize, DVec3, DVec3, bool),
) -> DAffine3 {
    let d0 = j.dof_start;
    let o = frame.translation;
    let mut m = frame.matrix3;
    // Rotates `m` about its principal axis `k` by DOF `d`, whose world axis is that column.
    let mut turn = |m: &mut DMat3, k: u8, d: usize| {
        set(d, m.col(usize::from(k)), o, true);
        rotate_principal(m, k, x[d]);
    };
    match j.motion {
        StepMotion::RotX => turn(&mut m, 0, d0),
        StepMotion::RotY => turn(&mut m, 1, d0),
        StepMotion::RotZ => turn(&mut m, 2, d0),
        StepMotion::Principal2(a, b) => {
            turn(&mut m, a, d0);
            turn(&mut m, b, d0 + 1);
        }
        StepMotion::Euler([i, jj, k]) => {
            // R = R_k(c) R_j(b) R_i(a): the leftmost factor is applied to the frame first.
            turn(&mut m, k, d0 + 2);
            turn(&mut m, jj, d0 + 1);
            turn(&mut m, i, d0);
        }
        _ => return general_moved_frame(j, frame, (x, rots), set),
    }
    DAffine3 {
        matrix3: m,
        translation: o,
    }
}

/// [`moved_frame`] by the general formulas, for any axes: `M(q)` as 3x3 matrix products
/// (axis-angle rotations, Euler matrices, quaternions) and the axes as matrix-vector
/// products. The principal-axis joints are tested against it.
///
/// Over 70 lines: one arm per joint kind, the table of motions.
#[inline(always)]
fn general_moved_frame(
    j: &ChainJoint,
    frame: DAffine3,
    (x, rots): (&[f64], &[DQuat]),
    set: &mut impl FnMut(usize, DVec3, DVec3, bool),
) -> DAffine3 {
    let (d0, o) = (j.dof_start, frame.translation);
    match j.kind {
        JointKind::Hinge { axis } => {
            let m = frame.matrix3 * joint_axis_rotation(axis, x[d0]);
            set(d0, frame.matrix3 * axis, o, true);
            DAffine3 {
                matrix3: m,
                translation: o,
            }
        }
        JointKind::Universal { axis1, axis2 } => {
            let m1 = frame.matrix3 * joint_axis_rotation(axis1, x[d0]);
            let m = m1 * joint_axis_rotation(axis2, x[d0 + 1]);
            set(d0, frame.matrix3 * axis1, o, true);
            set(d0 + 1, m1 * axis2, o, true);
            DAffine3 {
                matrix3: m,
                translation: o,
            }
        }
        JointKind::Gimbal { order } => {
            let a = [x[d0], x[d0 + 1], x[d0 + 2]];
            let m = frame.matrix3 * euler_to_mat(order, a);
            // R = R_k(c) R_j(b) R_i(a): the axis of c is e_k, of b R_k(c) e_j, of a R e_i.
            let [ai, aj, ak] = order.axes();
            set(d0 + 2, frame.matrix3 * unit_axis(ak), o, true);
            let bj = joint_axis_rotation(unit_axis(ak), a[2]) * unit_axis(aj);
            set(d0 + 1, frame.matrix3 * bj, o, true);
            set(d0, m * unit_axis(ai), o, true);
            DAffine3 {
                matrix3: m,
                translation: o,
            }
        }
        JointKind::Translational { axes, count } => {
            let mut t = DVec3::ZERO;
            for k in 0..count {
                t += axes[k] * x[d0 + k];
                set(d0 + k, frame.matrix3 * axes[k], o, false);
            }
            DAffine3 {
                matrix3: frame.matrix3,
                translation: o + frame.matrix3 * t,
            }
        }
        JointKind::Free => {
            let r = j.work_rot.map_or(DQuat::IDENTITY, |w| rots[w]);
            let m = frame.matrix3 * DMat3::from_quat(r);
            for k in 0..3 {
                set(d0 + k, m * unit_axis(k), o, true);
            }
            DAffine3 {
                matrix3: m,
                translation: o,
            }
        }
        JointKind::Root => {
            let r = j.work_rot.map_or(DQuat::IDENTITY, |w| rots[w]);
            let p = DVec3::new(x[d0], x[d0 + 1], x[d0 + 2]);
            let t = o + frame.matrix3 * p;
            let m = frame.matrix3 * DMat3::from_quat(r);
            for k in 0..3 {
                set(d0 + k, frame.matrix3 * unit_axis(k), t, false);
                set(d0 + 3 + k, m * unit_axis(k), t, true);
            }
            DAffine3 {
                matrix3: m,
                translation: t,
            }
        }
    }
}

/// One goal's path through the skeleton, resolved: the joint its effector hangs on, the
/// effector's offset in that joint's frame (metres), the joints from the root to it, and
/// the first of them that moves.
struct GoalPath {
    anchor: JointId,
    offset_local: DVec3,
    path: Vec<JointId>,
    first: usize,
}

impl GoalPath {
    /// Checks goal `g` and resolves its effector and movable set against `skeleton`.
    fn of(skeleton: &Skeleton, g: usize, goal: &IkGoal) -> Result<Self, IkError> {
        check_goal(g, goal)?;
        let (anchor, offset_local) = match goal.effector {
            PointId::Joint(j) if j.index() < skeleton.len() => (j, glam::DVec3::ZERO),
            PointId::Effector(e) if e.index() < skeleton.effectors().len() => {
                skeleton.point_anchor(goal.effector)
            }
            _ => {
                return Err(IkError::UnknownPoint {
                    goal: g,
                    skeleton: skeleton.name().into(),
                });
            }
        };
        let path = skeleton.path_from_root(anchor);
        let first = match goal.terms.movable {
            Movable::Chain { from } => {
                path.iter()
                    .position(|&j| j == from)
                    .ok_or_else(|| IkError::JointNotOnPath {
                        goal: g,
                        joint: skeleton
                            .get(from)
                            .map_or_else(|| format!("#{}", from.index()), |j| j.name().into()),
                        effector: skeleton.point_name(goal.effector).into(),
                    })?
            }
            Movable::PathToRoot { include_root } => usize::from(!include_root),
        };
        Ok(Self {
            anchor,
            offset_local,
            path,
            first,
        })
    }
}

/// The joints on the goals' paths, in skeleton order, and their movable DOF.
struct Chain {
    joints: Vec<ChainJoint>,
    names: Vec<String>,
    dofs: Vec<Dof>,
    /// Number of working quaternions (movable root and free joints).
    n_rot: usize,
    /// Chain index of each skeleton joint, `usize::MAX` off the paths.
    chain_index: Vec<usize>,
}

impl Chain {
    /// Keeps the joints on some path; a joint moves when it is at or below some goal's
    /// first movable joint and has DOF.
    fn compile(skeleton: &Skeleton, paths: &[GoalPath]) -> Self {
        let mut on_path = vec![false; skeleton.len()];
        let mut moves = vec![false; skeleton.len()];
        for p in paths {
            for (k, &j) in p.path.iter().enumerate() {
                on_path[j.index()] = true;
                if k >= p.first {
                    moves[j.index()] = true;
                }
            }
        }
        // Sized up front (a free joint's three rotation-vector DOF beside its coordinates):
        // the joints are large, and growing their vector copied it several times a compile.
        let count = on_path.iter().filter(|&&on| on).count();
        let dofs: usize = skeleton
            .joint_ids()
            .filter(|id| moves[id.index()])
            .map(|id| skeleton.joint(id).dof() + 3)
            .sum();
        let mut chain = Self {
            joints: Vec::with_capacity(count),
            names: Vec::with_capacity(count),
            dofs: Vec::with_capacity(dofs),
            n_rot: 0,
            chain_index: vec![usize::MAX; skeleton.len()],
        };
        for id in skeleton.joint_ids().filter(|id| on_path[id.index()]) {
            chain.push_joint(skeleton, id, moves[id.index()]);
        }
        chain
    }

    /// Appends joint `id` and, when it moves, its DOF: its plain coordinates with their
    /// limits, then three rotation-vector components for a rotation slot.
    fn push_joint(&mut self, skeleton: &Skeleton, id: JointId, moves: bool) {
        let j = skeleton.joint(id);
        self.names.push(j.name().to_string());
        self.chain_index[id.index()] = self.joints.len();
        let movable = moves && j.dof() > 0;
        let dof_start = self.dofs.len();
        let mut work_rot = None;
        if movable {
            for c in j.coord_range() {
                self.dofs.push(Dof {
                    lo: skeleton
                        .coord_lo()
                        .get(c)
                        .copied()
                        .unwrap_or(f64::NEG_INFINITY),
                    hi: skeleton.coord_hi().get(c).copied().unwrap_or(f64::INFINITY),
                    coord: Some(c),
                    rotvec: None,
                    angular: j.kind().coord_is_angle(),
                });
            }
            if j.kind().has_rotation() {
                work_rot = Some(self.n_rot);
                for k in 0..3 {
                    self.dofs.push(Dof {
                        lo: f64::NEG_INFINITY,
                        hi: f64::INFINITY,
                        coord: None,
                        rotvec: Some((self.n_rot, k)),
                        angular: true,
                    });
                }
                self.n_rot += 1;
            }
        }
        self.joints.push(ChainJoint {
            id,
            parent: j.parent().map(|p| self.chain_index[p.index()]),
            pre: j.pre(),
            pre_is_translation: j.pre_is_translation(),
            kind: *j.kind(),
            movable,
            dof_start,
            coord_start: j.coord_range().start,
            rot_slot: j.rot_slot(),
            work_rot,
            fixed_local: j.pre(),
            motion: StepMotion::of(j.kind()),
            swing_twist: j.swing_twist().filter(|_| movable),
        });
    }

    /// Goal `goal` compiled against the chain, its rows starting at `row_start`: which DOF
    /// move its effector, the first movable joint, and the reach bound (metres): the bone
    /// lengths below that joint plus the slides' largest displacements.
    fn goal_rows(&self, goal: &IkGoal, p: &GoalPath, row_start: usize) -> GoalRows {
        let mut affects = vec![false; self.dofs.len()];
        let mut reach = p.offset_local.length();
        let mut base_joint = None;
        for (k, &j) in p.path.iter().enumerate() {
            let c = self.chain_index[j.index()];
            let cj = &self.joints[c];
            if k > p.first {
                reach += cj.pre.translation.length();
            }
            if k >= p.first && cj.movable {
                base_joint.get_or_insert(c);
                for d in cj.dof_start..cj.dof_start + cj.kind.dof() {
                    affects[d] = true;
                }
                reach += translation_bound(&cj.kind, &self.dofs[cj.dof_start..]);
            }
        }
        GoalRows {
            anchor: self.chain_index[p.anchor.index()],
            offset_local: p.offset_local,
            target: goal.target_world,
            orientation: goal.orientation_world.map(DQuat::normalize),
            weight: goal.terms.weight,
            pos_tol: goal.terms.position_tolerance,
            rot_tol: goal.terms.orientation_tolerance,
            row_start,
            affects,
            base_joint,
            reach,
            base_world: DVec3::ZERO,
            gap: 0.0,
            rot_weight: 1.0,
            pos: DVec3::ZERO,
            rot: DMat3::IDENTITY,
            pos_err: 0.0,
            rot_err: 0.0,
        }
    }
}

/// The row groups of the stacked goals ([`IkProblem::jacobian`]'s pattern): a goal's
/// position rows are moved by every DOF that moves it, its orientation rows by those that
/// turn (a slide's angular rows are zero).
fn row_groups(goals: &[GoalRows], dofs: &[Dof], rows: usize) -> RowGroups {
    let n = dofs.len();
    let turning = dof_bits(n, |d| dofs[d].angular);
    let mut moved = vec![Vec::new(); rows / 3];
    for g in goals {
        let by = dof_bits(n, |d| g.affects[d]);
        let first = g.row_start / 3;
        if g.orientation.is_some()
            && let Some(set) = moved.get_mut(first + 1)
        {
            *set = by.iter().zip(&turning).map(|(a, b)| a & b).collect();
        }
        if let Some(set) = moved.get_mut(first) {
            *set = by;
        }
    }
    RowGroups::new(rows, &moved)
}

/// Largest displacement a joint's slides can make (0 for rotational joints).
fn translation_bound(kind: &JointKind, dofs: &[Dof]) -> f64 {
    let n = match kind {
        JointKind::Translational { count, .. } => *count,
        JointKind::Root => 3,
        _ => return 0.0,
    };
    dofs.iter()
        .take(n)
        .map(|d| d.lo.abs().max(d.hi.abs()))
        .sum()
}

fn check_goal(g: usize, goal: &IkGoal) -> Result<(), IkError> {
    if !goal.target_world.is_finite() {
        return Err(IkError::NonFinite {
            goal: g,
            what: "the target position",
        });
    }
    if let Some(o) = goal.orientation_world {
        if !o.is_finite() {
            return Err(IkError::NonFinite {
                goal: g,
                what: "the target orientation",
            });
        }
        if o.length() < 1e-12 {
            return Err(IkError::InvalidGoal {
                goal: g,
                what: "the target orientation has zero length",
            });
        }
    }
    for (v, what) in [
        (goal.terms.weight, "the weight"),
        (goal.terms.position_tolerance, "the position tolerance"),
        (
            goal.terms.orientation_tolerance,
            "the orientation tolerance",
        ),
    ] {
        if !v.is_finite() {
            return Err(IkError::NonFinite { goal: g, what });
        }
        if v < 0.0 {
            return Err(IkError::InvalidGoal {
                goal: g,
                what: "weights and tolerances must be >= 0",
            });
        }
    }
    Ok(())
}

/// Rotation vector taking `from` to `to` by the shortest arc (world space), zero when either
/// is (almost) zero; a half turn about a perpendicular axis when they are opposite.
#[must_use]
pub(crate) fn shortest_arc(from: DVec3, to: DVec3) -> DVec3 {
    let (a, b) = (from.normalize_or_zero(), to.normalize_or_zero());
    if a == DVec3::ZERO || b == DVec3::ZERO {
        return DVec3::ZERO;
    }
    let c = a.cross(b);
    let s = c.length();
    let cos = a.dot(b);
    if s < 1e-12 {
        if cos > 0.0 {
            return DVec3::ZERO;
        }
        return a.any_orthonormal_vector() * std::f64::consts::PI;
    }
    c * (s.atan2(cos) / s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::WithGoalTerms;

    #[test]
    fn shortest_arc_cases() {
        let r = shortest_arc(DVec3::X, DVec3::Y);
        assert!((r - DVec3::Z * std::f64::consts::FRAC_PI_2).length() < 1e-15);
        assert_eq!(shortest_arc(DVec3::X, DVec3::X * 2.0), DVec3::ZERO);
        assert_eq!(shortest_arc(DVec3::ZERO, DVec3::X), DVec3::ZERO);
        let opposite = shortest_arc(DVec3::X, -DVec3::X);
        assert!((opposite.length() - std::f64::consts::PI).abs() < 1e-15);
        assert!(opposite.dot(DVec3::X).abs() < 1e-15);
    }

    #[test]
    fn orientation_rows_weigh_a_radian_as_the_reach() -> Result<(), Box<dyn std::error::Error>> {
        use crate::skeleton::{JointDef, SkeletonBuilder};
        // One hinge about z with the tip 2 m along x: it reaches the circle of radius 2 only.
        // Within reach a radian weighs 2 (m), beyond it 0.01 of that; the same arm 1000 times
        // smaller weighs 1000 times less, so its rows keep their ratio.
        for scale in [1.0, 1e-3] {
            let mut b = SkeletonBuilder::new("arm");
            let hinge = JointDef::new("j", JointKind::Hinge { axis: DVec3::Z }, DVec3::ZERO);
            let root = b.add_root("base", DVec3::ZERO)?;
            let j = b.add_joint(root, hinge)?;
            let tip_at = DVec3::X * 2.0 * scale;
            b.add_effector(j, "tip", tip_at)?;
            let s = b.build()?;
            let (tip, j) = (s.find_point("tip")?, s.find("j")?);
            let turn = DQuat::from_rotation_x(0.5);
            let pose = Pose::rest(&s);
            for (target, rot_weight) in [
                (tip_at, 2.0 * scale),
                (tip_at * 3.0, BEYOND_REACH_ROT * 2.0 * scale),
            ] {
                let mut p = IkProblem::new(&s, &[IkGoal::pose(tip, target, turn).from_joint(j)])?;
                p.load(&pose)?;
                let radians = p.goals[0].rot_weight;
                let old = if target == tip_at { 1.0 } else { 1e-4 / 1e-3 };
                assert!((radians - old).abs() < 1e-15, "{radians}");
                p.load_in_reach_units(&pose, true)?;
                let got = p.goals[0].rot_weight;
                assert!(
                    (got - rot_weight).abs() < 1e-12 * scale,
                    "{got} vs {rot_weight}"
                );
                // The rest pose is off by 0.5 rad about x (and beyond reach by 4 lengths).
                let ev = p.evaluate();
                let pos = (target - tip_at).length();
                let want = pos * pos + (rot_weight * 0.5) * (rot_weight * 0.5);
                assert!((ev.cost - want).abs() < 1e-12, "{} vs {want}", ev.cost);
                assert!((p.goals[0].rot_err - 0.5).abs() < 1e-12);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
#[path = "moved_frame_props.rs"]
mod moved_frame_props;

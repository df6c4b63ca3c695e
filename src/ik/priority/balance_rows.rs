//! The balance as a row of the stacked first try (`stacked.rs`): when a balance task is in
//! the stack, the first pass meets the feet, the hands and the balance together instead of
//! leaving the balance to a second phase.
//!
//! The balance is an inequality: the centre of mass's ground projection `c` must lie inside
//! the support polygon `S`. As a least-squares term it is the squared distance
//! `d(c)² = |π_S(c) - c|²` to the polygon (`π_S` the closest point), zero inside: a
//! one-sided task that is active only while violated, the usual active-set treatment of an
//! inequality task (Kanoun, Lamiraux & Wieber, "Kinematic control of redundant manipulators:
//! generalizing the task-priority framework to inequality tasks", IEEE T-RO 27(4), 2011).
//! Outside, `d` is smooth and its gradient is `-uᵀ J_c`, with `u` the unit vector from `c`
//! toward `π_S(c)` and `J_c` the horizontal rows (x, z) of the CoM Jacobian: one row
//! `uᵀ J_c` with error `d` joins the tasks' rows, and the Levenberg-Marquardt iteration of
//! [`Dls`](crate::ik::Dls) runs on the sum (inside the polygon the row is zero). The feet's
//! motion, which moves the polygon, is left out of the row: their own rows pin them.
//!
//! The CoM Jacobian is `J_com = Σ mᵢ J(cᵢ) / M` over the segment centres `cᵢ`; column `d`
//! of a rotational DOF with world axis `a` through `o` is `a × (Σ_{i below d} mᵢ cᵢ -
//! M_d o) / M`, with `M_d` the mass below the DOF (a translational DOF: `a M_d / M`), so one
//! pass down the chain accumulating the masses and moments below each joint builds every
//! column in `O(joints + DOF)` instead of `O(segments × DOF)` (the composite-body form of the
//! CoM Jacobian; Sugihara, Nakamura & Inoue, "Realtime humanoid motion generation through
//! ZMP manipulation based on inverted pendulum control", ICRA 2002).

use glam::{DVec2, DVec3};

use super::stacked::STACKED_MU;
use crate::ik::balance::{BalanceTask, SegmentMass, Support, support};
use crate::ik::iterate::{lock_outward, randomize};
use crate::ik::linalg::{damped_normal_solve, jt_times};
use crate::ik::problem::IkProblem;
use crate::ik::rng::SplitMix64;
use crate::ik::row_groups::{RowGroups, dof_bits};
use crate::ik::{IkError, IkGoal, IkReport, Movable, StopReason, WithGoalTerms};
use crate::pose::Pose;
use crate::skeleton::{JointId, PointId, Skeleton};

/// The weight-0 goal that compiles one of the balance's points into a problem: its motion
/// moves the joints from the root (`move_root`) to the point.
fn anchor(b: &BalanceTask, p: PointId) -> IkGoal {
    IkGoal::position(p, DVec3::ZERO)
        .with_weight(0.0)
        .with_movable(Movable::PathToRoot {
            include_root: b.move_root,
        })
}

/// The support polygon's points (none for a support point).
fn support_points(b: &BalanceTask) -> &[PointId] {
    match &b.support {
        Support::Polygon(points) => points.as_slice(),
        Support::Point(_) => &[],
    }
}

/// The weight-0 goals that compile the balance's points into a problem after the tasks'
/// goals: one per mass segment (its joint's origin), then one per support point (the
/// layout of the task-priority iteration, `solver.rs`).
pub(super) fn anchor_goals(b: &BalanceTask) -> impl Iterator<Item = IkGoal> + '_ {
    b.masses
        .segments()
        .iter()
        .map(move |s| anchor(b, PointId::Joint(s.joint)))
        .chain(support_points(b).iter().map(move |&p| anchor(b, p)))
}

/// `Σ mᵢ cᵢ / M` over the segments, `centre` giving each segment's world centre.
fn com_from(b: &BalanceTask, centre: impl Fn(usize, &SegmentMass) -> DVec3) -> DVec3 {
    b.masses
        .segments()
        .iter()
        .enumerate()
        .map(|(k, s)| centre(k, s) * s.mass)
        .sum::<DVec3>()
        / b.masses.total()
}

/// `π_S(c) - c` on the ground (x, z) for the CoM `com`: from its ground projection to the
/// closest point of the support (zero inside the polygon), the polygon's points at the world
/// positions `points`.
/// `hull` holds the buffers of [`support::convex_hull_in`] (the points' projections, the
/// hull).
fn gap_from(
    b: &BalanceTask,
    com: DVec3,
    points: impl Iterator<Item = DVec3>,
    (ground, hull): (&mut Vec<DVec2>, &mut Vec<DVec2>),
) -> DVec2 {
    let at = support::ground(com);
    let to = match &b.support {
        Support::Point(x) => support::ground(*x),
        Support::Polygon(_) => {
            ground.clear();
            ground.extend(points.map(support::ground));
            support::convex_hull_in(ground, hull);
            support::closest_point(hull, at)
        }
    };
    to - at
}

/// The world centre of mass from the segment anchors of `p`, goals `k0..` (after a forward
/// pass; the layout of [`anchor_goals`]).
pub(super) fn com_of(p: &IkProblem, b: &BalanceTask, k0: usize) -> DVec3 {
    com_from(b, |k, s| {
        let g = &p.goals[k0 + k];
        g.pos + g.rot * s.com_local
    })
}

/// [`gap_from`] with the support points at the anchors of `p` from goal `s0` on (the layout
/// of [`anchor_goals`]).
pub(super) fn support_gap(p: &IkProblem, b: &BalanceTask, s0: usize, com: DVec3) -> DVec2 {
    let n = support_points(b).len();
    let points = p.goals[s0..s0 + n].iter().map(|g| g.pos);
    gap_from(b, com, points, (&mut Vec::new(), &mut Vec::new()))
}

/// Where the stacked problem finds the balance's points. Its goals are the tasks', then only
/// the anchors ([`anchor`]) that add a joint: a segment whose joint is on the path of a goal
/// that moves the same joints as its anchor would (every joint from the root, or from the
/// root's child without `move_root`) reads its frame from the chain, and a support point that
/// is such a goal's effector reads that goal. With two pinned feet and two hands of the
/// 60-joint humanoid that leaves the head and the toe tips: 3 anchors instead of 22, and the
/// problem's row count (its normal matrix's buffer) 33 instead of 90. The chain (joints,
/// movable DOF, their order) is the one the full [`anchor_goals`] compile.
struct StackPoints {
    /// Per mass segment, the chain index of its joint.
    segments: Vec<usize>,
    /// Per support point, the compiled goal whose effector it is.
    support: Vec<usize>,
}

/// The stacked problem's goals, `goals` then the anchors [`StackPoints`] needs, and per
/// support point the goal that carries it.
fn stack_goals(
    skeleton: &Skeleton,
    goals: &[IkGoal],
    b: &BalanceTask,
) -> (Vec<IkGoal>, Vec<usize>) {
    // A goal moves every joint its anchor would: the whole path to the root, the root itself
    // whenever the anchors move it. Points and joints of another skeleton are kept as
    // anchors, for `IkProblem::new` to report.
    let like_anchor = |g: &IkGoal| matches!(g.terms.movable, Movable::PathToRoot { include_root } if include_root || !b.move_root);
    let joint_of = |p: PointId| match p {
        PointId::Joint(j) => skeleton.get(j).map(|_| j),
        PointId::Effector(e) => skeleton.effectors().get(e.index()).map(|e| e.joint()),
    };
    let carries = |g: &IkGoal, j: JointId| {
        like_anchor(g) && joint_of(g.effector).is_some_and(|a| skeleton.is_ancestor_or_self(j, a))
    };
    let mut all = goals.to_vec();
    let mut support = Vec::new();
    for &point in support_points(b) {
        let at = all
            .iter()
            .position(|g| g.effector == point && like_anchor(g) && joint_of(point).is_some())
            .unwrap_or_else(|| {
                all.push(anchor(b, point));
                all.len() - 1
            });
        support.push(at);
    }
    let mut loose: Vec<JointId> = Vec::new();
    for s in b.masses.segments() {
        if skeleton.get(s.joint).is_none() {
            all.push(anchor(b, PointId::Joint(s.joint)));
        } else if !all.iter().any(|g| carries(g, s.joint)) {
            loose.push(s.joint);
        }
    }
    loose.sort_unstable();
    loose.dedup();
    // One anchor per leaf of the rest: it puts every joint above it on the chain.
    for &j in &loose {
        if !loose
            .iter()
            .any(|&o| o != j && skeleton.is_ancestor_or_self(j, o))
        {
            all.push(anchor(b, PointId::Joint(j)));
        }
    }
    // At least one anchor: its rows hold the balance row (the [`BalancedStack`] invariant).
    if all.len() == goals.len() {
        let first = b.masses.segments().first().map(|s| s.joint);
        all.extend(first.map(|j| anchor(b, PointId::Joint(j))));
    }
    (all, support)
}

/// The CoM Jacobian's columns, built by the composite-body pass (module docs), with its
/// buffers.
struct ComJacobian {
    /// Mass below each chain joint (kg).
    mass: Vec<f64>,
    /// `Σ mᵢ cᵢ` below each chain joint (kg m).
    moment: Vec<DVec3>,
    /// `∂com/∂q_d` per DOF (world, metres per unit of the DOF).
    cols: Vec<DVec3>,
}

impl ComJacobian {
    fn new(p: &IkProblem) -> Self {
        Self {
            mass: vec![0.0; p.joints.len()],
            moment: vec![DVec3::ZERO; p.joints.len()],
            cols: vec![DVec3::ZERO; p.dofs.len()],
        }
    }

    /// The columns at the last forward pass of `p`, the segments' joints at the chain
    /// indices `at` ([`StackPoints::segments`]).
    fn update(&mut self, p: &IkProblem, b: &BalanceTask, at: &[usize]) {
        self.mass.fill(0.0);
        self.moment.fill(DVec3::ZERO);
        for (s, &c) in b.masses.segments().iter().zip(at) {
            self.mass[c] += s.mass;
            self.moment[c] += p.frames[c].transform_point3(s.com_local) * s.mass;
        }
        // Chain joints come parents first: one backward sweep sums every subtree.
        for i in (0..p.joints.len()).rev() {
            if let Some(parent) = p.joints[i].parent {
                let (m, c) = (self.mass[i], self.moment[i]);
                self.mass[parent] += m;
                self.moment[parent] += c;
            }
        }
        let inv_total = 1.0 / b.masses.total();
        for (i, j) in p.joints.iter().enumerate().filter(|(_, j)| j.movable) {
            let (m, c) = (self.mass[i], self.moment[i]);
            for d in j.dof_start..j.dof_start + j.kind.dof() {
                let a = p.axis[d];
                self.cols[d] = inv_total
                    * if p.rotational[d] {
                        a.cross(c - p.origin[d] * m)
                    } else {
                        a * m
                    };
            }
        }
    }
}

/// The balance's state after a forward pass of a stacked problem.
#[derive(Debug, Clone, Copy)]
pub(super) struct BalanceAt {
    /// The world centre of mass.
    pub(super) com: DVec3,
    /// From the CoM's ground projection to the closest point of the support (x, z).
    pub(super) gap: DVec2,
}

/// What one evaluation of the stack measured.
#[derive(Clone, Copy)]
struct StackEval {
    /// `Σ |e_task|² + w² d²` (the tasks' rows as [`IkProblem`] weighs them).
    cost: f64,
    /// Every task within its tolerances.
    converged: bool,
    /// Every task at its error's lower bound and the balance met: nothing left to do.
    done: bool,
    max_pos: f64,
    max_rot: f64,
}

/// The stacked problem with the balance row: the tasks' goals, then the anchors
/// [`StackPoints`] needs, compiled once.
///
/// # Invariants
/// While solving, `p.rows` is the compact stack, the tasks' rows and then the balance row:
/// the anchors' rows are never built (their weight is 0), and the one row after the tasks is
/// the balance's (the first anchor's zero error, which [`IkProblem::evaluate`] writes there,
/// is overwritten). [`finish`](Self::finish) gives `p` back with its full row count.
struct BalancedStack<'a> {
    p: IkProblem,
    balance: &'a BalanceTask,
    /// Number of task goals (the first goals of `p`).
    tasks: usize,
    /// The balance row (= the tasks' row count).
    row: usize,
    full_rows: usize,
    /// `affects[g][d]`: DOF `d` is movable and above task goal `g`'s effector (every movable
    /// joint above an effector serves it, as in the task-priority iteration).
    affects: Vec<Vec<bool>>,
    /// The task rows by groups of three and the DOF that move each (a goal's position
    /// rows by the DOF it [`affects`](Self::affects), its orientation rows by those that
    /// turn), the balance row the border below them: the normal matrix and `Jᵀ v` sum
    /// only those ([`RowGroups::normal_upper_bordered`]).
    groups: RowGroups,
    com: ComJacobian,
    points: StackPoints,
    /// Unit direction from the CoM's projection toward the support (x, z), zero inside.
    toward: DVec2,
    /// Levenberg-Marquardt factor of the damping (`ik/dls.rs`).
    mu: f64,
    /// The support hull's buffers ([`gap_from`]), reused by every evaluation.
    hull: (Vec<DVec2>, Vec<DVec2>),
}

/// Factor of `μ` after a step that lowered the cost, and after a rejected one (`ik/dls.rs`).
const MU_DOWN: f64 = 0.5;
const MU_UP: f64 = 4.0;
/// Largest `μ`.
const MU_MAX: f64 = 1e12;
/// The damping's constant part relative to the squared length scale ([`Dls`]'s default).
///
/// [`Dls`]: crate::ik::Dls
const BIAS: f64 = 1e-6;
/// Iterations without [`MIN_PROGRESS`] that count as a stall ([`Dls`]'s default).
///
/// [`Dls`]: crate::ik::Dls
const STALL_ITERATIONS: usize = 8;
const MIN_PROGRESS: f64 = 1e-3;
/// A solve whose best cost (above its floor) fell by less than this fraction over the last
/// [`STALL_ITERATIONS`] is creeping and restarts, even when every few iterations make
/// [`MIN_PROGRESS`]. The creep is a free joint sliding along its swing-twist boundary, the
/// active set toggling between one and two normals and every other step rejected: on
/// `benches/data/ik_whole_body.json` `humanoid_balance` case 95 gains under 1 % per three
/// iterations for 150 iterations. A Levenberg-Marquardt solve that converges drops by
/// orders of magnitude in that window.
const WINDOW_DROP: f64 = 0.1;
/// How far a restart moves from the start toward a uniformly random pose inside the limits
/// (0: the start, 1: the random pose). A uniform pose of a 60-joint body (arms twisted
/// behind the back) is a poor start for four pose goals and the balance; a pose between
/// keeps the start's posture and still leaves its basin. Measured on `humanoid_balance`
/// with [`WINDOW_DROP`]: reachable cases missed 2 (blend 1), 1 (blend 0.3); blend 0.3 and
/// 0.6 were alike before the creep rule (4 each, against 6 with uniform restarts).
const RESTART_BLEND: f64 = 0.3;
/// Largest change of any coordinate in one step (radians or metres, [`Dls`]'s default).
///
/// [`Dls`]: crate::ik::Dls
const MAX_STEP: f64 = 0.8;

impl<'a> BalancedStack<'a> {
    fn new(
        skeleton: &Skeleton,
        goals: &[IkGoal],
        balance: &'a BalanceTask,
    ) -> Result<Self, IkError> {
        let (all, support) = stack_goals(skeleton, goals, balance);
        let mut p = IkProblem::new(skeleton, &all)?;
        let mut chain_index = vec![usize::MAX; skeleton.len()];
        for (c, j) in p.joints.iter().enumerate() {
            chain_index[j.id.index()] = c;
        }
        // Every segment's joint is on the chain (`stack_goals`); the problem checked them.
        let segments = balance
            .masses
            .segments()
            .iter()
            .map(|s| chain_index[s.joint.index()])
            .collect();
        let row = goals.iter().map(IkGoal::rows).sum();
        let full_rows = p.rows;
        p.rows = row + 1;
        let affects: Vec<Vec<bool>> = super::solver::affects_of(&p)
            .into_iter()
            .take(goals.len())
            .collect();
        let groups = task_groups(&p, &affects, row);
        let com = ComJacobian::new(&p);
        Ok(Self {
            p,
            balance,
            tasks: goals.len(),
            row,
            full_rows,
            affects,
            groups,
            com,
            points: StackPoints { segments, support },
            toward: DVec2::ZERO,
            mu: STACKED_MU.start,
            hull: (Vec::new(), Vec::new()),
        })
    }

    /// The CoM and its ground gap to the support ([`gap_from`]) after the last forward pass.
    fn balance_at(&mut self) -> BalanceAt {
        let (p, b, at) = (&self.p, self.balance, &self.points);
        let com = com_from(b, |k, s| {
            p.frames[at.segments[k]].transform_point3(s.com_local)
        });
        let points = at.support.iter().map(|&g| p.goals[g].pos);
        let (ground, hull) = &mut self.hull;
        let gap = gap_from(b, com, points, (ground, hull));
        BalanceAt { com, gap }
    }

    /// The errors after the last forward pass: the tasks' rows by [`IkProblem::evaluate`],
    /// the balance row `w d`.
    fn evaluate(&mut self) -> StackEval {
        let ev = self.p.evaluate();
        let b = self.balance;
        let gap = self.balance_at().gap;
        let d = gap.length();
        let wb = b.weight;
        self.toward = if d > 0.0 && wb > 0.0 {
            gap / d
        } else {
            DVec2::ZERO
        };
        self.p.err[self.row] = wb * d;
        // Weight-0 goals (the anchors) do not count; the tasks' own flags are their errors.
        let converged = self.p.goals[..self.tasks].iter().all(|g| {
            g.weight == 0.0
                || (g.pos_err <= g.pos_tol && (g.orientation.is_none() || g.rot_err <= g.rot_tol))
        });
        StackEval {
            cost: ev.cost + (wb * d).powi(2),
            converged,
            done: ev.at_floor && d <= b.tolerance,
            max_pos: ev.max_pos,
            max_rot: ev.max_rot,
        }
    }

    /// The compact Jacobian (tasks' rows, then the balance row) into `p.jac`, from the last
    /// forward pass, without locks. With the row groups (every stack with a task) only the
    /// entries they read are written: every group's entries of its DOF (below) and the
    /// balance row, zero while it is inactive; the rest of the buffer is stale and never
    /// read ([`RowGroups::normal_upper_bordered`], [`RowGroups::jt_times_bordered`]), which
    /// saves the `m x n` zero-fill per iteration (4.5 % of the instructions of
    /// `humanoid_balance`). Without the groups the dense fallbacks read everything: it is
    /// zeroed first.
    fn jacobian(&mut self) {
        let p = &mut self.p;
        let m = p.rows;
        let n = p.dofs.len();
        p.normal_cache.invalidate();
        // Compact rows: `IkProblem::jacobian`'s pattern no longer holds.
        p.jac_patterned = false;
        let active = self.toward != DVec2::ZERO && self.balance.weight > 0.0;
        if !self.groups.covers(m - 1) {
            p.jac[..m * n].fill(0.0);
        } else if !active {
            for col in p.jac[..m * n].chunks_exact_mut(m) {
                col[self.row] = 0.0;
            }
        }
        for (g, affects) in p.goals[..self.tasks].iter().zip(&self.affects) {
            let (w, wr, r0) = (g.weight, g.weight * g.rot_weight, g.row_start);
            for (d, _) in affects.iter().enumerate().filter(|(_, a)| **a) {
                let (lin, ang) = super::solver::column(p, d, g.pos);
                let col = &mut p.jac[d * m + r0..];
                col[..3].copy_from_slice(&(lin * w).to_array());
                if g.orientation.is_some() {
                    col[3..6].copy_from_slice(&(ang * wr).to_array());
                }
            }
        }
        if active {
            self.com.update(p, self.balance, &self.points.segments);
            let (u, w) = (self.toward, self.balance.weight);
            for (d, c) in self.com.cols.iter().enumerate() {
                p.jac[d * m + self.row] = w * (u.x * c.x + u.y * c.z);
            }
        }
    }

    /// `dq = Jᵀ (J Jᵀ + λ² I)⁻¹ e` with `λ² = μ (½ cost + bias L²)` (`ik/dls.rs`); `false`
    /// when no factor exists. The balance row is the last, non-zero in nearly every column:
    /// `J Jᵀ` is summed with it as a border ([`RowGroups::normal_upper_bordered`]).
    fn solve(&mut self, cost: f64) -> bool {
        let p = &mut self.p;
        let m = p.rows;
        let l2 = p.length_scale * p.length_scale;
        let lambda2 = self.mu * (0.5 * cost + BIAS * l2);
        // The compact Jacobian only (`p.jac` is sized for the full row count).
        let (jac, groups) = (&p.jac[..m * p.dofs.len()], &self.groups);
        let cache = &mut p.normal_cache;
        let solved = damped_normal_solve(
            m,
            (lambda2 + 1e-12 * l2, None),
            |mat, delta| cache.fill_normal(Some(groups), (jac, m), mat, (true, delta)),
            &mut p.mat,
            &p.err,
            &mut p.y,
        );
        if solved {
            cache.keep_factor();
            jt_bordered(&self.groups, &p.jac, m, &p.y, &mut p.dq);
        }
        solved
    }

    /// One step inside the limits (the active set of `ik/iterate.rs`); the largest
    /// coordinate change made, `None` when nothing could move.
    fn advance(&mut self, cost: f64) -> Option<f64> {
        self.p.locked.fill(false);
        self.jacobian();
        // `grad = Jᵀ e`, as `IkProblem::gradient` computes it.
        jt_bordered(
            &self.groups,
            &self.p.jac,
            self.p.rows,
            &self.p.err,
            &mut self.p.grad,
        );
        if self.p.update_active_set() {
            self.p.zero_locked_columns();
        }
        let mut moved = self.solve(cost);
        let mut rounds = 0;
        while moved && rounds < 2 && lock_outward(&mut self.p) {
            self.p.zero_locked_columns();
            moved = self.solve(cost);
            rounds += 1;
        }
        let largest = self.p.dq.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        (moved && largest.is_finite()).then(|| {
            let scale = (MAX_STEP / largest).min(1.0);
            self.p.apply_step(scale);
            largest * scale
        })
    }

    /// Gives the problem back with its full row count, and whether a limit holds the missed
    /// tasks back.
    fn finish(mut self, converged: bool) -> (IkProblem, bool) {
        self.p.rows = self.full_rows;
        let limited = !converged && {
            self.p.evaluate();
            self.p.held_by_limits()
        };
        (self.p, limited)
    }
}

/// `out = Jᵀ v` for the stack's column-major `m`-row Jacobian `jac`, each column summed over
/// its groups of task rows and then the balance row ([`RowGroups::jt_times_bordered`]; the
/// dense product when the groups do not fit). Called for the gradient and after every
/// solve, up to three times an iteration.
fn jt_bordered(groups: &RowGroups, jac: &[f64], m: usize, v: &[f64], out: &mut [f64]) {
    if !groups.jt_times_bordered(jac, m, v, out) {
        jt_times(jac, m, v, out);
    }
}

/// The row groups of the stack's `rows` task rows ([`BalancedStack::jacobian`]'s pattern):
/// task goal `k`'s position rows are moved by the DOF of `affects[k]`, its orientation rows
/// by those of them that turn (a slide's angular rows are zero; `p.rotational` is the
/// last forward pass's, not yet set when the stack is compiled).
fn task_groups(p: &IkProblem, affects: &[Vec<bool>], rows: usize) -> RowGroups {
    let n = p.dofs.len();
    let mut moved = vec![Vec::new(); rows / 3];
    for (g, a) in p.goals.iter().zip(affects) {
        let first = g.row_start / 3;
        if g.orientation.is_some()
            && let Some(set) = moved.get_mut(first + 1)
        {
            *set = dof_bits(n, |d| a[d] && p.dofs[d].angular);
        }
        if let Some(set) = moved.get_mut(first) {
            *set = dof_bits(n, |d| a[d]);
        }
    }
    RowGroups::new(rows, &moved)
}

/// Whether the best costs `history` (above the floor, one per iteration) fell by less than
/// [`WINDOW_DROP`] over the last [`STALL_ITERATIONS`].
fn creeping(history: &[f64]) -> bool {
    match history {
        [.., then, _, _, _, _, _, _, _, now] => *now > (1.0 - WINDOW_DROP) * *then,
        _ => false,
    }
}

/// A restart: a random pose inside the limits ([`randomize`]), blended toward the start by
/// [`RESTART_BLEND`] (coordinates linearly, which stays inside their intervals; rotations
/// by slerp, projected back into their swing-twist limits).
fn restart_near_start(p: &mut IkProblem, rng: &mut SplitMix64) {
    randomize(p, rng);
    for (x, x0) in p.x.iter_mut().zip(&p.start_x) {
        *x = x0 + RESTART_BLEND * (*x - x0);
    }
    for (r, r0) in p.rots.iter_mut().zip(&p.start_rots) {
        *r = r0.slerp(*r, RESTART_BLEND).normalize();
    }
    p.project_rotations();
}

/// The stacked solve of `goals` (the tasks as plain goals) with `balance` as one more row
/// (module docs), from `pose` (written back with the best pose found), within `budget`
/// `(max_iterations, restarts, seed)`: the Levenberg-Marquardt iteration, stall detection
/// and random restarts of [`Dls`](crate::ik::Dls) on the whole stack. The report's
/// `converged` is the tasks'; the problem returned holds the answer's state (its goals the
/// tasks' and then the anchors of [`StackPoints`]), with the balance's state there.
///
/// # Errors
/// As [`IkProblem::new`] and [`IkProblem::load`].
pub(super) fn balanced_solve(
    skeleton: &Skeleton,
    pose: &mut Pose,
    goals: &[IkGoal],
    balance: &BalanceTask,
    (max_iterations, restarts, seed): (usize, usize, u64),
) -> Result<(IkReport, IkProblem, BalanceAt), IkError> {
    let mut s = BalancedStack::new(skeleton, goals, balance)?;
    s.p.load(pose)?;
    let n = s.p.dofs.len();
    let floor = s.p.cost_floor();
    let mut ev = s.evaluate();
    let mut best = ev;
    s.p.save_best();
    let mut rng = SplitMix64::new(seed);
    let (mut iterations, mut used, mut since) = (0, 0, 0);
    // The best cost so far above the floor, after each iteration since the last restart.
    let mut history: Vec<f64> = Vec::with_capacity(max_iterations);
    while !best.done && iterations < max_iterations && n > 0 {
        iterations += 1;
        let moved = s.lm_step(&mut ev);
        if ev.cost < best.cost {
            let progress = ev.cost - floor < (best.cost - floor) * (1.0 - MIN_PROGRESS);
            since = if progress { 0 } else { since + 1 };
            best = ev;
            s.p.save_best();
        } else {
            since += 1;
        }
        history.push(best.cost - floor);
        let stalled =
            creeping(&history) || since >= STALL_ITERATIONS || moved.is_none_or(|m| m < 1e-14);
        if best.done || !stalled {
            continue;
        }
        if used >= restarts {
            break;
        }
        // A local minimum, or a creep: start again between the start and a random pose.
        used += 1;
        restart_near_start(&mut s.p, &mut rng);
        s.p.forward();
        ev = s.evaluate();
        s.mu = STACKED_MU.start;
        since = 0;
        history.clear();
        if ev.cost < best.cost {
            best = ev;
            s.p.save_best();
        }
    }
    let stop = if best.done {
        StopReason::Tolerance
    } else if iterations >= max_iterations {
        StopReason::MaxIterations
    } else {
        StopReason::Stalled
    };
    Ok(s.answer(pose, &best, (iterations, used), stop))
}

impl BalancedStack<'_> {
    /// One Levenberg-Marquardt step from the state evaluated as `ev`: kept when it does not
    /// raise the cost (the damping eased when it lowers it), undone with the damping raised
    /// when it does; `ev` becomes the state's. Returns the step's size (`None`: no step).
    fn lm_step(&mut self, ev: &mut StackEval) -> Option<f64> {
        self.p.save_prev();
        let moved = self.advance(ev.cost);
        if moved.is_some() {
            self.p.forward();
            let next = self.evaluate();
            if next.cost > ev.cost {
                self.mu = (self.mu * MU_UP).min(MU_MAX);
                self.p.restore_prev();
                self.p.forward();
                *ev = self.evaluate();
            } else {
                if next.cost < ev.cost {
                    self.mu = (self.mu * MU_DOWN).max(STACKED_MU.min);
                }
                *ev = next;
            }
        }
        moved
    }

    /// The answer of a solve whose best state was `best`, after `(iterations, restarts)`,
    /// stopped for `stop`: that state written to `pose`, its frames in the problem, the
    /// balance's state and the report.
    fn answer(
        mut self,
        pose: &mut Pose,
        best: &StackEval,
        (iterations, restarts): (usize, usize),
        stop: StopReason,
    ) -> (IkReport, IkProblem, BalanceAt) {
        // The last forward pass is the best state's when nothing came after it (a solve that
        // met its tasks on its last step, the usual case): its frames are the answer's.
        let at_best = self.p.at_best();
        self.p.restore_best();
        self.p.store(pose);
        if !at_best {
            self.p.forward();
        }
        let at = self.balance_at();
        let (p, limited) = self.finish(best.converged);
        let report = IkReport {
            converged: best.converged,
            iterations,
            restarts,
            position_error: best.max_pos,
            orientation_error: best.max_rot,
            stop,
            limited,
        };
        (report, p, at)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::WorldTransforms;
    use crate::ik::balance::MassModel;
    use crate::skeleton::{JointDef, JointKind, SkeletonBuilder};

    /// A slide, a hinge and a free joint: the CoM Jacobian of the composite-body pass
    /// against central differences of the CoM (a free joint's columns as the solver steps
    /// it, `q · exp(δ)`).
    #[test]
    fn the_com_jacobian_matches_finite_differences() {
        let mut b = SkeletonBuilder::new("s");
        let root = b.add_root("base", DVec3::ZERO).unwrap();
        let slide = JointKind::translational(&[DVec3::X]);
        let slide = b
            .add_joint(root, JointDef::new("slide", slide, DVec3::ZERO))
            .unwrap();
        let hinge = JointKind::Hinge { axis: DVec3::Z };
        let a = b
            .add_joint(slide, JointDef::new("a", hinge, DVec3::Y * 0.5))
            .unwrap();
        let c = b
            .add_joint(a, JointDef::new("b", JointKind::Free, DVec3::Y))
            .unwrap();
        b.add_effector(c, "tip", DVec3::new(0.2, 0.7, 0.1)).unwrap();
        let s = b.build().unwrap();
        let id = |n| s.find(n).unwrap();
        let segments = [
            (id("slide"), 2.0, None),
            (id("a"), 3.0, None),
            (id("b"), 1.5, None),
        ];
        let mut task = BalanceTask::new(
            MassModel::new(&s, &segments).unwrap(),
            Support::Point(DVec3::ZERO),
        );
        task.move_root = false;
        let goals = [IkGoal::position(s.find_point("tip").unwrap(), DVec3::ONE)];
        let mut st = BalancedStack::new(&s, &goals, &task).unwrap();
        st.p.load(&Pose::rest(&s)).unwrap();
        let n = st.p.dofs.len();
        assert_eq!(n, 5);
        // Away from the rest pose, where the columns are less special.
        st.p.dq.copy_from_slice(&[0.1, 0.4, -0.7, 0.3, 0.2]);
        st.p.apply_step(1.0);
        st.p.forward();
        st.com.update(&st.p, &task, &st.points.segments);
        for d in 0..n {
            let at = |h: f64| {
                let mut p = st.p.clone();
                p.dq.fill(0.0);
                p.dq[d] = h;
                p.apply_step(1.0);
                p.forward();
                let mut pose = Pose::rest(&s);
                p.store(&mut pose);
                task.masses.com(&WorldTransforms::compute(&s, &pose))
            };
            let h = 1e-6;
            let fd = (at(h) - at(-h)) / (2.0 * h);
            let col = st.com.cols[d];
            assert!((fd - col).length() < 1e-8, "{d}: {fd} {col}");
        }
    }

    /// A pelvis with a leg (sole and toe), an arm and a neck with a head, masses on all but
    /// the arm; the tasks pin the sole and the hand, the support is the sole and the toe.
    #[test]
    fn the_stack_compiles_only_the_anchors_that_add_joints() {
        let mut b = SkeletonBuilder::new("s");
        let root = b.add_root("base", DVec3::Y).unwrap();
        let hinge = |axis| JointKind::Hinge { axis };
        let mut add = |parent, name: &str, axis, offset| {
            b.add_joint(parent, JointDef::new(name, hinge(axis), offset))
                .unwrap()
        };
        let pelvis = add(root, "pelvis", DVec3::Y, DVec3::ZERO);
        let hip = add(pelvis, "hip", DVec3::X, DVec3::X * 0.1);
        let knee = add(hip, "knee", DVec3::X, DVec3::NEG_Y * 0.45);
        let shoulder = add(pelvis, "shoulder", DVec3::Z, DVec3::new(0.2, 0.5, 0.0));
        let neck = add(pelvis, "neck", DVec3::X, DVec3::Y * 0.6);
        add(neck, "head", DVec3::Z, DVec3::Y * 0.1);
        b.add_effector(knee, "sole", DVec3::NEG_Y * 0.5).unwrap();
        b.add_effector(knee, "toe", DVec3::new(0.0, -0.5, 0.2))
            .unwrap();
        b.add_effector(shoulder, "hand", DVec3::NEG_Y * 0.6)
            .unwrap();
        let s = b.build().unwrap();
        let (id, pt) = (|n| s.find(n).unwrap(), |n| s.find_point(n).unwrap());
        let segments: Vec<_> = ["pelvis", "hip", "knee", "neck", "head"]
            .iter()
            .map(|n| (id(n), 2.0, None))
            .collect();
        let mut task = BalanceTask::new(
            MassModel::new(&s, &segments).unwrap(),
            Support::Polygon(vec![pt("sole"), pt("toe")]),
        );
        task.move_root = false;
        let goals = [
            IkGoal::position(pt("sole"), DVec3::ZERO),
            IkGoal::position(pt("hand"), DVec3::ONE),
        ];
        let mut st = BalancedStack::new(&s, &goals, &task).unwrap();
        // The toe (a support point no task carries) and the head (which carries the neck).
        let anchors: Vec<PointId> = stack_goals(&s, &goals, &task).0[2..]
            .iter()
            .map(|g| g.effector)
            .collect();
        assert_eq!(anchors, [pt("toe"), PointId::Joint(id("head"))]);
        assert_eq!(st.points.support, [0, 2]);
        // The same chain as with every anchor, the same movable DOF and length scale.
        let mut all = goals.to_vec();
        all.extend(anchor_goals(&task));
        let mut full = IkProblem::new(&s, &all).unwrap();
        let ids = |p: &IkProblem| {
            p.joints
                .iter()
                .map(|j| (j.id, j.movable))
                .collect::<Vec<_>>()
        };
        assert_eq!(ids(&st.p), ids(&full));
        assert_eq!(st.p.length_scale, full.length_scale);
        // The balance's state as the full layout and the FK of the pose measure it.
        let mut pose = Pose::rest(&s);
        for (i, c) in pose.coords_all_mut().iter_mut().enumerate() {
            *c = 0.7 * (i as f64 + 1.0).sin();
        }
        st.p.load(&pose).unwrap();
        st.p.forward();
        full.load(&pose).unwrap();
        full.forward();
        let at = st.balance_at();
        let com = com_of(&full, &task, 2);
        assert_eq!(at.com, com);
        assert_eq!(at.gap, support_gap(&full, &task, 2 + segments.len(), com));
        let fk = task.masses.com(&WorldTransforms::compute(&s, &pose));
        assert!((at.com - fk).length() < 1e-12, "{} {fk}", at.com);
        assert!(at.gap.length() > 0.0);
    }
}

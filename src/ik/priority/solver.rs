//! [`PrioritySolver`]: damped task-priority IK with joint limits.
//!
//! Each iteration stacks the rows of each priority level `k` into `J_k` (weighted) and the
//! clamped errors into `e_k`, then, from `N_0` (the identity without the DOF held by a
//! limit), for `k = 0, 1, ..`:
//!
//! ```text
//! Ĵ_k = J_k N_k
//! dq += Ĵ_k^#λ (e_k - J_k dq)          damped inverse Ĵ_kᵀ (Ĵ_k Ĵ_kᵀ + λ² I)⁻¹
//! N_{k+1} = N_k - Ĵ_k⁺ Ĵ_k             projector, kept factored (never an n × n matrix)
//! ```
//!
//! the recursive null-space form of Siciliano & Slotine (1991), damped as in Chiaverini
//! ("Singularity-robust task-priority redundancy resolution", IEEE T-RA 13(3), 1997) and
//! with the joint limits handled as in Baerlocher & Boulic ("An inverse kinematics
//! architecture enforcing an arbitrary number of strict priority levels", The Visual
//! Computer 20, 2004): a DOF whose step would leave its range is moved to the limit, taken
//! out of `N_0` and the rest is solved again; a free joint on its swing-twist boundary loses
//! the outward direction the same way (`ik/limits.rs`). A step is accepted when it lowers
//! the levels' costs in lexicographic order (the first level whose cost changes by more than
//! its noise floor, a hundredth of its tolerances squared, decides), with one adaptive
//! damping per level (Levenberg-Marquardt): a rejected step damps the lowest level first.
//!
//! The tasks' movable sets are united: every movable joint above an effector serves that
//! effector's task (a joint that moves a pinned foot is in the foot's rows even if only the
//! hand's task made it movable), so a higher level is never disturbed behind its back.
//!
//! Speed: each level solves its small `m × m` Gram matrix by Cholesky rather than an SVD of
//! the `m × n` matrix, and the projectors stay factored ([`recursive_solve`]), so a 48-DOF
//! humanoid with four pose goals costs `O(m n)` per level and iteration, not `O(m n²)`.
//!
//! The balance task's rows are those of the centre of mass, `J_com = Σ mᵢ J(cᵢ) / Σ mᵢ`
//! over the segment centres `cᵢ`, restricted to the ground plane (x and z).

use glam::{DMat3, DQuat, DVec3};
use nalgebra::{DMatrix, DVector};

use super::balance_rows::{BalanceAt, anchor_goals, balanced_solve, com_of, support_gap};
use super::report::{BalanceOutcome, PriorityReport, TaskOutcome};
use super::reseed::{
    POLES, draw_trunk, limb_reach, limb_root, reseed_limb, reseed_trunk, trunk_of,
};
use super::stacked::{stacked_goals, stacked_solve};
use super::task::{IkTask, TaskTarget};
use super::trunk_fit::fit_trunk;
use crate::ik::balance::BalanceTask;
use crate::ik::iterate::randomize;
use crate::ik::problem::{IkProblem, shortest_arc};
use crate::ik::rng::SplitMix64;
use crate::ik::{IkError, IkGoal, IkReport};
use crate::math::rotvec_log;
use crate::pose::Pose;
use crate::skeleton::{JointId, Skeleton};

/// The task-priority solver (see the module docs for the method and its sources).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrioritySolver {
    /// Iteration budget of the whole solve, rejected trial steps and every phase included
    /// (the stacked try, the task-priority iteration and the re-seeds after a miss): the
    /// reported `iterations` never exceed it. Default 400: the first two phases keep the
    /// shares they have under 200 (`STACKED_ITERATIONS`, `reseed_reserve`) and the
    /// re-seeds get the rest, which they need to meet the whole-body property of issue #19
    /// (`tests/ik_whole_body.rs`, seeds `i * 0x9E3779B97F4A7C15 ^ 0x1234`, sets i < 1000,
    /// 1000..2000 and 2000..3000): with the geometric trunk fits (`PrioritySolver::fitted`,
    /// `trunk_fit.rs`) a budget of 200 met 993, 996 and 998, 300 995, 998 and 997, 400 999,
    /// 1000 and 1000;
    /// without them 985, 990 and 986 with 200, 988 and 993 (first two sets) with 300 (a
    /// re-seed reserve of 75), 999, 999 and 999 with 400, 999 and 999 with 500 (a reserve
    /// of 300). Only a solve that still misses
    /// after the stacked try and the task-priority iteration spends more than 200; an
    /// unreachable target spends all of it: on the 10 unreachable cases of each humanoid set
    /// of `benches/data/ik_whole_body.json` (release, median of 3 solves) 12.6 ms
    /// (`humanoid_4goals`) and 14.9 ms (`humanoid_balance`) per case with 400, 4.6 and
    /// 8.6 ms with 200. The bench (`kinema ik-bench`) sets its own budget per case file
    /// (200 in `benches/data`), under which every phase is as before.
    pub max_iterations: usize,
    /// Smallest damping, relative to the problem's length scale (default 1e-3).
    pub damping: f64,
    /// Largest task-space step per iteration: position errors are clamped to this fraction
    /// of the length scale, angles to 2.5 times this many radians (default 0.2).
    pub max_step: f64,
    /// Random restarts inside the limits when a solve is stuck short of its tasks
    /// (default 10; the best state found is returned).
    pub restarts: usize,
    /// Seed of the restarts.
    pub seed: u64,
}

impl Default for PrioritySolver {
    fn default() -> Self {
        Self {
            max_iterations: 400,
            damping: 1e-3,
            max_step: 0.2,
            restarts: 10,
            seed: 0x5EED,
        }
    }
}

/// Iteration budget of the flat phase after a stacked solve that met every task but the
/// balance: it starts next to a solution, so a few quadratic steps do.
const FLAT_ITERATIONS: usize = 40;

/// The stacked try's iteration budget: three quarters of the solve's budget, at most 150
/// (three quarters of 200). Its random restarts rarely meet a whole-body case the first 150
/// iterations did not (a random 60-joint pose is far from any answer), and the analytic
/// re-seeds do: with a budget of 400 and a re-seed reserve of 100, letting the stacked try
/// take 300 met 993 and 993 of the whole-body property's two seed sets
/// (`tests/ik_whole_body.rs`), capping it at 150 995 and 993 (999 and 999 with the reserve
/// of [`reseed_reserve`]).
const STACKED_ITERATIONS: usize = 150;

/// The stacked try's part of a budget of `max` iterations: three quarters (restarts from a
/// local minimum need it), at most [`STACKED_ITERATIONS`].
fn stacked_budget(max: usize) -> usize {
    (3 * max).div_ceil(4).min(STACKED_ITERATIONS)
}

/// The part of a budget of `max` iterations kept for the re-seeds after a miss
/// ([`PrioritySolver::reseeded`]), taken from the task-priority iteration's part: a quarter
/// of the first 200 ([`RESEED_SHARE`]) and three quarters of the rest, so that a budget of
/// 400 keeps 200 (the task-priority iteration gets at most 50 after a stacked try of 150,
/// as under 200 without the re-seeds). Measured with a budget of 400 on the whole-body
/// property's two seed sets (`tests/ik_whole_body.rs`): a reserve of 100 (the iteration up
/// to 150) met 995 and 993, 150 997 and 1000, 200 999 and 999, 248 (up to 2) 994 and 998;
/// the iteration's restarts meet a few cases the re-seeds do not, and a long one spends
/// the re-seeds' share.
fn reseed_reserve(max: usize) -> usize {
    max.min(200) / RESEED_SHARE + max.saturating_sub(200) * 3 / 4
}

/// The share of the first 200 iterations of the budget kept for the limb re-seeds after a
/// miss ([`reseed_reserve`]): `1 / RESEED_SHARE` of it, taken from the task-priority
/// iteration's part. Measured on `benches/data/ik_whole_body.json` (`kinema ik-bench`,
/// reachable cases met of 190): share 1/10 gave 190 (`humanoid_4goals`) and 189
/// (`humanoid_balance`), 1/5 190 and 189, 1/4 190 and 190; without re-seeds 189 and 189.
/// The priority tests (`tests/ik_priority.rs`) hold with it.
const RESEED_SHARE: usize = 4;

/// Iteration budget of one re-seed's refinement ([`PrioritySolver::reseeded`]): a re-seed
/// that leads to an answer converges quadratically from the analytic limb (most in a few
/// iterations); one that does not would otherwise take the whole reserve, and the other
/// poles would never be tried. Measured on the 1000 seeds of the whole-body property
/// (`tests/ik_whole_body.rs`): solved 981 (no cap: the first pole took all 50 iterations in
/// the 19 misses), 985 with a cap of 15 or 10, 984 with 7; `benches/data/ik_whole_body.json`
/// stays at 100 % on every set. With the default budget of 400, on both seed sets
/// (i < 1000 and 1000..2000): 999 and 999 with a cap of 12 or 15, 998 and 999 with 20.
const POLE_ITERATIONS: usize = 15;

/// Starts of the geometric trunk re-seed ([`fit_trunk`]): the stuck answer, the trunk at
/// rest, then reach-checked uniform samples of the trunk's limits ([`draw_trunk`]). On the
/// misses the first two mostly end in the stuck answer's own basin; the samples are what
/// find the exact fits (one in about eight), hence several within the budget.
const FIT_STARTS: usize = 8;

/// The largest residual (metres, `trunk_fit.rs`) of a geometric re-seed worth refining.
const FIT_REFINE: f64 = 0.01;

/// Levenberg-Marquardt iterations of one geometric trunk re-seed ([`fit_trunk`]), each
/// counted as one iteration of the solve's budget (one costs a forward-difference Jacobian:
/// one FK pass per unknown, 17 on `humanoid.kin`). The exact fits take 3 to 8; a start
/// that stalls is given up after 4 (`trunk_fit.rs`).
const FIT_ITERATIONS: usize = 10;

/// What one run of [`PrioritySolver::iterate`] reached.
struct LoopOut {
    states: States,
    iterations: usize,
    restarts: usize,
    limited: bool,
}

/// The best answer of the re-seeds so far ([`PrioritySolver::reseeded`]): its states and
/// level costs, the levels' noise floors, and the iterations the refinements used.
struct Kept {
    best: States,
    costs: Vec<f64>,
    eps: Vec<Noise>,
    used: usize,
}

impl Kept {
    /// Refines the re-seed `trial` by the stacked solve of `goals` within [`POLE_ITERATIONS`]
    /// (and `left.0`), seeded by `left.1`; `pose` and the best states become its answer when
    /// it meets every task or is strictly better by level.
    ///
    /// # Errors
    /// As the stacked solve's.
    fn refine(
        &mut self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        mut trial: Pose,
        goals: &[IkGoal],
        setup: &Setup<'_>,
        left: (usize, u64),
    ) -> Result<(), IkError> {
        let budget = (left.0.min(POLE_ITERATIONS), 0, left.1);
        let (r, sp, at) = stacked_or_balanced(skeleton, &mut trial, goals, setup.balance, budget)?;
        // At least one per refinement, so that a re-seed loop always ends.
        self.used += r.iterations.max(1);
        let next = measure_stacked(&sp, setup, at);
        let new = level_costs(setup, &next);
        if all_met(setup, &next) || better(&self.costs, &new, &self.eps, true) {
            *pose = trial;
            self.best = next;
            self.costs = new;
        }
        Ok(())
    }
}

/// Errors of one task, from the last forward pass.
struct TaskState {
    /// Position error `target - p` (metres), position and pose tasks.
    pos: Option<DVec3>,
    /// Angular error as a rotation vector (radians), orientation, pose and look-at tasks.
    ang: Option<DVec3>,
}

/// The balance task's state: the CoM and the ground-plane error to the support (y = 0).
struct BalanceState {
    com: DVec3,
    err: DVec3,
}

/// Every state after one forward pass.
struct States {
    tasks: Vec<TaskState>,
    balance: Option<BalanceState>,
}

/// What a solve compiled: the problem (tasks' goals first, then one weight-0 goal per mass
/// segment, then one per support point) and which DOF move which compiled goal.
struct Setup<'a> {
    tasks: &'a [IkTask],
    balance: Option<&'a BalanceTask>,
    /// `affects[g][d]`: DOF `d` is movable and above compiled goal `g`'s effector.
    affects: Vec<Vec<bool>>,
    levels: Vec<u32>,
    /// Every task and the balance solved as one level (the stacked phase, `stacked.rs`).
    flat: bool,
}

impl Setup<'_> {
    /// The levels solved: every level, or the first alone standing for all when flat.
    fn levels(&self) -> &[u32] {
        if self.flat {
            &self.levels[..self.levels.len().min(1)]
        } else {
            &self.levels
        }
    }

    /// Whether a task or balance of priority `priority` is solved on level `level`.
    fn on(&self, priority: u32, level: u32) -> bool {
        self.flat || priority == level
    }

    /// The tasks solved on level `level`, with their index in `tasks` (and in a
    /// [`States`]' `tasks`).
    fn tasks_on(&self, level: u32) -> impl Iterator<Item = (usize, &IkTask)> {
        self.tasks
            .iter()
            .enumerate()
            .filter(move |(_, t)| self.on(t.priority, level))
    }

    /// The balance task, if there is one and it is solved on level `level`.
    fn balance_on(&self, level: u32) -> Option<&BalanceTask> {
        self.balance.filter(|b| self.on(b.priority, level))
    }

    fn segments_start(&self) -> usize {
        self.tasks.len()
    }

    fn support_start(&self) -> usize {
        self.tasks.len() + self.balance.map_or(0, |b| b.masses.segments().len())
    }
}

impl PrioritySolver {
    /// Solves `tasks` on `skeleton` from `pose`, writing the result into `pose`.
    ///
    /// # Errors
    /// Invalid input only: as [`IkProblem::new`], a non-finite or zero orientation or aiming
    /// axis, a pose of another skeleton, or an invalid setting
    /// ([`IkError::InvalidConfig`]). Not meeting a task is a report.
    pub fn solve(
        &self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        tasks: &[IkTask],
    ) -> Result<PriorityReport, IkError> {
        self.solve_with(skeleton, pose, tasks, None)
    }

    /// [`solve`](Self::solve) with a balance task in the same stack.
    ///
    /// # Errors
    /// As [`solve`](Self::solve), and an invalid balance task ([`IkError::InvalidConfig`]).
    pub fn solve_balanced(
        &self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        tasks: &[IkTask],
        balance: &BalanceTask,
    ) -> Result<PriorityReport, IkError> {
        self.solve_with(skeleton, pose, tasks, Some(balance))
    }

    fn solve_with(
        &self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        tasks: &[IkTask],
        balance: Option<&BalanceTask>,
    ) -> Result<PriorityReport, IkError> {
        let (goals, mut setup) = self.compile(tasks, balance)?;
        // The stacked first try (`stacked.rs`): one damped least-squares problem over every
        // row; kept only when it meets every task (and the balance). The rest of the budget
        // ([`stacked_budget`]) is the task-priority iteration's and the re-seeds' when it
        // misses.
        let budget = (
            stacked_budget(self.max_iterations),
            self.restarts,
            self.seed,
        );
        let plain = stacked_goals(tasks);
        let mut early = None;
        if let Some(g) = &plain {
            // The stacked problem measures its own answer (its first goals are the tasks'
            // effectors, then the balance's anchors as in the priority problem), and the
            // priority problem is compiled only when the answer misses a task. With a
            // balance, the balance is one more row of the stack (`balance_rows.rs`).
            let mut trial = pose.clone();
            let (r, sp, at) = stacked_or_balanced(skeleton, &mut trial, g, balance, budget)?;
            let states = measure_stacked(&sp, &setup, at);
            if all_met(&setup, &states) {
                *pose = trial;
                return Ok(self.report(&setup, &states, r.iterations, r.restarts, r.limited));
            }
            early = Some((r, trial));
        }
        let mut p = IkProblem::new(skeleton, &goals)?;
        p.load(pose)?;
        setup.affects = affects_of(&p);
        let mut used = (0, 0);
        if let Some((r, trial)) = early {
            p.load(&trial)?;
            used = (r.iterations, r.restarts);
            if r.converged
                && balance.is_some()
                && let Some(report) = self.flat_phase(&mut p, &mut setup, pose, &mut used)
            {
                return Ok(report);
            }
            p.load(pose)?;
        }
        // The whole budget counts every phase's iterations; the re-seeds after a miss keep
        // [`reseed_reserve`] of it.
        let reserve = if plain.is_some() {
            reseed_reserve(self.max_iterations)
        } else {
            0
        };
        let left = self.max_iterations.saturating_sub(used.0 + reserve);
        let out = self.iterate(&mut p, &setup, left, self.restarts);
        let states = out.states;
        let (iterations, restarts, limited) = (out.iterations, out.restarts, out.limited);
        p.store(pose);
        let (states, reseed_iterations) = match &plain {
            Some(g) if !all_met(&setup, &states) => {
                // The re-seeds run only after a miss, with what is left of the budget (at
                // least [`reseed_reserve`]); the reachable bench cases are met before the
                // re-seeds and do not change.
                let left = self.max_iterations.saturating_sub(used.0 + iterations);
                self.reseeded(skeleton, pose, g, (&p, &setup, states), left)?
            }
            _ => (states, 0),
        };
        Ok(self.report(
            &setup,
            &states,
            used.0 + iterations + reseed_iterations,
            used.1 + restarts,
            limited && !all_met(&setup, &states),
        ))
    }

    /// After a stacked answer (loaded in `p`) that met every task but the balance: the same
    /// stack as one level, with the balance's rows (inactive inside the polygon), from there,
    /// within [`FLAT_ITERATIONS`], counted in `used`. Returns the report when that meets
    /// everything (`pose` then holds the answer).
    fn flat_phase(
        &self,
        p: &mut IkProblem,
        setup: &mut Setup<'_>,
        pose: &mut Pose,
        used: &mut (usize, usize),
    ) -> Option<PriorityReport> {
        setup.flat = true;
        let left = self.max_iterations.saturating_sub(used.0);
        let out = self.iterate(p, setup, FLAT_ITERATIONS.min(left), 0);
        used.0 += out.iterations;
        setup.flat = false;
        let states = measure(p, setup);
        if all_met(setup, &states) {
            p.store(pose);
            return Some(self.report(setup, &states, used.0, used.1, out.limited));
        }
        None
    }

    /// Checks the settings, `tasks` and `balance`, and compiles them: the goals of the
    /// priority problem (the tasks' effectors, then the balance's anchors) and the setup
    /// with its levels in order (its `affects` filled later, from the problem).
    ///
    /// # Errors
    /// As [`solve`](Self::solve) and [`solve_balanced`](Self::solve_balanced).
    fn compile<'a>(
        &self,
        tasks: &'a [IkTask],
        balance: Option<&'a BalanceTask>,
    ) -> Result<(Vec<IkGoal>, Setup<'a>), IkError> {
        self.check()?;
        for (i, t) in tasks.iter().enumerate() {
            t.check(i)?;
        }
        let mut goals: Vec<IkGoal> = tasks.iter().map(IkTask::goal).collect();
        if let Some(b) = balance {
            b.check()?;
            goals.extend(anchor_goals(b));
        }
        let mut levels: Vec<u32> = tasks.iter().map(|t| t.priority).collect();
        levels.extend(balance.map(|b| b.priority));
        levels.sort_unstable();
        levels.dedup();
        let setup = Setup {
            tasks,
            balance,
            affects: Vec::new(),
            levels,
            flat: false,
        };
        Ok((goals, setup))
    }

    /// After a miss: first the geometric trunk fits ([`Self::fitted`], `trunk_fit.rs`), then
    /// the analytic limb re-seeds of the missed limb tasks (`reseed.rs`), one per pole of
    /// [`POLES`], then the trunk re-seeds (the limbs' common trunk at rest, then
    /// at samples of its limits chosen by reach, [`draw_trunk`], with every limb it carries
    /// re-seeded, the poles in turn), each refined by the stacked solve of `goals` within
    /// [`POLE_ITERATIONS`] (with the balance row when there is one); `pose` and the states
    /// become a refined answer only when it meets every task or is lexicographically better
    /// by level ([`better`], strict), so the priorities hold and the answer is never worse.
    /// Returns the states of the answer kept and the iterations the refinements used.
    ///
    /// # Errors
    /// As the stacked solve's (invalid input, already checked by the first solve).
    fn reseeded(
        &self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        goals: &[IkGoal],
        (p, setup, states): (&IkProblem, &Setup<'_>, States),
        budget: usize,
    ) -> Result<(States, usize), IkError> {
        let limbs: Vec<(usize, JointId)> = (0..setup.tasks.len())
            .filter(|&i| !outcome(&setup.tasks[i], &states.tasks[i]).met)
            .filter_map(|i| limb_root(p, i).map(|j| (i, j)))
            .collect();
        let mut keep = Kept {
            eps: level_noise(setup),
            costs: level_costs(setup, &states),
            best: states,
            used: 0,
        };
        let seed = pose.clone();
        let uppers: Vec<JointId> = limbs.iter().map(|&(_, u)| u).collect();
        let trunk = trunk_of(p, &uppers);
        let carried: Vec<(usize, JointId, f64)> = (0..setup.tasks.len())
            .filter_map(|i| limb_root(p, i).map(|j| (i, j, limb_reach(p, i, j))))
            .filter(|&(i, _, _)| trunk.iter().any(|&k| p.moves_goal(k, i)))
            .collect();
        self.fitted(
            skeleton,
            pose,
            goals,
            (p, setup, &carried),
            &mut keep,
            budget,
        )?;
        for (k, &pole) in POLES.iter().enumerate() {
            if limbs.is_empty() || all_met(setup, &keep.best) || keep.used >= budget {
                break;
            }
            let mut trial = seed.clone();
            let mut moved = false;
            for &(i, upper) in &limbs {
                moved |= reseed_limb(skeleton, &mut trial, &setup.tasks[i], upper, pole);
            }
            if !moved {
                break;
            }
            let left = (budget - keep.used, self.seed ^ (k as u64 + 1));
            keep.refine(skeleton, pose, trial, goals, setup, left)?;
        }
        // The trunk re-seeds: a limb re-seed holds the trunk, and a trunk on its stops can
        // hold every limb out of reach at once.
        let mut rng = SplitMix64::new(self.seed ^ 0x7A0C);
        let mut k = 0;
        while !trunk.is_empty() && !all_met(setup, &keep.best) && keep.used < budget {
            let mut trial = seed.clone();
            if k == 0 {
                reseed_trunk(skeleton, &mut trial, p, &trunk, None);
            } else {
                trial = draw_trunk(skeleton, &seed, p, (&trunk, &carried), &mut rng);
            }
            for &(i, upper, _) in &carried {
                reseed_limb(
                    skeleton,
                    &mut trial,
                    &setup.tasks[i],
                    upper,
                    POLES[k % POLES.len()],
                );
            }
            k += 1;
            let left = (budget - keep.used, self.seed ^ (k as u64 + 0x100));
            keep.refine(skeleton, pose, trial, goals, setup, left)?;
        }
        Ok((keep.best, keep.used))
    }

    /// The geometric trunk re-seeds ([`fit_trunk`], `trunk_fit.rs`): the trunk carrying the
    /// limbs `carried` and every limb fitted to the limb tasks' target frames together,
    /// from the answer so far (`pose`), the trunk at rest, then reach-checked trunk samples
    /// ([`draw_trunk`]), [`FIT_STARTS`] in all, each fit's iterations counted in `budget`;
    /// a fit within [`FIT_REFINE`] is refined as the other re-seeds are ([`Kept::refine`]).
    /// They run first, from the answer of the task-priority iteration: measured on the
    /// whole-body property's three seed sets (`tests/ik_whole_body.rs`) this met 999, 1000
    /// and 1000 with the default budget of 400 and 993, 996 and 998 with 200 (without the
    /// fits 999, 999, 999 and 985, 990, 986); after the limb poles 998, 1000, 999 and 985,
    /// 990, 986 (the poles spend a budget of 200); starting every re-seed from the better of
    /// the stacked and the task-priority answers 999, 1000, 999 and 991, 991, 995. The
    /// reachable cases of `benches/data/ik_whole_body.json` met before the re-seeds do not
    /// change.
    ///
    /// # Errors
    /// As the stacked solve's.
    fn fitted(
        &self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        goals: &[IkGoal],
        (p, setup, carried): (&IkProblem, &Setup<'_>, &[(usize, JointId, f64)]),
        keep: &mut Kept,
        budget: usize,
    ) -> Result<(), IkError> {
        // Every limb task is fitted: the missed ones, and those the trunk carries (a met
        // limb on the trunk must stay met while the trunk moves).
        let limb_tasks: Vec<(usize, JointId, f64)> = (0..setup.tasks.len())
            .filter_map(|i| limb_root(p, i).map(|j| (i, j, limb_reach(p, i, j))))
            .collect();
        let fitted: Vec<(&IkTask, JointId, f64)> = limb_tasks
            .iter()
            .map(|&(i, u, r)| (&setup.tasks[i], u, r))
            .collect();
        let fit_uppers: Vec<JointId> = carried.iter().map(|&(_, u, _)| u).collect();
        let fit_joints = trunk_of(p, &fit_uppers);
        let seed = pose.clone();
        let mut draws = SplitMix64::new(self.seed ^ 0x6E0F);
        for start in 0..FIT_STARTS {
            if fitted.is_empty() || all_met(setup, &keep.best) || keep.used >= budget {
                break;
            }
            let from = match start {
                0 => seed.clone(),
                1 => {
                    let mut from = seed.clone();
                    reseed_trunk(skeleton, &mut from, p, &fit_joints, None);
                    from
                }
                _ => draw_trunk(skeleton, &seed, p, (&fit_joints, carried), &mut draws),
            };
            let cap = FIT_ITERATIONS.min(budget - keep.used);
            let Some((trial, used, miss)) =
                fit_trunk(skeleton, &from, p, &fit_joints, &fitted, cap)
            else {
                break;
            };
            keep.used += used;
            if miss <= FIT_REFINE && keep.used < budget {
                let left = (budget - keep.used, self.seed ^ (start as u64 + 0x200));
                keep.refine(skeleton, pose, trial, goals, setup, left)?;
            }
        }
        Ok(())
    }

    /// The damped task-priority iteration (module docs) on `p` from its loaded state, within
    /// `max_iterations` and `max_restarts`; leaves the best state found in `p`.
    // Long: one Levenberg-Marquardt loop whose state (the per-level dampings, the stall
    // count, the loose/strict phase, the best state and the restarts) every branch reads
    // and writes; cut apart, each piece would take and return all of it.
    fn iterate(
        &self,
        p: &mut IkProblem,
        setup: &Setup<'_>,
        max_iterations: usize,
        max_restarts: usize,
    ) -> LoopOut {
        let n = p.dofs.len();
        let scale = p.length_scale;
        let (lam_min, lam_max) = (self.damping * scale, 1e3 * scale);
        // One damping per level: a rejected step first damps the lowest level that can
        // still be damped, so a stuck lower level cannot hold a higher one back.
        let lam0 = (10.0 * self.damping * scale).max(lam_min);
        let mut lams = vec![lam0; setup.levels().len()];
        let mut states = measure(p, setup);
        let mut costs = level_costs(setup, &states);
        let eps = level_noise(setup);
        let mut best: Option<Vec<f64>> = None;
        let mut rng = SplitMix64::new(self.seed);
        let (mut iterations, mut restarts) = (0, 0);
        let mut limited = false;
        let mut stalls = 0;
        let mut strict = false;
        while iterations < max_iterations && !all_met(setup, &states) && n > 0 {
            iterations += 1;
            let rows: Vec<(DMatrix<f64>, DVector<f64>)> = setup
                .levels()
                .iter()
                .map(|&l| self.level_rows(p, setup, &states, l))
                .collect();
            limited = step(p, &rows, &lams);
            p.save_prev();
            p.locked.fill(false);
            p.apply_step(1.0);
            p.forward();
            let trial = measure(p, setup);
            let trial_costs = level_costs(setup, &trial);
            let mut stuck = false;
            if better(&costs, &trial_costs, &eps, strict) {
                // Progress is judged per level: a higher level still closing in counts even
                // when an unreachable lower one has stopped moving.
                let progress = costs
                    .iter()
                    .zip(&trial_costs)
                    .any(|(old, new)| *new < *old * (1.0 - 1e-6));
                stalls = if progress { 0 } else { stalls + 1 };
                costs = trial_costs;
                states = trial;
                for lam in &mut lams {
                    *lam = (*lam * 0.3).max(lam_min);
                }
            } else {
                p.restore_prev();
                p.forward();
                stalls += 1;
                match lams.iter_mut().rev().find(|l| **l < lam_max) {
                    Some(lam) => *lam = (*lam * 8.0).min(lam_max),
                    None => stuck = true,
                }
            }
            if (stuck || stalls >= 10) && !strict {
                // The loose phase is done: now every level keeps what it has.
                strict = true;
                lams.fill(lam0);
                stalls = 0;
            } else if stuck || stalls >= 10 {
                // A local minimum: keep the best state so far and start again from a random
                // one inside the limits (the restarts of the other solvers, ik/iterate.rs).
                if best.as_ref().is_none_or(|b| better(b, &costs, &eps, true)) {
                    p.save_best();
                    best = Some(costs.clone());
                }
                if restarts >= max_restarts {
                    break;
                }
                restarts += 1;
                randomize(p, &mut rng);
                p.forward();
                states = measure(p, setup);
                costs = level_costs(setup, &states);
                lams.fill(lam0);
                stalls = 0;
                strict = false;
            }
        }
        if let Some(b) = &best
            && better(&costs, b, &eps, true)
        {
            p.restore_best();
            p.forward();
            states = measure(p, setup);
        }
        LoopOut {
            states,
            iterations,
            restarts,
            limited,
        }
    }

    /// The report of the final states.
    #[allow(clippy::unused_self)]
    fn report(
        &self,
        setup: &Setup<'_>,
        states: &States,
        iterations: usize,
        restarts: usize,
        limited: bool,
    ) -> PriorityReport {
        let outcomes: Vec<TaskOutcome> = setup
            .tasks
            .iter()
            .zip(&states.tasks)
            .map(|(t, s)| outcome(t, s))
            .collect();
        let balance = balance_outcome(setup, states);
        PriorityReport {
            converged: outcomes.iter().all(|o| o.met) && balance.is_none_or(|b| b.met),
            iterations,
            restarts,
            tasks: outcomes,
            limited,
            balance,
        }
    }

    fn check(&self) -> Result<(), IkError> {
        if !(self.damping.is_finite() && self.damping > 0.0) {
            return Err(IkError::InvalidConfig {
                name: "damping",
                why: "must be a positive finite number",
            });
        }
        if !(self.max_step.is_finite() && self.max_step > 0.0) {
            return Err(IkError::InvalidConfig {
                name: "max_step",
                why: "must be a positive finite number",
            });
        }
        Ok(())
    }

    /// The weighted rows and clamped errors of the tasks of level `level`.
    fn level_rows(
        &self,
        p: &IkProblem,
        setup: &Setup<'_>,
        states: &States,
        level: u32,
    ) -> (DMatrix<f64>, DVector<f64>) {
        let tasks = setup.tasks;
        let picked: Vec<usize> = setup
            .tasks_on(level)
            .filter(|(_, t)| t.terms.weight > 0.0)
            .map(|(i, _)| i)
            .collect();
        let balance = setup.balance_on(level).filter(|b| b.weight > 0.0);
        let m: usize = picked.iter().map(|&i| tasks[i].rows()).sum::<usize>()
            + 3 * usize::from(balance.is_some());
        let n = p.dofs.len();
        let mut j = DMatrix::zeros(m, n);
        let mut e = DVector::zeros(m);
        let max_pos = self.max_step * p.length_scale;
        let max_ang = 2.5 * self.max_step;
        let mut r0 = 0;
        for &i in &picked {
            let (t, s, g) = (&tasks[i], &states.tasks[i], &p.goals[i]);
            let w = t.terms.weight;
            let pos_rows = s.pos.map(|v| {
                put(&mut e, r0, w * clamp(v, max_pos));
                r0
            });
            let ang_row = pos_rows.map_or(r0, |r| r + 3);
            if let Some(v) = s.ang {
                put(&mut e, ang_row, w * clamp(v, max_ang));
            }
            // The look-at rows: P (J_ω + [d]x J_v / r), P = I - d dᵀ, d the unit direction
            // to the point at distance r (the aim turns with the joints and with the
            // effector's own motion).
            let look = match t.target {
                TaskTarget::LookAt { target, .. } => {
                    let to = target - g.pos;
                    let r = to.length();
                    Some((r > 1e-12).then(|| (to / r, r)))
                }
                _ => None,
            };
            for d in 0..n {
                if !setup.affects[i][d] {
                    continue;
                }
                let (lin, ang) = column(p, d, g.pos);
                if let Some(r) = pos_rows {
                    put_col(&mut j, r, d, w * lin);
                }
                match look {
                    Some(Some((dir, dist))) => {
                        let v = ang + dir.cross(lin) / dist;
                        put_col(&mut j, ang_row, d, w * (v - dir * dir.dot(v)));
                    }
                    Some(None) => {}
                    None if s.ang.is_some() => put_col(&mut j, ang_row, d, w * ang),
                    None => {}
                }
            }
            r0 += t.rows();
        }
        if let (Some(b), Some(bs)) = (balance, &states.balance) {
            put(&mut e, r0, b.weight * clamp(bs.err, max_pos));
            com_rows(p, setup, (b, bs), r0, &mut j);
        }
        (j, e)
    }
}

/// The balance task `b`'s rows of the centre of mass (module docs), from row `r0` of `j`,
/// in its state `bs`: inside the polygon the error is zero and the rows stay zero, so that
/// an inequality does not take motion away from the levels below.
fn com_rows(
    p: &IkProblem,
    setup: &Setup<'_>,
    (b, bs): (&BalanceTask, &BalanceState),
    r0: usize,
    j: &mut DMatrix<f64>,
) {
    if bs.err == DVec3::ZERO {
        return;
    }
    let k0 = setup.segments_start();
    let total = b.masses.total();
    for (k, seg) in b.masses.segments().iter().enumerate() {
        let g = &p.goals[k0 + k];
        let c = g.pos + g.rot * seg.com_local;
        let share = b.weight * seg.mass / total;
        for d in 0..p.dofs.len() {
            if setup.affects[k0 + k][d] {
                let (lin, _) = column(p, d, c);
                j[(r0, d)] += share * lin.x;
                j[(r0 + 2, d)] += share * lin.z;
            }
        }
    }
}

fn put(e: &mut DVector<f64>, r: usize, v: DVec3) {
    e[r] = v.x;
    e[r + 1] = v.y;
    e[r + 2] = v.z;
}

fn put_col(j: &mut DMatrix<f64>, r: usize, d: usize, v: DVec3) {
    j[(r, d)] = v.x;
    j[(r + 1, d)] = v.y;
    j[(r + 2, d)] = v.z;
}

/// The linear and angular Jacobian columns of DOF `d` at the world point `at`.
pub(super) fn column(p: &IkProblem, d: usize, at: DVec3) -> (DVec3, DVec3) {
    let a = p.axis[d];
    if p.rotational[d] {
        (a.cross(at - p.origin[d]), a)
    } else {
        (a, DVec3::ZERO)
    }
}

/// `affects[g][d]` for every compiled goal: DOF `d` belongs to a movable joint on the path
/// from the root to goal `g`'s effector.
pub(super) fn affects_of(p: &IkProblem) -> Vec<Vec<bool>> {
    let n = p.dofs.len();
    p.goals
        .iter()
        .map(|g| {
            let mut a = vec![false; n];
            let mut c = Some(g.anchor);
            while let Some(i) = c {
                let j = &p.joints[i];
                if j.movable {
                    for slot in a.iter_mut().skip(j.dof_start).take(j.kind.dof()) {
                        *slot = true;
                    }
                }
                c = j.parent;
            }
            a
        })
        .collect()
}

/// Computes the step into `p.dq` with the clamping loop; returns whether a limit held some
/// DOF back.
fn step(p: &mut IkProblem, rows: &[(DMatrix<f64>, DVector<f64>)], lams: &[f64]) -> bool {
    let n = p.dofs.len();
    let mut held = vec![false; n];
    let mut fixed = DVector::<f64>::zeros(n);
    for w in &mut p.rot_active {
        *w = [DVec3::ZERO; 2];
    }
    let mut any = false;
    let mut dq = DVector::<f64>::zeros(n);
    for _ in 0..=n.min(16) {
        let free = FreeSpace::of(p, &held);
        dq = &fixed + recursive_solve(rows, &fixed, &free, lams);
        let mut newly = false;
        for d in 0..n {
            let dof = p.dofs[d];
            if held[d] || dof.rotvec.is_some() {
                continue;
            }
            let to = p.x[d] + dq[d];
            if to < dof.lo || to > dof.hi {
                held[d] = true;
                fixed[d] = to.clamp(dof.lo, dof.hi) - p.x[d];
                newly = true;
            }
        }
        if p.has_rot_limits {
            for d in 0..n {
                p.dq[d] = dq[d];
            }
            newly |= p.lock_outward_rot();
        }
        any |= newly;
        if !newly {
            break;
        }
    }
    for d in 0..n {
        p.dq[d] = if dq[d].is_finite() { dq[d] } else { 0.0 };
    }
    any
}

/// `N_0`, the motion the limits leave free, kept in factored form: the identity without the
/// held DOF, and without the active swing-twist normals (orthonormal, `ik/limits.rs`) in the
/// free joints' 3-DOF blocks. Applying it to the rows of a level costs `O(m n)`, where the
/// dense `J N_0` cost `O(m n²)`.
struct FreeSpace {
    held: Vec<bool>,
    /// `(first DOF of the block, its active normals)`.
    blocks: Vec<(usize, [DVec3; 2])>,
}

impl FreeSpace {
    fn of(p: &IkProblem, held: &[bool]) -> Self {
        let blocks = p
            .rot_limits
            .iter()
            .zip(&p.rot_active)
            .filter_map(|(lim, act)| {
                let (_, d0) = (*lim)?;
                (*act != [DVec3::ZERO; 2]).then_some((d0, *act))
            })
            .collect();
        Self {
            held: held.to_vec(),
            blocks,
        }
    }

    /// `j ← j N_0`.
    fn apply(&self, j: &mut DMatrix<f64>) {
        for (d, &h) in self.held.iter().enumerate() {
            if h {
                j.column_mut(d).fill(0.0);
            }
        }
        for &(d0, normals) in &self.blocks {
            for nrm in normals {
                if nrm == DVec3::ZERO {
                    continue;
                }
                for r in 0..j.nrows() {
                    let row = DVec3::new(j[(r, d0)], j[(r, d0 + 1)], j[(r, d0 + 2)]);
                    let v = row - nrm * row.dot(nrm);
                    j[(r, d0)] = v.x;
                    j[(r, d0 + 1)] = v.y;
                    j[(r, d0 + 2)] = v.z;
                }
            }
        }
    }
}

/// The Cholesky factor of `a + shift I`, the shift raised tenfold until the factor exists
/// (a few times at most: `a` is a Gram matrix, positive semi-definite up to rounding).
fn cholesky_shifted(
    a: &DMatrix<f64>,
    shift: f64,
) -> Option<nalgebra::Cholesky<f64, nalgebra::Dyn>> {
    let mut s = shift.max(1e-300);
    for _ in 0..8 {
        let mut m = a.clone();
        for i in 0..m.nrows() {
            m[(i, i)] += s;
        }
        if let Some(c) = m.cholesky() {
            return Some(c);
        }
        s *= 10.0;
    }
    None
}

/// The recursive damped null-space solve over the levels (module docs), from the free space
/// `N_0`, for the errors left after the fixed part `fixed` of the step; level `k` is damped
/// by `lams[k]`.
///
/// Each level works on its small `m × m` Gram matrix instead of an SVD of `Ĵ_k = J_k N_k`:
/// the damped inverse is `Ĵᵀ (Ĵ Ĵᵀ + λ² I)⁻¹` (the same `Σ σ/(σ²+λ²) v uᵀ`), solved by
/// Cholesky, and the projector is never formed: `N_k = N_0 - Σ_{l<k} Ĵ_lᵀ G_l⁻¹ Ĵ_l` with
/// `G_l = Ĵ_l Ĵ_lᵀ + ε I` (ε = 1e-18 of its mean diagonal: directions with
/// `σ² ≲ ε`, the SVD's cut-off of 1e-9 σ_max, are left to the lower levels), so that
/// `J_k N_k = J_k N_0 - Σ (G_l⁻¹ Ĵ_l J_kᵀ)ᵀ Ĵ_l`. Cost per level `O(m n (1 + Σ m_l))`
/// instead of the SVD's and the dense projector's `O(m n² + n² m)`.
fn recursive_solve(
    rows: &[(DMatrix<f64>, DVector<f64>)],
    fixed: &DVector<f64>,
    free: &FreeSpace,
    lams: &[f64],
) -> DVector<f64> {
    let n = fixed.len();
    let mut dq = DVector::<f64>::zeros(n);
    let last = rows.iter().rposition(|(j, _)| j.nrows() > 0);
    let mut prev: Vec<(DMatrix<f64>, nalgebra::Cholesky<f64, nalgebra::Dyn>)> = Vec::new();
    for (k, ((j, e), &lam)) in rows.iter().zip(lams).enumerate() {
        if j.nrows() == 0 {
            continue;
        }
        let mut jh = j.clone();
        free.apply(&mut jh);
        for (jl, gl) in &prev {
            // X = G_l⁻¹ Ĵ_l J_kᵀ (m_l × m); Ĵ_k -= Xᵀ Ĵ_l.
            let x = gl.solve(&(jl * j.transpose()));
            jh.gemm(-1.0, &x.transpose(), jl, 1.0);
        }
        let r = e - j * (fixed + &dq);
        let gram = &jh * jh.transpose();
        let Some(damped) = cholesky_shifted(&gram, lam * lam) else {
            continue;
        };
        let y = damped.solve(&r);
        dq.gemv_tr(1.0, &jh, &y, 1.0);
        if Some(k) != last {
            let mean = gram.trace() / gram.nrows() as f64;
            if let Some(g) = cholesky_shifted(&gram, 1e-18 * mean) {
                prev.push((jh, g));
            }
        }
    }
    dq
}

/// The stacked solve of `goals` (`stacked.rs`), with the balance row when there is a
/// balance (`balance_rows.rs`): the report, the problem at the answer (after a forward pass)
/// and, with a balance, its state there.
///
/// # Errors
/// As [`stacked_solve`] and [`balanced_solve`].
fn stacked_or_balanced(
    skeleton: &Skeleton,
    pose: &mut Pose,
    goals: &[IkGoal],
    balance: Option<&BalanceTask>,
    budget: (usize, usize, u64),
) -> Result<(IkReport, IkProblem, Option<BalanceAt>), IkError> {
    Ok(match balance {
        Some(b) => {
            let (r, p, at) = balanced_solve(skeleton, pose, goals, b, budget)?;
            (r, p, Some(at))
        }
        None => {
            let (r, mut p) = stacked_solve(skeleton, pose, goals, budget)?;
            p.forward();
            (r, p, None)
        }
    })
}

/// The states of a stacked answer: the tasks' from `p` (its first goals), the balance's
/// from `at` (the stacked problem compiles only the anchors it needs, `balance_rows.rs`).
fn measure_stacked(p: &IkProblem, setup: &Setup<'_>, at: Option<BalanceAt>) -> States {
    States {
        tasks: task_states(p, setup),
        balance: at.map(|a| BalanceState {
            com: a.com,
            err: DVec3::new(a.gap.x, 0.0, a.gap.y),
        }),
    }
}

/// Every state after the last forward pass.
fn measure(p: &IkProblem, setup: &Setup<'_>) -> States {
    let balance = setup.balance.map(|b| {
        let com = com_of(p, b, setup.segments_start());
        let d = support_gap(p, b, setup.support_start(), com);
        BalanceState {
            com,
            err: DVec3::new(d.x, 0.0, d.y),
        }
    });
    States {
        tasks: task_states(p, setup),
        balance,
    }
}

/// Every task's state after the last forward pass of `p` (its first goals are the tasks').
fn task_states(p: &IkProblem, setup: &Setup<'_>) -> Vec<TaskState> {
    setup
        .tasks
        .iter()
        .zip(&p.goals)
        .map(|(t, g)| {
            let orient = |q: DQuat| {
                let cur = DQuat::from_mat3(&g.rot);
                rotvec_log(q.normalize() * cur.conjugate())
            };
            match t.target {
                TaskTarget::Position(x) => TaskState {
                    pos: Some(x - g.pos),
                    ang: None,
                },
                TaskTarget::Orientation(q) => TaskState {
                    pos: None,
                    ang: Some(orient(q)),
                },
                TaskTarget::Pose {
                    position,
                    orientation,
                } => TaskState {
                    pos: Some(position - g.pos),
                    ang: Some(orient(orientation)),
                },
                TaskTarget::LookAt { target, axis_local } => TaskState {
                    pos: None,
                    ang: Some(shortest_arc(aim_of(g.rot, axis_local), target - g.pos)),
                },
            }
        })
        .collect()
}

/// The world aiming axis of an effector frame.
fn aim_of(rot: DMat3, axis_local: DVec3) -> DVec3 {
    (rot * axis_local).normalize_or_zero()
}

fn clamp(v: DVec3, max: f64) -> DVec3 {
    let l = v.length();
    if l > max { v * (max / l) } else { v }
}

fn outcome(t: &IkTask, s: &TaskState) -> TaskOutcome {
    let position_error = s.pos.map(DVec3::length);
    let angle_error = s.ang.map(DVec3::length);
    TaskOutcome {
        position_error,
        angle_error,
        met: position_error.is_none_or(|e| e <= t.terms.position_tolerance)
            && angle_error.is_none_or(|e| e <= t.terms.orientation_tolerance),
    }
}

fn balance_outcome(setup: &Setup<'_>, states: &States) -> Option<BalanceOutcome> {
    let (b, s) = (setup.balance?, states.balance.as_ref()?);
    let distance = s.err.length();
    Some(BalanceOutcome {
        com: s.com,
        distance,
        met: distance <= b.tolerance,
    })
}

fn all_met(setup: &Setup<'_>, states: &States) -> bool {
    setup
        .tasks
        .iter()
        .zip(&states.tasks)
        .all(|(t, s)| outcome(t, s).met)
        && balance_outcome(setup, states).is_none_or(|b| b.met)
}

/// Each level's sum of `task(i, t)` over its tasks, plus `balance(b)` for the balance task
/// if it is on the level (and `balance` gives a term), in level order: the shape of both a
/// level's cost and its thresholds.
fn level_sums<'s>(
    setup: &'s Setup<'_>,
    task: impl Fn(usize, &IkTask) -> f64 + 's,
    balance: impl Fn(&BalanceTask) -> Option<f64> + 's,
) -> impl Iterator<Item = f64> + 's {
    setup.levels().iter().map(move |&l| {
        let mut sum: f64 = setup.tasks_on(l).map(|(i, t)| task(i, t)).sum();
        if let Some(b) = setup.balance_on(l).and_then(&balance) {
            sum += b;
        }
        sum
    })
}

/// Each level's cost `Σ_{tasks of the level} w² |e|²` (full, unclamped errors), in level
/// order.
fn level_costs(setup: &Setup<'_>, states: &States) -> Vec<f64> {
    level_sums(
        setup,
        |i, t| {
            let s = &states.tasks[i];
            let e =
                s.pos.map_or(0.0, DVec3::length_squared) + s.ang.map_or(0.0, DVec3::length_squared);
            t.terms.weight * t.terms.weight * e
        },
        |b| {
            states
                .balance
                .as_ref()
                .map(|s| b.weight * b.weight * s.err.length_squared())
        },
    )
    .collect()
}

/// A level's cost thresholds, from `T = Σ w² tol²` over its tasks (the position tolerance
/// for tasks with position rows, the angle tolerance otherwise).
struct Noise {
    /// A cost change below it is rounding, not progress: `T / 100`.
    noise: f64,
    /// In the final (strict) phase, a level below it is met well enough that the levels
    /// below may move it: `0.09 T` (each error within about 0.3 tol).
    strict: f64,
    /// In the first (loose) phase: `100 T` (errors within about 10 tol, which the level's
    /// own next step takes back), so that the second-order effect of a lower level's
    /// null-space step on a higher level does not stall it.
    loose: f64,
}

/// Each level's [`Noise`].
fn level_noise(setup: &Setup<'_>) -> Vec<Noise> {
    level_sums(
        setup,
        |_, t| {
            let tol = if t.has_position() {
                t.terms.position_tolerance
            } else {
                t.terms.orientation_tolerance
            };
            (t.terms.weight * tol).powi(2)
        },
        |b| Some((b.weight * b.tolerance).powi(2)),
    )
    .map(|tol2| Noise {
        noise: 0.01 * tol2,
        strict: 0.09 * tol2,
        loose: 100.0 * tol2,
    })
    .collect()
}

/// Whether the level costs `new` are lexicographically below `old`: levels below their floor
/// in both are passed over, and the first level whose cost moves by more than its noise
/// decides.
fn better(old: &[f64], new: &[f64], eps: &[Noise], strict: bool) -> bool {
    for ((o, n), e) in old.iter().zip(new).zip(eps) {
        let floor = if strict { e.strict } else { e.loose };
        if *n <= floor && *o <= floor {
            continue;
        }
        if *n < *o - e.noise {
            return true;
        }
        if *n > *o + e.noise {
            return false;
        }
    }
    // Every change is within the noise: take the step if the total went down.
    new.iter().sum::<f64>() < old.iter().sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lower_level_moves_only_in_the_null_space_of_the_higher() {
        // Level 0: dq0 = 1. Level 1: dq0 + dq1 = 5, which only dq1 can still serve.
        let rows = vec![
            (
                DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]),
                DVector::from_vec(vec![1.0]),
            ),
            (
                DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]),
                DVector::from_vec(vec![5.0]),
            ),
        ];
        let all = FreeSpace {
            held: vec![false; 3],
            blocks: Vec::new(),
        };
        let dq = recursive_solve(&rows, &DVector::zeros(3), &all, &[1e-6, 1e-6]);
        assert!((dq[0] - 1.0).abs() < 1e-9, "{dq}");
        assert!((dq[1] - 4.0).abs() < 1e-9, "{dq}");
        assert!(dq[2].abs() < 1e-12, "{dq}");
        // Held DOF 1 (N_0 without it): level 1 cannot be served at all.
        let n0 = FreeSpace {
            held: vec![false, true, false],
            blocks: Vec::new(),
        };
        let dq = recursive_solve(&rows, &DVector::zeros(3), &n0, &[1e-6, 1e-6]);
        assert!((dq[0] - 1.0).abs() < 1e-9 && dq[1] == 0.0, "{dq}");
    }

    #[test]
    fn the_phases_fit_in_the_budget_and_keep_their_shares_under_200() {
        for max in 0..=1000usize {
            let stacked = stacked_budget(max);
            assert!(stacked + reseed_reserve(max) <= max, "{max}");
            if max <= 200 {
                assert_eq!(reseed_reserve(max), max / RESEED_SHARE, "{max}");
                assert_eq!(stacked, (3 * max).div_ceil(4), "{max}");
            }
        }
        // The default keeps 200 for the re-seeds: at most 50 for the task-priority iteration
        // after a stacked try that spends its 150.
        assert_eq!(
            reseed_reserve(PrioritySolver::default().max_iterations),
            200
        );
    }

    #[test]
    fn steps_are_judged_level_by_level() {
        let e = || Noise {
            noise: 1e-12,
            strict: 1e-10,
            loose: 1e-6,
        };
        let eps = [e(), e()];
        // A higher level that improves wins over a lower one that worsens, and back.
        assert!(better(&[1e-3, 1.0], &[1e-5, 2.0], &eps, false));
        assert!(!better(&[1e-5, 2.0], &[1e-3, 1.0], &eps, false));
        // A higher level below its floor in both leaves the decision to the lower level.
        assert!(better(&[1e-13, 2.0], &[5e-11, 1.0], &eps, true));
        assert!(!better(&[1e-13, 1.0], &[5e-11, 2.0], &eps, true));
        // Leaving the floor counts against the step; the loose floor is wider.
        assert!(!better(&[1e-13, 2.0], &[5e-10, 1.0], &eps, true));
        assert!(better(&[1e-13, 2.0], &[5e-10, 1.0], &eps, false));
        assert_eq!(clamp(DVec3::X * 3.0, 1.0), DVec3::X);
        assert_eq!(clamp(DVec3::X * 0.5, 1.0), DVec3::X * 0.5);
    }
}

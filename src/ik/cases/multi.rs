//! A multi-goal set (`"goal": "multi"`, docs/ik-cases.md) compiled for the task-priority
//! solver: one [`IkTask`] per goal at its priority, and the balance goal as a
//! [`BalanceTask`] over the support effectors, with the chain's masses.

use glam::DVec3;

use super::chain::BuiltChain;
use super::format::{CaseSpec, SetSpec};
use super::tolerances::GoalTolerances;
use crate::ik::balance::{BalanceTask, MassModel, Support};
use crate::ik::{IkError, IkTask, PriorityReport, PrioritySolver, WithGoalTerms};
use crate::math::quat_from_wxyz;
use crate::pose::Pose;
use crate::skeleton::Skeleton;

/// The tasks of a multi-goal set, pointed at one case at a time.
#[derive(Debug, Clone)]
pub struct MultiProblem {
    /// One task per goal, in the set's `goals` order.
    pub tasks: Vec<IkTask>,
    /// The balance goal, when the set has one.
    pub balance: Option<BalanceTask>,
}

impl MultiProblem {
    /// Compiles `set`'s goals on `chain` (targets of the first case, or the origin).
    ///
    /// # Errors
    /// A message for an effector the chain does not have, or an invalid mass model.
    pub fn new(set: &SetSpec, chain: &BuiltChain) -> Result<Self, String> {
        let effector = |name: &str| {
            chain
                .effectors
                .get(name)
                .copied()
                .ok_or_else(|| format!("set `{}`: unknown effector `{name}`", set.name))
        };
        let mut tasks = Vec::with_capacity(set.goals.len());
        for g in &set.goals {
            let e = effector(&g.effector)?;
            let t = if g.is_pose() {
                IkTask::pose(e, DVec3::ZERO, glam::DQuat::IDENTITY)
            } else {
                IkTask::position(e, DVec3::ZERO)
            };
            tasks.push(t.with_priority(g.priority));
        }
        let balance = match &set.balance {
            None => None,
            Some(b) => {
                let masses = MassModel::new(&chain.skeleton, &chain.masses)
                    .map_err(|e| format!("set `{}`: {e}", set.name))?;
                let support = b
                    .support
                    .iter()
                    .map(|s| effector(s))
                    .collect::<Result<Vec<_>, _>>()?;
                let mut task =
                    BalanceTask::new(masses, Support::Polygon(support)).with_priority(b.priority);
                // The bench's root is fixed; the file's own joints carry the pelvis.
                task.move_root = false;
                Some(task)
            }
        };
        let mut out = Self { tasks, balance };
        if let Some(c) = set.cases.first() {
            out.point_at(c);
        }
        Ok(out)
    }

    /// Gives every task, and the balance goal, the tolerances `t` (the library's defaults
    /// until then: 1e-5 m, 1e-4 rad, and 1e-4 m for the balance).
    pub fn set_tolerances(&mut self, t: GoalTolerances) {
        for task in &mut self.tasks {
            *task = task.with_tolerances(t.position, t.orientation);
        }
        if let Some(b) = &mut self.balance {
            b.tolerance = t.position;
        }
    }

    /// Points every task at `case`'s targets.
    pub fn point_at(&mut self, case: &CaseSpec) {
        for (task, t) in self.tasks.iter_mut().zip(&case.targets) {
            let position = DVec3::from_array(t.position);
            task.target = match t.orientation {
                Some([w, x, y, z]) if task.rows() == 6 => crate::ik::TaskTarget::Pose {
                    position,
                    orientation: quat_from_wxyz(w, x, y, z),
                },
                _ => crate::ik::TaskTarget::Position(position),
            };
        }
    }

    /// Solves the tasks (and the balance) from `pose`.
    ///
    /// # Errors
    /// As [`PrioritySolver::solve`].
    pub fn solve(
        &self,
        solver: &PrioritySolver,
        skeleton: &Skeleton,
        pose: &mut Pose,
    ) -> Result<PriorityReport, IkError> {
        match &self.balance {
            Some(b) => solver.solve_balanced(skeleton, pose, &self.tasks, b),
            None => solver.solve(skeleton, pose, &self.tasks),
        }
    }
}

//! A `solve` with `balance` or `priority`: its goals as [`IkTask`]s, its balance as a
//! [`BalanceTask`], solved by the task-priority solver ([`PrioritySolver`], Siciliano &
//! Slotine 1991), and the report in the model's terms.

use crate::ik::balance::{BalanceTask, MassModel, Support};
use crate::ik::{IkTask, PriorityReport, PrioritySolver, TaskTarget};
use crate::lang::eval::backend::{GoalRequest, SolveRequest, TargetRequest};
use crate::model::{BalanceSummary, SolveSummary};
use crate::pose::Pose;

/// The method name a prioritized solve reports.
pub const PRIORITY_METHOD: &str = "priority";

/// One goal as a task: a position, or a pose with `orient`; its weight, level, tolerance
/// and chain.
fn task(g: &GoalRequest) -> IkTask {
    let position = match &g.target {
        TargetRequest::Point(p) => *p,
        // The checker refuses paths in a solve; a path means its first key.
        TargetRequest::Path(_, keys) => keys.first().map_or(glam::DVec3::ZERO, |k| k.1),
    };
    let target = match g.orient {
        Some(orientation) => TaskTarget::Pose {
            position,
            orientation,
        },
        None => TaskTarget::Position(position),
    };
    IkTask {
        effector: g.effector,
        target,
        priority: g.priority,
        terms: g.terms(),
    }
}

/// Solves `req` with the task-priority solver.
///
/// # Errors
/// The solver's refusal of invalid input, as a message.
pub fn solve(req: &SolveRequest<'_>) -> Result<(Pose, SolveSummary), String> {
    let tasks: Vec<IkTask> = req.goals.iter().map(task).collect();
    let solver = PrioritySolver::default();
    let mut pose = req.start.clone();
    let report = match &req.balance {
        Some(b) => {
            let masses = MassModel::new(req.skeleton, &b.masses).map_err(|e| e.to_string())?;
            let mut task = BalanceTask::new(masses, b.support.clone()).with_priority(b.priority);
            task.weight = b.weight;
            if let Some(t) = b.tolerance {
                task.tolerance = t;
            }
            solver.solve_balanced(req.skeleton, &mut pose, &tasks, &task)
        }
        None => solver.solve(req.skeleton, &mut pose, &tasks),
    }
    .map_err(|e| e.to_string())?;
    let mut out = summary(&report);
    if let (Some(b), Some(req_b)) = (out.balance.as_mut(), &req.balance) {
        let world = crate::fk::WorldTransforms::compute(req.skeleton, &pose);
        b.support_world = match &req_b.support {
            Support::Point(p) => vec![*p],
            Support::Polygon(points) => points.iter().map(|&p| world.position(p)).collect(),
        };
    }
    Ok((pose, out))
}

/// The model's summary of a priority report: the largest errors over the goals, the balance.
#[must_use]
pub fn summary(report: &PriorityReport) -> SolveSummary {
    let worst = |f: fn(&crate::ik::TaskOutcome) -> Option<f64>| {
        report.tasks.iter().filter_map(f).fold(0.0_f64, f64::max)
    };
    let stop = if report.converged {
        "tolerance"
    } else if report.limited {
        "limits"
    } else {
        "not_met"
    };
    SolveSummary {
        method: PRIORITY_METHOD.to_owned(),
        converged: report.converged,
        iterations: report.iterations,
        position_error: worst(|t| t.position_error),
        orientation_error: worst(|t| t.angle_error),
        stop_reason: stop.to_owned(),
        balance: report.balance.map(|b| BalanceSummary {
            com: b.com,
            distance: b.distance,
            met: b.met,
            support_world: Vec::new(),
        }),
    }
}

//! Task-priority IK: several goals on a tree at once (positions, orientations, look-at
//! directions on any effectors), each with a weight, grouped in priority levels; a lower
//! level acts only in the null space of the levels above it, so pinned feet stay where they
//! are while a hand reaches (Siciliano & Slotine, "A general framework for managing multiple
//! tasks in highly redundant robotic systems", ICAR 1991).
//!
//! - [`IkTask`] / [`TaskTarget`]: one goal, its weight, level and tolerances.
//! - [`PrioritySolver`]: the damped, recursive null-space solve with joint limits (plain DOF
//!   clamped with an active set, free joints kept in their swing-twist limits).
//! - [`PriorityReport`]: each task's error and whether it was met, and the balance.
//! - A [`BalanceTask`](crate::ik::balance::BalanceTask) joins the stack through
//!   [`PrioritySolver::solve_balanced`]; in the stacked first try it is one one-sided row
//!   (`balance_rows.rs`).

mod balance_rows;
mod report;
mod reseed;
mod solver;
mod stacked;
mod task;
mod trunk_fit;

pub use report::{BalanceOutcome, PriorityReport, TaskOutcome};
pub use solver::PrioritySolver;
pub use task::{IkTask, TaskTarget};

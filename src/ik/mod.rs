//! Inverse kinematics: goals, a compiled problem, and every classic solver behind one report.
//!
//! - [`IkGoal`] names an effector, a target position (and optionally an orientation), a
//!   weight, tolerances and the [`Movable`] joint set; several goals are solved together.
//! - [`IkProblem`] compiles goals once into a flat chain of movable DOF with all the buffers a
//!   solve needs; solve it repeatedly with [`IkSolver::solve_problem`] (no allocation per
//!   iteration for DLS, the Jacobian transpose, CCD and FABRIK).
//! - Solvers, each a config struct with `Default` and [`IkSolver::solve`]:
//!   [`Dls`] (damped least squares, adaptive damping: the default), [`JacobianTranspose`],
//!   [`PseudoInverse`], [`WeightedPseudoInverse`], [`Ccd`], [`Fabrik`], [`TwoBone`];
//!   [`Method`] names them, and [`params::METHODS`] is the one table of their names and
//!   parameters ([`MethodConfig`] builds a solver from it).
//! - Every solve returns an [`IkReport`]; `Err(`[`IkError`]`)` is for invalid input only.
//!   Joint limits hold in every result (clamping plus an active set), the swing-twist limits
//!   of free joints ([`SwingTwist`](crate::skeleton::SwingTwist)) included.
//! - [`priority`]: several goals at once (positions, orientations, look-at) on any effectors,
//!   with weights and priority levels, each level in the null space of the ones above
//!   ([`PrioritySolver`], [`IkTask`]); the report gives each task's error.
//! - [`balance`]: segment masses, the centre of mass and the support polygon; a
//!   [`BalanceTask`](balance::BalanceTask) joins a priority stack.
//! - [`cases`]: the `ik-cases/1` benchmark files (docs/ik-cases.md): read, run, judge with an
//!   independent FK, and report (`kinema ik-bench`).
//!
//! ```
//! use glam::DVec3;
//! use kinema::ik::{Dls, IkGoal, IkSolver};
//! use kinema::pose::Pose;
//! use kinema::skeleton::{JointDef, JointKind, SkeletonBuilder};
//! let mut b = SkeletonBuilder::new("arm");
//! let root = b.add_root("base", DVec3::ZERO).unwrap();
//! let shoulder = b.add_joint(root, JointDef::new("shoulder", JointKind::Free, DVec3::ZERO)).unwrap();
//! let elbow = b.add_joint(shoulder, JointDef::new("elbow", JointKind::Hinge { axis: DVec3::Z }, DVec3::Y * 0.3)).unwrap();
//! b.add_effector(elbow, "hand", DVec3::Y * 0.25).unwrap();
//! let skeleton = b.build().unwrap();
//! let hand = skeleton.find_point("hand").unwrap();
//! let mut pose = Pose::rest(&skeleton);
//! let report = Dls::default()
//!     .solve(&skeleton, &mut pose, &[IkGoal::position(hand, DVec3::new(0.2, 0.3, 0.1))])
//!     .unwrap();
//! assert!(report.converged);
//! ```

pub mod balance;
mod cancel;
pub mod cases;
mod ccd;
mod dls;
mod error;
mod fabrik;
mod goal;
mod iterate;
mod limits;
pub(crate) mod linalg;
mod method;
pub mod params;
mod pinv;
pub mod priority;
mod problem;
mod report;
mod rng;
mod row_groups;
mod solver;
mod transpose;
mod two_bone;

pub use cancel::{CHECK_EVERY, Cancel};
pub use ccd::Ccd;
pub use dls::{Damping, Dls, NullSpace, NullSpaceTarget};
pub use error::IkError;
pub use fabrik::Fabrik;
pub use goal::{GoalTerms, IkGoal, Movable, WithGoalTerms};
pub use iterate::Iterations;
pub use method::Method;
pub use params::{MethodConfig, ParamValue};
pub use pinv::{PseudoInverse, WeightedPseudoInverse};
pub use priority::{IkTask, PriorityReport, PrioritySolver, TaskOutcome, TaskTarget};
pub use problem::IkProblem;
pub use report::{IkReport, StopReason};
pub use solver::IkSolver;
pub use transpose::JacobianTranspose;
pub use two_bone::TwoBone;

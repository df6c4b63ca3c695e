//! The IK case files of docs/ik-cases.md (`ik-cases/1`): read them, build each chain as a
//! skeleton, run solvers on every case, judge the answers with an independent FK and sum
//! them up per set. `kinema ik-bench` is a thin command over this module; `benches/ik.rs` and
//! the tests use [`prepare_sets`].
//!
//! - [`format`](mod@format): the file's data model and its validation ([`CasesFile::load`]).
//! - [`chain`]: a chain of the file as a Kinema skeleton; [`PreparedSet`] for benches.
//! - [`judge`]: the README's FK, written apart from the library's, and the success criterion.
//! - [`least`]: the least position error of an unreachable case, by a search apart from
//!   the solvers.
//! - [`multi`]: a multi-goal set's goals and balance as task-priority tasks.
//! - [`tolerances`]: the tolerances the solvers' goals get, a fraction of the criterion.
//! - [`param_args`]: `--param [METHOD.]NAME=VALUE`, read through the parameter table.
//! - [`run`]: one method on one set ([`SetResult`]), and every method on every set.
//! - [`stats`]: a set's numbers ([`SetStats`]): success rate, time percentiles, and the
//!   median and max ratio of final to least possible error on unreachable cases (and to the
//!   file's lower bound).
//! - [`report`]: the table, the JSON summary and the per-case results file.

pub mod chain;
pub mod format;
pub mod judge;
pub mod least;
pub mod multi;
pub mod param_args;
pub mod report;
pub mod run;
pub mod stats;
pub mod tolerances;

pub use chain::{PreparedCase, PreparedSet, prepare_sets};
pub use format::{CasesError, CasesFile, Criterion};
pub use multi::MultiProblem;
pub use param_args::method_configs;
pub use run::{MAX_REPEAT, SetResult, run_configs, run_file};
pub use stats::{RatioSample, SetStats};
pub use tolerances::{CRITERION_FRACTION, GoalTolerances};

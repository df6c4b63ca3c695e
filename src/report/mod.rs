//! Reports of an evaluated [`crate::model::Model`] for people and programs: what `kinema eval`
//! and `kinema run` print. [`model_json`] is the `eval --json` document (world-space joints,
//! solves, pin and goal metrics); [`summary`] is the one-screen summary `run` prints and
//! [`eval_text`] the readable `eval` (the summary, then every effector's world position).
//!
//! Above the model and forward kinematics (the reports compute world transforms), below the
//! language and the commands: the CLI only chooses one and prints it, and the fuzz support
//! ([`crate::fuzz`]) checks the same JSON for non-finite numbers.

mod finite;
mod json;
mod text;

pub use finite::{
    FILE_MAX, MAX_SKIN_JOINTS, Unfit, first_non_finite_pose, first_non_finite_world, first_unfit,
    first_unfit_model, point_name, unfit_message,
};
pub use json::model_json;
pub use text::{balance_held_line, balance_line, eval_text, summary};

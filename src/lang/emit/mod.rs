//! The one writer of `.kin` source: the inverse of the evaluator.
//!
//! | file | holds |
//! | --- | --- |
//! | `from_model.rs` | the core's types (skeleton, poses, keyed or baked motion) as a [`Program`] |
//! | `program.rs` | a [`Program`] as the language's own syntax tree ([`crate::lang::ast`]) |
//! | `skeleton.rs`, `values.rs`, `anim.rs`, `goal.rs` | the items and statements of that tree |
//! | `number.rs` | numbers, angles, times, vectors and quaternions as exact literals |
//! | `names.rs` | names made valid and unique, in one place |
//! | `layout.rs` | where the emitter's comments go |
//!
//! The tree is printed by the formatter ([`crate::lang::fmt::format_file`]), so there is one
//! printer of the language. The contract is the round trip: `eval(parse(script(p)))` gives
//! what evaluating `p` gives: the same skeletons (up to names made valid) and the same joint
//! transforms at every sampled frame, to rounding (1e-12; `tests/lang_emit.rs`).
//!
//! # Writing a script
//! A command that writes a script builds a [`Program`] (from a checked script, or from the
//! core's types with [`program_from_model`], [`skeleton_def`], [`pose_def`],
//! [`keyed_animation`], adding goals and pins as [`crate::lang::check::program`] defines
//! them) and calls [`script`]:
//!
//! ```
//! use kinema::lang::emit::{EmitOptions, program_from_model, script};
//! let src = "skeleton s {\n  root r at (0, 1, 0) {\n    joint k: hinge(x) at (0, -0.5, 0)\n  }\n}\n\
//!            animation a on s {\n  fps 10\n  0s: { k = 10deg }\n  1s: { k = -0.5rad }\n}\n";
//! let (model, _) = kinema::lang::eval_source("a.kin", src).unwrap();
//! let text = script(&program_from_model(&model), &EmitOptions::default()).unwrap();
//! let (again, _) = kinema::lang::eval_source("again.kin", &text).unwrap();
//! assert_eq!(again.animations[0].times, model.animations[0].times);
//! assert!(text.contains("0s: {"), "{text}");
//! ```

mod anim;
mod from_model;
mod goal;
mod layout;
pub mod names;
pub mod number;
mod program;
mod skeleton;
mod values;

pub use from_model::{
    is_off_rest, keyed_animation, moving_joints, off_rest_joints, pose_def, pose_values,
    program_from_model, skeleton_def,
};

use crate::lang::check::program::Program;

/// How to write a script.
#[derive(Debug, Clone, PartialEq)]
pub struct EmitOptions {
    /// Comment lines at the top of the file (without `//`).
    pub header: Vec<String>,
    /// Comment lines above joints (importer notes).
    pub notes: Vec<JointNote>,
    /// The names joints and effectors have in the file a script is imported from, where
    /// the importer changed them: the comment at the joint says the file's name with the
    /// identifier the script writes (the program's name may be the importer's, not yet an
    /// identifier).
    pub file_names: Vec<FileName>,
    /// Whether to write the skeleton items (false for a fragment that adds poses or
    /// animations to a script that already declares the skeletons).
    pub skeletons: bool,
}

impl Default for EmitOptions {
    fn default() -> Self {
        Self {
            header: Vec::new(),
            notes: Vec::new(),
            file_names: Vec::new(),
            skeletons: true,
        }
    }
}

/// A comment line above a joint's declaration.
#[derive(Debug, Clone, PartialEq)]
pub struct JointNote {
    /// Index of the skeleton in the program.
    pub skeleton: usize,
    /// The joint's (or effector's) name in the program.
    pub joint: String,
    /// The text, one line (line breaks become spaces).
    pub text: String,
}

/// A joint's (or effector's) name in the file a script is imported from, and why the
/// importer changed it.
#[derive(Debug, Clone, PartialEq)]
pub struct FileName {
    /// Index of the skeleton in the program.
    pub skeleton: usize,
    /// The joint's (or effector's) name in the program.
    pub joint: String,
    /// Its name in the file.
    pub file: String,
    /// Why it changed, as the comment gives it (`an earlier joint has that name`).
    pub why: String,
}

/// Why no script could be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EmitError {
    /// A value is NaN or infinite: no literal reads back to it.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Where, e.g. `animation walk, key 3`.
        what: String,
    },
}

/// `program` as formatted `.kin` source.
///
/// Runs on the language's big stack (the tree of a 100,000-joint chain is as deep as the
/// chain), so any skeleton the core accepts can be written.
///
/// # Errors
/// [`EmitError::NonFinite`] when a number cannot be written; nothing is half-written.
pub fn script(program: &Program, options: &EmitOptions) -> Result<String, EmitError> {
    crate::lang::syntax::limits::on_big_stack(|| {
        let mut nums = number::Numbers::default();
        let (file, layout) = program::file(program, options, &mut nums);
        let text = crate::lang::fmt::format_file(&file, layout.source());
        drop(file);
        match nums.bad {
            Some(what) => Err(EmitError::NonFinite { what }),
            None => Ok(text),
        }
    })
}

//! Kinema: a scripting language and interpreter for character animation.
//!
//! # Module map (each layer uses only the layers above it in this list; `tests/tidy.rs`
//! holds the same order, fails on a path into a later layer, and checks this list)
//! - [`plural`]: counts with their noun in messages (`1 iteration`, `2 iterations`).
//! - [`math`]: rotations: quaternions `(w, x, y, z)`, rotation vectors, Euler orders, BVH order.
//! - [`skeleton`]: joint kinds, limits, [`skeleton::SkeletonBuilder`] -> immutable
//!   [`skeleton::Skeleton`] addressed by [`skeleton::JointId`].
//! - [`pose`]: [`pose::Pose`] and the generalized coordinates `q` with their layout table.
//! - [`fk`]: forward kinematics into a caller-owned [`fk::WorldTransforms`], Jacobian axes.
//! - [`ik`]: inverse kinematics: goals, a compiled [`ik::IkProblem`], solvers (DLS default,
//!   CCD, Jacobian transpose, pseudo-inverses, FABRIK, analytic two-bone), [`ik::IkReport`].
//! - [`anim`]: keyframe curves (scalar and rotation channels), clips over a skeleton,
//!   IK along time and baking.
//! - [`rigs`]: ready-made skeletons (a 60-joint humanoid, a 7-DOF arm, hinge chains).
//! - [`model`]: the evaluated [`model::Model`] (skeletons, poses, animations) that scripts
//!   and generators produce and exporters consume.
//! - [`report`]: what `kinema eval` and `run` print of a model: the `eval --json` document
//!   (world-space joints, solves, metrics) and the text summary.
//! - [`retarget`]: a motion moved onto another skeleton: joints matched by name (one alias
//!   table) or a map file, rotations relative to each rest, root motion scaled, feet re-pinned.
//! - [`lang`]: the Kinema language: pest grammar, spanned AST, checker with miette
//!   diagnostics, formatter, evaluator into a [`model::Model`], and the one writer of
//!   `.kin` source ([`lang::emit`]).
//! - [`export`]: glTF 2.0 (`.gltf`/`.glb`) and BVH writers and readers, over [`model::Model`];
//!   never uses the language.
//! - [`import`]: glTF and BVH files as `.kin` scripts (`kinema import`): reads with
//!   [`export`], writes with [`lang::emit`].
//! - [`render`]: SVG drawings of a skeleton in a pose (front, side, top views).
//! - [`fuzz`]: every command's path on arbitrary input (script text, model files), with
//!   the invariants checked: the bodies of the fuzz targets in `fuzz/` and of
//!   `tests/fuzz_paths.rs`.
//! - [`script`]: sandboxed Rhai scripts that generate models (`kinema run gen.rhai --arg legs=12`).
//! - [`motion`]: the jobs of `kinema cleanup` and `kinema retarget` (a motion loaded from a
//!   take or a script, cleaned or retargeted, written by extension), for any caller.
//! - [`batch`]: `kinema batch`: a TOML jobs file's inputs on every core (rayon), as shards of a
//!   cluster job array, with progress and a JSON report.
//! - [`lsp`]: `kinema lsp`, the language server for editors (diagnostics, hover, go-to,
//!   rename, completion, quick fixes) over [`lang`] and its index of names.
//! - [`preview`]: `kinema preview` (a local page that draws the script with three.js and
//!   reloads it on save) and `kinema run --watch`.
//! - [`repl`]: the interactive session: a terminal-free core ([`repl::ReplState`]) and a
//!   thin rustyline layer ([`repl::run_interactive`]).
//! - `cli`: the `kinema` command line (the binary is a thin wrapper over it).
//!
//! # Pins and IK goals over time
//! A pin or an IK goal `during a..b blend t` ([`anim::IkTrack`]) holds at full weight over
//! the whole declared range `[a, b]` (for a pin, the contact phase: the effector does not
//! move there) and ramps in over `[a - t, a]` and out over `[b, b + t]`, outside the range
//! (a smoothstep); a ramp past a clamped clip's ends is cut there, and in a looping clip it
//! wraps around. Every metric names the range it measured: [`anim::PinDrift`] and
//! [`anim::GoalError`] are measured on the baked frames over the declared range, with their
//! frame count. Weight over time:
//!
//! ```text
//!  weight
//!  1 |         ________________________
//!    |        /:                      :\
//!    |       / :   full weight: a..b  : \
//!  0 |______/  :                      :  \______  time
//!         a-t  a                      b  b+t
//! ```
pub mod anim;
pub mod batch;
pub mod cli;
pub mod export;
pub mod files;
pub mod fk;
pub mod fuzz;
pub mod ik;
pub mod import;
pub mod lang;
pub mod lsp;
pub mod math;
pub mod model;
pub mod motion;
pub mod plural;
pub mod pose;
pub mod preview;
pub mod render;
pub mod repl;
pub mod report;
pub mod retarget;
pub mod rigs;
pub mod script;
pub mod skeleton;

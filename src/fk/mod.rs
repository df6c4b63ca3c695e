//! Forward kinematics: world transforms of every joint and effector in one O(n) pass, and
//! the world-space motion axes of each DOF that a geometric Jacobian is built from, and a
//! joint's local translation and rotation in a pose (what the files carry).
//!
//! `W_child = W_parent · T(offset) · R(rest) · M(q)` (CONVENTIONS.md, Joints). Joints are
//! stored parents first, so one forward loop suffices (no recursion, any depth).

mod axes;
mod local;
mod world;

pub use axes::{DofAxis, DofKind, dof_axes, point_jacobian_column};
pub use local::local_trs;
pub use world::{
    WorldTransforms, forward, forward_changed, forward_changed_reusing, forward_changed_reusing_on,
    forward_joints,
};

//! Blending two poses: linear interpolation of plain coordinates and slerp of quaternions
//! (`kinema render` draws an animation between its frames with it). The REPL's takes are
//! baked by the language, from the text `:save` writes (see `lang_bridge.rs`), not here.

/// The pose between `a` (at 0) and `b` (at 1): the one pose interpolation of the exporters.
pub use crate::export::interpolate_pose as blend;

//! Skeletons: joints of typed DOF in a flat arena addressed by [`JointId`], parents before
//! children in depth-first order as declared, plus named effector points.
//!
//! Authoring goes through [`SkeletonBuilder`], which validates names, axes, limits and the
//! hierarchy once; the resulting [`Skeleton`] is immutable (ozz-animation's raw skeleton ->
//! builder -> runtime skeleton split).

pub mod aliases;
mod builder;
mod error;
pub(crate) mod fk_step;
mod joint;
mod limit;
pub mod name_index;
mod names;
#[allow(clippy::module_inception)]
mod skeleton;
mod swing_twist;

pub use aliases::{Side, body_part, canonical_name};
pub use builder::{DraftId, SkeletonBuilder};
pub use error::SkeletonError;
pub(crate) use joint::axis_rotation as joint_axis_rotation;
pub use joint::{Joint, JointDef, JointKind, MAX_JOINT_DOF};
pub use limit::Limit;
pub use names::{closest_names, edit_distance, validate_name};
pub use skeleton::{Effector, EffectorId, JointId, PointId, Skeleton};
pub use swing_twist::SwingTwist;

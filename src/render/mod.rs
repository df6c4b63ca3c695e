//! SVG drawings of a skeleton in a pose, for `:show` in the REPL and `kinema render` (which
//! pose of a model: [`RenderChoice`]).
//!
//! Three orthographic views side by side (front, side, top; see [`View`] for the exact
//! projections in the +Y up, +Z forward world), one common scale fitted to the skeleton, its
//! effectors and any IK targets. Joints are dots (the root larger and orange), bones are lines
//! from parent to child, effectors are diamonds joined to their joint by a dashed line, IK
//! targets are crossed rings joined to their effector by a dashed red line. Every joint's and
//! effector's name, type and world position appear on hover (`<title>`).
//!
//! ```
//! use glam::DVec3;
//! use kinema::pose::Pose;
//! use kinema::render::{RenderOptions, svg};
//! use kinema::skeleton::{JointDef, JointKind, SkeletonBuilder};
//! let mut b = SkeletonBuilder::new("arm");
//! let root = b.add_root("base", DVec3::ZERO).unwrap();
//! b.add_joint(root, JointDef::new("elbow", JointKind::Hinge { axis: DVec3::X }, DVec3::Y)).unwrap();
//! let skeleton = b.build().unwrap();
//! let text = svg(&skeleton, &Pose::rest(&skeleton), &RenderOptions::default());
//! assert!(text.contains("data-joint=\"elbow\""));
//! ```

mod bounds;
mod choice;
mod options;
mod svg;
mod view;
mod xml;

pub use bounds::{Bounds2, MIN_EXTENT, common_scale};
pub use choice::{ChoiceError, RenderChoice, model_svg, pose_at};
pub use options::{RenderBalance, RenderOptions, RenderTarget};
pub use svg::svg;
pub use view::View;
pub use xml::escape;

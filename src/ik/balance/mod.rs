//! Balance: segment masses, the centre of mass (CoM), and the support polygon on the ground.
//!
//! - [`MassModel`]: a mass (kg) and a centre per joint's segment; the skeleton's CoM from
//!   world transforms.
//! - [`support`]: the ground plane (+Y up: the XZ plane, CONVENTIONS.md), the convex hull
//!   of the support points and the CoM projection's distance from it.
//! - [`BalanceTask`]: the CoM's ground projection kept above a point or inside the support
//!   polygon of chosen effectors, as one task of a
//!   [`PrioritySolver`](crate::ik::PrioritySolver) stack.

mod mass;
pub mod support;
mod task;

pub use mass::{MassModel, SegmentMass};
pub use task::{BalanceTask, Support};

//! Poses and generalized coordinates.
//!
//! A [`Pose`] holds every joint's coordinates: plain numbers for translations and angles, and
//! unit quaternions for the root orientation and free joints. The flat vector `q`
//! (CONVENTIONS.md, Generalized coordinates) is a view of it: root position 3, root
//! orientation 3 (rotation vector), then every other joint depth-first, free joints as
//! rotation vectors of their motion relative to rest. [`q_layout`] says which index is which.

mod gimbal;
mod layout;
#[allow(clippy::module_inception)]
mod pose;

pub use gimbal::{GIMBAL_WARNING_TOLERANCE, NearLock, gimbal_near_lock};
pub use layout::{QEntry, QKind, q_layout};
pub use pose::{LimitViolation, Pose};

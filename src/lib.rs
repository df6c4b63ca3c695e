//! Kinema
pub mod math;

//! Kinema
pub mod math;
pub mod lang;

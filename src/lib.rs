//! Kinema: a scripting language and interpreter for character animation.
pub mod fk;
pub mod math;
pub mod pose;
pub mod skeleton;

//! [`ApiError`]: how Kinema's Rhai functions fail.
//!
//! A registered function returns `Err(ErrorRuntime(ApiError, Position::NONE))`; Rhai fills in
//! the position of the call, so the diagnostic points at the script line that made it. A
//! script can `catch` it; printed, it reads as its message.

use rhai::{Dynamic, EvalAltResult, Position};

use super::ScriptErrorKind;
use crate::skeleton::SkeletonError;

/// The result type of Kinema's registered functions.
pub(crate) type RhaiResult<T> = Result<T, Box<EvalAltResult>>;

/// A rejected call into Kinema's API, carried through Rhai as the value of a runtime error.
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    /// Which diagnostic code it becomes ([`ScriptErrorKind::Api`], [`ScriptErrorKind::Type`],
    /// [`ScriptErrorKind::Limit`] or [`ScriptErrorKind::Output`]).
    pub kind: ScriptErrorKind,
    /// What was wrong.
    pub message: String,
    /// How to fix it.
    pub help: Option<String>,
}

impl std::fmt::Display for ApiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl ApiError {
    /// An error of `kind` with a message and a help line.
    #[must_use]
    pub fn new(kind: ScriptErrorKind, message: impl Into<String>, help: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
            help: Some(help.into()),
        }
    }

    /// Boxed as a Rhai runtime error without a position (Rhai adds the call's).
    #[must_use]
    pub fn into_rhai(self) -> Box<EvalAltResult> {
        Box::new(EvalAltResult::ErrorRuntime(
            Dynamic::from(self),
            Position::NONE,
        ))
    }
}

/// `Err` of an [`ScriptErrorKind::Api`] error.
pub(crate) fn api<T>(message: impl Into<String>, help: impl Into<String>) -> RhaiResult<T> {
    Err(ApiError::new(ScriptErrorKind::Api, message, help).into_rhai())
}

/// `Err` of a [`ScriptErrorKind::Type`] error.
pub(crate) fn type_error<T>(message: impl Into<String>, help: impl Into<String>) -> RhaiResult<T> {
    Err(ApiError::new(ScriptErrorKind::Type, message, help).into_rhai())
}

/// `Err` of a [`ScriptErrorKind::Limit`] error.
pub(crate) fn limit<T>(message: impl Into<String>, help: impl Into<String>) -> RhaiResult<T> {
    Err(ApiError::new(ScriptErrorKind::Limit, message, help).into_rhai())
}

/// A core skeleton error as an API error, with a help line per variant.
#[must_use]
pub(crate) fn from_skeleton(e: &SkeletonError) -> Box<EvalAltResult> {
    let help = match e {
        SkeletonError::DuplicateName { .. } => "joint and effector names are unique per skeleton",
        SkeletonError::InvalidName { .. } => {
            "names are 1 to 63 bytes, without spaces or `[ ] . : /`"
        }
        SkeletonError::UnknownName { .. } => {
            "a parent must be added before its children; pass the joint handle or its name"
        }
        SkeletonError::ZeroAxis { .. } => "give a non-zero axis, e.g. vec3(1, 0, 0) or \"x\"",
        SkeletonError::NotPerpendicular { .. } => {
            "a universal joint's two axes must be perpendicular"
        }
        SkeletonError::AxisCount { .. } => "a translational joint takes 1 to 3 axes",
        SkeletonError::LimitOrder { .. } => "write a limit as (lo, hi) with lo <= hi",
        SkeletonError::LimitCount { .. } => {
            "give at most one limit per coordinate; free joints and the root take none"
        }
        SkeletonError::NonFinite { .. } => "a value is NaN or infinite; check divisions by zero",
        SkeletonError::SwingTwist { .. } => {
            "a free joint's swing half-angles lie in 0..PI and its twist range in -PI..PI"
        }
        SkeletonError::ZeroRotation { .. } => "a rotation must be a non-zero quaternion",
        SkeletonError::NoRoot { .. } => "call b.root(name, offset) first",
        SkeletonError::SecondRoot { .. } => {
            "a skeleton has one root; add other joints with b.joint"
        }
        SkeletonError::RootKindBelowRoot { .. } => "only the first joint is a root",
        SkeletonError::UnknownParent { .. } => "use a joint handle returned by this builder",
        SkeletonError::WrongLength { .. } => "give one number per coordinate of the joint",
        SkeletonError::NoRotation { .. } => "only free and root joints take a quaternion",
    };
    ApiError::new(ScriptErrorKind::Api, e.to_string(), help).into_rhai()
}

//! The one error enum of skeleton definition and lookup.

use thiserror::Error;

/// Why a skeleton definition or a lookup was rejected. Each invalid definition has its own
/// variant, with the joint's name, so the language layer can point at the right span.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SkeletonError {
    /// A joint or effector name is used twice in one skeleton.
    #[error("the name `{name}` is used twice")]
    DuplicateName { name: String },
    /// A name breaks the file rules (empty, over 63 bytes, or has a space or `[ ] . : /`).
    #[error("invalid name `{name}`: {reason}")]
    InvalidName { name: String, reason: &'static str },
    /// A name was looked up and not found.
    #[error("no joint or effector named `{name}`{}", fmt_suggestions(.suggestions))]
    UnknownName {
        name: String,
        suggestions: Vec<String>,
    },
    /// An axis has zero (or almost zero) length.
    #[error("joint `{joint}`: axis {index} has zero length")]
    ZeroAxis { joint: String, index: usize },
    /// A universal joint's two axes, or a translational joint's axes, are not perpendicular.
    #[error("joint `{joint}`: axes {first} and {second} are not perpendicular (cos = {cos:.3})")]
    NotPerpendicular {
        joint: String,
        first: usize,
        second: usize,
        cos: f64,
    },
    /// A translational joint has no axis or more than three.
    #[error("joint `{joint}`: a translational joint takes 1 to 3 axes, got {count}")]
    AxisCount { joint: String, count: usize },
    /// A limit with `lo > hi`.
    #[error("joint `{joint}`: limit {index} has lo {lo} > hi {hi}")]
    LimitOrder {
        joint: String,
        index: usize,
        lo: f64,
        hi: f64,
    },
    /// More limits than the joint has coordinates, or limits on a joint that takes none.
    #[error("joint `{joint}`: {given} limits given for {dof} limited coordinates")]
    LimitCount {
        joint: String,
        given: usize,
        dof: usize,
    },
    /// A NaN or infinite number in a definition or a pose value.
    #[error("joint `{joint}`: {what} is not a finite number")]
    NonFinite { joint: String, what: &'static str },
    /// Swing-twist limits on a joint that is not free, or with a half-angle outside
    /// `[0, π]` or a twist range outside `[-π, π]` or empty.
    #[error("joint `{joint}`: swing-twist limits: {why}")]
    SwingTwist { joint: String, why: &'static str },
    /// The rest orientation is not a usable rotation (zero-length quaternion).
    #[error("joint `{joint}`: the rest orientation has zero length")]
    ZeroRotation { joint: String },
    /// No root was added before building, or a joint was added before the root.
    #[error("skeleton `{skeleton}` has no root joint")]
    NoRoot { skeleton: String },
    /// A second root was added.
    #[error(
        "skeleton `{skeleton}` already has the root `{existing}`; `{name}` cannot be a second root"
    )]
    SecondRoot {
        skeleton: String,
        existing: String,
        name: String,
    },
    /// Only the root may be of kind `root`.
    #[error("joint `{joint}`: only the skeleton's root has the 6-DOF root kind")]
    RootKindBelowRoot { joint: String },
    /// A draft handle from another builder, or out of range.
    #[error("unknown parent handle {index}")]
    UnknownParent { index: usize },
    /// A value vector has the wrong length (pose coordinates or `q`).
    #[error("`{what}` expects {expected} numbers, got {got}")]
    WrongLength {
        what: String,
        expected: usize,
        got: usize,
    },
    /// A joint has no rotation slot (asked for the quaternion of a hinge, say).
    #[error("joint `{joint}` is not a free or root joint and has no quaternion")]
    NoRotation { joint: String },
}

fn fmt_suggestions(s: &[String]) -> String {
    match s {
        [] => String::new(),
        [one] => format!("; did you mean `{one}`?"),
        many => format!(
            "; did you mean one of {}?",
            many.iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

//! The one error enum of inverse kinematics: invalid input only. Not reaching a target is a
//! report ([`super::IkReport`]), never an error.

use thiserror::Error;

/// Why an IK problem or a solve was rejected (invalid input: the solver did not run).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IkError {
    /// No goal was given.
    #[error("an IK solve needs at least one goal")]
    NoGoals,
    /// A goal names a joint or effector that is not in the skeleton.
    #[error("goal {goal}: the effector is not a point of skeleton `{skeleton}`")]
    UnknownPoint { goal: usize, skeleton: String },
    /// A goal's chain starts at a joint that is not on the path from the root to the effector.
    #[error("goal {goal}: joint `{joint}` is not on the path from the root to `{effector}`")]
    JointNotOnPath {
        goal: usize,
        joint: String,
        effector: String,
    },
    /// A target, weight or tolerance is NaN or infinite.
    #[error("goal {goal}: {what} is not a finite number")]
    NonFinite { goal: usize, what: &'static str },
    /// A weight or tolerance is negative, or a target orientation has zero length.
    #[error("goal {goal}: {what}")]
    InvalidGoal { goal: usize, what: &'static str },
    /// The pose does not belong to the problem's skeleton (wrong number of coordinates).
    #[error(
        "the pose has {got} coordinates and {got_rot} rotations, the skeleton {expected} and {expected_rot}"
    )]
    PoseMismatch {
        expected: usize,
        got: usize,
        expected_rot: usize,
        got_rot: usize,
    },
    /// A goal index out of range (in [`super::IkProblem::set_target`]).
    #[error("goal index {index} out of range ({count} goals)")]
    GoalIndex { index: usize, count: usize },
    /// A solver setting outside its valid range (negative damping, zero iterations, ...).
    #[error("invalid solver setting `{name}`: {why}")]
    InvalidConfig {
        name: &'static str,
        why: &'static str,
    },
    /// The solver cannot express this problem (a two-bone solve on a chain without a middle
    /// hinge, FABRIK with an orientation goal, ...).
    #[error("{solver} cannot solve this problem: {why}")]
    Unsupported { solver: &'static str, why: String },
}

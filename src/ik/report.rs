//! The result of every solve: [`IkReport`] (CONVENTIONS.md, Inverse kinematics).

/// Why a solve stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// Every goal is within its tolerances.
    Tolerance,
    /// The iteration budget ran out.
    MaxIterations,
    /// The error stopped decreasing (and the restarts, if any, did not help).
    Stalled,
    /// A target lies beyond the chain's reach: the pose is the best reachable one.
    Unreachable,
    /// The solve's [`Cancel`](super::Cancel) fired (a time limit or Ctrl-C): the pose is the
    /// best one found so far.
    Cancelled,
}

impl StopReason {
    /// A short lower-case name (`tolerance`, `max-iterations`, `stalled`, `unreachable`,
    /// `cancelled`).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Tolerance => "tolerance",
            Self::MaxIterations => "max-iterations",
            Self::Stalled => "stalled",
            Self::Unreachable => "unreachable",
            Self::Cancelled => "cancelled",
        }
    }
}

/// What a solve did. The pose passed to the solver holds the best pose found (lowest
/// weighted error), inside the joint limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkReport {
    /// Whether every goal is within its tolerances.
    pub converged: bool,
    /// Iterations used, restarts included (one iteration = one update of the joints).
    pub iterations: usize,
    /// Random restarts used.
    pub restarts: usize,
    /// Largest position error over the goals (metres), at the returned pose.
    pub position_error: f64,
    /// Largest orientation error over the goals with an orientation (radians), 0 if none.
    pub orientation_error: f64,
    /// Why the solve stopped.
    pub stop: StopReason,
    /// A joint limit held the answer back: at the returned pose some joint sits on a limit
    /// (a coordinate's end, a swing cone, a twist end) that the missed goals pull against,
    /// so the pose is as close as the limits let it come (for the analytic two-bone: a
    /// limit clamped its answer). Always `false` when `converged`.
    pub limited: bool,
}

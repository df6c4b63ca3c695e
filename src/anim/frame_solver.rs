//! The per-frame IK interface the baker drives ([`FrameSolver`]), its goal and report types.
//!
//! Two solvers implement it: [`super::PositionDls`] (position goals, converging to the
//! reaching pose nearest the interpolated one) and [`super::IkFrameSolver`] (that, with the
//! IK layer's damped least squares and its restarts as the fallback).

use glam::{DQuat, DVec3};

use super::AnimError;
use crate::fk::WorldTransforms;
use crate::ik::{GoalTerms, MethodConfig, Movable};
use crate::pose::Pose;
use crate::skeleton::{JointId, PointId, Skeleton};

/// What a goal says beyond its target: its own solver, chain, tolerance and orientation.
/// A goal with all of them unset is solved by the frame solver's default method; one with
/// any set is solved by its method (default damped least squares) over its chain, after the
/// default goals of the frame, so that everything a goal says is honoured.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GoalSettings {
    /// The solver (`None`: the frame solver's default).
    pub method: Option<MethodConfig>,
    /// Top joint of the chain that may move (`None`: the path to the root, root excluded).
    pub chain_from: Option<JointId>,
    /// Position tolerance, metres (`None`: the method's `tolerance`, else the default).
    pub tolerance: Option<f64>,
    /// Target orientation, world space (`None`: position only).
    pub orient: Option<DQuat>,
}

impl GoalSettings {
    /// True when nothing is set (the goal is a plain position goal).
    #[must_use]
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// One goal of one frame: put `effector` at `target_world`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameGoal {
    /// The point to move.
    pub effector: PointId,
    /// Where to put it, world space (metres).
    pub target_world: DVec3,
    /// Relative weight (> 0).
    pub weight: f64,
    /// Its own solver, chain, tolerance and orientation, if any.
    pub settings: GoalSettings,
}

impl FrameGoal {
    /// A plain position goal: `effector` to `target_world` with `weight`.
    #[must_use]
    pub fn new(effector: PointId, target_world: DVec3, weight: f64) -> Self {
        Self {
            effector,
            target_world,
            weight,
            settings: GoalSettings::default(),
        }
    }

    /// Its weight, tolerance and chain as the IK layer's [`GoalTerms`], what a plain goal
    /// and a task of the priority solver both take (as `GoalRequest::terms` in
    /// `lang::eval::backend` makes them from a script's goal); what it leaves out keeps the
    /// default (the orientation tolerance, the path below the root).
    #[must_use]
    pub fn terms(&self) -> GoalTerms {
        let mut terms = GoalTerms {
            weight: self.weight,
            ..GoalTerms::default()
        };
        if let Some(tol) = self.settings.tolerance {
            terms.position_tolerance = tol;
        }
        if let Some(from) = self.settings.chain_from {
            terms.movable = Movable::Chain { from };
        }
        terms
    }
}

/// What a frame solve reported.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameReport {
    /// Every goal within the solver's tolerance.
    pub converged: bool,
    /// Iterations used.
    pub iterations: usize,
    /// Largest remaining position error over the goals (m).
    pub position_error: f64,
}

/// One baked frame after its solve, as [`FrameSolver::after_solve`] sees it.
#[derive(Debug)]
pub struct SolvedFrame<'a> {
    /// The skeleton.
    pub skeleton: &'a Skeleton,
    /// The frame's time (s).
    pub t: f64,
    /// The clip's loop period (s; not finite when it does not loop).
    pub period: f64,
    /// The frame as solved for `goals` (as interpolated when there were none).
    pub pose: &'a mut Pose,
    /// The frame's goals (empty when none was active).
    pub goals: &'a [FrameGoal],
    /// The world transforms of `pose`: a step that changes `pose` updates them. Those of
    /// every joint when the solver's [`FrameSolver::after_solve_reads_world`], else of the
    /// joints on the paths from the root to the tracks' effectors (the others are stale).
    pub world: &'a mut WorldTransforms,
}

/// A solver the baker can call once per frame: move `pose` (warm-started with the
/// interpolated pose) toward `goals`, keep joint limits, report.
///
/// Not reaching a goal is a report with `converged = false`, not an error; an
/// `Err` is for input the solver cannot use at all.
pub trait FrameSolver {
    /// The solver's error for invalid input.
    type Error: std::fmt::Display;

    /// Solves one frame in place.
    ///
    /// # Errors
    /// Solver-specific, for invalid input.
    fn solve_frame(
        &mut self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        goals: &[FrameGoal],
    ) -> Result<FrameReport, Self::Error>;

    /// The world transforms of the pose the last [`solve_frame`](Self::solve_frame) left,
    /// for the joints listed (parents before children), when the solver has them: the
    /// baker takes them instead of computing them again. `None` (the default) when it has
    /// not, e.g. when it returned another pose than the one it last ran the FK of.
    fn solved_transforms(&self) -> Option<(&WorldTransforms, &[JointId])> {
        None
    }

    /// A step after every frame's solve (frames without goals too), before the baker
    /// measures the frame: none by default; [`super::Balanced`] keeps the centre of mass over
    /// the support there, below the frame's goals.
    ///
    /// # Errors
    /// An [`AnimError`] for input the step cannot use; it ends the bake.
    fn after_solve(&mut self, frame: &mut SolvedFrame<'_>) -> Result<(), AnimError> {
        let _ = frame;
        Ok(())
    }

    /// Whether [`after_solve`](Self::after_solve) reads the transforms of joints other than
    /// those on the paths from the root to the tracks' effectors ([`SolvedFrame::world`]).
    /// When it does not (the default, as the default step reads nothing), the baker
    /// computes the FK of those paths alone.
    fn after_solve_reads_world(&self) -> bool {
        false
    }
}

/// Error of [`super::PositionDls`]: a goal names a point outside the skeleton.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("IK goal {index} names a point that is not in the skeleton")]
pub struct UnknownGoalPoint {
    /// Index of the goal.
    pub index: usize,
}

//! [`IkFrameSolver`]: the baker's default per-frame solver. It solves each frame with
//! [`PositionDls`] (the reaching pose nearest the interpolated one, warm-started from the
//! previous frame's correction), and only when that does not converge falls back to
//! `crate::ik`'s damped least squares: first from the interpolated pose, then with random
//! restarts inside the limits.
//!
//! For the fallback, consecutive frames usually carry the same goals with moved targets, so
//! the compiled [`IkProblem`] is kept and only its targets are moved
//! ([`IkProblem::set_target`]); it is recompiled when the set of effectors or their weights
//! changes.

use crate::fk::WorldTransforms;
use crate::ik::{
    Cancel, Dls, IkError, IkGoal, IkProblem, IkReport, IkSolver, Iterations, Method, MethodConfig,
    Movable,
};
use crate::pose::Pose;
use crate::skeleton::{JointId, PointId, Skeleton};

use super::{FrameGoal, FrameReport, FrameSolver, PositionDls};

/// The fallback runs only when [`PositionDls`] leaves a goal farther than this (m): a goal
/// missed by less is reached as far as any metric ([`super::GOAL_MISS_TOLERANCE`]) or viewer
/// can tell. What remains there is mostly the inconsistency of blended targets: two points
/// of one rigid foot (a sole and a toe) moved toward their pins by the same ramp weight
/// are no longer a rigid pair, no pose meets both exactly, and thirty random restarts
/// (most of a walk's bake time, perf) only trade the swivel of the knee for a few microns.
pub const FALLBACK_ABOVE: f64 = super::GOAL_MISS_TOLERANCE;

/// A [`FrameSolver`] over the goals' paths to the root (the root itself stays as the keys
/// put it: limbs reach, the body follows the animation): [`PositionDls`] first, `crate::ik`'s
/// [`Dls`] as the fallback.
#[derive(Debug, Clone)]
pub struct IkFrameSolver {
    /// The first solver (default: [`PositionDls::default`], the root locked).
    pub primary: PositionDls,
    /// The fallback (default: adaptive damping, 200 iterations, no restarts on the first
    /// try; 30 restarts on the second).
    pub dls: Dls,
    /// Position tolerance per goal, metres (default 1e-6).
    pub tolerance: f64,
    /// When the `crate::ik` solves give up early (Ctrl-C, a time limit); never by default.
    pub cancel: Cancel,
    key: Vec<(PointId, u64)>,
    problem: Option<IkProblem>,
    goals: Vec<IkGoal>,
    /// The interpolated pose of the frame being solved (a reused buffer).
    start: Option<Pose>,
    /// The last frame's pose is the primary's solution as it returned it.
    primary_pose: bool,
}

impl Default for IkFrameSolver {
    fn default() -> Self {
        Self {
            primary: PositionDls::default(),
            dls: Dls {
                iterations: Iterations {
                    restarts: 0,
                    ..Dls::default().iterations
                },
                ..Dls::default()
            },
            tolerance: 1e-6,
            cancel: Cancel::never(),
            key: Vec::new(),
            problem: None,
            goals: Vec::new(),
            start: None,
            primary_pose: false,
        }
    }
}

impl IkFrameSolver {
    /// The compiled problem of `goals`, reused when only the targets moved.
    fn problem(
        &mut self,
        skeleton: &Skeleton,
        goals: &[FrameGoal],
    ) -> Result<&mut IkProblem, IkError> {
        let same = self.problem.is_some()
            && self.key.len() == goals.len()
            && self
                .key
                .iter()
                .zip(goals)
                .all(|(k, g)| k.0 == g.effector && k.1 == g.weight.to_bits());
        if !same {
            self.goals = goals
                .iter()
                .map(|g| {
                    let mut goal = IkGoal::position(g.effector, g.target_world);
                    goal.terms.weight = g.weight;
                    goal.terms.position_tolerance = self.tolerance;
                    goal.terms.movable = Movable::PathToRoot {
                        include_root: false,
                    };
                    goal
                })
                .collect();
            self.problem = None;
            self.key = goals
                .iter()
                .map(|g| (g.effector, g.weight.to_bits()))
                .collect();
        }
        let mut problem = match self.problem.take() {
            Some(mut p) => {
                for (i, g) in goals.iter().enumerate() {
                    p.set_target(i, g.target_world, None)?;
                }
                p
            }
            None => IkProblem::new(skeleton, &self.goals)?,
        };
        problem.set_cancel(self.cancel.clone());
        Ok(self.problem.insert(problem))
    }
}

impl FrameSolver for IkFrameSolver {
    type Error = IkError;

    /// Solves the frame's plain goals with the default method, then each group of goals
    /// that names its own method (or chain, tolerance, orientation) with that method, in
    /// the order the groups first appear.
    fn solve_frame(
        &mut self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        goals: &[FrameGoal],
    ) -> Result<FrameReport, IkError> {
        if goals.iter().all(|g| g.settings.is_default()) {
            return self.solve_plain(skeleton, pose, goals);
        }
        let plain: Vec<FrameGoal> = goals
            .iter()
            .filter(|g| g.settings.is_default())
            .copied()
            .collect();
        let mut report = self.solve_plain(skeleton, pose, &plain)?;
        // The goals with their own solver move the pose after the primary.
        self.primary_pose = false;
        let own: Vec<&FrameGoal> = goals.iter().filter(|g| !g.settings.is_default()).collect();
        let config_of = |g: &FrameGoal| {
            g.settings
                .method
                .unwrap_or_else(|| MethodConfig::new(Method::Dls))
        };
        let mut done = vec![false; own.len()];
        for i in 0..own.len() {
            if done[i] {
                continue;
            }
            let config = config_of(own[i]);
            let mut group = Vec::new();
            for (j, g) in own.iter().enumerate().skip(i) {
                if !done[j] && config_of(g) == config {
                    done[j] = true;
                    group.push(own_goal(g, &config));
                }
            }
            let mut problem = IkProblem::new(skeleton, &group)?;
            problem.set_cancel(self.cancel.clone());
            let r = config.solver().solve_problem(&mut problem, pose)?;
            merge(&mut report, &r);
        }
        Ok(report)
    }

    fn solved_transforms(&self) -> Option<(&WorldTransforms, &[JointId])> {
        if self.primary_pose {
            self.primary.solved_transforms()
        } else {
            None
        }
    }
}

/// The `crate::ik` goal of a frame goal that says how it is solved.
fn own_goal(g: &FrameGoal, config: &MethodConfig) -> IkGoal {
    let mut goal = match g.settings.orient {
        Some(q) => IkGoal::pose(g.effector, g.target_world, q),
        None => IkGoal::position(g.effector, g.target_world),
    };
    goal.terms = g.terms();
    // A goal without a tolerance of its own takes its method's.
    if g.settings.tolerance.is_none()
        && let Some(t) = config.tolerance()
    {
        goal.terms.position_tolerance = t;
    }
    goal
}

fn merge(report: &mut FrameReport, r: &IkReport) {
    report.converged &= r.converged;
    report.iterations += r.iterations;
    report.position_error = report.position_error.max(r.position_error);
}

impl IkFrameSolver {
    /// Goals without settings of their own: [`PositionDls`], then the DLS fallback.
    fn solve_plain(
        &mut self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        goals: &[FrameGoal],
    ) -> Result<FrameReport, IkError> {
        self.primary_pose = false;
        if goals.is_empty() {
            return Ok(FrameReport {
                converged: true,
                iterations: 0,
                position_error: 0.0,
            });
        }
        // 1. The reaching pose nearest the interpolated one (warm-started).
        let mut start = self.start.take().unwrap_or_else(|| pose.clone());
        start.clone_from(pose);
        let first = self
            .primary
            .solve_frame(skeleton, pose, goals)
            .map_err(|e| IkError::UnknownPoint {
                goal: e.index,
                skeleton: skeleton.name().into(),
            });
        let mut report = match first {
            Ok(r) => {
                self.primary_pose = true;
                r
            }
            Err(e) => {
                self.start = Some(start);
                return Err(e);
            }
        };
        // 2. The IK layer's DLS from the interpolated pose, then with random restarts inside
        //    the limits, as a last resort (a target out of reach, a limb stuck at a limit).
        if !report.converged && report.position_error > FALLBACK_ABOVE {
            let dls = self.dls;
            let mut replaced = false;
            self.primary_pose = false;
            let problem = self.problem(skeleton, goals)?;
            let tries = dls.iterations.restarts;
            for restarts in [tries, tries.max(30)] {
                let mut other = start.clone();
                let iterations = Iterations {
                    restarts,
                    ..dls.iterations
                };
                let r = Dls { iterations, ..dls }.solve_problem(problem, &mut other)?;
                report.iterations += r.iterations;
                if r.position_error < report.position_error {
                    *pose = other;
                    replaced = true;
                    report.position_error = r.position_error;
                    report.converged = r.converged;
                }
                if report.converged {
                    break;
                }
            }
            self.primary_pose = !replaced;
        }
        self.start = Some(start);
        Ok(report)
    }
}

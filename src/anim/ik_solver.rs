//! [`IkFrameSolver`]: the baker's per-frame solver over `crate::ik`'s damped least squares.
//!
//! Consecutive frames usually carry the same goals with moved targets, so the compiled
//! [`IkProblem`] is kept and only its targets are moved ([`IkProblem::set_target`]); it is
//! recompiled when the set of effectors or their weights changes. Joint limits, the active
//! set and adaptive damping are the IK layer's.

use crate::ik::{Dls, IkError, IkGoal, IkProblem, IkSolver, Movable};
use crate::pose::Pose;
use crate::skeleton::{PointId, Skeleton};

use super::{FrameGoal, FrameReport, FrameSolver};

/// A [`FrameSolver`] running [`Dls`] on the goals' paths to the root (the root itself stays
/// as the keys put it: limbs reach, the body follows the animation).
#[derive(Debug, Clone)]
pub struct IkFrameSolver {
    /// The solver (default: adaptive damping, 200 iterations, restarts on stalls).
    pub dls: Dls,
    /// Position tolerance per goal, metres.
    pub tolerance: f64,
    key: Vec<(PointId, u64)>,
    problem: Option<IkProblem>,
    goals: Vec<IkGoal>,
    /// The previous frame's solution: the warm start of the joints the goals move.
    last: Option<Pose>,
}

impl Default for IkFrameSolver {
    fn default() -> Self {
        // No random restarts: a frame must stay near its interpolated pose, or the limb flips.
        Self {
            dls: Dls {
                restarts: 0,
                ..Dls::default()
            },
            tolerance: 1e-6,
            key: Vec::new(),
            problem: None,
            goals: Vec::new(),
            last: None,
        }
    }
}

impl FrameSolver for IkFrameSolver {
    type Error = IkError;

    fn solve_frame(
        &mut self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        goals: &[FrameGoal],
    ) -> Result<FrameReport, IkError> {
        if goals.is_empty() {
            return Ok(FrameReport {
                converged: true,
                iterations: 0,
                position_error: 0.0,
            });
        }
        let same = self.problem.is_some()
            && self.key.len() == goals.len()
            && self
                .key
                .iter()
                .zip(goals)
                .all(|(k, g)| k.0 == g.effector && k.1 == g.weight.to_bits());
        if same {
            if let Some(problem) = self.problem.as_mut() {
                for (i, g) in goals.iter().enumerate() {
                    problem.set_target(i, g.target_world, None)?;
                }
            }
        } else {
            self.goals = goals
                .iter()
                .map(|g| {
                    let mut goal = IkGoal::position(g.effector, g.target_world);
                    goal.weight = g.weight;
                    goal.position_tolerance = self.tolerance;
                    goal.movable = Movable::PathToRoot {
                        include_root: false,
                    };
                    goal
                })
                .collect();
            self.problem = Some(IkProblem::new(skeleton, &self.goals)?);
            self.key = goals
                .iter()
                .map(|g| (g.effector, g.weight.to_bits()))
                .collect();
        }
        let Some(problem) = self.problem.as_mut() else {
            return Ok(FrameReport::default());
        };
        // 1. From the previous frame's solution for the joints the goals move (the rest of
        //    the body as this frame's keys put it): the nearest solution to the last one, so the
        //    limb moves continuously (a straight knee in the interpolated pose would also stall
        //    the gradient). The first frame starts from the interpolated pose.
        let start = pose.clone();
        if let Some(last) = &self.last {
            for id in problem.movable_joints().collect::<Vec<_>>() {
                let coords = last.coords(skeleton, id).to_vec();
                let _ = pose.set_coords(skeleton, id, &coords);
                if skeleton.joint(id).rot_slot().is_some() {
                    let _ = pose.set_rotation(skeleton, id, last.rotation(skeleton, id));
                }
            }
        }
        let mut report = self.dls.solve_problem(problem, pose)?;
        let mut iterations = report.iterations;
        // 2. From the interpolated pose itself.
        if !report.converged && self.last.is_some() {
            let mut second = start.clone();
            let r2 = self.dls.solve_problem(problem, &mut second)?;
            iterations += r2.iterations;
            if r2.position_error < report.position_error {
                *pose = second;
                report = r2;
            }
        }
        // 3. Random restarts inside the limits, as a last resort.
        if !report.converged {
            let mut third = start;
            let r3 = Dls {
                restarts: 30,
                ..self.dls
            }
            .solve_problem(problem, &mut third)?;
            iterations += r3.iterations;
            if r3.position_error < report.position_error {
                *pose = third;
                report = r3;
            }
        }
        self.last = Some(pose.clone());
        Ok(FrameReport {
            converged: report.converged,
            iterations,
            position_error: report.position_error,
        })
    }
}

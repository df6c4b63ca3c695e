//! FABRIK, Forward And Backward Reaching Inverse Kinematics (Aristidou & Lasenby 2011), for
//! position goals.
//!
//! The movable joints on a goal's path are grouped by position (a universal joint, a gimbal,
//! co-located hinges form one node); each iteration runs the backward pass (tip placed on the
//! target, each node pulled toward the next at its segment length) and the forward pass (base
//! back in place), then turns the joints, base first, so that each next node reaches its
//! FABRIK position as nearly as the joint's DOF and limits allow (the CCD alignment of
//! [`super::ccd`] applied to the next node instead of the effector). That last step is how
//! joint constraints enter: FABRIK itself only knows points and distances.

use glam::{DMat3, DVec3};

use super::ccd::{Align, update_joint};
use super::iterate::{Budget, run_sweeps};
use super::problem::IkProblem;
use super::{IkError, IkReport, IkSolver};
use crate::pose::Pose;

/// FABRIK solver (position goals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fabrik {
    /// Iterations (backward + forward pass + joint update), restarts included (default 200).
    pub max_iterations: usize,
    /// Random restarts inside the limits when the error stalls (default 10).
    pub restarts: usize,
    /// Iterations without 0.1 % progress that count as a stall (default 10).
    pub stall_iterations: usize,
    /// Seed of the restarts.
    pub seed: u64,
}

impl Default for Fabrik {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            restarts: 10,
            stall_iterations: 10,
            seed: 0x5EED,
        }
    }
}

/// Groups of co-located movable chain joints along goal `g`'s path, base first.
fn node_groups(p: &IkProblem, g: usize) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut last = None::<DVec3>;
    for (ji, j) in p.joints.iter().enumerate() {
        if !j.movable
            || !p.goals[g]
                .affects
                .get(j.dof_start)
                .copied()
                .unwrap_or(false)
        {
            continue;
        }
        let o = p.frames[ji].translation;
        match (last, groups.last_mut()) {
            (Some(l), Some(group)) if (o - l).length() < 1e-9 => group.push(ji),
            _ => groups.push(vec![ji]),
        }
        last = Some(o);
    }
    groups
}

impl IkSolver for Fabrik {
    fn name(&self) -> &'static str {
        "fabrik"
    }

    fn solve_problem(&self, problem: &mut IkProblem, pose: &mut Pose) -> Result<IkReport, IkError> {
        if problem.goals.iter().any(|g| g.orientation.is_some()) {
            return Err(IkError::Unsupported {
                solver: "fabrik",
                why: "FABRIK solves position goals only".into(),
            });
        }
        let budget = Budget {
            max_iterations: self.max_iterations,
            restarts: self.restarts,
            stall_iterations: self.stall_iterations,
            max_step: 1.0,
            seed: self.seed,
        };
        // Node groups depend on positions only through coincidence, which joint motion keeps.
        problem.load(pose)?;
        let groups: Vec<Vec<Vec<usize>>> = (0..problem.goals.len())
            .map(|g| node_groups(problem, g))
            .collect();
        let mut pts: Vec<DVec3> = Vec::new();
        let mut lens: Vec<f64> = Vec::new();
        run_sweeps(problem, pose, &budget, |p| {
            for (g, nodes) in groups.iter().enumerate() {
                if nodes.is_empty() || p.goals[g].weight == 0.0 {
                    continue;
                }
                p.forward();
                pts.clear();
                pts.extend(nodes.iter().map(|n| p.frames[n[0]].translation));
                pts.push(p.goals[g].pos);
                lens.clear();
                lens.extend(pts.windows(2).map(|w| (w[1] - w[0]).length()));
                let (base, target) = (pts[0], p.goals[g].target);
                let k = pts.len() - 1;
                // Backward pass: tip on the target.
                pts[k] = target;
                for i in (0..k).rev() {
                    let dir = (pts[i] - pts[i + 1]).normalize_or_zero();
                    pts[i] = pts[i + 1] + dir * lens[i];
                }
                // Forward pass: base back in place.
                pts[0] = base;
                for i in 0..k {
                    let dir = (pts[i + 1] - pts[i]).normalize_or_zero();
                    pts[i + 1] = pts[i] + dir * lens[i];
                }
                // Joints, base first: each node's group aims the next node at its new place.
                for (i, group) in nodes.iter().enumerate() {
                    if i > 0 {
                        p.forward();
                    }
                    let next = if i + 1 < nodes.len() {
                        p.frames[nodes[i + 1][0]].translation
                    } else {
                        p.goals[g].pos
                    };
                    let mut al = Align {
                        point: next,
                        frame: DMat3::IDENTITY,
                        target: pts[i + 1],
                        target_frame: None,
                        frame_weight: 0.0,
                    };
                    for &ji in group.iter().rev() {
                        update_joint(p, ji, &mut al, 1.0, std::f64::consts::PI);
                    }
                }
            }
        })
    }
}

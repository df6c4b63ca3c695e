//! Cyclic coordinate descent (Wang & Chen 1991; Kenwright 2012): joint nearest the effector
//! first, each rotational DOF turned by the angle that best aligns the effector with the
//! target about its axis, `θ = atan2(B, A)` for `A cos θ + B sin θ` = the alignment of the
//! projections on the plane normal to the axis (plus, for a pose goal, of the frame axes,
//! weighted by the squared reach so that metres and radians compare). A universal or gimbal
//! joint is handled DOF by DOF from the innermost axis outward (each axis depends only on
//! the DOF above it, so every update is exact), a free joint about its three current axes,
//! which is its shortest arc projected onto its DOF; a slide moves by the projection of the
//! remaining error on its axis. Every update is clamped into the limits (a free joint's
//! rotation projected into its swing cone and twist range after each of its three turns);
//! `damping` scales the angles against oscillation.

use glam::{DMat3, DQuat, DVec3};

use super::iterate::{Iterations, run_sweeps};
use super::problem::IkProblem;
use super::{IkError, IkReport, IkSolver};
use crate::math::euler::unit_axis;
use crate::pose::Pose;
use crate::skeleton::{JointKind, SwingTwist};

/// CCD solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ccd {
    /// Sweeps over the chain, restarts included (default 200), random restarts when the
    /// error stalls (default 10) and sweeps without 0.1 % progress that count as a stall
    /// (default 10).
    pub iterations: Iterations,
    /// Fraction of each DOF's optimal angle applied (0 < damping <= 1, default 1).
    pub damping: f64,
    /// Largest rotation of one DOF in one update (radians, default π).
    pub max_angle: f64,
}

impl Default for Ccd {
    fn default() -> Self {
        Self {
            iterations: Iterations::default(),
            damping: 1.0,
            max_angle: std::f64::consts::PI,
        }
    }
}

/// What one CCD-style update aligns: a point (and optionally a frame) with a target.
pub(crate) struct Align {
    pub(crate) point: DVec3,
    pub(crate) frame: DMat3,
    pub(crate) target: DVec3,
    pub(crate) target_frame: Option<DMat3>,
    /// Weight of the frame alignment relative to the point's (squared metres).
    pub(crate) frame_weight: f64,
}

impl Align {
    /// The rotation about the unit `axis` through `origin` that best aligns, radians.
    pub(crate) fn best_angle(&self, axis: DVec3, origin: DVec3) -> f64 {
        let u = self.point - origin;
        let v = self.target - origin;
        let (u, v) = (u - axis * axis.dot(u), v - axis * axis.dot(v));
        let mut a = u.dot(v);
        let mut b = axis.dot(u.cross(v));
        if let Some(t) = self.target_frame {
            for i in 0..3 {
                let c = self.frame.col(i);
                let d = t.col(i);
                a += self.frame_weight * (c.dot(d) - axis.dot(c) * axis.dot(d));
                b += self.frame_weight * axis.dot(c.cross(d));
            }
        }
        if a * a + b * b < 1e-30 {
            0.0
        } else {
            b.atan2(a)
        }
    }

    /// Turns the aligned point and frame by `angle` about `axis` through `origin`.
    pub(crate) fn rotate(&mut self, axis: DVec3, origin: DVec3, angle: f64) {
        self.rotate_by(DMat3::from_axis_angle(axis, angle), origin);
    }

    /// Turns the aligned point and frame by the world rotation `r` about `origin`.
    pub(crate) fn rotate_by(&mut self, r: DMat3, origin: DVec3) {
        self.point = origin + r * (self.point - origin);
        self.frame = r * self.frame;
    }
}

/// One CCD update of chain joint `ji` toward `al`, DOF by DOF from the innermost; returns
/// nothing, updates `p.x`/`p.rots` and `al`. `only` restricts to DOF the aligned point
/// depends on.
pub(crate) fn update_joint(
    p: &mut IkProblem,
    ji: usize,
    al: &mut Align,
    damping: f64,
    max_angle: f64,
) {
    let j = p.joints[ji].clone();
    let d0 = j.dof_start;
    let hinge = |p: &mut IkProblem, al: &mut Align, d: usize| {
        let (axis, origin) = (p.axis[d], p.origin[d]);
        let theta = (al.best_angle(axis, origin) * damping).clamp(-max_angle, max_angle);
        let dof = p.dofs[d];
        let new = (p.x[d] + theta).max(dof.lo).min(dof.hi);
        let applied = new - p.x[d];
        p.x[d] = new;
        if applied != 0.0 {
            al.rotate(axis, origin, applied);
        }
    };
    let slide = |p: &mut IkProblem, al: &mut Align, d: usize| {
        let axis = p.axis[d];
        let dof = p.dofs[d];
        let want = axis.dot(al.target - al.point) * damping;
        let new = (p.x[d] + want).max(dof.lo).min(dof.hi);
        al.point += axis * (new - p.x[d]);
        p.x[d] = new;
    };
    match j.kind {
        JointKind::Hinge { .. } => hinge(p, al, d0),
        JointKind::Universal { .. } => {
            hinge(p, al, d0 + 1);
            hinge(p, al, d0);
        }
        JointKind::Gimbal { .. } => {
            for k in 0..3 {
                hinge(p, al, d0 + k);
            }
        }
        JointKind::Translational { count, .. } => {
            for k in 0..count {
                slide(p, al, d0 + k);
            }
        }
        JointKind::Free | JointKind::Root => {
            let base = if matches!(j.kind, JointKind::Root) {
                3
            } else {
                0
            };
            if let Some(w) = j.work_rot {
                let origin = p.origin[d0 + base];
                turn_rotation(p, ji, w, j.swing_twist, origin, al, (damping, max_angle));
            }
            if base == 3 {
                for k in 0..3 {
                    slide(p, al, d0 + k);
                }
            }
        }
    }
}

/// The CCD update of a rotation joint's quaternion (`w` among the working ones) about its
/// frame's three axes in turn, each turn kept inside `swing_twist` when the joint has one;
/// `step` is the damping and the largest angle of one turn.
fn turn_rotation(
    p: &mut IkProblem,
    ji: usize,
    w: usize,
    swing_twist: Option<SwingTwist>,
    origin: DVec3,
    al: &mut Align,
    (damping, max_angle): (f64, f64),
) {
    let mut world = p.frames[ji].matrix3;
    for k in 0..3 {
        let axis = world * unit_axis(k);
        let theta = (al.best_angle(axis, origin) * damping).clamp(-max_angle, max_angle);
        if theta == 0.0 {
            continue;
        }
        // World rotation exp(axis θ) = local tangent step e_k θ.
        let old = p.rots[w];
        let turned = (old * DQuat::from_axis_angle(unit_axis(k), theta)).normalize();
        if let Some(st) = swing_twist {
            // Clamped into the cone and twist range: the turn actually made is
            // `old⁻¹ new` in the joint's frame, `world · that · worldᵀ` in the world.
            let new = st.project(turned);
            p.rots[w] = new;
            let delta = world * DMat3::from_quat(old.conjugate() * new) * world.transpose();
            world = delta * world;
            al.rotate_by(delta, origin);
        } else {
            p.rots[w] = turned;
            world = DMat3::from_axis_angle(axis, theta) * world;
            al.rotate(axis, origin, theta);
        }
    }
}

impl IkSolver for Ccd {
    fn name(&self) -> &'static str {
        "ccd"
    }

    fn solve_problem(&self, problem: &mut IkProblem, pose: &mut Pose) -> Result<IkReport, IkError> {
        if !(self.damping > 0.0 && self.damping <= 1.0) {
            return Err(IkError::InvalidConfig {
                name: "damping",
                why: "must lie in (0, 1]",
            });
        }
        if !(self.max_angle > 0.0) {
            return Err(IkError::InvalidConfig {
                name: "max_angle",
                why: "must be positive",
            });
        }
        let budget = self.iterations.budget(1.0);
        let (damping, max_angle) = (self.damping, self.max_angle);
        let frame_weight = problem.length_scale * problem.length_scale;
        run_sweeps(problem, pose, &budget, |p| {
            for g in 0..p.goals.len() {
                if p.goals[g].weight == 0.0 {
                    continue;
                }
                if g > 0 {
                    p.forward();
                }
                let goal = &p.goals[g];
                let mut al = Align {
                    point: goal.pos,
                    frame: goal.rot,
                    target: goal.target,
                    target_frame: goal.orientation.map(DMat3::from_quat),
                    frame_weight,
                };
                for ji in (0..p.joints.len()).rev() {
                    if !p.moves_goal(ji, g) {
                        continue;
                    }
                    update_joint(p, ji, &mut al, damping, max_angle);
                }
            }
        })
    }
}

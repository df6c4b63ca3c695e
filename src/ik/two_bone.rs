//! The analytic two-bone solver (the law of cosines; ozz-animation's `IKTwoBoneJob`),
//! generalised to any hinge axis and to Kinema's joint kinds.
//!
//! The chain is: an *upper* group (the first movable joints on the goal's path, all at one
//! point `s`: a free joint, a gimbal, or co-located hinges / a universal joint), then a
//! *middle* hinge at `m`; movable joints below the middle hinge are held. With `u = e - m`
//! (the lower bone to the effector `e`) and `w = m - s`, turning the middle hinge by `Δ`
//! gives `|e(Δ) - s|² = C + P cos Δ + Q sin Δ` with `C = |w|² + |u|² + 2 w·u∥`,
//! `P = 2 w·u⊥`, `Q = 2 w·(a × u)`: the law of cosines for any axis (for an axis normal to
//! the bones it is exactly `d² = l1² + l2² - 2 l1 l2 cos(π - θ)`). The middle angle solves it
//! for `d = |t - s|` inside the hinge limits (fully stretched toward a target out of reach,
//! folded as far as the limits allow toward one too close). Then the upper group turns the
//! effector onto the target by the shortest arc, and about the `s → t` axis so that the
//! middle joint lies toward the pole vector (the bend-plane hint). A free joint or a 3-DOF
//! group takes that rotation exactly (an Euler decomposition for hinges); a 1-2 DOF group
//! takes its best approximation by CCD alignment. `weight` blends from the start pose (0)
//! to the solution (1), as in ozz.

use std::f64::consts::PI;

use glam::{DMat3, DQuat, DVec3};

use super::ccd::{Align, update_joint};
use super::problem::IkProblem;
use super::{IkError, IkReport, IkSolver, StopReason};
use crate::math::euler::unit_axis;
use crate::math::{EulerOrder, mat_to_euler, rotvec_exp};
use crate::pose::Pose;
use crate::skeleton::JointKind;

use super::problem::shortest_arc;

/// The analytic two-bone solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoBone {
    /// Pole vector, world space: the middle joint bends toward this direction. `None` keeps
    /// the current bend plane (the smallest rotation).
    pub pole_world: Option<DVec3>,
    /// Blend from the start pose (0) to the solution (1); clamped into `[0, 1]`.
    pub weight: f64,
}

impl Default for TwoBone {
    fn default() -> Self {
        Self {
            pole_world: None,
            weight: 1.0,
        }
    }
}

/// The joints a two-bone solve moves.
struct Layout {
    upper: Vec<usize>,
    mid: usize,
}

fn layout(p: &IkProblem) -> Result<Layout, IkError> {
    let unsupported = |why: &str| IkError::Unsupported {
        solver: "two-bone",
        why: why.into(),
    };
    if p.goals.len() != 1 {
        return Err(unsupported("it takes exactly one goal"));
    }
    let movable: Vec<usize> = (0..p.joints.len())
        .filter(|&ji| p.moves_goal(ji, 0))
        .collect();
    let Some(&first) = movable.first() else {
        return Err(unsupported("no movable joint"));
    };
    let rotational =
        |k: &JointKind| !matches!(k, JointKind::Translational { .. } | JointKind::Root);
    let s = p.frames[first].translation;
    let mut upper = Vec::new();
    for &ji in &movable {
        let j = &p.joints[ji];
        if (p.frames[ji].translation - s).length() < 1e-9 && rotational(&j.kind) {
            upper.push(ji);
        } else {
            break;
        }
    }
    let is_hinge = |ji: usize| matches!(p.joints[ji].kind, JointKind::Hinge { .. });
    // A zero-length upper bone puts the middle hinge at the upper point, where the grouping
    // above swallowed it: when nothing follows the group, its last hinge is the middle joint
    // (ozz's zero-length bone edge case).
    if movable.get(upper.len()).is_none()
        && upper.len() >= 2
        && upper.last().is_some_and(|&ji| is_hinge(ji))
    {
        upper.pop();
    }
    let mid = movable
        .get(upper.len())
        .copied()
        .filter(|&ji| is_hinge(ji))
        .ok_or_else(|| {
            unsupported("the chain needs rotational joints at one point, then a hinge")
        })?;
    if upper.is_empty() {
        return Err(unsupported(
            "the chain needs rotational joints at one point, then a hinge",
        ));
    }
    Ok(Layout { upper, mid })
}

/// The middle hinge angle change `Δ` that brings `|e - s|` nearest to `d` within
/// `[lo - θ0, hi - θ0]`, preferring the smallest motion.
#[allow(clippy::too_many_arguments)]
fn middle_delta(
    s: DVec3,
    m: DVec3,
    e: DVec3,
    axis: DVec3,
    d: f64,
    theta0: f64,
    lo: f64,
    hi: f64,
) -> f64 {
    let (u, w) = (e - m, m - s);
    let u_par = axis * axis.dot(u);
    let u_perp = u - u_par;
    let c = w.length_squared() + u.length_squared() + 2.0 * w.dot(u_par);
    let (pp, qq) = (2.0 * w.dot(u_perp), 2.0 * w.dot(axis.cross(u)));
    let r = pp.hypot(qq);
    if r < 1e-12 {
        return 0.0; // a zero-length bone, or the upper point on the hinge axis: any angle
    }
    let phi = qq.atan2(pp);
    let dist = |delta: f64| (c + pp * delta.cos() + qq * delta.sin()).max(0.0).sqrt();
    let ca = ((d * d - c) / r).clamp(-1.0, 1.0);
    let acos = ca.acos();
    let (lo_d, hi_d) = (lo - theta0, hi - theta0);
    // Candidates: both exact solutions (wrapped by 2π), the extremes of f, the limits.
    let mut best = (f64::INFINITY, f64::INFINITY, 0.0);
    let mut consider = |delta: f64| {
        for k in [-2.0, -1.0, 0.0, 1.0, 2.0] {
            let dd = delta + k * 2.0 * PI;
            if dd >= lo_d - 1e-12 && dd <= hi_d + 1e-12 {
                let dd = dd.clamp(lo_d, hi_d);
                let key = ((dist(dd) - d).abs(), dd.abs());
                if key.0 < best.0 - 1e-12 || (key.0 <= best.0 + 1e-12 && key.1 < best.1) {
                    best = (key.0, key.1, dd);
                }
            }
        }
    };
    consider(phi + acos);
    consider(phi - acos);
    consider(phi);
    consider(phi + PI);
    if lo_d.is_finite() {
        consider(lo_d);
    }
    if hi_d.is_finite() {
        consider(hi_d);
    }
    best.2
}

/// The Euler order of co-located principal-axis hinges `h1 h2 h3` (outer to inner):
/// `R = R1 R2 R3` is extrinsic order (a3, a2, a1).
fn hinge_order(p: &IkProblem, upper: &[usize]) -> Option<EulerOrder> {
    if upper.len() != 3 {
        return None;
    }
    let mut axes = [0usize; 3];
    for (k, &ji) in upper.iter().enumerate() {
        let j = &p.joints[ji];
        if k > 0 && !(j.pre_is_translation && j.pre.translation.length() < 1e-12) {
            return None;
        }
        let JointKind::Hinge { axis } = j.kind else {
            return None;
        };
        axes[2 - k] = (0..3).find(|&i| unit_axis(i) == axis)?;
    }
    EulerOrder::from_axes(axes)
}

/// Applies the world rotation `delta` to the upper group; returns whether a limit clamped it.
fn turn_upper(p: &mut IkProblem, upper: &[usize], delta: DMat3, target: DVec3) -> bool {
    let first = upper[0];
    let j = p.joints[first].clone();
    let parent = j.parent.map_or(glam::DAffine3::IDENTITY, |q| p.frames[q]);
    let frame = parent.matrix3 * j.pre.matrix3;
    let last_world = p.frames[upper[upper.len() - 1]].matrix3;
    // The group's new local rotation in its frame.
    let local = frame.transpose() * delta * last_world;
    let mut clamped = false;
    let mut clamp = |p: &mut IkProblem, d: usize, v: f64| {
        let dof = p.dofs[d];
        p.x[d] = v.max(dof.lo).min(dof.hi);
        clamped |= p.x[d] != v;
    };
    match (upper.len(), j.kind) {
        (1, JointKind::Free) => {
            if let Some(w) = j.work_rot {
                let want = DQuat::from_mat3(&local).normalize();
                p.rots[w] = j.swing_twist.map_or(want, |st| st.project(want));
                clamped |= p.rots[w] != want;
            }
        }
        (1, JointKind::Gimbal { order }) => {
            let a = mat_to_euler(order, local);
            for k in 0..3 {
                clamp(p, j.dof_start + k, a[k]);
            }
        }
        _ => {
            if let Some(order) = hinge_order(p, upper) {
                let a = mat_to_euler(order, local); // angles of (h3, h2, h1)
                for (k, &ji) in upper.iter().enumerate() {
                    let d = p.joints[ji].dof_start;
                    clamp(p, d, a[2 - k]);
                }
            } else {
                // 1-2 DOF: the best the group's DOF allow, by CCD alignment of the effector.
                for _ in 0..8 {
                    p.forward();
                    let mut al = Align {
                        point: p.goals[0].pos,
                        frame: DMat3::IDENTITY,
                        target,
                        target_frame: None,
                        frame_weight: 0.0,
                    };
                    for &ji in upper.iter().rev() {
                        update_joint(p, ji, &mut al, 1.0, PI);
                    }
                }
            }
        }
    }
    clamped
}

/// Step 2's rotation of the upper group about its base `s`: the shortest arc that turns the
/// effector onto `target`, then the twist about the base-target line that puts the middle
/// joint (`mid`) on the side of `pole`.
fn upper_turn(p: &IkProblem, mid: usize, s: DVec3, target: DVec3, pole: Option<DVec3>) -> DMat3 {
    let e = p.goals[0].pos;
    let r1 = DMat3::from_quat(rotvec_exp(shortest_arc(e - s, target - s)));
    let mut rot = r1;
    if let Some(pole) = pole {
        let n = (target - s).normalize_or_zero();
        let m1 = r1 * (p.frames[mid].translation - s);
        let (a, b) = (m1 - n * n.dot(m1), pole - n * n.dot(pole));
        if n != DVec3::ZERO && a.length() > 1e-9 && b.length() > 1e-9 {
            // The twist is about n (a and b are normal to it), also when they are opposite.
            let angle = n.dot(a.cross(b)).atan2(a.dot(b));
            rot = DMat3::from_axis_angle(n, angle) * r1;
        }
    }
    rot
}

/// Step 3: the solved pose blended with the start pose by `w` in [0, 1] (coordinates
/// linearly, rotations by slerp); 0 is the start pose, 1 the solved one.
fn blend_with_start(p: &mut IkProblem, w: f64) {
    if w == 0.0 {
        p.restore_start();
    } else if w < 1.0 {
        for d in 0..p.dofs.len() {
            p.x[d] = p.start_x[d] + w * (p.x[d] - p.start_x[d]);
        }
        for (r, r0) in p.rots.iter_mut().zip(&p.start_rots) {
            *r = r0.slerp(*r, w).normalize();
        }
    }
}

impl IkSolver for TwoBone {
    fn name(&self) -> &'static str {
        "two-bone"
    }

    fn solve_problem(&self, p: &mut IkProblem, pose: &mut Pose) -> Result<IkReport, IkError> {
        if !self.weight.is_finite() {
            return Err(IkError::InvalidConfig {
                name: "weight",
                why: "must be a finite number",
            });
        }
        if let Some(pole) = self.pole_world
            && !pole.is_finite()
        {
            return Err(IkError::InvalidConfig {
                name: "pole_world",
                why: "must be finite",
            });
        }
        p.load(pose)?;
        if p.goals.iter().any(|g| g.orientation.is_some()) {
            return Err(IkError::Unsupported {
                solver: "two-bone",
                why: "it solves a position goal (with a pole vector), not an orientation".into(),
            });
        }
        let lay = layout(p)?;
        let target = p.goals[0].target;
        let s = p.frames[lay.upper[0]].translation;
        // 1. The middle hinge sets the distance |e - s|.
        let md = p.joints[lay.mid].dof_start;
        let delta = middle_delta(
            s,
            p.frames[lay.mid].translation,
            p.goals[0].pos,
            p.axis[md],
            (target - s).length(),
            p.x[md],
            p.dofs[md].lo,
            p.dofs[md].hi,
        );
        p.x[md] = (p.x[md] + delta).max(p.dofs[md].lo).min(p.dofs[md].hi);
        // The middle angle is chosen inside its range: it was clamped when it ends on an end.
        let mut clamped = p.x[md] <= p.dofs[md].lo || p.x[md] >= p.dofs[md].hi;
        p.forward();
        // 2. The upper group turns e onto the target, then twists toward the pole.
        let rot = upper_turn(p, lay.mid, s, target, self.pole_world);
        clamped |= turn_upper(p, &lay.upper, rot, target);
        // 3. Blend with the start pose.
        blend_with_start(p, self.weight.clamp(0.0, 1.0));
        p.forward();
        let ev = p.evaluate();
        p.store(pose);
        let stop = if ev.converged {
            StopReason::Tolerance
        } else if p.beyond_reach() {
            StopReason::Unreachable
        } else {
            StopReason::Stalled
        };
        Ok(IkReport {
            converged: ev.converged,
            iterations: 1,
            restarts: 0,
            position_error: ev.max_pos,
            orientation_error: ev.max_rot,
            stop,
            limited: clamped && !ev.converged,
        })
    }
}

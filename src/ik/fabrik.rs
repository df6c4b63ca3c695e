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
//!
//! FABRIK moves points freely, so it applies to chains whose nodes can aim their next
//! segment anywhere: nodes of 2 or 3 rotational DOF (universal, gimbal, free, co-located
//! hinges), a planar chain of parallel hinges, and a lone hinge right below a 3-DOF node (a
//! knee below a hip, an elbow below a shoulder): there the upper node also turns the hinge's
//! plane onto the plane of the new points, the hinge constraint of Aristidou et al. (2016,
//! *Extending FABRIK with model constraints*). Other chains (slides, which change segment
//! lengths; lone hinges elsewhere, as on an industrial arm) are [`IkError::Unsupported`],
//! so that a caller learns FABRIK does not apply instead of getting a silent failure.

use glam::{DMat3, DVec3};

use super::ccd::{Align, update_joint};
use super::iterate::{Iterations, run_sweeps};
use super::problem::IkProblem;
use super::{IkError, IkReport, IkSolver};
use crate::pose::Pose;
use crate::skeleton::JointKind;

/// FABRIK solver (position goals).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Fabrik {
    /// Iterations (backward + forward pass + joint update), restarts included (default 200),
    /// random restarts when the error stalls (default 10) and iterations without 0.1 %
    /// progress that count as a stall (default 10).
    pub iterations: Iterations,
}

/// Groups of co-located movable chain joints along goal `g`'s path, base first.
fn node_groups(p: &IkProblem, g: usize) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut last = None::<DVec3>;
    for ji in 0..p.joints.len() {
        if !p.moves_goal(ji, g) {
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

/// Rotational DOF of a node group.
fn group_dof(p: &IkProblem, group: &[usize]) -> usize {
    group.iter().map(|&ji| p.joints[ji].kind.dof()).sum()
}

/// Checks that FABRIK can express goal `g`'s chain (module docs) and returns, per node, whether
/// it must also turn the plane of a lone hinge right below it.
fn plan(p: &IkProblem, groups: &[Vec<usize>]) -> Result<Vec<bool>, IkError> {
    let unsupported = |why: String| IkError::Unsupported {
        solver: "fabrik",
        why,
    };
    for group in groups {
        for &ji in group {
            if matches!(
                p.joints[ji].kind,
                JointKind::Translational { .. } | JointKind::Root
            ) {
                return Err(unsupported(format!(
                    "FABRIK keeps segment lengths fixed, and joint `{}` slides",
                    p.names[ji]
                )));
            }
        }
    }
    let lone: Vec<Option<DVec3>> = groups
        .iter()
        .map(|group| match (group.as_slice(), group_dof(p, group)) {
            ([ji], 1) => Some(p.axis[p.joints[*ji].dof_start]),
            _ => None,
        })
        .collect();
    let first_axis = lone.first().copied().flatten();
    let planar = first_axis.is_some_and(|a0| {
        lone.iter()
            .all(|a| a.is_some_and(|a| a.cross(a0).length() < 1e-9))
    });
    let mut twist = vec![false; groups.len()];
    if planar {
        return Ok(twist);
    }
    for (i, axis) in lone.iter().enumerate() {
        if axis.is_none() {
            continue;
        }
        if i > 0 && group_dof(p, &groups[i - 1]) >= 3 {
            twist[i - 1] = true;
        } else {
            return Err(unsupported(format!(
                "FABRIK moves points freely and cannot keep the lone hinge `{}` in its plane: it \
                 needs a 3-DOF joint right above it (a hip above a knee) or a planar chain; use \
                 dls or ccd",
                p.names[groups[i][0]]
            )));
        }
    }
    Ok(twist)
}

/// The world rotation that takes the segment `u_cur` onto `u_new` and turns the hinge axis
/// `a_cur` (of the node at the segment's end) toward the normal of the bend from `u_new` to
/// `v_new`, keeping the sign of the current bend (or, straight, the one the limits allow).
fn hinge_plane_turn(
    u_cur: DVec3,
    v_cur: DVec3,
    a_cur: DVec3,
    u_new: DVec3,
    v_new: DVec3,
    bend_positive: bool,
) -> Option<DMat3> {
    let (uc, un) = (u_cur.normalize_or_zero(), u_new.normalize_or_zero());
    if uc == DVec3::ZERO || un == DVec3::ZERO {
        return None;
    }
    let side = a_cur.dot(u_cur.cross(v_cur));
    let sign = if side.abs() > 1e-12 {
        side.signum()
    } else if bend_positive {
        1.0
    } else {
        -1.0
    };
    let n = un.cross(v_new) * sign;
    let ac = (a_cur - uc * uc.dot(a_cur)).normalize_or_zero();
    let an = (n - un * un.dot(n)).normalize_or_zero();
    if ac == DVec3::ZERO || an == DVec3::ZERO {
        return None;
    }
    let b_cur = DMat3::from_cols(uc, ac, uc.cross(ac));
    let b_new = DMat3::from_cols(un, an, un.cross(an));
    Some(b_new * b_cur.transpose())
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
        let budget = self.iterations.budget(1.0);
        // Node groups depend on positions only through coincidence, which joint motion keeps.
        problem.load(pose)?;
        let groups: Vec<Vec<Vec<usize>>> = (0..problem.goals.len())
            .map(|g| node_groups(problem, g))
            .collect();
        let twists: Vec<Vec<bool>> = groups
            .iter()
            .map(|nodes| plan(problem, nodes))
            .collect::<Result<_, _>>()?;
        let mut pts: Vec<DVec3> = Vec::new();
        let mut lens: Vec<f64> = Vec::new();
        run_sweeps(problem, pose, &budget, |p| {
            for (g, nodes) in groups.iter().enumerate() {
                if nodes.is_empty() || p.goals[g].weight == 0.0 {
                    continue;
                }
                sweep_goal(p, g, nodes, &twists[g], &mut pts, &mut lens);
            }
        })
    }
}

/// One FABRIK sweep of goal `g` over its node groups `nodes` (`twists`: which groups turn
/// the plane of the lone hinge below them): the points are moved by the backward and forward
/// passes (Aristidou & Lasenby 2011), then the joints follow, base first. `pts` and `lens`
/// are reused buffers.
fn sweep_goal(
    p: &mut IkProblem,
    g: usize,
    nodes: &[Vec<usize>],
    twists: &[bool],
    pts: &mut Vec<DVec3>,
    lens: &mut Vec<f64>,
) {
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
    // Only the frames from the group just turned up to the nodes this step reads
    // (the next two, or the effector) are recomputed: a whole forward pass per
    // node made an iteration O(n^2) (16 s for one solve of 10,000 joints).
    let anchor = p.goals[g].anchor;
    let upto = |i: usize| nodes.get(i).map_or(anchor, |n| n[0]).min(anchor) + 1;
    for (i, group) in nodes.iter().enumerate() {
        let span = (group[0], upto(i + 2).max(group[group.len() - 1] + 1));
        if i > 0 {
            p.forward_span(nodes[i - 1][0], span.1);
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
        if twists[i] && i + 1 < nodes.len() {
            turn_hinge_plane(p, g, nodes, i, pts, &mut al);
        }
        // Several DOF aiming a point and a frame: a few CCD passes converge on it.
        let passes = if group.len() > 1 && al.target_frame.is_some() {
            4
        } else {
            1
        };
        for _ in 0..passes {
            for &ji in group.iter().rev() {
                update_joint(p, ji, &mut al, 1.0, std::f64::consts::PI);
            }
            if passes > 1 {
                p.forward_span(span.0, span.1);
            }
        }
    }
}

/// The lone hinge below node group `i` of goal `g`: `al` (aiming the next node at its new
/// place `pts[i + 1]`) also turns the group's frame so that the hinge's plane lies on the
/// new points' plane, when [`hinge_plane_turn`] finds such a turn.
fn turn_hinge_plane(
    p: &IkProblem,
    g: usize,
    nodes: &[Vec<usize>],
    i: usize,
    pts: &[DVec3],
    al: &mut Align,
) {
    let group = &nodes[i];
    let next = al.point;
    let o = p.frames[group[0]].translation;
    let hinge = nodes[i + 1][0];
    let d = p.joints[hinge].dof_start;
    let after = match nodes.get(i + 2) {
        Some(n) => p.frames[n[0]].translation,
        None => p.goals[g].pos,
    };
    let limits = p.dofs[d];
    if let Some(turn) = hinge_plane_turn(
        next - o,
        after - next,
        p.axis[d],
        pts[i + 1] - o,
        pts[i + 2] - pts[i + 1],
        limits.hi > 0.0 && limits.lo >= -limits.hi,
    ) {
        let last = group[group.len() - 1];
        al.frame = p.frames[last].matrix3;
        al.target_frame = Some(turn * al.frame);
        al.target = o + turn * (next - o);
        al.frame_weight = (next - o).length_squared();
    }
}

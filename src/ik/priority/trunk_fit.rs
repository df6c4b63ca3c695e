//! The geometric trunk re-seed of a [`PrioritySolver`](super::PrioritySolver) solve that
//! missed a limb's pose task: the trunk and the limbs' lower joints chosen together, from
//! the targets, so that each limb's upper joint (a free shoulder) sits where its limb can
//! reach its target pose with the upper joint's rotation inside its swing-twist limits.
//!
//! The misses it addresses (the whole-body property, `tests/ik_whole_body.rs`): a hand
//! 1e-3 to 0.1 m short with the chest, upper chest and clavicles on their stops, the budget
//! spent; the full solve's local minimum has the trunk where no arm motion reaches both
//! targets. A pose target fixes the effector's frame `T`; with the limb's joints below the
//! upper joint at `c` and the upper joint's own rotation left out, FK gives the upper
//! joint's frame before its rotation, `P(q)` (it depends on the trunk `q` only), and the
//! effector's frame in it, `F(c)`. The limb meets its target exactly when some rotation `R`
//! of the upper joint has `R F(c) = P⁻¹ T =: G`: the rotation is then `R = rot(G) rot(F)ᵀ`
//! and what is left is the translation,
//!
//! ```text
//! r_pos = R · trans(F) - trans(G)                  (metres, in P's frame)
//! r_lim = L · violation(R)                         (the swing-twist excess, times the reach)
//! ```
//!
//! four residuals per limb, over the trunk's coordinates and every limb's lower ones (on
//! `humanoid.kin` 11 + 2 × 3 unknowns, 8 residuals), each inside its box. They are solved
//! by a projected Levenberg-Marquardt iteration (Madsen, Nielsen & Tingleff, "Methods for
//! non-linear least squares problems", 2004, §3.2; a coordinate on a bound whose gradient
//! points outward is held, as in the hinge limits' active set) with forward-difference
//! Jacobians: one FK pass per unknown and iteration, the cost of a few of the full solve's
//! iterations. The answer is a complete seed (trunk, limbs and upper rotations, projected
//! into their limits) that the caller refines and keeps only when it is better.

use glam::{DAffine3, DMat3, DQuat};
use nalgebra::{DMatrix, DVector};

use super::reseed::reseed_limb;
use super::task::{IkTask, TaskTarget};
use crate::fk::{WorldTransforms, forward};
use crate::ik::problem::IkProblem;
use crate::pose::Pose;
use crate::skeleton::{JointId, PointId, Skeleton};

/// A residual norm (metres) below which the fit is exact: a hundredth of the bench's
/// position tolerance.
const EXACT: f64 = 1e-6;

/// After this many iterations a fit whose residual is still above this norm (metres) is
/// given up. Measured on the whole-body property's misses: the fits that end exact are
/// below 1e-2 m after 4 iterations (most converge in 3-6), the others stall at 3e-2 to
/// 0.3 m.
const PATIENCE: (usize, f64) = (4, 0.03);

/// Forward-difference step of the Jacobian (radians or metres).
const STEP: f64 = 1e-7;

/// One limb of the fit: its effector, target frame, upper (free) joint and reach.
struct Limb {
    effector: PointId,
    target: DAffine3,
    upper: JointId,
    reach: f64,
}

/// The fit's unknowns: global coordinate indices with their boxes.
struct Unknowns {
    coord: Vec<usize>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Unknowns {
    fn push_joint(&mut self, skeleton: &Skeleton, id: JointId) {
        let j = skeleton.joint(id);
        if j.rot_slot().is_some() {
            return;
        }
        let angular = Pose::is_angular(skeleton, id);
        for (c, coord) in j.coord_range().enumerate() {
            let range = j
                .limit(c)
                .map(|l| (l.lo, l.hi))
                .or(angular.then_some((-std::f64::consts::PI, std::f64::consts::PI)));
            if let Some((lo, hi)) = range {
                self.coord.push(coord);
                self.lo.push(lo);
                self.hi.push(hi);
            }
        }
    }
}

/// The problem of one fit: the limbs, the unknowns and a pose and FK buffer to evaluate in.
struct Fit<'a> {
    skeleton: &'a Skeleton,
    limbs: Vec<Limb>,
    unknowns: Unknowns,
    pose: Pose,
    world: WorldTransforms,
}

impl Fit<'_> {
    /// The residuals at `x` (module docs), four per limb; also each limb's upper rotation.
    fn residuals(&mut self, x: &[f64], out: &mut DVector<f64>) -> Vec<DQuat> {
        for (k, &c) in self.unknowns.coord.iter().enumerate() {
            self.pose.coords_all_mut()[c] = x[k];
        }
        forward(self.skeleton, &self.pose, &mut self.world);
        let mut rots = Vec::with_capacity(self.limbs.len());
        for (i, l) in self.limbs.iter().enumerate() {
            let pre_inv = self.world.joint(l.upper).inverse();
            let f = pre_inv * self.world.point(l.effector);
            let g = pre_inv * l.target;
            let r: DMat3 = g.matrix3 * f.matrix3.transpose();
            let q = DQuat::from_mat3(&r).normalize();
            let d = r * f.translation - g.translation;
            let excess = self
                .skeleton
                .joint(l.upper)
                .swing_twist()
                .map_or(0.0, |st| st.violation(q));
            out[4 * i] = d.x;
            out[4 * i + 1] = d.y;
            out[4 * i + 2] = d.z;
            out[4 * i + 3] = l.reach * excess;
            rots.push(q);
        }
        rots
    }
}

/// The geometric re-seed of `start` (module docs) for the pose tasks `limbs` (task, upper
/// joint, reach), over the trunk joints `trunk` (indices into `p`'s joints) and the limbs'
/// lower joints, within `max_iterations` Levenberg-Marquardt iterations. Returns the seed
/// (`None` when no limb has a pose target or nothing can move), the iterations used and the
/// residual norm left (metres).
pub(super) fn fit_trunk(
    skeleton: &Skeleton,
    start: &Pose,
    p: &IkProblem,
    trunk: &[usize],
    limbs: &[(&IkTask, JointId, f64)],
    max_iterations: usize,
) -> Option<(Pose, usize, f64)> {
    let (mut fit, x) = Fit::new(skeleton, start, p, trunk, limbs)?;
    let (x, rots, iterations, cost) = fit.solve(x, max_iterations);
    let mut out = fit.pose;
    for (k, &c) in fit.unknowns.coord.iter().enumerate() {
        out.coords_all_mut()[c] = x[k];
    }
    for (l, q) in fit.limbs.iter().zip(rots) {
        let j = skeleton.joint(l.upper);
        let q = j.swing_twist().map_or(q, |st| st.project(q));
        if let Some(slot) = j.rot_slot() {
            out.rotations_all_mut()[slot] = q;
        }
    }
    Some((out, iterations, cost.sqrt()))
}

impl<'a> Fit<'a> {
    /// The fit of [`fit_trunk`]'s arguments and its start inside the boxes: the unknowns
    /// (the trunk's coordinates, then each pose limb's lower ones, started by the two-bone
    /// solve that puts the wrist where the target frame has it) and the upper rotations left
    /// out of FK (identity). `None` when no limb has a pose target or nothing can move.
    fn new(
        skeleton: &'a Skeleton,
        start: &Pose,
        p: &IkProblem,
        trunk: &[usize],
        limbs: &[(&IkTask, JointId, f64)],
    ) -> Option<(Self, Vec<f64>)> {
        let mut unknowns = Unknowns {
            coord: Vec::new(),
            lo: Vec::new(),
            hi: Vec::new(),
        };
        for &k in trunk {
            unknowns.push_joint(skeleton, p.joints[k].id);
        }
        let mut fit_limbs = Vec::new();
        let mut pose = start.clone();
        for &(task, upper, reach) in limbs {
            let TaskTarget::Pose {
                position,
                orientation,
            } = task.target
            else {
                continue;
            };
            if skeleton.joint(upper).rot_slot().is_none() {
                continue;
            }
            let (anchor, offset) = skeleton.point_anchor(task.effector);
            // The start of the limb's lower joints: the two-bone solve that puts the anchor
            // (the wrist) where the target frame has it, `position - orientation · offset`,
            // so that the fit starts with the shoulder-to-wrist distance right.
            let wrist = position - orientation.normalize() * offset;
            let to_wrist = IkTask::position(PointId::Joint(anchor), wrist);
            reseed_limb(skeleton, &mut pose, &to_wrist, upper, None);
            let mut c = Some(anchor);
            while let Some(j) = c.filter(|&j| j != upper) {
                unknowns.push_joint(skeleton, j);
                c = skeleton.joint(j).parent;
            }
            if c != Some(upper) {
                continue;
            }
            fit_limbs.push(Limb {
                effector: task.effector,
                target: DAffine3::from_rotation_translation(orientation.normalize(), position),
                upper,
                reach,
            });
        }
        // The upper rotations are solved in closed form: left out of FK (identity).
        for l in &fit_limbs {
            if let Some(slot) = skeleton.joint(l.upper).rot_slot() {
                pose.rotations_all_mut()[slot] = DQuat::IDENTITY;
            }
        }
        if fit_limbs.is_empty() || unknowns.coord.is_empty() {
            return None;
        }
        let x: Vec<f64> = unknowns
            .coord
            .iter()
            .zip(unknowns.lo.iter().zip(&unknowns.hi))
            .map(|(&c, (&lo, &hi))| pose.coords_all()[c].clamp(lo, hi))
            .collect();
        let fit = Fit {
            skeleton,
            limbs: fit_limbs,
            unknowns,
            pose,
            world: WorldTransforms::new(skeleton),
        };
        Some((fit, x))
    }

    /// The projected Levenberg-Marquardt iteration (module docs) from `x`, within
    /// `max_iterations`: the unknowns reached, the upper rotations there, the iterations
    /// used and the cost (the residuals' squared norm).
    fn solve(
        &mut self,
        mut x: Vec<f64>,
        max_iterations: usize,
    ) -> (Vec<f64>, Vec<DQuat>, usize, f64) {
        let (n, m) = (self.unknowns.coord.len(), 4 * self.limbs.len());
        let mut r = DVector::zeros(m);
        let mut rots = self.residuals(&x, &mut r);
        let mut cost = r.norm_squared();
        let mut lam = 1e-3;
        let mut iterations = 0;
        let mut jac = DMatrix::zeros(m, n);
        let mut rt = DVector::zeros(m);
        while iterations < max_iterations && cost > EXACT * EXACT {
            if iterations >= PATIENCE.0 && cost > PATIENCE.1 * PATIENCE.1 {
                // Too slow to finish within the budget: another start does better.
                break;
            }
            iterations += 1;
            self.jacobian(&mut x, &r, &mut jac);
            let grad = jac.transpose() * &r;
            // The active set: a coordinate on a bound whose descent direction leaves it is
            // held.
            let free: Vec<usize> = (0..n)
                .filter(|&k| {
                    let (lo, hi) = (self.unknowns.lo[k], self.unknowns.hi[k]);
                    !((x[k] <= lo && grad[k] > 0.0) || (x[k] >= hi && grad[k] < 0.0))
                })
                .collect();
            if free.is_empty() {
                break;
            }
            let jf = jac.select_columns(&free);
            let jtj = jf.transpose() * &jf;
            let gf = jf.transpose() * &r;
            let mut improved = false;
            for _ in 0..6 {
                let mut a = jtj.clone();
                for i in 0..free.len() {
                    a[(i, i)] += lam * (jtj[(i, i)] + 1e-9);
                }
                let Some(ch) = a.cholesky() else {
                    lam *= 10.0;
                    continue;
                };
                let delta = ch.solve(&(-&gf));
                let mut trial = x.clone();
                for (i, &k) in free.iter().enumerate() {
                    trial[k] = (x[k] + delta[i]).clamp(self.unknowns.lo[k], self.unknowns.hi[k]);
                }
                let trial_rots = self.residuals(&trial, &mut rt);
                let trial_cost = rt.norm_squared();
                if trial_cost.is_finite() && trial_cost < cost {
                    x = trial;
                    std::mem::swap(&mut r, &mut rt);
                    rots = trial_rots;
                    cost = trial_cost;
                    lam = (lam * 0.3).max(1e-12);
                    improved = true;
                    break;
                }
                lam *= 10.0;
            }
            if !improved {
                break;
            }
        }
        (x, rots, iterations, cost)
    }

    /// The forward-difference Jacobian of the residuals at `x` (whose residuals are `r`)
    /// into `jac`, each step inside the box (backwards on an upper bound); `x` is restored.
    fn jacobian(&mut self, x: &mut [f64], r: &DVector<f64>, jac: &mut DMatrix<f64>) {
        let mut rt = DVector::zeros(r.len());
        for k in 0..x.len() {
            let (lo, hi) = (self.unknowns.lo[k], self.unknowns.hi[k]);
            let h = if x[k] + STEP <= hi { STEP } else { -STEP };
            let keep = x[k];
            x[k] = (keep + h).clamp(lo, hi);
            self.residuals(x, &mut rt);
            x[k] = keep;
            let col = (&rt - r) / h;
            jac.set_column(k, &col);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::IkGoal;
    use crate::skeleton::{JointDef, JointKind, Limit, SkeletonBuilder, SwingTwist};

    /// A waist hinge (the trunk), a free shoulder with a cone and a twist range, a hinge
    /// elbow, a universal wrist and a hand.
    fn arm() -> Skeleton {
        let mut b = SkeletonBuilder::new("arm");
        let root = b.add_root("base", glam::DVec3::ZERO).unwrap();
        let waist = JointDef::new(
            "waist",
            JointKind::Hinge {
                axis: glam::DVec3::Y,
            },
            glam::DVec3::Y,
        )
        .with_limits(vec![Some(Limit::new(-1.0, 1.0))]);
        let waist = b.add_joint(root, waist).unwrap();
        let cone = SwingTwist::cone(2.6).with_twist(-1.5, 1.5);
        let shoulder = JointDef::new("shoulder", JointKind::Free, glam::DVec3::X * 0.2);
        let shoulder = b.add_joint(waist, shoulder.with_swing_twist(cone)).unwrap();
        let elbow = JointDef::new(
            "elbow",
            JointKind::Hinge {
                axis: glam::DVec3::X,
            },
            glam::DVec3::NEG_Y * 0.33,
        )
        .with_limits(vec![Some(Limit::new(-2.6, 0.0))]);
        let elbow = b.add_joint(shoulder, elbow).unwrap();
        let wrist = JointDef::new(
            "wrist",
            JointKind::Universal {
                axis1: glam::DVec3::X,
                axis2: glam::DVec3::Z,
            },
            glam::DVec3::NEG_Y * 0.26,
        )
        .with_limits(vec![
            Some(Limit::new(-1.2, 1.2)),
            Some(Limit::new(-0.5, 0.5)),
        ]);
        let wrist = b.add_joint(elbow, wrist).unwrap();
        b.add_effector(wrist, "hand", glam::DVec3::NEG_Y * 0.09)
            .unwrap();
        b.build().unwrap()
    }

    #[test]
    fn a_pose_target_of_an_in_limit_pose_is_fitted_exactly_inside_the_limits() {
        let s = arm();
        let mut truth = Pose::rest(&s);
        truth
            .set_coords(&s, s.find("waist").unwrap(), &[0.6])
            .unwrap();
        truth
            .set_coords(&s, s.find("elbow").unwrap(), &[-1.1])
            .unwrap();
        truth
            .set_coords(&s, s.find("wrist").unwrap(), &[0.4, -0.2])
            .unwrap();
        let sh = s.find("shoulder").unwrap();
        truth
            .set_rotation(
                &s,
                sh,
                DQuat::from_rotation_z(0.7) * DQuat::from_rotation_y(0.3),
            )
            .unwrap();
        let hand = s.find_point("hand").unwrap();
        let f = WorldTransforms::compute(&s, &truth).point(hand);
        let task = IkTask::pose(hand, f.translation, DQuat::from_mat3(&f.matrix3));
        let mut p = IkProblem::new(&s, &[IkGoal::position(hand, f.translation)]).unwrap();
        let rest = Pose::rest(&s);
        p.load(&rest).unwrap();
        let trunk = [p
            .joints
            .iter()
            .position(|j| j.id == s.find("waist").unwrap())
            .unwrap()];
        let (fit, used, miss) = fit_trunk(&s, &rest, &p, &trunk, &[(&task, sh, 0.68)], 30).unwrap();
        assert!(used <= 30 && miss < EXACT, "{used} {miss}");
        assert!(fit.limit_violations(&s, 1e-9).is_empty());
        let got = WorldTransforms::compute(&s, &fit).point(hand);
        assert!((got.translation - f.translation).length() < 1e-5);
        let angle = DQuat::from_mat3(&got.matrix3).angle_between(DQuat::from_mat3(&f.matrix3));
        assert!(angle < 1e-4, "{angle}");
        // A task without a pose target has nothing to fit.
        let turn = IkTask::position(hand, f.translation);
        assert!(fit_trunk(&s, &rest, &p, &trunk, &[(&turn, sh, 0.68)], 30).is_none());
    }
}

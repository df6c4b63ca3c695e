//! Swing-twist limits of free joints inside the iterative solvers: projection after every
//! step, and the active set (the free-joint counterpart of locking a hinge at its limit).
//!
//! A free joint's step is a local tangent vector `δ` (`q · exp(δ)`). When the joint sits on
//! its cone or at an end of its twist range and the descent direction (or the computed step)
//! points outward, the outward normal `n` of that limit ([`SwingTwist::active_normals`]) is
//! taken out of the joint's three Jacobian columns, `J_j ← J_j (I - n nᵀ)`, and the step is
//! solved again: the step then slides along the limit and the other joints make up for the
//! blocked direction (projected gradient with an active set; Nocedal & Wright, *Numerical
//! Optimization*, §16.7), instead of being cut off by the projection and wasting the
//! iteration.

use glam::DVec3;

use super::problem::IkProblem;
use crate::skeleton::SwingTwist;

impl IkProblem {
    /// [`SwingTwist::active_normals`] of working quaternion `w` under its limits `st`,
    /// remembered with the rotation they were computed for: one step asks for them up to
    /// three times at the same rotation (the active set from the gradient, then after each
    /// solve), and each computation is seven swing-twist decompositions.
    pub(crate) fn limit_normals(&mut self, w: usize, st: &SwingTwist) -> [DVec3; 2] {
        let q = self.rots[w];
        let (at, normals) = self.rot_normals[w];
        if at.to_array().map(f64::to_bits) == q.to_array().map(f64::to_bits) {
            return normals;
        }
        let (split_at, parts) = self.rot_split[w];
        let normals = if split_at.to_array().map(f64::to_bits) == q.to_array().map(f64::to_bits) {
            st.active_normals_of(q, parts)
        } else {
            st.active_normals(q)
        };
        self.rot_normals[w] = (q, normals);
        normals
    }

    /// Moves every limited working quaternion into its swing-twist limits; one left as it
    /// was keeps its decomposition for [`limit_normals`](Self::limit_normals) (after a step,
    /// the next ask is at that rotation).
    pub(crate) fn project_rotations(&mut self) {
        if !self.has_rot_limits {
            return;
        }
        for ((r, lim), split) in self
            .rots
            .iter_mut()
            .zip(&self.rot_limits)
            .zip(&mut self.rot_split)
        {
            if let Some((st, _)) = lim {
                let (q, parts) = st.project_split(*r);
                *r = q;
                if let Some(parts) = parts {
                    *split = (q, parts);
                }
            }
        }
    }

    /// The active swing-twist normals from the gradient `p.grad` (descent direction): a limit
    /// the joint sits on is active when the descent pushes outward. Returns whether any is.
    pub(crate) fn update_rot_active(&mut self) -> bool {
        let mut any = false;
        for w in 0..self.rots.len() {
            self.rot_active[w] = [DVec3::ZERO; 2];
            let Some((st, d0)) = self.rot_limits[w] else {
                continue;
            };
            let g = DVec3::new(self.grad[d0], self.grad[d0 + 1], self.grad[d0 + 2]);
            for n in self.limit_normals(w, &st) {
                if n != DVec3::ZERO && g.dot(n) > 0.0 {
                    any |= add_normal(&mut self.rot_active[w], n);
                }
            }
        }
        any
    }

    /// Adds the limits that the computed step `p.dq` pushes outward to the active set;
    /// returns whether any was added.
    pub(crate) fn lock_outward_rot(&mut self) -> bool {
        let mut any = false;
        for w in 0..self.rots.len() {
            let Some((st, d0)) = self.rot_limits[w] else {
                continue;
            };
            let s = DVec3::new(self.dq[d0], self.dq[d0 + 1], self.dq[d0 + 2]);
            if s == DVec3::ZERO {
                continue;
            }
            for n in self.limit_normals(w, &st) {
                if n != DVec3::ZERO && s.dot(n) > 1e-15 * s.length() {
                    any |= add_normal(&mut self.rot_active[w], n);
                }
            }
        }
        any
    }

    /// `J_j ← J_j (I - Σ n nᵀ)` for every free joint with active normals (orthonormal).
    pub(crate) fn project_active_columns(&mut self) {
        let m = self.rows;
        for w in 0..self.rots.len() {
            let Some((_, d0)) = self.rot_limits[w] else {
                continue;
            };
            let active = self.rot_active[w];
            if active == [DVec3::ZERO; 2] {
                continue;
            }
            for r in 0..m {
                let mut v = DVec3::new(
                    self.jac[d0 * m + r],
                    self.jac[(d0 + 1) * m + r],
                    self.jac[(d0 + 2) * m + r],
                );
                for n in active {
                    v -= n * v.dot(n);
                }
                self.jac[d0 * m + r] = v.x;
                self.jac[(d0 + 1) * m + r] = v.y;
                self.jac[(d0 + 2) * m + r] = v.z;
            }
        }
    }

    /// Whether a limit holds the current pose back: some DOF sits at a limit (a hinge or
    /// slide end, a swing cone, a twist end) that the goals' descent direction pushes
    /// against. Builds the Jacobian and gradient at the current state (after a forward pass
    /// and an evaluation).
    pub(crate) fn held_by_limits(&mut self) -> bool {
        self.locked.fill(false);
        self.jacobian();
        self.gradient();
        let scale = self.grad.iter().fold(0.0f64, |a, g| a.max(g.abs()));
        if !(scale > 0.0) {
            return false;
        }
        // A push below 1e-9 of the largest gradient entry is rounding, not a limit at work.
        let tiny = 1e-9 * scale;
        for d in 0..self.dofs.len() {
            let (dof, x, g) = (self.dofs[d], self.x[d], self.grad[d]);
            if (x <= dof.lo && g < -tiny) || (x >= dof.hi && g > tiny) {
                return true;
            }
        }
        for w in 0..self.rots.len() {
            let Some((st, d0)) = self.rot_limits[w] else {
                continue;
            };
            let g = DVec3::new(self.grad[d0], self.grad[d0 + 1], self.grad[d0 + 2]);
            if self.limit_normals(w, &st).iter().any(|n| g.dot(*n) > tiny) {
                return true;
            }
        }
        false
    }
}

/// Adds the unit normal `n` to the orthonormal pair `set` (Gram-Schmidt); returns whether
/// it added a new direction.
fn add_normal(set: &mut [DVec3; 2], n: DVec3) -> bool {
    let mut v = n;
    for u in set.iter() {
        v -= *u * v.dot(*u);
    }
    let len = v.length();
    if len < 1e-6 {
        return false;
    }
    for slot in set.iter_mut() {
        if *slot == DVec3::ZERO {
            *slot = v / len;
            return true;
        }
    }
    false
}

//! The iteration driver shared by the Jacobian solvers: evaluate, build the Jacobian, let the
//! solver's step rule compute `dq`, bound it, apply it inside the limits, keep the best pose,
//! detect stalls and restart from a random configuration inside the limits (TRAC-IK style,
//! Beeson & Ames 2015), all within one iteration budget.
//!
//! Limits use clamping plus an active set: a DOF at a limit whose step would push it further
//! out gets a zero Jacobian column and the step is recomputed, so the remaining DOF make up
//! for it instead of wasting the iteration.

use std::f64::consts::PI;

use glam::DQuat;

use super::problem::{Eval, IkProblem};
use super::rng::SplitMix64;
use super::{IkError, IkReport, StopReason};
use crate::pose::Pose;

/// Budget and robustness settings common to the iterative solvers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Budget {
    pub(crate) max_iterations: usize,
    pub(crate) restarts: usize,
    pub(crate) stall_iterations: usize,
    pub(crate) max_step: f64,
    pub(crate) seed: u64,
}

impl Budget {
    pub(crate) fn check(&self) -> Result<(), IkError> {
        if self.max_iterations == 0 {
            return Err(IkError::InvalidConfig {
                name: "max_iterations",
                why: "must be at least 1",
            });
        }
        if !(self.max_step > 0.0) || !self.max_step.is_finite() {
            return Err(IkError::InvalidConfig {
                name: "max_step",
                why: "must be a positive finite number",
            });
        }
        if self.stall_iterations == 0 {
            return Err(IkError::InvalidConfig {
                name: "stall_iterations",
                why: "must be at least 1",
            });
        }
        Ok(())
    }
}

/// How one iterative solver turns the Jacobian (`p.jac`, locked columns zeroed) and the error
/// (`p.err`) into a step `p.dq`.
pub(crate) trait StepRule {
    /// Writes `p.dq`; returns `false` if no step could be computed.
    fn step(&mut self, p: &mut IkProblem, eval: &Eval) -> bool;
    /// Called after a restart.
    fn reset(&mut self) {}
}

/// A relative decrease of the cost smaller than this does not count as progress.
const MIN_PROGRESS: f64 = 1e-3;

/// Runs `rule` on `p` from `pose`, writes the best pose found back into `pose`.
pub(crate) fn run<R: StepRule>(
    p: &mut IkProblem,
    pose: &mut Pose,
    budget: &Budget,
    rule: &mut R,
) -> Result<IkReport, IkError> {
    budget.check()?;
    p.load(pose)?;
    p.locked.fill(false);
    let mut ev = p.evaluate();
    let mut best = ev;
    p.save_best();
    let unreachable = p.beyond_reach();
    let mut rng = SplitMix64::new(budget.seed);
    let (mut iterations, mut restarts, mut since) = (0, 0, 0);
    let mut stop = StopReason::MaxIterations;
    let n = p.dofs.len();
    while !best.converged {
        if iterations >= budget.max_iterations || n == 0 {
            stop = if n == 0 {
                StopReason::Stalled
            } else {
                StopReason::MaxIterations
            };
            break;
        }
        iterations += 1;
        p.locked.fill(false);
        p.jacobian();
        p.gradient();
        if p.update_active_set() {
            p.zero_locked_columns();
        }
        let mut moved = rule.step(p, &ev);
        // Active set: lock DOF at a limit that the step pushes outward, and solve again.
        for _ in 0..2 {
            if !moved || !lock_outward(p) {
                break;
            }
            p.zero_locked_columns();
            moved = rule.step(p, &ev);
        }
        let largest = p.dq.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let scale = if largest > budget.max_step {
            budget.max_step / largest
        } else {
            1.0
        };
        if moved && largest.is_finite() {
            p.apply_step(scale);
            p.forward();
            ev = p.evaluate();
        }
        if ev.cost < best.cost {
            if ev.cost < best.cost * (1.0 - MIN_PROGRESS) {
                since = 0;
            } else {
                since += 1;
            }
            best = ev;
            p.save_best();
        } else {
            since += 1;
        }
        if best.converged {
            break;
        }
        let tiny = !moved || !largest.is_finite() || largest * scale < 1e-14;
        if since >= budget.stall_iterations || tiny {
            if restarts < budget.restarts && !unreachable {
                restarts += 1;
                randomize(p, &mut rng);
                p.forward();
                ev = p.evaluate();
                since = 0;
                rule.reset();
                if ev.cost < best.cost {
                    best = ev;
                    p.save_best();
                }
            } else {
                stop = StopReason::Stalled;
                break;
            }
        }
    }
    p.restore_best();
    p.store(pose);
    let stop = if best.converged {
        StopReason::Tolerance
    } else if unreachable {
        StopReason::Unreachable
    } else {
        stop
    };
    Ok(IkReport {
        converged: best.converged,
        iterations,
        restarts,
        position_error: best.max_pos,
        orientation_error: best.max_rot,
        stop,
    })
}

/// Locks every unlocked DOF at a limit whose step points outward; returns whether any was.
fn lock_outward(p: &mut IkProblem) -> bool {
    let mut any = false;
    for d in 0..p.dofs.len() {
        let dof = p.dofs[d];
        if p.locked[d] {
            continue;
        }
        let (x, s) = (p.x[d], p.dq[d]);
        if (x <= dof.lo && s < 0.0) || (x >= dof.hi && s > 0.0) {
            p.locked[d] = true;
            any = true;
        }
    }
    any
}

/// A random configuration inside the limits: uniform on each limited coordinate, uniform in
/// `[-π, π]` (intersected with a one-sided limit) for unlimited angles, unchanged for
/// unlimited slides, and a uniform random rotation for quaternion joints (Shoemake 1992).
pub(crate) fn randomize(p: &mut IkProblem, rng: &mut SplitMix64) {
    for d in 0..p.dofs.len() {
        let dof = p.dofs[d];
        if dof.coord.is_none() {
            continue;
        }
        let (lo, hi) = if dof.lo.is_finite() && dof.hi.is_finite() {
            (dof.lo, dof.hi)
        } else if dof.angular {
            (dof.lo.max(-PI), dof.hi.min(PI))
        } else {
            continue;
        };
        if lo <= hi {
            p.x[d] = rng.uniform(lo, hi).max(dof.lo).min(dof.hi);
        }
    }
    for r in &mut p.rots {
        let (u1, u2, u3) = (rng.next_f64(), rng.next_f64(), rng.next_f64());
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (t2, t3) = (2.0 * PI * u2, 2.0 * PI * u3);
        *r = DQuat::from_xyzw(a * t2.sin(), a * t2.cos(), b * t3.sin(), b * t3.cos()).normalize();
    }
}

/// The driver of the sweep solvers (CCD, FABRIK): `sweep` updates the working state in place
/// (inside the limits) once per iteration; best-pose tracking, stall detection and restarts
/// are as in [`run`].
pub(crate) fn run_sweeps<F: FnMut(&mut IkProblem)>(
    p: &mut IkProblem,
    pose: &mut Pose,
    budget: &Budget,
    mut sweep: F,
) -> Result<IkReport, IkError> {
    budget.check()?;
    p.load(pose)?;
    p.locked.fill(false);
    let mut ev = p.evaluate();
    let mut best = ev;
    p.save_best();
    let unreachable = p.beyond_reach();
    let mut rng = SplitMix64::new(budget.seed);
    let (mut iterations, mut restarts, mut since) = (0, 0, 0);
    let mut stop = StopReason::MaxIterations;
    while !best.converged {
        if iterations >= budget.max_iterations || p.dofs.is_empty() {
            if p.dofs.is_empty() {
                stop = StopReason::Stalled;
            }
            break;
        }
        iterations += 1;
        sweep(p);
        p.forward();
        let before = ev.cost;
        ev = p.evaluate();
        if ev.cost < best.cost {
            if ev.cost < best.cost * (1.0 - MIN_PROGRESS) {
                since = 0;
            } else {
                since += 1;
            }
            best = ev;
            p.save_best();
        } else {
            since += 1;
        }
        if best.converged {
            break;
        }
        if since >= budget.stall_iterations || ev.cost == before {
            if restarts < budget.restarts && !unreachable {
                restarts += 1;
                randomize(p, &mut rng);
                p.forward();
                ev = p.evaluate();
                since = 0;
                if ev.cost < best.cost {
                    best = ev;
                    p.save_best();
                }
            } else {
                stop = StopReason::Stalled;
                break;
            }
        }
    }
    p.restore_best();
    p.store(pose);
    let stop = if best.converged {
        StopReason::Tolerance
    } else if unreachable {
        StopReason::Unreachable
    } else {
        stop
    };
    Ok(IkReport {
        converged: best.converged,
        iterations,
        restarts,
        position_error: best.max_pos,
        orientation_error: best.max_rot,
        stop,
    })
}

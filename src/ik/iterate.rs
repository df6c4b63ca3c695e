//! The iteration driver shared by every iterative solver (one loop, [`drive`]): advance the
//! pose (a Jacobian solver builds the Jacobian, lets its step rule compute `dq`, bounds it and
//! applies it inside the limits; a sweep solver runs its sweep), evaluate, undo a step the
//! rule rejects (Levenberg-Marquardt), keep the best pose, detect stalls and restart from a
//! random configuration inside the limits (TRAC-IK style, Beeson & Ames 2015), all within one
//! iteration budget.
//!
//! Limits use clamping plus an active set: a DOF at a limit whose step would push it further
//! out gets a zero Jacobian column and the step is recomputed, so the remaining DOF make up
//! for it instead of wasting the iteration. A free joint on its swing cone or at a twist end
//! has the limit's outward normal taken out of its columns instead (`ik/limits.rs`).

use std::f64::consts::PI;

use glam::DQuat;

use super::params::DEFAULT_ITERATIONS;
use super::problem::{Eval, IkProblem};
use super::rng::SplitMix64;
use super::{IkError, IkReport, StopReason};
use crate::pose::Pose;

/// The iteration budget and restart settings every iterative solver holds (its
/// `iterations` field), read by `drive`: how many iterations in all, how many random
/// restarts, after how many iterations without progress a solve counts as stalled, and the
/// seed that makes the restarts the same on every run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iterations {
    /// Iteration budget, restarts included (one iteration = one update of the joints; a
    /// sweep for CCD and FABRIK).
    pub max_iterations: usize,
    /// Random restarts inside the limits when a solve stalls.
    pub restarts: usize,
    /// Iterations without 0.1 % progress that count as a stall.
    pub stall_iterations: usize,
    /// Seed of the restarts (deterministic: same seed, same result).
    pub seed: u64,
}

impl Default for Iterations {
    /// [`DEFAULT_ITERATIONS`] iterations, 10 restarts, a stall after 10 iterations
    /// without progress (the sweep solvers' settings; each Jacobian solver sets its own
    /// restarts and stall count).
    fn default() -> Self {
        Self {
            max_iterations: DEFAULT_ITERATIONS,
            restarts: 10,
            stall_iterations: 10,
            seed: 0x5EED,
        }
    }
}

impl Iterations {
    /// The budget of one solve whose steps change no coordinate by more than `max_step`
    /// (radians or metres).
    pub(crate) fn budget(self, max_step: f64) -> Budget {
        Budget {
            iterations: self,
            max_step,
        }
    }
}

/// What [`drive`] runs within: the solver's [`Iterations`] and its step bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Budget {
    pub(crate) iterations: Iterations,
    pub(crate) max_step: f64,
}

impl Budget {
    pub(crate) fn check(&self) -> Result<(), IkError> {
        let it = &self.iterations;
        if it.max_iterations == 0 {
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
        if it.stall_iterations == 0 {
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
    /// Whether the rule sees the slides in reach lengths
    /// ([`IkProblem::slide_columns_in_reach_units`]): its step is then the same at any scale
    /// of the chain. The default; the Jacobian transpose and the task-priority solver's
    /// stacked solve keep metres.
    fn slides_in_reach_units(&self) -> bool {
        true
    }
    /// Whether the problem's orientation rows are weighted by the reach
    /// ([`IkProblem::load_in_reach_units`]); by default as the slides.
    fn orientation_in_reach_units(&self) -> bool {
        self.slides_in_reach_units()
    }
    /// The last step raised the cost: return `true` to have it undone and the iteration
    /// retried from the previous pose (a Levenberg-Marquardt rule raises its damping here).
    /// The default keeps every step.
    fn reject(&mut self) -> bool {
        false
    }
    /// The last step lowered the cost.
    fn accept(&mut self) {}
    /// Called after a restart.
    fn reset(&mut self) {}
}

/// One iteration of a solver: moves the working state of `p` once, inside the limits,
/// without the forward pass (the driver runs it).
trait Iteration {
    /// Returns the largest coordinate change made (radians or metres), `None` if nothing
    /// could move.
    fn advance(&mut self, p: &mut IkProblem, eval: &Eval) -> Option<f64>;
    /// See [`StepRule::reject`].
    fn reject(&mut self) -> bool {
        false
    }
    /// See [`StepRule::accept`].
    fn accept(&mut self) {}
    /// Called after a restart.
    fn reset(&mut self) {}
    /// Whether the problem's orientation rows are weighted in reach lengths
    /// ([`IkProblem::load_in_reach_units`]); the sweeps keep radians.
    fn reach_units(&self) -> bool {
        false
    }
}

/// A Jacobian solver's iteration: Jacobian, active set, the rule's step, bounded by
/// `max_step`, applied inside the limits.
struct JacobianStep<'a, R: StepRule> {
    rule: &'a mut R,
    max_step: f64,
}

impl<R: StepRule> Iteration for JacobianStep<'_, R> {
    fn advance(&mut self, p: &mut IkProblem, eval: &Eval) -> Option<f64> {
        p.locked.fill(false);
        p.jacobian();
        p.gradient();
        let reach_units = self.rule.slides_in_reach_units();
        if reach_units {
            p.slide_columns_in_reach_units();
        }
        if p.update_active_set() {
            p.zero_locked_columns();
        }
        let mut moved = self.rule.step(p, eval);
        // Active set: lock DOF at a limit that the step pushes outward, and solve again.
        for _ in 0..2 {
            if !moved || !lock_outward(p) {
                break;
            }
            p.zero_locked_columns();
            moved = self.rule.step(p, eval);
        }
        if reach_units {
            p.slide_steps_to_metres();
        }
        let largest = step_size(p, reach_units);
        if !moved || !largest.is_finite() {
            return None;
        }
        let scale = if largest > self.max_step {
            self.max_step / largest
        } else {
            1.0
        };
        p.apply_step(scale);
        Some(largest * scale)
    }

    fn reject(&mut self) -> bool {
        self.rule.reject()
    }

    fn accept(&mut self) {
        self.rule.accept();
    }

    fn reset(&mut self) {
        self.rule.reset();
    }

    fn reach_units(&self) -> bool {
        self.rule.orientation_in_reach_units()
    }
}

/// The size of the step `p.dq` that `max_step` bounds: the largest change of an angle
/// (radians), or, for a rule that works in reach lengths (`reach_units`), of a slide in
/// units of the problem's length scale (its reach, `L`), so that a slide may move as far in
/// one iteration as a rotation of `max_step` swings a point at the reach (`max_step · L`
/// metres, the task-priority solver's bound on a position error). A bound in plain metres
/// stalls a chain metres long whose slides span tens of metres, and lets a millimetre
/// chain's slides jump past their whole range. Other rules bound a slide in metres.
fn step_size(p: &IkProblem, reach_units: bool) -> f64 {
    let per_metre = if reach_units {
        1.0 / p.length_scale
    } else {
        1.0
    };
    p.dq.iter().zip(&p.dofs).fold(0.0f64, |a, (v, dof)| {
        a.max(if dof.angular {
            v.abs()
        } else {
            v.abs() * per_metre
        })
    })
}

/// A sweep solver's iteration (CCD, FABRIK): the sweep updates the state in place.
struct Sweep<F: FnMut(&mut IkProblem)>(F);

impl<F: FnMut(&mut IkProblem)> Iteration for Sweep<F> {
    fn advance(&mut self, p: &mut IkProblem, _eval: &Eval) -> Option<f64> {
        // The driver saved the state before the sweep in `prev_*`.
        (self.0)(p);
        let rot = p
            .rots
            .iter()
            .zip(&p.prev_rots)
            .fold(0.0f64, |a, (r, r0)| a.max(r0.angle_between(*r)));
        let largest =
            p.x.iter()
                .zip(&p.prev_x)
                .fold(rot, |a, (x, x0)| a.max((x - x0).abs()));
        Some(largest)
    }
}

/// A relative decrease of the cost smaller than this does not count as progress.
const MIN_PROGRESS: f64 = 1e-3;

/// Runs the Jacobian solver `rule` on `p` from `pose`, writes the best pose found back into
/// `pose`.
pub(crate) fn run<R: StepRule>(
    p: &mut IkProblem,
    pose: &mut Pose,
    budget: &Budget,
    rule: &mut R,
) -> Result<IkReport, IkError> {
    let mut it = JacobianStep {
        rule,
        max_step: budget.max_step,
    };
    drive(p, pose, budget, &mut it)
}

/// Runs a sweep solver (CCD, FABRIK): `sweep` updates the working state in place (inside the
/// limits) once per iteration; the rest is as in [`run`].
pub(crate) fn run_sweeps<F: FnMut(&mut IkProblem)>(
    p: &mut IkProblem,
    pose: &mut Pose,
    budget: &Budget,
    sweep: F,
) -> Result<IkReport, IkError> {
    drive(p, pose, budget, &mut Sweep(sweep))
}

/// The one iteration loop of every iterative solver: advance, evaluate, undo a step the
/// solver rejects, keep the best pose, detect stalls (progress is measured on the cost above
/// its lower bound, so that an unreachable target's irreducible error does not hide it) and
/// restart inside the limits, all within one iteration budget. A target out of reach ends as
/// soon as the pose is within tolerance of the error's lower bound; otherwise (a bound the
/// chain cannot attain, or a local minimum against the limits) it restarts like any stalled
/// solve and ends when the restarts or the budget run out, with the best pose found.
fn drive<I: Iteration>(
    p: &mut IkProblem,
    pose: &mut Pose,
    budget: &Budget,
    it: &mut I,
) -> Result<IkReport, IkError> {
    budget.check()?;
    let allowed = &budget.iterations;
    p.load_in_reach_units(pose, it.reach_units())?;
    p.locked.fill(false);
    let mut ev = p.evaluate();
    let mut best = ev;
    p.save_best();
    let unreachable = p.beyond_reach();
    let floor = p.cost_floor();
    let mut rng = SplitMix64::new(allowed.seed);
    let (mut iterations, mut restarts, mut since) = (0, 0, 0);
    let mut stop = StopReason::MaxIterations;
    let n = p.dofs.len();
    while !best.at_floor {
        if n == 0 {
            stop = StopReason::Stalled;
            break;
        }
        if iterations >= allowed.max_iterations {
            stop = StopReason::MaxIterations;
            break;
        }
        if iterations.is_multiple_of(super::CHECK_EVERY) && p.cancel.is_cancelled() {
            stop = StopReason::Cancelled;
            break;
        }
        iterations += 1;
        let moved = step(p, it, &mut ev);
        if keep_best(p, ev, &mut best, floor) {
            since = 0;
        } else {
            since += 1;
        }
        if best.at_floor {
            break;
        }
        let tiny = moved.is_none_or(|s| s < 1e-14);
        if since >= allowed.stall_iterations || tiny {
            if restarts < allowed.restarts {
                restarts += 1;
                randomize(p, &mut rng);
                p.forward();
                ev = p.evaluate();
                since = 0;
                it.reset();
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
    // Whether the limits hold the answer back (only asked of a solve that missed a goal).
    let limited = !best.converged && {
        p.forward();
        p.evaluate();
        p.held_by_limits()
    };
    Ok(IkReport {
        converged: best.converged,
        iterations,
        restarts,
        position_error: best.max_pos,
        orientation_error: best.max_rot,
        stop: reported_stop(best.converged, stop, unreachable, iterations),
        limited,
    })
}

/// One iteration's step: advance, evaluate, and undo the step when it raised the cost and
/// the solver rejects it (Levenberg-Marquardt); `ev` becomes the evaluation of the pose
/// kept. Returns the step's size (`None`: nothing moved).
fn step<I: Iteration>(p: &mut IkProblem, it: &mut I, ev: &mut Eval) -> Option<f64> {
    p.save_prev();
    let moved = it.advance(p, ev);
    if moved.is_some() {
        p.forward();
        let next = p.evaluate();
        if next.cost > ev.cost && it.reject() {
            p.restore_prev();
            p.forward();
            *ev = p.evaluate();
        } else {
            if next.cost < ev.cost {
                it.accept();
            }
            *ev = next;
        }
    }
    moved
}

/// Keeps `ev` as the best pose when it is better; returns whether it is progress, a cut of
/// at least [`MIN_PROGRESS`] of the cost above its lower bound `floor` (anything else counts
/// towards a stall).
fn keep_best(p: &mut IkProblem, ev: Eval, best: &mut Eval, floor: f64) -> bool {
    if ev.cost < best.cost {
        let progress = ev.cost - floor < (best.cost - floor) * (1.0 - MIN_PROGRESS);
        *best = ev;
        p.save_best();
        progress
    } else {
        false
    }
}

/// The stop reason reported: reaching the goals comes first, then a cancel, then a target
/// out of reach; a solve that ran no iteration (every unmet goal has weight 0) stalled, as
/// no iteration ran out.
fn reported_stop(
    converged: bool,
    stop: StopReason,
    unreachable: bool,
    iterations: usize,
) -> StopReason {
    if converged {
        StopReason::Tolerance
    } else if stop == StopReason::Cancelled {
        stop
    } else if unreachable {
        StopReason::Unreachable
    } else if iterations == 0 {
        StopReason::Stalled
    } else {
        stop
    }
}

/// Locks every unlocked DOF at a limit whose step points outward; returns whether any was.
pub(crate) fn lock_outward(p: &mut IkProblem) -> bool {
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
    if p.has_rot_limits {
        any |= p.lock_outward_rot();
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
    for (r, lim) in p.rots.iter_mut().zip(&p.rot_limits) {
        let (u1, u2, u3) = (rng.next_f64(), rng.next_f64(), rng.next_f64());
        if let Some((st, _)) = lim {
            // Uniform over the limits' own parameters, so that every restart starts inside.
            *r = st.sample([u1, u2, u3]);
            continue;
        }
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (t2, t3) = (2.0 * PI * u2, 2.0 * PI * u3);
        *r = DQuat::from_xyzw(a * t2.sin(), a * t2.cos(), b * t3.sin(), b * t3.cos()).normalize();
    }
}

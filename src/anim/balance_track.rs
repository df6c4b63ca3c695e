//! Balance along time: [`BalanceTrack`] (`balance over l_sole, r_sole during 1s..3s`) keeps
//! the centre of mass's ground projection inside the support polygon of chosen points (or
//! above a point) on every frame of its range, and [`BalancePass`] does it in the bake, run by
//! the frame solver [`Balanced`] after each frame's solve.
//!
//! # Where it sits in a frame
//! The baker first solves the frame's pins and goals (the frame solver, [`super::bake`]);
//! the pass then measures the CoM. Inside the support (within the track's tolerance) the
//! frame is left alone: balance is an inequality, inactive where it already holds. Outside,
//! the frame is solved again by the task-priority solver ([`PrioritySolver`], Siciliano &
//! Slotine 1991) with the frame's goals and pins at level 0, each support point held where
//! the first solve put it (a foot that carries the body does not slide to balance it), and
//! the balance one level below ([`BalanceTask`]), so it only uses the motion that leaves
//! the pins where they are. The result is kept only when no level-0 goal ends farther from
//! its target than it was (or than [`HOLD_SLACK`]) and the CoM came closer to the support;
//! otherwise the first solve's frame stays and the metrics say how far outside it is.
//! The solver runs without random restarts: a restart may land in another pose family,
//! and neighbouring frames must not jump between families.
//!
//! # Blend ramps (`blend T`)
//! Without a blend the correction switches on at the range's start: when the CoM is outside
//! the support there, the frame before the range is the pins-only pose and the frame at the
//! start the balanced one, and every joint pops. With `blend T` the correction is faded in
//! over `[start, start + T]` and out over `[end - T, end]`, a displacement map as the pins'
//! ramps are (Bruderlin and Williams, "Motion signal processing", SIGGRAPH 1995): each frame
//! of a ramp is `q_pins(t) + w(t) (q_balanced(t) - q_pins(t))` (coordinates interpolated,
//! rotations slerped), with the smoothstep `w` of [`super::IkTrack::blend_weight`], so the
//! pose leaves the pins-only motion with zero velocity at the edge.
//!
//! Pins put their ramps outside their range, using the correction at the edge; balance puts
//! them inside it, using each frame's own correction. The baker runs forward in time, and a
//! pin's correction at its start is known before that frame is solved (it is the animated
//! position there), while balance's is only known once the frame at the start has been
//! solved and balanced. The cost: the balance holds fully on `[start + T, end - T]` only;
//! the metrics ([`BalanceDrift`]) measure that part. The joint-space mix holds the pins to
//! first order only (both ends hold them; the mix moves a pin by the curvature of the path
//! between them), so a ramp frame's pins and goals are solved again from the mixed pose,
//! without the balance, before the kept-or-refused test above.

use super::AnimError;
use super::frame_solver::{FrameGoal, FrameReport, FrameSolver, SolvedFrame};
use crate::fk::{WorldTransforms, forward};
use crate::ik::balance::{BalanceTask, MassModel, Support, support};
use crate::ik::{IkTask, PrioritySolver, TaskTarget};
use crate::pose::Pose;
use crate::skeleton::{JointId, PointId, Skeleton};

/// How far the balance solve may leave a level-0 goal from its target before its frame is
/// refused (m), when the goal was closer than that before: a tenth of
/// [`super::GOAL_MISS_TOLERANCE`], so a pin that held still counts as held.
pub const HOLD_SLACK: f64 = super::GOAL_MISS_TOLERANCE / 10.0;

/// Default largest distance of the CoM's ground projection from the support that counts as
/// inside (m): the balance task's own default ([`BalanceTask::new`]).
pub const DEFAULT_BALANCE_TOLERANCE: f64 = 1e-4;

/// A balance goal over a time range `[start, end]` (s) of a clip.
///
/// # Invariants
/// `start < end`, both finite (the language's rule for a range: not empty); `tolerance > 0` and finite; a polygon support has at least
/// one point of the skeleton, a point support is finite.
#[derive(Debug, Clone, PartialEq)]
pub struct BalanceTrack {
    support: Support,
    start: f64,
    end: f64,
    tolerance: f64,
    blend: f64,
}

impl BalanceTrack {
    /// Balance over `support` on `[start, end]` (s), inside when the distance is at most
    /// `tolerance` (m; `None`: [`DEFAULT_BALANCE_TOLERANCE`]).
    ///
    /// # Errors
    /// [`AnimError::BadBalanceTrack`] for a non-finite, reversed or empty range, a tolerance that is
    /// not positive and finite, an empty polygon, a point outside `skeleton` or a
    /// non-finite support point.
    pub fn new(
        skeleton: &Skeleton,
        start: f64,
        end: f64,
        support: Support,
        tolerance: Option<f64>,
    ) -> Result<Self, AnimError> {
        let tolerance = tolerance.unwrap_or(DEFAULT_BALANCE_TOLERANCE);
        let bad = |why| Err(AnimError::BadBalanceTrack { start, end, why });
        if !(start.is_finite() && end.is_finite() && start < end) {
            return bad("the range needs finite times with start < end");
        }
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return bad("the tolerance must be a positive finite number of metres");
        }
        match &support {
            Support::Point(p) if !p.is_finite() => return bad("the support point is not finite"),
            Support::Polygon(v) if v.is_empty() => {
                return bad("a support polygon needs at least one point");
            }
            Support::Polygon(v) if !v.iter().all(|&p| known(skeleton, p)) => {
                return bad("a support point is not in the skeleton");
            }
            _ => {}
        }
        Ok(Self {
            support,
            start,
            end,
            tolerance,
            blend: 0.0,
        })
    }

    /// The same track with ramps of `blend` (s) inside each edge of its range (module docs).
    ///
    /// # Errors
    /// [`AnimError::BadBalanceTrack`] if `blend` is negative or not finite, or longer than
    /// half the range (both ramps lie inside it).
    pub fn with_blend(mut self, blend: f64) -> Result<Self, AnimError> {
        let bad = |why| {
            Err(AnimError::BadBalanceTrack {
                start: self.start,
                end: self.end,
                why,
            })
        };
        if !(blend.is_finite() && blend >= 0.0) {
            return bad("the blend must be a finite number of seconds, 0 or more");
        }
        if 2.0 * blend > self.end - self.start {
            return bad("the blend is longer than half the range: both ramps must fit in it");
        }
        self.blend = blend;
        Ok(self)
    }

    /// The ramp length (s; 0: none).
    #[must_use]
    pub fn blend(&self) -> f64 {
        self.blend
    }

    /// How much of the balance correction the frame at `t` (s) gets, in `[0, 1]`: 0 outside
    /// the range, the smoothstep ramps of length `blend` inside its edges, 1 between them (a
    /// blend of half the range reaches 1 at its middle only). In a clip
    /// looping with `period`, the largest over `t` and `t` one period earlier or later.
    #[must_use]
    pub fn weight_at(&self, t: f64, period: f64) -> f64 {
        let w = |t: f64| {
            if !(self.start..=self.end).contains(&t) {
                return 0.0;
            }
            if self.blend <= 0.0 {
                return 1.0;
            }
            let s = ((t - self.start).min(self.end - t) / self.blend).clamp(0.0, 1.0);
            s * s * (3.0 - 2.0 * s)
        };
        if period.is_finite() && period > 0.0 {
            w(t).max(w(t - period)).max(w(t + period))
        } else {
            w(t)
        }
    }

    /// Whether `t` is where the balance holds fully: in the range, off its ramps.
    fn fully_at(&self, t: f64, period: f64) -> bool {
        self.weight_at(t, period) >= 1.0
    }

    /// The range `[start, end]` (s).
    #[must_use]
    pub fn range(&self) -> [f64; 2] {
        [self.start, self.end]
    }

    /// Whether this track's range and `other`'s share more than an edge: two balances may
    /// not hold at once (the later one's solve would undo the earlier one's).
    #[must_use]
    pub fn overlaps(&self, other: &Self) -> bool {
        self.start < other.end && other.start < self.end
    }

    /// The support.
    #[must_use]
    pub fn support(&self) -> &Support {
        &self.support
    }

    /// Largest distance from the support that counts as inside (m).
    #[must_use]
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Whether `t` (s) lies in the range, or, in a clip looping with `period` (s; not finite
    /// = no loop), in the same range one period earlier or later.
    #[must_use]
    pub fn holds_at(&self, t: f64, period: f64) -> bool {
        let inside = |t: f64| (self.start..=self.end).contains(&t);
        inside(t)
            || (period.is_finite() && period > 0.0 && (inside(t - period) || inside(t + period)))
    }

    /// The distance of the CoM's ground projection from the support in the pose `world`
    /// holds (m; 0 inside the polygon).
    #[must_use]
    pub fn distance(&self, masses: &MassModel, world: &WorldTransforms) -> f64 {
        let com = support::ground(masses.com(world));
        match &self.support {
            Support::Point(p) => (com - support::ground(*p)).length(),
            Support::Polygon(points) => {
                let ground: Vec<_> = points
                    .iter()
                    .map(|&p| support::ground(world.position(p)))
                    .collect();
                support::distance(&support::convex_hull(&ground), com)
            }
        }
    }
}

fn known(skeleton: &Skeleton, p: PointId) -> bool {
    match p {
        PointId::Joint(j) => j.index() < skeleton.len(),
        PointId::Effector(e) => e.index() < skeleton.effectors().len(),
    }
}

/// How well a balance track held, measured on the baked frames of its range.
#[derive(Debug, Clone, PartialEq)]
pub struct BalanceDrift {
    /// Index of the track in the pass's list.
    pub track: usize,
    /// The support as written: the points' names, or `(x, y, z)` for a point.
    pub support: Vec<String>,
    /// The part of the track's range measured (s): `[start, end]`, or without its blend
    /// ramps `[start + blend, end - blend]` (empty, start > end, when the ramps meet).
    pub range: [f64; 2],
    /// The track's tolerance (m).
    pub tolerance: f64,
    /// Frames measured (those inside the range).
    pub frames: usize,
    /// Largest distance of the CoM's ground projection from the support (m).
    pub distance_max: f64,
    /// Time of the frame with the largest distance (s); the measured part's start without
    /// frames.
    pub worst_time: f64,
    /// Frames where the distance exceeds the tolerance.
    pub frames_outside: usize,
    /// The largest distance on the frames as the pins and goals left them, before the
    /// balance solve (m): what the balance corrected.
    pub distance_max_without: f64,
    /// Frames the balance solve changed.
    pub frames_balanced: usize,
}

/// The bake's balance step ([`Balanced`] runs it): see the module docs.
#[derive(Debug, Clone)]
pub struct BalancePass {
    masses: MassModel,
    tracks: Vec<BalanceTrack>,
    tasks: Vec<BalanceTask>,
    solver: PrioritySolver,
    drift: Vec<BalanceDrift>,
    trial: Option<(Pose, WorldTransforms)>,
}

impl BalancePass {
    /// The pass of `tracks` on `skeleton` with the segment masses `masses`.
    #[must_use]
    pub fn new(skeleton: &Skeleton, masses: MassModel, tracks: Vec<BalanceTrack>) -> Self {
        let tasks = tracks
            .iter()
            .map(|t| {
                let mut task = BalanceTask::new(masses.clone(), t.support.clone()).with_priority(1);
                task.tolerance = t.tolerance;
                task
            })
            .collect();
        let drift = tracks
            .iter()
            .enumerate()
            .map(|(k, t)| BalanceDrift {
                track: k,
                support: support_names(skeleton, &t.support),
                range: [t.start + t.blend, t.end - t.blend],
                tolerance: t.tolerance,
                frames: 0,
                distance_max: 0.0,
                worst_time: t.start + t.blend,
                frames_outside: 0,
                distance_max_without: 0.0,
                frames_balanced: 0,
            })
            .collect();
        Self {
            masses,
            tracks,
            tasks,
            solver: PrioritySolver {
                restarts: 0,
                ..PrioritySolver::default()
            },
            drift,
            trial: None,
        }
    }

    /// What each track achieved, in track order.
    #[must_use]
    pub fn into_drift(self) -> Vec<BalanceDrift> {
        self.drift
    }

    /// Solves the frame `pose` again with `goals` and the holds at level 0 and track `k`'s
    /// balance at level 1; keeps the result as the module docs say. Returns whether it did.
    ///
    /// # Errors
    /// The solver's refusal of the tasks (invalid input).
    fn rebalance(
        &mut self,
        skeleton: &Skeleton,
        k: usize,
        pose: &mut Pose,
        goals: &[FrameGoal],
        world: &mut WorldTransforms,
        weight: f64,
    ) -> Result<bool, crate::ik::IkError> {
        let before = self.tracks[k].distance(&self.masses, world);
        let mut tasks: Vec<IkTask> = goals.iter().map(goal_task).collect();
        if let Support::Polygon(points) = &self.tracks[k].support {
            for &p in points {
                if !goals.iter().any(|g| g.effector == p) {
                    tasks.push(IkTask::position(p, world.position(p)));
                }
            }
        }
        let miss = |w: &WorldTransforms| {
            tasks
                .iter()
                .filter_map(|task| match task.target {
                    TaskTarget::Position(p) | TaskTarget::Pose { position: p, .. } => {
                        Some(w.position(task.effector).distance(p))
                    }
                    _ => None,
                })
                .fold(0.0_f64, f64::max)
        };
        let miss_before = miss(world);
        let (trial, trial_world) = self
            .trial
            .get_or_insert_with(|| (pose.clone(), WorldTransforms::new(skeleton)));
        trial.clone_from(pose);
        self.solver
            .solve_balanced(skeleton, trial, &tasks, &self.tasks[k])?;
        if weight < 1.0 {
            // On a ramp: the correction faded, then the pins and goals solved again from
            // there (the joint-space mix holds them only to first order).
            mix(trial, pose, weight);
            self.solver.solve(skeleton, trial, &tasks)?;
        }
        forward(skeleton, trial, trial_world);
        let after = self.tracks[k].distance(&self.masses, trial_world);
        let kept = after < before && miss(trial_world) <= miss_before.max(HOLD_SLACK);
        if kept {
            pose.clone_from(trial);
            world.clone_from(trial_world);
        }
        Ok(kept)
    }
}

/// `to` moved back toward `from` so that it is `from + w (to - from)`: coordinates
/// interpolated, rotations slerped along the shorter arc (the module's blend ramps).
fn mix(to: &mut Pose, from: &Pose, w: f64) {
    for (b, &a) in to.coords_all_mut().iter_mut().zip(from.coords_all()) {
        *b = a + w * (*b - a);
    }
    for (b, &a) in to.rotations_all_mut().iter_mut().zip(from.rotations_all()) {
        *b = a.slerp(*b, w).normalize();
    }
}

/// A frame goal as a level-0 task: its target, with its orientation, weight, tolerance and
/// chain.
fn goal_task(g: &FrameGoal) -> IkTask {
    let target = match g.settings.orient {
        Some(orientation) => TaskTarget::Pose {
            position: g.target_world,
            orientation,
        },
        None => TaskTarget::Position(g.target_world),
    };
    let mut task = IkTask::new(g.effector, target);
    task.terms = g.terms();
    task
}

/// The support as written: point names, or the point's coordinates.
fn support_names(skeleton: &Skeleton, s: &Support) -> Vec<String> {
    match s {
        Support::Point(p) => vec![format!("({}, {}, {})", p.x, p.y, p.z)],
        Support::Polygon(points) => points
            .iter()
            .map(|&p| super::ik_track::point_name(skeleton, p))
            .collect(),
    }
}

impl BalancePass {
    /// The step on one frame: each track that holds at its time rebalances it if needed,
    /// then each is measured on the frame as it is left.
    ///
    /// # Errors
    /// [`AnimError::Solver`] when the solver refuses the tasks.
    pub fn run(&mut self, frame: &mut SolvedFrame<'_>) -> Result<(), AnimError> {
        let (t, period) = (frame.t, frame.period);
        for k in 0..self.tracks.len() {
            let weight = self.tracks[k].weight_at(t, period);
            if weight <= 0.0 {
                continue;
            }
            let before = self.tracks[k].distance(&self.masses, frame.world);
            if weight >= 1.0 {
                let d = &mut self.drift[k];
                d.distance_max_without = d.distance_max_without.max(before);
            }
            if before <= self.tracks[k].tolerance {
                continue;
            }
            let kept = self
                .rebalance(
                    frame.skeleton,
                    k,
                    frame.pose,
                    frame.goals,
                    frame.world,
                    weight,
                )
                .map_err(|e| AnimError::Solver {
                    time: t,
                    message: e.to_string(),
                })?;
            self.drift[k].frames_balanced += usize::from(kept);
        }
        // Measured once every track has run: on the frame as it is baked, where the
        // balance holds fully (off the ramps).
        for (track, d) in self.tracks.iter().zip(&mut self.drift) {
            if !track.fully_at(t, period) {
                continue;
            }
            let dist = track.distance(&self.masses, frame.world);
            d.frames += 1;
            if dist > d.distance_max {
                d.distance_max = dist;
                d.worst_time = t;
            }
            d.frames_outside += usize::from(dist > track.tolerance);
        }
        Ok(())
    }
}

/// A frame solver with a balance step: `solver` solves each frame's goals, then `pass` (if
/// any) keeps the centre of mass over the support ([`FrameSolver::after_solve`]).
#[derive(Debug, Clone)]
pub struct Balanced<S> {
    /// The frame solver of the goals and pins.
    pub solver: S,
    /// The balance step (`None`: the solver alone).
    pub pass: Option<BalancePass>,
}

impl<S: FrameSolver> FrameSolver for Balanced<S> {
    type Error = S::Error;

    fn solve_frame(
        &mut self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        goals: &[FrameGoal],
    ) -> Result<FrameReport, Self::Error> {
        self.solver.solve_frame(skeleton, pose, goals)
    }

    fn solved_transforms(&self) -> Option<(&WorldTransforms, &[JointId])> {
        self.solver.solved_transforms()
    }

    fn after_solve(&mut self, frame: &mut SolvedFrame<'_>) -> Result<(), AnimError> {
        self.solver.after_solve(frame)?;
        match &mut self.pass {
            Some(pass) => pass.run(frame),
            None => Ok(()),
        }
    }

    fn after_solve_reads_world(&self) -> bool {
        // The balance step measures the centre of mass: every segment's transform.
        self.pass.is_some() || self.solver.after_solve_reads_world()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn bad_tracks_are_refused() {
        let mut b = crate::skeleton::SkeletonBuilder::new("t");
        b.add_root("base", DVec3::ZERO).unwrap();
        let s = b.build().unwrap();
        let p = Support::Point(DVec3::ZERO);
        assert!(BalanceTrack::new(&s, 0.0, 1.0, p.clone(), None).is_ok());
        assert!(BalanceTrack::new(&s, 1.0, 0.0, p.clone(), None).is_err());
        assert!(BalanceTrack::new(&s, 1.0, 1.0, p.clone(), None).is_err());
        let t = BalanceTrack::new(&s, 0.0, 1.0, p.clone(), None).unwrap();
        assert!(t.clone().with_blend(0.5).is_ok() && t.clone().with_blend(0.6).is_err());
        assert!(t.clone().with_blend(-0.1).is_err());
        let later = BalanceTrack::new(&s, 1.0, 2.0, p.clone(), None).unwrap();
        let inside = BalanceTrack::new(&s, 0.5, 0.7, p.clone(), None).unwrap();
        assert!(!t.overlaps(&later) && t.overlaps(&inside) && inside.overlaps(&t));
        assert!(BalanceTrack::new(&s, f64::NAN, 1.0, p.clone(), None).is_err());
        assert!(BalanceTrack::new(&s, 0.0, 1.0, p, Some(0.0)).is_err());
        assert!(BalanceTrack::new(&s, 0.0, 1.0, Support::Polygon(vec![]), None).is_err());
        assert!(BalanceTrack::new(&s, 0.0, 1.0, Support::Point(DVec3::NAN), None).is_err());
        let outside = Support::Polygon(vec![PointId::Effector(
            crate::skeleton::EffectorId::from_index(99),
        )]);
        assert!(BalanceTrack::new(&s, 0.0, 1.0, outside, None).is_err());
        // A loop brings the range back one period later.
        let t = BalanceTrack::new(&s, 0.0, 0.2, Support::Point(DVec3::ZERO), None).unwrap();
        assert!(t.holds_at(1.1, 1.0) && !t.holds_at(1.1, f64::NAN) && !t.holds_at(0.5, 1.0));
    }
}

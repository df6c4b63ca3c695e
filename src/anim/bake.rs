//! Baking: sample a [`Clip`] at a frame rate, solving [`IkTrack`]s per frame, and
//! measure what the goals achieved.

use glam::DVec3;

use super::frame_solver::{FrameGoal, FrameReport, FrameSolver, SolvedFrame};
use super::ik_track::{Ramp, point_name};
use super::{AnimError, Clip, Extrapolation, FrameTimes, IkTrack, PositionDls};
use crate::fk::{
    WorldTransforms, forward, forward_changed_reusing, forward_changed_reusing_on, forward_joints,
};
use crate::ik::Cancel;
pub use crate::pose::GIMBAL_WARNING_TOLERANCE;
use crate::pose::{Pose, gimbal_near_lock};
use crate::skeleton::{JointId, PointId, Skeleton};

/// A goal counts as missed at a frame of its declared range when its effector is farther
/// than this from the target there (m): a tenth of a millimetre, far above what the frame
/// solver leaves on a reachable goal (1e-6 m) and below anything a viewer sees.
pub const GOAL_MISS_TOLERANCE: f64 = 1e-4;

/// What a track's metric ([`PinDrift`], [`GoalError`]) was measured over: the track, its
/// point and its declared range (where its weight is 1, [`IkTrack`]), the same for pins and
/// goals so the reports and the model read it in one place.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredRange {
    /// Index of the track in the bake's track list.
    pub track: usize,
    /// The pinned point or the goal's point.
    pub effector: PointId,
    /// Its name.
    pub effector_name: String,
    /// The track's declared range `[start, end]` (s): the range measured.
    pub range: [f64; 2],
    /// Blend time of the ramps outside the range (s): the larger of blend-in and out.
    pub blend: f64,
    /// Frames measured (those inside the declared range).
    pub frames: usize,
}

/// How well a pin held: drift of the effector from its pinned position over the
/// pin's declared range (where its weight is 1, [`IkTrack`]), measured on the baked
/// frames themselves, with and without IK.
#[derive(Debug, Clone, PartialEq)]
pub struct PinDrift {
    /// The track and the range measured.
    pub measured: MeasuredRange,
    /// Largest distance from the pinned position with the pin solved (m).
    pub drift_max: f64,
    /// The same in the interpolated pose, the pin switched off (m).
    pub drift_max_without: f64,
}

/// The worst position error of a (non-pin) IK track over its declared range, measured on
/// the baked frames.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalError {
    /// The track and the range measured.
    pub measured: MeasuredRange,
    /// Largest distance from the target (m).
    pub error_max: f64,
    /// Time of the frame with the largest distance (s); the range's start without frames.
    pub worst_time: f64,
    /// Frames of the range where the distance exceeds [`GOAL_MISS_TOLERANCE`].
    pub frames_missed: usize,
}

/// Totals of the per-frame solves.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveStats {
    /// Frames with at least one active goal (each solved once).
    pub frames_solved: usize,
    /// Iterations over all solves.
    pub iterations_total: usize,
    /// Most iterations of one solve.
    pub iterations_max: usize,
    /// Solves that ended with `converged = false`.
    pub unconverged_frames: usize,
}

/// A gimbal joint that came within [`GIMBAL_WARNING_TOLERANCE`] of lock in a
/// baked frame.
#[derive(Debug, Clone, PartialEq)]
pub struct GimbalWarning {
    /// The joint.
    pub joint: JointId,
    /// Its name.
    pub joint_name: String,
    /// The first frame time near lock (s).
    pub first_time: f64,
    /// The smallest distance from lock over the bake (rad).
    pub min_distance: f64,
}

/// Everything measured during a bake.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BakeMetrics {
    /// One entry per pin track, in track order.
    pub pins: Vec<PinDrift>,
    /// One entry per non-pin track, in track order.
    pub goals: Vec<GoalError>,
    /// Solver totals.
    pub solves: SolveStats,
    /// Gimbal joints near lock, one entry per joint.
    pub gimbal_warnings: Vec<GimbalWarning>,
}

/// A baked animation: one pose per frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Baked {
    /// Frames per second.
    pub fps: f64,
    /// Frame times (s): `start + k / fps`, the clip's last key always included.
    pub times: Vec<f64>,
    /// One pose per frame.
    pub frames: Vec<Pose>,
    /// What the goals achieved.
    pub metrics: BakeMetrics,
}

/// Per-track state during a bake.
struct TrackState {
    pin: DVec3,
    /// `target(start) - p_anim(start)`: what the blend-in ramp fades in ([`IkTrack`]).
    start_correction: DVec3,
    /// `target(end) - p_anim(end)`: what the blend-out ramp fades out.
    end_correction: DVec3,
    frames: usize,
    worst: f64,
    worst_time: f64,
    worst_without: f64,
    missed: usize,
}

/// Whether `t` (s) lies in the track's declared range, or, in a clip looping with
/// `period` (s; not finite = no loop), in the same range one period earlier or later.
fn in_declared_range(track: &IkTrack, t: f64, period: f64) -> bool {
    let [a, b] = track.range();
    let inside = |t: f64| (a..=b).contains(&t);
    inside(t) || (period.is_finite() && period > 0.0 && (inside(t - period) || inside(t + period)))
}

/// The tracks whose support (`[start - blend_in, end + blend_out]`) holds the frame time,
/// in track order, kept by a sweep over the increasing frame times: a long clip's hundreds
/// of pins cost per frame only the few that are on. In a looping clip every track is kept
/// (a support may wrap around).
struct ActiveTracks {
    /// Track indices by support start.
    by_start: Vec<usize>,
    next: usize,
    /// Active track indices, ascending.
    indices: Vec<usize>,
    looping: bool,
}

impl ActiveTracks {
    fn new(tracks: &[IkTrack], period: f64) -> Self {
        let looping = period.is_finite() && period > 0.0;
        let mut by_start: Vec<usize> = (0..tracks.len()).collect();
        by_start.sort_by(|&a, &b| tracks[a].support()[0].total_cmp(&tracks[b].support()[0]));
        Self {
            indices: if looping {
                (0..tracks.len()).collect()
            } else {
                Vec::new()
            },
            by_start,
            next: 0,
            looping,
        }
    }

    /// Moves to frame time `t` (not below the last one).
    fn advance(&mut self, tracks: &[IkTrack], t: f64) {
        if self.looping {
            return;
        }
        self.indices.retain(|&k| tracks[k].support()[1] >= t);
        while let Some(&k) = self.by_start.get(self.next) {
            if tracks[k].support()[0] > t {
                break;
            }
            self.next += 1;
            if tracks[k].support()[1] >= t {
                let at = self.indices.partition_point(|&i| i < k);
                self.indices.insert(at, k);
            }
        }
    }

    /// The goals of the frame at time `t` of a clip of loop `period` into `goals`: each
    /// active track's target inside its range, and on its ramps the animated point
    /// (`world_anim`) moved by the faded-in or faded-out correction; a track off at `t` has
    /// none.
    fn goals(
        &self,
        tracks: &[IkTrack],
        states: &[TrackState],
        world_anim: &WorldTransforms,
        (t, period): (f64, f64),
        goals: &mut Vec<FrameGoal>,
    ) {
        goals.clear();
        for &k in &self.indices {
            let (track, state) = (&tracks[k], &states[k]);
            let p = world_anim.position(track.effector());
            let goal = match track.ramp_in_loop(t, period) {
                Ramp::Off => continue,
                Ramp::Inside => track.target_at(t, state.pin),
                Ramp::In(w) => p + w * state.start_correction,
                Ramp::Out(w) => p + w * state.end_correction,
            };
            goals.push(FrameGoal {
                settings: *track.settings(),
                ..FrameGoal::new(track.effector(), goal, track.weight())
            });
        }
    }
}

/// Bakes `clip` on `skeleton` at `fps` frames per second over the clip's key range,
/// solving the active `tracks` per frame with `solver`.
///
/// Each frame: sample the clip (the interpolated pose), then, if some track has a
/// blend weight > 0 ([`IkTrack::weight_in_loop`] with the clip's duration as the period
/// when the clip cycles), solve from that pose (warm start) toward the blended targets
/// on the ramps, the animated position plus the edge's faded correction ([`IkTrack`],
/// [`Ramp`]). Pins take their position from the
/// interpolated pose at their range's start time (sampled exactly there, on the
/// grid or not). The baker itself hands every solve the frame's interpolated pose;
/// that pose is also what the solvers stay nearest ([`super::PositionDls`]: the
/// reaching pose closest to the animation, so a blended goal returns to it). A
/// solver may keep state between frames ([`super::PositionDls`] warm-starts from the
/// previous frame's correction), so use a fresh solver per bake.
///
/// # Errors
/// [`AnimError::BadFrameRate`], [`AnimError::PoseMismatch`] (a clip of another
/// skeleton), [`AnimError::UnknownJoint`] for a track on a point outside the
/// skeleton, [`AnimError::Solver`] if the solver rejects a frame.
pub fn bake<S: FrameSolver>(
    skeleton: &Skeleton,
    clip: &Clip,
    fps: f64,
    tracks: &[IkTrack],
    solver: &mut S,
) -> Result<Baked, AnimError> {
    bake_until(skeleton, clip, fps, tracks, solver, &Cancel::never())
}

/// [`bake`] that stops when `cancel` fires (checked before every frame; a frame solver
/// that holds the same [`Cancel`] also stops inside a frame's solve), so that Ctrl-C in
/// the REPL ends a long bake within a frame.
///
/// # Errors
/// As [`bake`], and [`AnimError::Cancelled`] when `cancel` fires.
pub fn bake_until<S: FrameSolver>(
    skeleton: &Skeleton,
    clip: &Clip,
    fps: f64,
    tracks: &[IkTrack],
    solver: &mut S,
    cancel: &Cancel,
) -> Result<Baked, AnimError> {
    // Every key at its exact time too: `fps` is a sampling rate, not a grid for the keys.
    let grid = FrameTimes::new(clip.start_time(), clip.end_time(), fps)?;
    super::check_joint_frames(grid.frame_count() as f64, skeleton.len())?;
    let grid = super::time::with_key_times(grid, clip.key_times());
    let mut anim = Pose::rest(skeleton);
    let mut world_anim = WorldTransforms::new(skeleton);
    let mut world = WorldTransforms::new(skeleton);
    check_tracks(skeleton, tracks)?;
    let mut states = track_states(skeleton, clip, tracks, &mut anim, &mut world_anim)?;
    let period = loop_period(clip);
    // Per joint: the first time near lock and the smallest distance.
    let mut near_lock: Vec<Option<(f64, f64)>> = vec![None; skeleton.len()];
    let mut goals: Vec<FrameGoal> = Vec::with_capacity(tracks.len());
    let mut stats = SolveStats::default();
    let mut times = Vec::with_capacity(grid.len());
    let mut frames = Vec::with_capacity(grid.len());
    let mut active = ActiveTracks::new(tracks, period);
    // The FK of the interpolated frame is read at the tracks' effectors (their goals, their
    // metrics, the solved frame's transforms taken from it where the solve left a joint as
    // it was), so it runs over their paths to the root alone, unless the step after the
    // solve reads more: a third of the humanoid's joints for two feet.
    let paths = (!solver.after_solve_reads_world()).then(|| track_paths(skeleton, tracks));
    for t in grid {
        if cancel.is_cancelled() {
            return Err(AnimError::Cancelled { time: t });
        }
        clip.sample(t, &mut anim)?;
        interpolated_world(skeleton, &anim, paths.as_deref(), &mut world_anim);
        active.advance(tracks, t);
        active.goals(tracks, &states, &world_anim, (t, period), &mut goals);
        let mut pose = anim.clone();
        if goals.is_empty() {
            world.clone_from(&world_anim);
        } else {
            let report = solver
                .solve_frame(skeleton, &mut pose, &goals)
                .map_err(|e| AnimError::Solver {
                    time: t,
                    message: e.to_string(),
                })?;
            stats.add(&report);
            let known = solver.solved_transforms();
            let base = (&anim, &world_anim);
            solved_world(skeleton, &pose, base, known, paths.as_deref(), &mut world);
        }
        solver.after_solve(&mut SolvedFrame {
            skeleton,
            t,
            period,
            pose: &mut pose,
            goals: &goals,
            world: &mut world,
        })?;
        for &k in &active.indices {
            if in_declared_range(&tracks[k], t, period) {
                states[k].measure(&tracks[k], t, &world, &world_anim);
            }
        }
        note_near_locks(skeleton, &pose, t, &mut near_lock);
        times.push(t);
        frames.push(pose);
    }
    let metrics = metrics_of(skeleton, tracks, &states, stats, &near_lock);
    Ok(Baked {
        fps,
        times,
        frames,
        metrics,
    })
}

impl SolveStats {
    /// Counts one frame's solve.
    fn add(&mut self, report: &FrameReport) {
        self.frames_solved += 1;
        self.iterations_total += report.iterations;
        self.iterations_max = self.iterations_max.max(report.iterations);
        self.unconverged_frames += usize::from(!report.converged);
    }
}

/// The loop period of `clip`: its duration when it cycles, NaN when it clamps.
fn loop_period(clip: &Clip) -> f64 {
    match clip.extrapolation() {
        Extrapolation::Cycle => clip.duration(),
        Extrapolation::Clamp => f64::NAN,
    }
}

/// The FK of the interpolated frame `anim`, over the tracks' `paths` alone when given.
fn interpolated_world(
    skeleton: &Skeleton,
    anim: &Pose,
    paths: Option<&[JointId]>,
    world_anim: &mut WorldTransforms,
) {
    match paths {
        Some(ids) => forward_joints(skeleton, anim, world_anim, ids),
        None => forward(skeleton, anim, world_anim),
    }
}

/// The FK of the solved `pose`. The solve moved the limbs with goals: the rest is the
/// interpolated frame's (`base`: its pose and FK); the moved limbs' transforms are the
/// solver's own (`known`) where it has them for this pose. Over the tracks' `paths` alone
/// when given.
fn solved_world(
    skeleton: &Skeleton,
    pose: &Pose,
    (anim, world_anim): (&Pose, &WorldTransforms),
    known: Option<(&WorldTransforms, &[JointId])>,
    paths: Option<&[JointId]>,
    world: &mut WorldTransforms,
) {
    match paths {
        Some(ids) => {
            forward_changed_reusing_on(skeleton, pose, anim, world_anim, known, ids, world);
        }
        None => forward_changed_reusing(skeleton, pose, anim, world_anim, known, world),
    }
}

/// Notes the gimbal joints of `pose` (the frame at `t`) near lock: per joint, the first
/// time and the smallest distance so far.
fn note_near_locks(skeleton: &Skeleton, pose: &Pose, t: f64, near_lock: &mut [Option<(f64, f64)>]) {
    for lock in gimbal_near_lock(skeleton, pose, GIMBAL_WARNING_TOLERANCE) {
        if let Some(slot) = near_lock.get_mut(lock.joint.index()) {
            let d = lock.distance;
            *slot = Some(slot.map_or((t, d), |(first, min)| (first, min.min(d))));
        }
    }
}

/// The joints on the paths from the root to the tracks' effectors, parents first (joint
/// order), for [`forward_joints`]; tracks checked ([`check_tracks`]).
fn track_paths(skeleton: &Skeleton, tracks: &[IkTrack]) -> Vec<JointId> {
    let mut on_path = vec![false; skeleton.len()];
    for track in tracks {
        let mut cur = Some(skeleton.point_anchor(track.effector()).0);
        while let Some(j) = cur {
            match on_path.get_mut(j.index()) {
                Some(slot) if !*slot => *slot = true,
                _ => break,
            }
            cur = skeleton.joint(j).parent();
        }
    }
    skeleton
        .joint_ids()
        .filter(|id| on_path.get(id.index()).copied().unwrap_or(false))
        .collect()
}

/// Every track's effector is a joint or effector of `skeleton`.
fn check_tracks(skeleton: &Skeleton, tracks: &[IkTrack]) -> Result<(), AnimError> {
    for track in tracks {
        let (index, ok) = match track.effector() {
            PointId::Joint(j) => (j.index(), j.index() < skeleton.len()),
            PointId::Effector(e) => (e.index(), e.index() < skeleton.effectors().len()),
        };
        if !ok {
            return Err(AnimError::UnknownJoint {
                index,
                skeleton: skeleton.name().into(),
            });
        }
    }
    Ok(())
}

/// Each track's state before the first frame: a pin holds where the interpolated pose puts
/// its effector at the pin's start.
fn track_states(
    skeleton: &Skeleton,
    clip: &Clip,
    tracks: &[IkTrack],
    anim: &mut Pose,
    world_anim: &mut WorldTransforms,
) -> Result<Vec<TrackState>, AnimError> {
    let mut states = Vec::with_capacity(tracks.len());
    for track in tracks {
        let [start, end] = track.range();
        let mut at = |t: f64| -> Result<DVec3, AnimError> {
            clip.sample(t, anim)?;
            forward(skeleton, anim, world_anim);
            Ok(world_anim.position(track.effector()))
        };
        let (p_start, p_end) = (at(start)?, at(end)?);
        let pin = if track.is_pin() { p_start } else { DVec3::ZERO };
        states.push(TrackState {
            pin,
            start_correction: track.target_at(start, pin) - p_start,
            end_correction: track.target_at(end, pin) - p_end,
            frames: 0,
            worst: 0.0,
            worst_time: track.range()[0],
            worst_without: 0.0,
            missed: 0,
        });
    }
    Ok(states)
}

impl TrackState {
    /// One frame at `t` inside the track's declared range: the solved effector's distance
    /// from its target (`world`), and the interpolated one's (`world_anim`, the drift
    /// without the pin).
    fn measure(
        &mut self,
        track: &IkTrack,
        t: f64,
        world: &WorldTransforms,
        world_anim: &WorldTransforms,
    ) {
        let target = track.target_at(t, self.pin);
        self.frames += 1;
        let d = world.position(track.effector()).distance(target);
        if d > self.worst {
            self.worst = d;
            self.worst_time = t;
        }
        self.missed += usize::from(d > GOAL_MISS_TOLERANCE);
        self.worst_without = self
            .worst_without
            .max(world_anim.position(track.effector()).distance(target));
    }
}

/// What the bake measured: each track's drift or error over its declared range, the solver
/// totals and the gimbal joints near lock (`near_lock`: per joint, the first time near lock
/// and the smallest distance, rad).
fn metrics_of(
    skeleton: &Skeleton,
    tracks: &[IkTrack],
    states: &[TrackState],
    stats: SolveStats,
    near_lock: &[Option<(f64, f64)>],
) -> BakeMetrics {
    let mut metrics = BakeMetrics {
        solves: stats,
        ..BakeMetrics::default()
    };
    for (index, (track, state)) in tracks.iter().zip(states).enumerate() {
        let measured = MeasuredRange {
            track: index,
            effector: track.effector(),
            effector_name: point_name(skeleton, track.effector()),
            range: track.range(),
            blend: track.blend().0.max(track.blend().1),
            frames: state.frames,
        };
        if track.is_pin() {
            metrics.pins.push(PinDrift {
                measured,
                drift_max: state.worst,
                drift_max_without: state.worst_without,
            });
        } else {
            metrics.goals.push(GoalError {
                measured,
                error_max: state.worst,
                worst_time: state.worst_time,
                frames_missed: state.missed,
            });
        }
    }
    for (joint, slot) in skeleton.joint_ids().zip(near_lock) {
        if let Some((first_time, min_distance)) = *slot {
            metrics.gimbal_warnings.push(GimbalWarning {
                joint,
                joint_name: skeleton.joint(joint).name().into(),
                first_time,
                min_distance,
            });
        }
    }
    metrics
}

/// Bakes `clip` without IK: the interpolated pose at every frame.
///
/// # Errors
/// As [`bake`].
pub fn bake_plain(skeleton: &Skeleton, clip: &Clip, fps: f64) -> Result<Baked, AnimError> {
    bake(skeleton, clip, fps, &[], &mut PositionDls::default())
}

//! Baking: sample a [`Clip`] at a frame rate, solving [`IkTrack`]s per frame, and
//! measure what the goals achieved.

use glam::DVec3;

use super::frame_solver::{FrameGoal, FrameSolver};
use super::ik_track::point_name;
use super::{AnimError, Clip, FrameTimes, IkTrack, PositionDls};
use crate::fk::{WorldTransforms, forward};
use crate::math::gimbal_lock_distance;
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, PointId, Skeleton};

/// A gimbal joint comes "near lock" when its middle angle is within this many
/// radians (5°) of ±90°.
pub const GIMBAL_WARNING_TOLERANCE: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// How well a pin held: drift of the effector from its pinned position over the
/// pin's full-weight range ([`IkTrack::full_range`]), with and without IK.
#[derive(Debug, Clone, PartialEq)]
pub struct PinDrift {
    /// Index of the track in the bake's track list.
    pub track: usize,
    /// The pinned point.
    pub effector: PointId,
    /// Its name.
    pub effector_name: String,
    /// The track's range `[start, end]` (s).
    pub range: [f64; 2],
    /// Frames measured (those inside the full-weight range).
    pub frames: usize,
    /// Largest distance from the pinned position with the pin solved (m).
    pub drift_max: f64,
    /// The same in the interpolated pose, the pin switched off (m).
    pub drift_max_without: f64,
}

/// The worst position error of a (non-pin) IK track over its full-weight range.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalError {
    /// Index of the track in the bake's track list.
    pub track: usize,
    /// The goal's point.
    pub effector: PointId,
    /// Its name.
    pub effector_name: String,
    /// The track's range `[start, end]` (s).
    pub range: [f64; 2],
    /// Frames measured.
    pub frames: usize,
    /// Largest distance from the target (m).
    pub error_max: f64,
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
    frames: usize,
    worst: f64,
    worst_without: f64,
}

/// Bakes `clip` on `skeleton` at `fps` frames per second over the clip's key range,
/// solving the active `tracks` per frame with `solver`.
///
/// Each frame: sample the clip (the interpolated pose), then, if some track has a
/// blend weight > 0, solve from that pose (warm start) toward the blended targets
/// `lerp(p_anim, target, w)` ([`IkTrack`]). Pins take their position from the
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
    let grid = FrameTimes::new(clip.start_time(), clip.end_time(), fps)?;
    super::check_joint_frames(grid.frame_count() as f64, skeleton.len())?;
    let mut anim = Pose::rest(skeleton);
    let mut world_anim = WorldTransforms::new(skeleton);
    let mut world = WorldTransforms::new(skeleton);
    for track in tracks {
        let ok = match track.effector() {
            PointId::Joint(j) => j.index() < skeleton.len(),
            PointId::Effector(e) => e.index() < skeleton.effectors().len(),
        };
        if !ok {
            return Err(AnimError::UnknownJoint {
                index: match track.effector() {
                    PointId::Joint(j) => j.index(),
                    PointId::Effector(e) => e.index(),
                },
                skeleton: skeleton.name().into(),
            });
        }
    }
    // Pinned positions, from the interpolated pose at each pin's start.
    let mut states = Vec::with_capacity(tracks.len());
    for track in tracks {
        let mut pin = DVec3::ZERO;
        if track.is_pin() {
            clip.sample(track.range()[0], &mut anim)?;
            forward(skeleton, &anim, &mut world_anim);
            pin = world_anim.position(track.effector());
        }
        states.push(TrackState {
            pin,
            frames: 0,
            worst: 0.0,
            worst_without: 0.0,
        });
    }
    let gimbals: Vec<(JointId, usize)> = skeleton
        .joint_ids()
        .filter(|&id| matches!(skeleton.joint(id).kind(), JointKind::Gimbal { .. }))
        .map(|id| (id, skeleton.joint(id).coord_range().start))
        .collect();
    let mut near_lock: Vec<Option<(f64, f64)>> = vec![None; gimbals.len()];
    let mut goals: Vec<FrameGoal> = Vec::with_capacity(tracks.len());
    let mut stats = SolveStats::default();
    let mut times = Vec::with_capacity(grid.frame_count());
    let mut frames = Vec::with_capacity(grid.frame_count());
    for t in grid {
        clip.sample(t, &mut anim)?;
        forward(skeleton, &anim, &mut world_anim);
        goals.clear();
        for (track, state) in tracks.iter().zip(&states) {
            let w = track.blend_weight(t);
            if w > 0.0 {
                let p = world_anim.position(track.effector());
                let target = track.target_at(t, state.pin);
                goals.push(FrameGoal {
                    settings: *track.settings(),
                    ..FrameGoal::new(track.effector(), p.lerp(target, w), track.weight())
                });
            }
        }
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
            stats.frames_solved += 1;
            stats.iterations_total += report.iterations;
            stats.iterations_max = stats.iterations_max.max(report.iterations);
            stats.unconverged_frames += usize::from(!report.converged);
            forward(skeleton, &pose, &mut world);
        }
        for (track, state) in tracks.iter().zip(states.iter_mut()) {
            let [a, b] = track.full_range();
            if !(a..=b).contains(&t) {
                continue;
            }
            let target = track.target_at(t, state.pin);
            state.frames += 1;
            state.worst = state
                .worst
                .max(world.position(track.effector()).distance(target));
            state.worst_without = state
                .worst_without
                .max(world_anim.position(track.effector()).distance(target));
        }
        for (slot, &(_, start)) in near_lock.iter_mut().zip(&gimbals) {
            let c = pose.coords_all();
            let angles = [0, 1, 2].map(|k| c.get(start + k).copied().unwrap_or(0.0));
            let d = gimbal_lock_distance(angles);
            if d < GIMBAL_WARNING_TOLERANCE {
                *slot = Some(slot.map_or((t, d), |(first, min)| (first, min.min(d))));
            }
        }
        times.push(t);
        frames.push(pose);
    }
    let mut metrics = BakeMetrics {
        solves: stats,
        ..BakeMetrics::default()
    };
    for (index, (track, state)) in tracks.iter().zip(&states).enumerate() {
        let effector_name = point_name(skeleton, track.effector());
        if track.is_pin() {
            metrics.pins.push(PinDrift {
                track: index,
                effector: track.effector(),
                effector_name,
                range: track.range(),
                frames: state.frames,
                drift_max: state.worst,
                drift_max_without: state.worst_without,
            });
        } else {
            metrics.goals.push(GoalError {
                track: index,
                effector: track.effector(),
                effector_name,
                range: track.range(),
                frames: state.frames,
                error_max: state.worst,
            });
        }
    }
    for (&(joint, _), slot) in gimbals.iter().zip(&near_lock) {
        if let Some((first_time, min_distance)) = *slot {
            metrics.gimbal_warnings.push(GimbalWarning {
                joint,
                joint_name: skeleton.joint(joint).name().into(),
                first_time,
                min_distance,
            });
        }
    }
    Ok(Baked {
        fps,
        times,
        frames,
        metrics,
    })
}

/// Bakes `clip` without IK: the interpolated pose at every frame.
///
/// # Errors
/// As [`bake`].
pub fn bake_plain(skeleton: &Skeleton, clip: &Clip, fps: f64) -> Result<Baked, AnimError> {
    bake(skeleton, clip, fps, &[], &mut PositionDls::default())
}

//! [`CoreBackend`]: the evaluator's IK and animation backend over `crate::ik` and
//! `crate::anim`.
//!
//! A `solve` becomes [`IkGoal`]s solved by the named method (damped least squares by
//! default); an `animation` becomes an [`anim::Clip`] with one channel per
//! coordinate, IK and pin tracks, baked at the requested rate.

use glam::{DQuat, DVec3};

use crate::anim::{
    self, ClipBuilder, CubicBezierEase, Extrapolation, GimbalMode, IkTarget, IkTrack,
    Interpolation, RotationInterpolation, RotationKey, ScalarChannel, ScalarKey,
};
use crate::ik::{Cancel, IkGoal, IkProblem, MethodConfig};
use crate::lang::ast::InterpMode;
use crate::lang::eval::backend::{
    Backend, BakeRequest, GoalRequest, KeyRequest, KeyframeRequest, SolveRequest, TargetRequest,
};
use crate::model::{
    BakedAnimation, BalanceMetric, ContactMetric, GoalMetric, PinMetric, SolveSummary,
};
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind};

/// Frames per second when neither the script nor the caller sets a rate.
pub const DEFAULT_FPS: f64 = 30.0;

/// The backend of this build: IK from `crate::ik`, baking from `crate::anim`.
#[derive(Clone, Debug, Default)]
pub struct CoreBackend {
    /// Sampling rate that overrides the scripts' `fps` (the CLI's `--fps`).
    pub fps_override: Option<f64>,
    /// When solves and bakes give up early (the REPL's Ctrl-C); never by default. A
    /// cancelled solve ends with stop reason `cancelled`, a cancelled bake is an error.
    pub cancel: Cancel,
}

impl CoreBackend {
    /// A backend whose animations are sampled at `fps` when given.
    #[must_use]
    pub fn with_fps(fps: Option<f64>) -> Self {
        Self {
            fps_override: fps,
            cancel: Cancel::never(),
        }
    }

    /// The same backend, stopping its solves and bakes when `cancel` fires.
    #[must_use]
    pub fn with_cancel(self, cancel: Cancel) -> Self {
        Self { cancel, ..self }
    }
}

fn ik_goal(req: &GoalRequest, t: f64) -> IkGoal {
    let target = match &req.target {
        TargetRequest::Point(p) => *p,
        TargetRequest::Path(_, keys) => {
            // A solve has no time: a path target means its value at `t`.
            keys.iter()
                .rev()
                .find(|(kt, _)| *kt <= t)
                .or(keys.first())
                .map_or(glam::DVec3::ZERO, |(_, p)| *p)
        }
    };
    IkGoal {
        effector: req.effector,
        target_world: target,
        orientation_world: req.orient,
        terms: req.terms(),
    }
}

impl Backend for CoreBackend {
    fn solve(&self, req: &SolveRequest<'_>) -> Result<(Pose, SolveSummary), String> {
        if req.prioritized {
            return crate::lang::eval::priority_solve::solve(req);
        }
        let mut goals: Vec<IkGoal> = req.goals.iter().map(|g| ik_goal(g, 0.0)).collect();
        let config = req
            .method
            .copied()
            .unwrap_or_else(|| MethodConfig::new(crate::ik::Method::Dls));
        let explicit: Vec<bool> = req.goals.iter().map(|g| g.tolerance.is_some()).collect();
        config.apply_tolerance(&mut goals, &explicit);
        let mut pose = req.start.clone();
        let mut problem = IkProblem::new(req.skeleton, &goals).map_err(|e| e.to_string())?;
        problem.set_cancel(self.cancel.clone());
        let report = config
            .solver()
            .solve_problem(&mut problem, &mut pose)
            .map_err(|e| e.to_string())?;
        let summary = SolveSummary {
            method: config.spec().name.to_string(),
            converged: report.converged,
            iterations: report.iterations,
            position_error: report.position_error,
            orientation_error: report.orientation_error,
            stop_reason: report.stop.name().to_string(),
            balance: None,
        };
        Ok((pose, summary))
    }

    fn bake(&self, req: &BakeRequest<'_>) -> Result<BakedAnimation, String> {
        let fps = self.fps_override.or(req.fps).unwrap_or(DEFAULT_FPS);
        let clip = build_clip(req).map_err(|e| e.to_string())?;
        let mut tracks = ik_tracks(req).map_err(|e| e.to_string())?;
        let contacts = auto_pins(req, &clip, fps, &mut tracks).map_err(|e| e.to_string())?;
        let mut solver = anim::Balanced {
            solver: anim::IkFrameSolver::default(),
            pass: balance_pass(req)?,
        };
        solver.solver.cancel = self.cancel.clone();
        let baked = anim::bake_until(req.skeleton, &clip, fps, &tracks, &mut solver, &self.cancel)
            .map_err(|e| e.to_string())?;
        let mut out = baked_animation(req, baked);
        out.contacts = contact_metrics(req.name, &contacts);
        if let Some(pass) = solver.pass {
            out.balance = pass
                .into_drift()
                .into_iter()
                .map(|held| BalanceMetric {
                    animation: req.name.to_owned(),
                    held,
                })
                .collect();
        }
        Ok(out)
    }

    fn is_cancelled(&self) -> bool {
        self.cancel.is_cancelled()
    }
}

/// The IK goals and pins of `req` as tracks over their ranges, blended in and out.
fn ik_tracks(req: &BakeRequest<'_>) -> Result<Vec<IkTrack>, anim::AnimError> {
    let skeleton = req.skeleton;
    let mut tracks = Vec::new();
    for track_req in &req.ik {
        let (goal, (t0, t1), blend) = (&track_req.what.goal, &track_req.range, &track_req.blend);
        let target = match &goal.target {
            TargetRequest::Point(p) => IkTarget::Point(*p),
            TargetRequest::Path(mode, keys) => path_target(*mode, keys)?,
        };
        let track = IkTrack::new(skeleton, goal.effector, *t0, *t1, target)
            .and_then(|t| t.with_blend(skeleton, *blend, *blend))?;
        let settings = anim::GoalSettings {
            method: track_req.what.method.copied(),
            chain_from: goal.chain_from,
            tolerance: goal.tolerance,
            orient: goal.orient,
        };
        tracks.push(track.with_weight(goal.weight).with_settings(settings));
    }
    for pin in &req.pins {
        let (point, (t0, t1), blend) = (&pin.what, &pin.range, &pin.blend);
        let track = IkTrack::new(skeleton, *point, *t0, *t1, IkTarget::Pin)
            .and_then(|t| t.with_blend(skeleton, *blend, *blend))?;
        tracks.push(track);
    }
    Ok(tracks)
}

/// The balance pass of `req`'s `balance over .. during` statements, if it has any (they share
/// the skeleton's masses).
fn balance_pass(req: &BakeRequest<'_>) -> Result<Option<anim::BalancePass>, String> {
    let Some(first) = req.balance.first() else {
        return Ok(None);
    };
    let masses = crate::ik::balance::MassModel::new(req.skeleton, &first.what.masses)
        .map_err(|e| e.to_string())?;
    let tracks = req
        .balance
        .iter()
        .map(|b| {
            anim::BalanceTrack::new(
                req.skeleton,
                b.range.0,
                b.range.1,
                b.what.support.clone(),
                b.what.tolerance,
            )
            .and_then(|t| t.with_blend(b.blend))
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    Ok(Some(anim::BalancePass::new(req.skeleton, masses, tracks)))
}

/// The contacts of `req`'s `pin A, B auto(..)` statements, found in `clip` sampled at `fps`
/// without IK (the motion the keys make), each pinned: their tracks join `tracks`.
fn auto_pins(
    req: &BakeRequest<'_>,
    clip: &anim::Clip,
    fps: f64,
    tracks: &mut Vec<IkTrack>,
) -> Result<Vec<anim::FootContacts>, anim::AnimError> {
    if req.auto_pins.is_empty() {
        return Ok(Vec::new());
    }
    let plain = anim::bake_plain(req.skeleton, clip, fps)?;
    let mut found = Vec::new();
    for auto in &req.auto_pins {
        let contacts = anim::find_contacts(
            req.skeleton,
            &plain.times,
            &plain.frames,
            &auto.effectors,
            &auto.params,
            clip.extrapolation(),
        );
        tracks.extend(anim::contact_tracks(req.skeleton, &contacts, &auto.params)?);
        found.extend(contacts);
    }
    Ok(found)
}

/// One metric per contact found, named by the animation.
fn contact_metrics(animation: &str, contacts: &[anim::FootContacts]) -> Vec<ContactMetric> {
    contacts
        .iter()
        .flat_map(|foot| {
            foot.intervals.iter().map(|c| ContactMetric {
                animation: animation.to_owned(),
                effector: foot.effector_name.clone(),
                range: [c.start, c.end],
                frames: c.frames(),
            })
        })
        .collect()
}

/// A moving target `path { t: (x, y, z) .. }`: one curve per world axis (metres).
fn path_target(mode: InterpMode, keys: &[(f64, DVec3)]) -> Result<IkTarget, anim::AnimError> {
    let interp = scalar_interp(mode).unwrap_or(Interpolation::Linear);
    let channel = |axis: usize| {
        ScalarChannel::new(
            keys.iter()
                .map(|(t, p)| ScalarKey::new(*t, p[axis], interp))
                .collect(),
            Extrapolation::Clamp,
        )
    };
    Ok(IkTarget::Curve {
        x: channel(0)?,
        y: channel(1)?,
        z: channel(2)?,
    })
}

/// The model's form of a bake: its frames, and each pin's and goal's metrics named by the
/// animation.
fn baked_animation(req: &BakeRequest<'_>, baked: anim::Baked) -> BakedAnimation {
    let name = req.name.to_string();
    let anim::BakeMetrics { pins, goals, .. } = &baked.metrics;
    let pins = pins.iter().map(|p| PinMetric::of(&name, p)).collect();
    let goals = goals.iter().map(|g| GoalMetric::of(&name, g)).collect();
    BakedAnimation {
        name,
        skeleton: req.skeleton_index,
        fps: baked.fps,
        times: baked.times,
        frames: baked.frames,
        pins,
        goals,
        contacts: Vec::new(),
        balance: Vec::new(),
    }
}

fn scalar_interp(mode: InterpMode) -> Option<Interpolation> {
    Some(match mode {
        InterpMode::Step => Interpolation::Step,
        InterpMode::Linear => Interpolation::Linear,
        InterpMode::Bezier => Interpolation::Bezier,
        InterpMode::CatmullRom => Interpolation::CatmullRom,
        InterpMode::BSpline => Interpolation::BSpline,
        InterpMode::Slerp | InterpMode::Nlerp | InterpMode::Squad | InterpMode::Euler => {
            return None;
        }
    })
}

fn rotation_interp(mode: InterpMode) -> Option<RotationInterpolation> {
    Some(match mode {
        InterpMode::Step => RotationInterpolation::Step,
        InterpMode::Slerp | InterpMode::Linear => RotationInterpolation::Slerp,
        InterpMode::Nlerp => RotationInterpolation::Nlerp,
        InterpMode::Squad | InterpMode::Bezier | InterpMode::CatmullRom | InterpMode::BSpline => {
            RotationInterpolation::Squad
        }
        InterpMode::Euler => return None,
    })
}

/// The interpolation of the segment that LEAVES key `i`: the spec of key `i + 1`
/// (the language attaches easing and interpolation to the segment arriving at a key),
/// else the joint's mode, else the animation's default.
struct SegmentSpec {
    scalar: Option<Interpolation>,
    rotation: Option<RotationInterpolation>,
}

fn segment_spec(keys: &[KeyframeRequest], i: usize) -> Result<SegmentSpec, anim::AnimError> {
    let next = keys.get(i + 1);
    if let Some([x1, y1, x2, y2]) = next.and_then(|k| k.ease) {
        return Ok(SegmentSpec {
            scalar: Some(Interpolation::Ease(CubicBezierEase::new(x1, y1, x2, y2)?)),
            rotation: None,
        });
    }
    let mode = next.and_then(|k| k.interp);
    Ok(SegmentSpec {
        scalar: mode.and_then(scalar_interp),
        rotation: mode.and_then(rotation_interp),
    })
}

/// Whether a key sets nothing (`0s: {}`).
fn is_empty_key(key: &KeyframeRequest) -> bool {
    matches!(&key.value, KeyRequest::Partial(items) if items.is_empty())
}

/// The clip of `req`. An empty key (`0s: {}`) is a key at its time holding the pose the
/// other keys interpolate to there, or the base (rest) pose when no key that sets
/// something comes before it: it is never dropped, so it can start, hold or end the clip.
fn build_clip(req: &BakeRequest<'_>) -> Result<anim::Clip, anim::AnimError> {
    if !req.keys.iter().any(is_empty_key) {
        return build_clip_from(req, &req.keys);
    }
    let setting: Vec<KeyframeRequest> = req
        .keys
        .iter()
        .filter(|k| !is_empty_key(k))
        .cloned()
        .collect();
    let first_setting = setting.first().map(|k| k.time);
    let reference = if setting.is_empty() {
        None
    } else {
        Some(build_clip_from(req, &setting)?)
    };
    let keys: Vec<KeyframeRequest> = req
        .keys
        .iter()
        .map(|k| {
            if !is_empty_key(k) {
                return k.clone();
            }
            let pose = match (&reference, first_setting) {
                (Some(clip), Some(t0)) if k.time > t0 => clip.pose_at(k.time),
                _ => Pose::rest(req.skeleton),
            };
            KeyframeRequest {
                value: KeyRequest::Pose(pose),
                ..k.clone()
            }
        })
        .collect();
    build_clip_from(req, &keys)
}

/// The clip of `keys` with `req`'s options: extrapolation, the default and per-joint
/// interpolations, then every key's coordinates and rotations.
fn build_clip_from(
    req: &BakeRequest<'_>,
    keys: &[KeyframeRequest],
) -> Result<anim::Clip, anim::AnimError> {
    let skeleton = req.skeleton;
    let mut b = ClipBuilder::new(skeleton, req.name);
    if req.looping {
        b.set_extrapolation(Extrapolation::Cycle);
    }
    if let Some(mode) = req.default_interp {
        if let Some(s) = scalar_interp(mode) {
            b.set_default_interpolation(s);
        }
        if let Some(r) = rotation_interp(mode) {
            b.set_default_rotation_interpolation(r);
        }
    }
    let modes = Modes::set(&mut b, req)?;
    for (i, key) in keys.iter().enumerate() {
        let seg = segment_spec(keys, i)?;
        let mut put = |joint: JointId, coords: &[f64], rotation: Option<DQuat>| {
            modes.key(&mut b, &seg, key.time, joint, coords, rotation)
        };
        match &key.value {
            KeyRequest::Pose(pose) => {
                for id in skeleton.joint_ids() {
                    let rot = skeleton
                        .joint(id)
                        .kind()
                        .has_rotation()
                        .then(|| pose.rotation(skeleton, id));
                    put(id, pose.coords(skeleton, id), rot)?;
                }
            }
            KeyRequest::Partial(items) => {
                for (joint, coords, rotation) in items {
                    put(*joint, coords, *rotation)?;
                }
            }
        }
    }
    b.build()
}

/// The interpolation each joint's keys take when their segment says nothing: the joint's
/// `interpolate J MODE`, else the animation's `interpolate * MODE`, else the core's default.
struct Modes {
    joint_scalar: Vec<Option<Interpolation>>,
    joint_rotation: Vec<Option<RotationInterpolation>>,
    default_scalar: Interpolation,
    default_rotation: RotationInterpolation,
}

impl Modes {
    /// Reads the per-joint modes of `req` and hands them to the builder (a gimbal joint's
    /// rotational mode switches it to rotation interpolation).
    fn set(b: &mut ClipBuilder<'_>, req: &BakeRequest<'_>) -> Result<Self, anim::AnimError> {
        let skeleton = req.skeleton;
        let mut joint_scalar: Vec<Option<Interpolation>> = vec![None; skeleton.len()];
        let mut joint_rotation: Vec<Option<RotationInterpolation>> = vec![None; skeleton.len()];
        for (joint, mode) in &req.interp {
            let j = skeleton.joint(*joint);
            match (j.kind(), *mode) {
                (JointKind::Gimbal { .. }, InterpMode::Euler) => {
                    b.set_gimbal_mode(*joint, GimbalMode::Euler)?
                }
                (JointKind::Gimbal { .. }, m)
                    if rotation_interp(m).is_some() && scalar_interp(m).is_none() =>
                {
                    b.set_gimbal_mode(
                        *joint,
                        GimbalMode::Rotation(rotation_interp(m).unwrap_or_default()),
                    )?;
                }
                (_, m) => {
                    joint_scalar[joint.index()] = scalar_interp(m);
                    joint_rotation[joint.index()] = rotation_interp(m);
                    if let Some(s) = scalar_interp(m) {
                        b.set_joint_interpolation(*joint, s)?;
                    }
                    if let Some(r) = rotation_interp(m).filter(|_| j.kind().has_rotation()) {
                        b.set_joint_rotation_interpolation(*joint, r)?;
                    }
                }
            }
        }
        Ok(Modes {
            joint_scalar,
            joint_rotation,
            default_scalar: req
                .default_interp
                .and_then(scalar_interp)
                .unwrap_or_default(),
            default_rotation: req
                .default_interp
                .and_then(rotation_interp)
                .unwrap_or_default(),
        })
    }

    /// Keys `joint` at `time` (s): each coordinate, and the rotation if it has one, with
    /// the segment's interpolation, else the joint's, else the default.
    fn key(
        &self,
        b: &mut ClipBuilder<'_>,
        seg: &SegmentSpec,
        time: f64,
        joint: JointId,
        coords: &[f64],
        rotation: Option<DQuat>,
    ) -> Result<(), anim::AnimError> {
        let scalar = seg
            .scalar
            .or(self.joint_scalar[joint.index()])
            .unwrap_or(self.default_scalar);
        for (c, &value) in coords.iter().enumerate() {
            b.key_coord(joint, c, ScalarKey::new(time, value, scalar))?;
        }
        if let Some(rotation) = rotation {
            let interpolation = seg
                .rotation
                .or(self.joint_rotation[joint.index()])
                .unwrap_or(self.default_rotation);
            b.key_rotation(
                joint,
                RotationKey {
                    time,
                    rotation,
                    interpolation,
                },
            )?;
        }
        Ok(())
    }
}

//! Animations from Rhai, in one of two styles:
//!
//! - keyed, as the language does: `a.key(0.5, p)` (or `a.key(0.5, p, ["elbow"])` for a
//!   partial key), `a.interpolate("elbow", "catmull-rom")`, `a.looping(true)`; saving
//!   builds an [`anim::Clip`](crate::anim::Clip) and bakes it with
//!   [`anim::bake_plain`](crate::anim::bake_plain) at the animation's rate;
//! - baked by the script: `a.push(p)` appends the frame at `t_k = k / fps`.
//!
//! A keyed animation may also keep its centre of mass over a support along time:
//! `a.balance(["l_sole", "r_sole"], 0.0, 2.0, #{tolerance: 0.001, blend: 0.2})`, the
//! language's `balance over .. during` (`api_anim_balance.rs`); saving then bakes with the
//! balance step ([`crate::anim::Balanced`]) and the model reports how it held.
//!
//! Either way the model gets a baked animation (CONVENTIONS.md, Animation: frames at
//! `k / fps`, the last key included). An animation is a handle (copies share it), since it
//! accumulates keys or frames as a builder does; frames count against
//! [`Limits::max_frames`](super::Limits) and the model's number budget.

use std::sync::{Arc, Mutex};

use rhai::{Dynamic, Engine, INT};

use super::api_error::{RhaiResult, api, limit};
use super::api_pose::PoseValue;
use super::api_skeleton::SkeletonHandle;
use super::sink::{SharedSink, lock};
use super::value::{to_f64, to_str};
use crate::anim::{
    ClipBuilder, CubicBezierEase, Extrapolation, GimbalMode, Interpolation, RotationInterpolation,
    bake_plain,
};
use crate::model::BakedAnimation;
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind};

#[derive(Debug)]
pub(super) struct AnimState {
    pub(super) name: String,
    pub(super) skeleton: SkeletonHandle,
    fps: f64,
    pub(super) frames: Vec<Pose>,
    keys: Vec<(f64, Pose, Option<Vec<JointId>>)>,
    default_mode: Option<Mode>,
    joint_modes: Vec<(JointId, Mode)>,
    looping: bool,
    saved: bool,
    /// `a.balance(..)`: the centre of mass kept over a support over time ranges.
    pub(super) balance: Vec<crate::anim::BalanceTrack>,
}

/// An interpolation name of the language (`step`, `linear`, `bezier`, `catmull-rom`,
/// `bspline`, `slerp`, `nlerp`, `squad`, `euler`) or an ease preset (`ease`, `ease-in`,
/// `ease-out`, `ease-in-out`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Mode {
    scalar: Option<Interpolation>,
    rotation: Option<RotationInterpolation>,
    euler: bool,
}

const MODE_NAMES: &str = "step, linear, bezier, catmull-rom, bspline, slerp, nlerp, squad, euler, ease, ease-in, ease-out, ease-in-out";

fn parse_mode(name: &str) -> RhaiResult<Mode> {
    use Interpolation as I;
    use RotationInterpolation as R;
    let (scalar, rotation) = match name {
        "step" => (Some(I::Step), Some(R::Step)),
        "linear" => (Some(I::Linear), Some(R::Slerp)),
        "bezier" => (Some(I::Bezier), Some(R::Squad)),
        "catmull-rom" => (Some(I::CatmullRom), Some(R::Squad)),
        "bspline" => (Some(I::BSpline), Some(R::Squad)),
        "slerp" => (None, Some(R::Slerp)),
        "nlerp" => (None, Some(R::Nlerp)),
        "squad" => (None, Some(R::Squad)),
        "euler" => {
            return Ok(Mode {
                scalar: None,
                rotation: None,
                euler: true,
            });
        }
        "ease" => (Some(I::Ease(CubicBezierEase::EASE)), Some(R::Slerp)),
        "ease-in" => (Some(I::Ease(CubicBezierEase::EASE_IN)), Some(R::Slerp)),
        "ease-out" => (Some(I::Ease(CubicBezierEase::EASE_OUT)), Some(R::Slerp)),
        "ease-in-out" => (Some(I::Ease(CubicBezierEase::EASE_IN_OUT)), Some(R::Slerp)),
        other => {
            return api(
                format!("`{other}` is not an interpolation"),
                format!("use one of {MODE_NAMES}"),
            );
        }
    };
    Ok(Mode {
        scalar,
        rotation,
        euler: false,
    })
}

fn anim_error(e: &crate::anim::AnimError) -> Box<rhai::EvalAltResult> {
    super::api_error::ApiError::new(
        super::ScriptErrorKind::Api,
        format!("the animation cannot be built: {e}"),
        "keys need finite, distinct times; interpolations must suit the joint",
    )
    .into_rhai()
}

impl AnimState {
    /// Builds the clip of the keys and bakes it, with the balance step when the animation
    /// has balances (`bake` does that part).
    fn bake_keys(
        &self,
        max_frames: usize,
        bake: impl FnOnce(&crate::anim::Clip) -> RhaiResult<crate::anim::Baked>,
    ) -> RhaiResult<crate::anim::Baked> {
        let sk = &self.skeleton.skeleton;
        let mut b = ClipBuilder::new(sk, self.name.clone());
        if self.looping {
            b.set_extrapolation(Extrapolation::Cycle);
        }
        if let Some(m) = self.default_mode {
            if let Some(s) = m.scalar {
                b.set_default_interpolation(s);
            }
            if let Some(r) = m.rotation {
                b.set_default_rotation_interpolation(r);
            }
        }
        self.set_joint_modes(&mut b)?;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (t, pose, joints) in &self.keys {
            lo = lo.min(*t);
            hi = hi.max(*t);
            match joints {
                None => b.key_pose(*t, pose),
                Some(j) => b.key_joints(*t, pose, j),
            }
            .map_err(|e| anim_error(&e))?;
        }
        let frames = ((hi - lo) * self.fps).ceil() + 1.0;
        #[allow(clippy::cast_precision_loss)]
        if !(frames <= max_frames as f64) {
            return limit(
                format!("the animation would bake {frames} frames, over the limit of {max_frames}"),
                "lower the frame rate or the duration, or raise Limits::max_frames",
            );
        }
        let clip = b.build().map_err(|e| anim_error(&e))?;
        let baked = if self.balance.is_empty() {
            bake_plain(sk, &clip, self.fps).map_err(|e| anim_error(&e))?
        } else {
            bake(&clip)?
        };
        // The bake samples the grid and every key's own time: up to `frames` plus the
        // keys (each at most `max_frames`, so the work above is bounded): 30,000 grid
        // frames and 1,000,000 keys baked 1,020,000 frames. The limit is on what is baked.
        if baked.frames.len() > max_frames {
            return limit(
                format!(
                    "the animation would bake {} frames (its frame grid and its keys' times), \
                     over the limit of {max_frames}",
                    baked.frames.len()
                ),
                "lower the frame rate or the duration, key fewer times, or raise \
                 Limits::max_frames",
            );
        }
        Ok(baked)
    }

    /// Each joint's own interpolation (`interpolate JOINT ...`) set on the clip builder `b`:
    /// `euler` or a rotation mode for a gimbal, a scalar and a rotation mode for a joint
    /// with a rotation, a scalar mode for the rest; a mode the joint cannot take is an error.
    fn set_joint_modes(&self, b: &mut ClipBuilder<'_>) -> RhaiResult<()> {
        let sk = &self.skeleton.skeleton;
        for (joint, m) in &self.joint_modes {
            let kind = *sk.joint(*joint).kind();
            let res = match kind {
                JointKind::Gimbal { .. } if m.euler => b.set_gimbal_mode(*joint, GimbalMode::Euler),
                JointKind::Gimbal { .. } if m.scalar.is_none() => {
                    b.set_gimbal_mode(*joint, GimbalMode::Rotation(m.rotation.unwrap_or_default()))
                }
                _ if m.euler => {
                    return api(
                        format!(
                            "`euler` interpolation is for gimbal joints, not the {} `{}`",
                            kind.type_name(),
                            sk.joint(*joint).name()
                        ),
                        "use it on gimbal joints only",
                    );
                }
                _ if kind.has_rotation() => {
                    if let Some(s) = m.scalar.filter(|_| kind.coord_count() > 0) {
                        b.set_joint_interpolation(*joint, s)
                            .map_err(|e| anim_error(&e))?;
                    }
                    b.set_joint_rotation_interpolation(*joint, m.rotation.unwrap_or_default())
                }
                _ => match m.scalar {
                    Some(s) => b.set_joint_interpolation(*joint, s),
                    None => {
                        return api(
                            format!(
                                "`{}` has no rotation to slerp, nlerp or squad",
                                sk.joint(*joint).name()
                            ),
                            "use step, linear, bezier, catmull-rom, bspline or an ease",
                        );
                    }
                },
            };
            res.map_err(|e| anim_error(&e))?;
        }
        Ok(())
    }

    /// The sampling rate (frames per second).
    pub(super) fn fps(&self) -> f64 {
        self.fps
    }

    /// `Ok` unless the animation is saved already; else the error with `hint`.
    pub(super) fn not_saved(&self, hint: &str) -> RhaiResult<()> {
        if self.saved {
            return api(format!("animation `{}` is already saved", self.name), hint);
        }
        Ok(())
    }
}

/// An animation under construction.
#[derive(Debug, Clone)]
pub struct AnimHandle(pub(super) Arc<Mutex<AnimState>>);

#[allow(clippy::cast_precision_loss)]
fn frame_time(k: usize, fps: f64) -> f64 {
    k as f64 / fps
}

/// Registers `animation`, its methods (`a.balance(..)` too) and `save_animation`, whose
/// balanced bakes stop at the run's `deadline`.
pub(crate) fn register(engine: &mut Engine, sink: &SharedSink, deadline: std::time::Instant) {
    engine.register_type_with_name::<AnimHandle>("Animation");
    engine.register_fn("animation", new_animation);
    register_frames(engine, sink);
    register_keys(engine, sink);
    super::api_anim_balance::register(engine, sink);
    let s = Arc::clone(sink);
    engine.register_fn("save_animation", move |a: AnimHandle| {
        save_animation(&a, &s, deadline)
    });
}

/// `animation(name, skeleton, fps)`: an empty animation at `fps` frames per second.
fn new_animation(name: Dynamic, skeleton: SkeletonHandle, fps: Dynamic) -> RhaiResult<AnimHandle> {
    let name = to_str(&name, "the animation name")?;
    let fps = to_f64(&fps, "the frame rate")?;
    if !(fps.is_finite() && (crate::export::MIN_FPS..=1000.0).contains(&fps)) {
        // `1e-320` in full is 320 digits.
        let got = if fps != 0.0 && fps.abs() < 1e-3 {
            format!("{fps:e}")
        } else {
            format!("{fps}")
        };
        return api(
            format!(
                "the frame rate must be from {} to 1000 frames per second, got {got}",
                crate::export::MIN_FPS
            ),
            "use a rate such as 24, 30 or 60",
        );
    }
    Ok(AnimHandle(Arc::new(Mutex::new(AnimState {
        name,
        skeleton,
        fps,
        frames: Vec::new(),
        keys: Vec::new(),
        default_mode: None,
        joint_modes: Vec::new(),
        looping: false,
        saved: false,
        balance: Vec::new(),
    }))))
}

/// The pose `p` is of the animation's skeleton; else an error with `hint`.
fn check_skeleton(st: &AnimState, p: &PoseValue, hint: &str) -> RhaiResult<()> {
    if Arc::ptr_eq(&st.skeleton.skeleton, &p.skeleton.skeleton) {
        return Ok(());
    }
    api(
        format!(
            "animation `{}` animates `{}`, but the pose is of `{}`",
            st.name,
            st.skeleton.skeleton.name(),
            p.skeleton.skeleton.name()
        ),
        hint,
    )
}

/// The baked style: `push`, and the frame getters `frame_count`, `fps`, `name`,
/// `next_time`, `time_of`.
fn register_frames(engine: &mut Engine, sink: &SharedSink) {
    let s = Arc::clone(sink);
    engine.register_fn(
        "push",
        move |a: &mut AnimHandle, p: PoseValue| -> RhaiResult<()> {
            let mut st = lock(&a.0);
            check_skeleton(
                &st,
                &p,
                "push poses made with pose(sk) of the animation's skeleton",
            )?;
            if !st.keys.is_empty() || !st.balance.is_empty() {
                return api(
                    format!("animation `{}` is keyed; push() adds baked frames", st.name),
                    "use either a.key(t, pose) or a.push(pose) in one animation",
                );
            }
            let max = lock(&s).limits.max_frames;
            if st.frames.len() >= max {
                return limit(
                    format!("an animation has at most {max} frames"),
                    "lower the frame rate or the duration, or raise Limits::max_frames",
                );
            }
            lock(&s).charge(p.pose.coords_all().len() + 4 * p.pose.rotations_all().len())?;
            st.frames.push(p.pose);
            Ok(())
        },
    );
    engine.register_get("frame_count", |a: &mut AnimHandle| {
        lock(&a.0).frames.len() as INT
    });
    engine.register_get("fps", |a: &mut AnimHandle| lock(&a.0).fps);
    engine.register_get("name", |a: &mut AnimHandle| lock(&a.0).name.clone());
    engine.register_get("next_time", |a: &mut AnimHandle| {
        let st = lock(&a.0);
        frame_time(st.frames.len(), st.fps)
    });
    engine.register_fn("time_of", |a: &mut AnimHandle, k: INT| -> RhaiResult<f64> {
        let st = lock(&a.0);
        let Ok(k) = usize::try_from(k) else {
            return api("a frame index is not negative", "frames count from 0");
        };
        Ok(frame_time(k, st.fps))
    });
    engine.register_fn("to_string", |a: &mut AnimHandle| {
        let st = lock(&a.0);
        format!(
            "animation `{}` ({} frames at {} fps)",
            st.name,
            st.frames.len(),
            st.fps
        )
    });
}

/// Adds a key at `t` seconds: the whole pose, or only `joints`.
fn add_key(
    a: &AnimHandle,
    s: &SharedSink,
    t: &Dynamic,
    p: PoseValue,
    joints: Option<Vec<JointId>>,
) -> RhaiResult<()> {
    let t = to_f64(t, "the key time")?;
    let mut st = lock(&a.0);
    if !t.is_finite() {
        return api(
            "a key time is not finite",
            "key times are seconds, e.g. 0.5",
        );
    }
    if !st.frames.is_empty() {
        return api(
            format!("animation `{}` has pushed frames; key() adds keys", st.name),
            "use either a.key(t, pose) or a.push(pose) in one animation",
        );
    }
    check_skeleton(&st, &p, "key poses of the animation's skeleton")?;
    // Each key is a frame of the bake and holds a whole pose until then: a loop of
    // `a.key(..)` on a 2,000-joint rig held 0.9 GB within the time limit, past the frame
    // limit and the number budget that `push` keeps.
    let max = lock(s).limits.max_frames;
    if st.keys.len() >= max {
        return limit(
            format!("an animation has at most {max} keys"),
            "key fewer times (the bake adds the frames between them), or raise \
             Limits::max_frames",
        );
    }
    lock(s).charge(p.pose.coords_all().len() + 4 * p.pose.rotations_all().len())?;
    st.keys.push((t, p.pose, joints));
    Ok(())
}

/// The keyed style: `key` (whole or partial), `interpolate` (default or per joint),
/// `looping`, `key_count`.
fn register_keys(engine: &mut Engine, sink: &SharedSink) {
    let s = Arc::clone(sink);
    engine.register_fn(
        "key",
        move |a: &mut AnimHandle, t: Dynamic, p: PoseValue| add_key(a, &s, &t, p, None),
    );
    let s = Arc::clone(sink);
    engine.register_fn(
        "key",
        move |a: &mut AnimHandle,
              t: Dynamic,
              p: PoseValue,
              joints: rhai::Array|
              -> RhaiResult<()> {
            let ids = joints
                .iter()
                .map(|j| {
                    p.skeleton
                        .joint_id(&super::value::to_str(j, "a joint name")?)
                })
                .collect::<RhaiResult<Vec<_>>>()?;
            add_key(a, &s, &t, p, Some(ids))
        },
    );
    engine.register_fn(
        "interpolate",
        |a: &mut AnimHandle, mode: &str| -> RhaiResult<()> {
            lock(&a.0).default_mode = Some(parse_mode(mode)?);
            Ok(())
        },
    );
    engine.register_fn(
        "interpolate",
        |a: &mut AnimHandle, joint: &str, mode: &str| -> RhaiResult<()> {
            let m = parse_mode(mode)?;
            let mut st = lock(&a.0);
            let id = st.skeleton.joint_id(joint)?;
            st.joint_modes.retain(|(j, _)| *j != id);
            st.joint_modes.push((id, m));
            Ok(())
        },
    );
    engine.register_fn("looping", |a: &mut AnimHandle, on: bool| {
        lock(&a.0).looping = on;
    });
    engine.register_get("key_count", |a: &mut AnimHandle| {
        lock(&a.0).keys.len() as INT
    });
}

/// `save_animation(a)`: bakes the keys (or takes the pushed frames) into the model, once.
fn save_animation(a: &AnimHandle, s: &SharedSink, deadline: std::time::Instant) -> RhaiResult<()> {
    let mut st = lock(&a.0);
    st.not_saved("save it once")?;
    if !st.keys.is_empty() {
        let max_frames = lock(s).limits.max_frames;
        let mut held = Vec::new();
        let baked = st.bake_keys(max_frames, |clip| {
            let (baked, drift) = super::api_anim_balance::bake(&st, clip, s, deadline)?;
            held = drift;
            Ok(baked)
        })?;
        let per_frame = st.skeleton.skeleton.coord_len() + 4 * st.skeleton.skeleton.rot_len();
        lock(s).charge(baked.frames.len().saturating_mul(per_frame))?;
        st.saved = true;
        st.keys.clear();
        let anim = BakedAnimation {
            name: st.name.clone(),
            skeleton: st.skeleton.index,
            fps: baked.fps,
            times: baked.times,
            frames: baked.frames,
            pins: Vec::new(),
            goals: Vec::new(),
            contacts: Vec::new(),
            balance: held
                .into_iter()
                .map(|held| crate::model::BalanceMetric {
                    animation: st.name.clone(),
                    held,
                })
                .collect(),
        };
        return lock(s).add_animation(anim);
    }
    if st.frames.is_empty() {
        return api(
            format!("animation `{}` has no keys or frames", st.name),
            "key poses with a.key(t, pose) or push frames with a.push(pose)",
        );
    }
    let fps = st.fps;
    let anim = BakedAnimation {
        name: st.name.clone(),
        skeleton: st.skeleton.index,
        fps,
        times: (0..st.frames.len()).map(|k| frame_time(k, fps)).collect(),
        frames: std::mem::take(&mut st.frames),
        pins: Vec::new(),
        goals: Vec::new(),
        contacts: Vec::new(),
        balance: Vec::new(),
    };
    st.saved = true;
    lock(s).add_animation(anim)
}

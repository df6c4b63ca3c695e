//! Animations from Rhai: `let a = animation("wave", sk, 30); a.push(p); save_animation(a);`
//!
//! Frames are baked: the `k`-th pushed pose is the frame at `t_k = k / fps`
//! (CONVENTIONS.md, Animation), the form every exporter and reader agrees on. An animation
//! is a handle (copies share it), since it accumulates frames as a builder does; its frames
//! count against [`Limits::max_frames`](super::Limits) and the model's number budget as they
//! are pushed.

use std::sync::{Arc, Mutex};

use rhai::{Dynamic, Engine, INT};

use super::api_error::{RhaiResult, api, limit};
use super::api_pose::PoseValue;
use super::api_skeleton::SkeletonHandle;
use super::sink::{SharedSink, lock};
use super::value::{to_f64, to_str};
use crate::model::BakedAnimation;
use crate::pose::Pose;

#[derive(Debug)]
struct AnimState {
    name: String,
    skeleton: SkeletonHandle,
    fps: f64,
    frames: Vec<Pose>,
    saved: bool,
}

/// An animation under construction.
#[derive(Debug, Clone)]
pub struct AnimHandle(Arc<Mutex<AnimState>>);

#[allow(clippy::cast_precision_loss)]
fn frame_time(k: usize, fps: f64) -> f64 {
    k as f64 / fps
}

/// Registers `animation`, its methods and `save_animation`.
pub(crate) fn register(engine: &mut Engine, sink: &SharedSink) {
    engine.register_type_with_name::<AnimHandle>("Animation");
    engine.register_fn(
        "animation",
        |name: Dynamic, skeleton: SkeletonHandle, fps: Dynamic| -> RhaiResult<AnimHandle> {
            let name = to_str(&name, "the animation name")?;
            let fps = to_f64(&fps, "the frame rate")?;
            if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
                return api(
                    format!("the frame rate must be in (0, 1000] frames per second, got {fps}"),
                    "use a rate such as 24, 30 or 60",
                );
            }
            Ok(AnimHandle(Arc::new(Mutex::new(AnimState {
                name,
                skeleton,
                fps,
                frames: Vec::new(),
                saved: false,
            }))))
        },
    );
    let s = Arc::clone(sink);
    engine.register_fn("push", move |a: &mut AnimHandle, p: PoseValue| -> RhaiResult<()> {
        let mut st = lock(&a.0);
        if !Arc::ptr_eq(&st.skeleton.skeleton, &p.skeleton.skeleton) {
            return api(
                format!(
                    "animation `{}` animates `{}`, but the pose is of `{}`",
                    st.name,
                    st.skeleton.skeleton.name(),
                    p.skeleton.skeleton.name()
                ),
                "push poses made with pose(sk) of the animation's skeleton",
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
    });
    engine.register_get("frame_count", |a: &mut AnimHandle| lock(&a.0).frames.len() as INT);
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
        format!("animation `{}` ({} frames at {} fps)", st.name, st.frames.len(), st.fps)
    });
    let s = Arc::clone(sink);
    engine.register_fn("save_animation", move |a: AnimHandle| -> RhaiResult<()> {
        let mut st = lock(&a.0);
        if st.saved {
            return api(format!("animation `{}` is already saved", st.name), "save it once");
        }
        if st.frames.is_empty() {
            return api(
                format!("animation `{}` has no frames", st.name),
                "push at least one pose with a.push(p)",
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
        };
        st.saved = true;
        lock(&s).add_animation(anim)
    });
}

//! Keyframe animation: curves over time (this module), and, above them, clips over
//! a skeleton and IK along time.
//!
//! # Module map
//! | file | idea |
//! | --- | --- |
//! | `error.rs` | [`AnimError`], the one error enum |
//! | `time.rs` | [`Extrapolation`] (clamp / cycle) and the frame grid [`FrameTimes`] |
//! | `key_times.rs` | `KeyTimes`: validated key times and where a time falls (both channels) |
//! | `key.rs` | authoring data: [`ScalarKey`], [`Interpolation`], [`Handles`], [`Handle`] |
//! | `ease.rs` | [`CubicBezierEase`]: CSS `cubic-bezier` timing functions and presets |
//! | `bezier.rs` | (time, value) Bezier segments, Newton + bisection solve of `x(u) = s` |
//! | `tangent.rs` | Catmull-Rom and auto-clamped (no overshoot) slopes |
//! | `tridiagonal.rs` | Thomas algorithm |
//! | `bspline.rs` | approximating uniform B-spline, interpolating (natural) spline |
//! | `segment.rs` | runtime form of one key interval |
//! | `block_cholesky.rs` | the frame solver's normal equations, one diagonal block at a time |
//! | `scalar_channel.rs` | [`ScalarChannel`]: value and velocity at any time |
//! | `slerp.rs` | quaternion log/exp, [`slerp()`], [`nlerp()`] with angular velocity |
//! | `squad.rs` | Shoemake's [`squad()`] |
//! | `rotation_channel.rs` | [`RotationChannel`]: rotation and angular velocity |
//! | `clip.rs` | [`Clip`]: channels over a skeleton, sampled into a pose |
//! | `clip_builder.rs` | [`ClipBuilder`]: keys from poses and channels, validated into a clip |
//! | `ik_track.rs` | [`IkTrack`]: an IK goal or pin over a time range, with blending |
//! | `frame_solver.rs` | [`FrameSolver`], the per-frame IK interface |
//! | `position_dls.rs` | [`PositionDls`]: position goals, nearest the interpolated pose |
//! | `ik_solver.rs` | [`IkFrameSolver`]: that, with `crate::ik`'s DLS as the fallback |
//! | `bake.rs` | [`bake()`]: frames at a rate with IK solved per frame, and metrics |
//! | `balance_options.rs` | [`BALANCE_OPTIONS`]: the options of `balance over ..`, in solves and animations |
//! | `balance_track.rs` | [`BalanceTrack`], [`BalancePass`], [`Balanced`]: the CoM kept over the support along time |
//! | `contacts.rs` | [`find_contacts`]: foot contacts found (low and slow), pinned ([`contact_tracks`]) |
//! | `footskate.rs` | [`foot_skate`] (Kovar et al. 2002) and [`largest_step`] (pops) |
//! | `cleanup.rs` | [`clean_up`]: contacts found, pinned, solved, skate before and after |
//! | `cleanup_report.rs` | [`Cleaned::report`]: what a cleanup found and measured, as text |
//! | `budget.rs` | the frame budget every sampler checks before it allocates ([`check_joint_frames`]) |
//! | `rates.rs` | the frame rates every layer accepts ([`fps_fits`], [`MIN_FPS`], [`MAX_FPS`]) |
//!
//! # Conventions
//! Time in seconds, f64 throughout. A channel is an immutable runtime object built
//! (and validated) once from its keys; evaluation never allocates and never
//! panics. Key times are strictly increasing; outside the key range a channel
//! clamps or cycles ([`Extrapolation`]). Every interpolant gives a value and its
//! time derivative. Only [`Interpolation::BSpline`] is approximating (it does not
//! pass through its keys); everything else interpolates.

mod bake;
mod balance_options;
mod balance_track;
mod bezier;
mod block_cholesky;
mod block_products;
mod bspline;
mod budget;
mod cleanup;
mod cleanup_report;
mod clip;
mod clip_builder;
mod contacts;
mod ease;
mod error;
mod footskate;
mod frame_solver;
mod ik_solver;
mod ik_track;
mod key;
mod key_times;
mod position_dls;
mod rates;
mod rotation_channel;
mod scalar_channel;
mod segment;
mod slerp;
mod squad;
mod tangent;
mod time;
mod tridiagonal;

#[cfg(test)]
mod curve_props;

pub use bake::{
    BakeMetrics, Baked, GIMBAL_WARNING_TOLERANCE, GOAL_MISS_TOLERANCE, GimbalWarning, GoalError,
    MeasuredRange, PinDrift, SolveStats, bake, bake_plain, bake_until,
};
pub use balance_options::{
    BALANCE_OPTIONS, BalanceOptionSpec, BalanceOptionUnit, animation_balance_options,
    balance_option,
};
pub use balance_track::{
    BalanceDrift, BalancePass, BalanceTrack, Balanced, DEFAULT_BALANCE_TOLERANCE, HOLD_SLACK,
};
pub use budget::{
    DEFAULT_MAX_JOINT_FRAMES, FrameBudgetError, check_joint_frames, grid_frames, max_joint_frames,
    set_max_joint_frames,
};
pub use cleanup::{Cleaned, clean_up, find_feet, frame_clip, resolve_feet};
pub use clip::{Clip, GimbalMode};
pub use clip_builder::ClipBuilder;
pub use contacts::{
    CONTACT_PARAMS, ContactInterval, ContactParamError, ContactParamSpec, ContactParams,
    ContactUnit, FootContacts, contact_tracks, contacts_on_path, find_contacts, pin_point,
    point_paths,
};
pub use ease::CubicBezierEase;
pub use error::AnimError;
pub use footskate::{FootSkate, foot_skate, largest_step};
pub use frame_solver::{
    FrameGoal, FrameReport, FrameSolver, GoalSettings, SolvedFrame, UnknownGoalPoint,
};
pub use ik_solver::IkFrameSolver;
pub use ik_track::{IkTarget, IkTrack, Ramp};
pub use key::{Handle, Handles, Interpolation, ScalarKey};
pub use key_times::MIN_KEY_GAP;
pub use position_dls::PositionDls;
pub use rates::{MAX_FPS, MIN_FPS, fps_fits};
pub use rotation_channel::{RotationChannel, RotationInterpolation, RotationKey, RotationSample};
pub use scalar_channel::{ScalarChannel, ScalarSample};
pub use slerp::{
    angular_velocity, nlerp, nlerp_with_velocity, quat_exp, quat_log, same_hemisphere, slerp,
    slerp_with_velocity,
};
pub use squad::{squad, squad_control, squad_with_velocity};
pub use time::{Extrapolation, FrameTimes, with_key_times};

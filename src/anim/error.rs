//! The one error enum of the animation layer.

/// Invalid input to a curve, channel or sampler of the animation layer.
///
/// Not reaching something (an IK target, say) is never an `AnimError`: these are
/// for data that cannot describe an animation at all. Indices name the offending key
/// in the order the caller gave the keys (0-based), so the language layer can point
/// at the key in the script.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnimError {
    /// Sampling would exceed the frame budget ([`super::check_joint_frames`]).
    #[error(transparent)]
    FrameBudget(#[from] super::FrameBudgetError),
    /// A channel was built from an empty key list.
    #[error("a channel needs at least one key")]
    NoKeys,
    /// Key times must be strictly increasing within a channel.
    #[error(
        "key {index} at t = {time} s is not after the previous key at t = {previous} s: \
         key times must be strictly increasing"
    )]
    KeyTimesNotIncreasing {
        /// Index of the offending key.
        index: usize,
        /// Its time (s).
        time: f64,
        /// The previous key's time (s).
        previous: f64,
    },
    /// Two keys closer than [`super::MIN_KEY_GAP`] (slopes over the gap would overflow).
    #[error(
        "key {index} at t = {time:e} s is less than a nanosecond after the previous key at \
         t = {previous:e} s: keys must be at least 1 ns apart"
    )]
    KeysTooClose {
        /// Index of the offending key.
        index: usize,
        /// Its time (s).
        time: f64,
        /// The previous key's time (s).
        previous: f64,
    },
    /// A key holds a NaN or infinite number.
    #[error("key {index}: its {what} is not a finite number")]
    NonFinite {
        /// Index of the offending key.
        index: usize,
        /// Which field: "time", "value", "handle", "rotation", ...
        what: &'static str,
    },
    /// A CSS-style `cubic-bezier(x1, y1, x2, y2)` ease whose x control values leave
    /// `[0, 1]` (time would run backwards) or which is not finite.
    #[error("ease cubic-bezier({x1}, {y1}, {x2}, {y2}): x1 and x2 must lie in [0, 1]")]
    EaseOutOfRange {
        /// First control point, time fraction.
        x1: f64,
        /// First control point, value fraction.
        y1: f64,
        /// Second control point, time fraction.
        x2: f64,
        /// Second control point, value fraction.
        y2: f64,
    },
    /// A Bezier handle with a negative time length, or a zero time length and a
    /// non-zero value offset (a vertical tangent: infinite velocity).
    #[error(
        "key {index}: bezier handle (dt = {dt} s, dv = {dv}) needs dt > 0 \
         (or dt = dv = 0)"
    )]
    BadHandle {
        /// Index of the offending key.
        index: usize,
        /// Handle time length (s).
        dt: f64,
        /// Handle value offset.
        dv: f64,
    },
    /// A rotation key that is not (close to) a unit quaternion.
    #[error("key {index}: rotation is not a unit quaternion (|q| = {norm})")]
    NotUnitQuaternion {
        /// Index of the offending key.
        index: usize,
        /// Its norm.
        norm: f64,
    },
    /// A sampling rate that is not a finite positive number of frames per second.
    #[error("frame rate {fps} must be a finite number of frames per second > 0")]
    BadFrameRate {
        /// The rate given (1/s).
        fps: f64,
    },
    /// A time range whose end is before its start, or which is not finite.
    #[error("time range [{start}, {end}] s is not a finite range with start <= end")]
    BadTimeRange {
        /// Start (s).
        start: f64,
        /// End (s).
        end: f64,
    },
    /// A joint handle that does not belong to the clip's skeleton.
    #[error("joint #{index} is not a joint of skeleton `{skeleton}`")]
    UnknownJoint {
        /// The handle's index.
        index: usize,
        /// The skeleton's name.
        skeleton: String,
    },
    /// A coordinate index past the joint's coordinate count.
    #[error("joint `{joint}` ({kind}) has {}; there is no coordinate {index}", crate::plural::count(*count, "coordinate"))]
    NoSuchCoordinate {
        /// The joint's name.
        joint: String,
        /// Its kind's keyword.
        kind: &'static str,
        /// The index asked for (0-based).
        index: usize,
        /// How many it has.
        count: usize,
    },
    /// A rotation key (or a rotation interpolation) for a joint without a quaternion.
    #[error("joint `{joint}` ({kind}) has no rotation channel: only the root and free joints do")]
    NoRotationChannel {
        /// The joint's name.
        joint: String,
        /// Its kind's keyword.
        kind: &'static str,
    },
    /// A gimbal mode for a joint that is not a gimbal joint.
    #[error(
        "joint `{joint}` ({kind}) is not a gimbal joint: only gimbal joints choose Euler or rotation interpolation"
    )]
    NotGimbal {
        /// The joint's name.
        joint: String,
        /// Its kind's keyword.
        kind: &'static str,
    },
    /// A pose (or a clip) made for another skeleton.
    #[error(
        "pose has {coords} coordinates and {rotations} rotations; the skeleton needs \
         {expected_coords} and {expected_rotations}"
    )]
    PoseMismatch {
        /// Plain coordinates in the pose.
        coords: usize,
        /// Quaternions in the pose.
        rotations: usize,
        /// Plain coordinates the skeleton needs.
        expected_coords: usize,
        /// Quaternions the skeleton needs.
        expected_rotations: usize,
    },
    /// An IK track whose range or blend times are not usable.
    #[error(
        "IK track on `{effector}`: range [{start}, {end}] s with blend in {blend_in} s and \
         out {blend_out} s is invalid (need finite times, start <= end and blends >= 0)"
    )]
    BadIkTrack {
        /// The effector's name.
        effector: String,
        /// Range start (s).
        start: f64,
        /// Range end (s).
        end: f64,
        /// Blend-in time (s).
        blend_in: f64,
        /// Blend-out time (s).
        blend_out: f64,
    },
    /// A balance track whose range, support or tolerance is not usable.
    #[error("balance track over [{start}, {end}] s is invalid: {why}")]
    BadBalanceTrack {
        /// Range start (s).
        start: f64,
        /// Range end (s).
        end: f64,
        /// What is wrong.
        why: &'static str,
    },
    /// The frame solver refused a frame's goals (invalid input, not "unreachable").
    #[error("IK solve at t = {time} s failed: {message}")]
    Solver {
        /// The frame's time (s).
        time: f64,
        /// The solver's error, rendered.
        message: String,
    },
    /// The bake's [`Cancel`](crate::ik::Cancel) fired (Ctrl-C, a time limit) before the
    /// frame at `time`: nothing is kept of a partial bake.
    #[error("baking was cancelled at t = {time} s")]
    Cancelled {
        /// The time of the first frame not baked (s).
        time: f64,
    },
}

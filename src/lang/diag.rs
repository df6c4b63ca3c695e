//! The diagnostics of the Kinema language: one miette `Diagnostic` enum with a stable
//! code per variant (`kinema::unknown_joint`, ...), a labelled span and, where we can
//! offer one, a help line.
//!
//! A [`LangError`] holds spans only; [`Diagnostic`](crate::lang::Diagnostic) pairs it with
//! the file it points into, and [`Diagnostics`](crate::lang::Diagnostics) is every
//! diagnostic of one run (errors and warnings, in source order).

use miette::SourceSpan;
use thiserror::Error;

// Many variants share the shape message/label/span/help on purpose: each is its own
// diagnostic code with its own label text, which miette derives per variant.
/// Every error and warning the language reports. The code of a variant never changes.
#[derive(Debug, Clone, PartialEq, Error, miette::Diagnostic)]
pub enum LangError {
    /// The source does not follow the grammar.
    #[error("{message}")]
    #[diagnostic(code(kinema::syntax))]
    Syntax {
        /// "expected ..., found ...".
        message: String,
        /// Label text.
        label: String,
        /// Where parsing stopped.
        #[label("{label}")]
        span: SourceSpan,
        /// A hint, if any.
        #[help]
        help: Option<String>,
    },

    /// A `{` that is never closed, or a `}` that closes nothing (found when a file does
    /// not parse, by [`crate::lang::syntax::recover`]).
    #[error("{message}")]
    #[diagnostic(code(kinema::syntax))]
    Brace {
        /// "the `{` of joint `l_elbow` at 14:77 is never closed".
        message: String,
        /// Label text.
        label: String,
        /// The brace.
        #[label(primary, "{label}")]
        span: SourceSpan,
        /// Second label's text.
        context_label: String,
        /// Where the construct should have ended, or the block a `}` follows.
        #[label("{context_label}")]
        context: Option<SourceSpan>,
        /// How to fix it.
        #[help]
        help: Option<String>,
    },

    /// Brackets or expressions nested deeper than the language allows.
    #[error("{what} nested too deeply (more than {limit} levels)")]
    #[diagnostic(
        code(kinema::nesting),
        help("flatten the script; deeper nesting is refused to keep the parser safe")
    )]
    Nesting {
        /// "parentheses", "braces", "expression".
        what: &'static str,
        /// The limit.
        limit: usize,
        /// Where the limit was crossed.
        #[label("level {limit} is crossed here")]
        span: SourceSpan,
    },

    /// A joint name that the skeleton does not have.
    #[error("unknown joint `{name}` in skeleton `{skeleton}`")]
    #[diagnostic(code(kinema::unknown_joint))]
    UnknownJoint {
        /// The name as written.
        name: String,
        /// The skeleton searched.
        skeleton: String,
        /// Where it is written.
        #[label("not a joint of `{skeleton}`")]
        span: SourceSpan,
        /// "did you mean ...?"
        #[help]
        help: Option<String>,
    },

    /// A skeleton name that is not declared.
    #[error("unknown skeleton `{name}`")]
    #[diagnostic(code(kinema::unknown_skeleton))]
    UnknownSkeleton {
        /// The name.
        name: String,
        /// Where.
        #[label("no skeleton of this name")]
        span: SourceSpan,
        /// "did you mean ...?"
        #[help]
        help: Option<String>,
    },

    /// A pose name that is not declared (before this point).
    #[error("unknown pose `{name}`")]
    #[diagnostic(code(kinema::unknown_pose))]
    UnknownPose {
        /// The name.
        name: String,
        /// Where.
        #[label("no pose of this name is declared before here")]
        span: SourceSpan,
        /// "did you mean ...?"
        #[help]
        help: Option<String>,
    },

    /// A constant that no `let` declares.
    #[error("unknown constant `{name}`")]
    #[diagnostic(code(kinema::unknown_constant))]
    UnknownConstant {
        /// The name.
        name: String,
        /// Where.
        #[label("not declared by a `let` before here")]
        span: SourceSpan,
        /// "did you mean ...?"
        #[help]
        help: Option<String>,
    },

    /// A function the language does not have.
    #[error("unknown function `{name}`")]
    #[diagnostic(code(kinema::unknown_function))]
    UnknownFunction {
        /// The name.
        name: String,
        /// Where.
        #[label("not a function")]
        span: SourceSpan,
        /// Suggestion and the list of functions.
        #[help]
        help: Option<String>,
    },

    /// An IK method the language does not know.
    #[error("unknown IK method `{name}`")]
    #[diagnostic(code(kinema::unknown_method))]
    UnknownMethod {
        /// The name.
        name: String,
        /// Where.
        #[label("not an IK method")]
        span: SourceSpan,
        /// Suggestion and the list of methods.
        #[help]
        help: Option<String>,
    },

    /// A parameter the IK method does not take.
    #[error("IK method `{method}` has no parameter `{name}`")]
    #[diagnostic(code(kinema::unknown_param))]
    UnknownParam {
        /// The method.
        method: String,
        /// The parameter.
        name: String,
        /// Where.
        #[label("unknown parameter")]
        span: SourceSpan,
        /// Suggestion and the list of parameters.
        #[help]
        help: Option<String>,
    },

    /// `joint.field` with a field the joint does not have.
    #[error("{message}")]
    #[diagnostic(code(kinema::unknown_field))]
    UnknownField {
        /// What went wrong.
        message: String,
        /// Where.
        #[label("{label}")]
        span: SourceSpan,
        /// Label text.
        label: String,
        /// Suggestion.
        #[help]
        help: Option<String>,
    },

    /// The wrong number of values, arguments or axes.
    #[error("{message}")]
    #[diagnostic(code(kinema::arity))]
    Arity {
        /// What was expected and found.
        message: String,
        /// Label text.
        label: String,
        /// Where.
        #[label("{label}")]
        span: SourceSpan,
        /// How to write it.
        #[help]
        help: Option<String>,
    },

    /// A quantity of the wrong dimension (an angle where a length belongs, ...).
    #[error("unit mismatch: expected {expected}, found {found}")]
    #[diagnostic(code(kinema::unit_mismatch))]
    UnitMismatch {
        /// "an angle", "a length", ...
        expected: String,
        /// What the expression is.
        found: String,
        /// Where.
        #[label("this is {found}")]
        span: SourceSpan,
        /// How to fix it.
        #[help]
        help: Option<String>,
    },

    /// A bare number where an angle or a time is needed.
    #[error("{expected} needs a unit")]
    #[diagnostic(code(kinema::missing_unit))]
    MissingUnit {
        /// "an angle" or "a time".
        expected: &'static str,
        /// Where.
        #[label("a bare number")]
        span: SourceSpan,
        /// The units to choose from.
        #[help]
        help: Option<String>,
    },

    /// A value of the wrong kind (a rotation where a number belongs, ...).
    #[error("type mismatch: expected {expected}, found {found}")]
    #[diagnostic(code(kinema::type_mismatch))]
    TypeMismatch {
        /// What belongs here.
        expected: String,
        /// What was written.
        found: String,
        /// Where.
        #[label("this is {found}")]
        span: SourceSpan,
        /// How to write it.
        #[help]
        help: Option<String>,
    },

    /// A name declared twice in the same namespace.
    #[error("duplicate {kind} `{name}`")]
    #[diagnostic(
        code(kinema::duplicate_name),
        help("names of {kind}s must be unique; rename one of them")
    )]
    DuplicateName {
        /// "joint", "pose", "skeleton", ...
        kind: &'static str,
        /// The name.
        name: String,
        /// The second declaration.
        #[label(primary, "declared again here")]
        span: SourceSpan,
        /// The first declaration (in the same file), if known.
        #[label("first declared here")]
        first: Option<SourceSpan>,
    },

    /// A parameter that `pin ... auto(..)` does not take ([`crate::anim::CONTACT_PARAMS`]).
    #[error("`auto` has no parameter `{name}`")]
    #[diagnostic(code(kinema::unknown_param))]
    UnknownContactParam {
        /// The parameter.
        name: String,
        /// Where.
        #[label("unknown parameter")]
        span: SourceSpan,
        /// Suggestion and the list of parameters.
        #[help]
        help: Option<String>,
    },

    /// An option that `retarget` does not take ([`crate::retarget::RETARGET_OPTIONS`],
    /// [`crate::anim::CONTACT_PARAMS`]).
    #[error("`retarget` has no option `{name}`")]
    #[diagnostic(code(kinema::unknown_option))]
    UnknownRetargetOption {
        /// The option.
        name: String,
        /// Where.
        #[label("unknown option")]
        span: SourceSpan,
        /// Suggestion and the list of options.
        #[help]
        help: Option<String>,
    },

    /// An option or assignment given twice.
    #[error("`{option}` is given twice")]
    #[diagnostic(code(kinema::duplicate_option), help("remove one of them"))]
    DuplicateOption {
        /// The option or joint.
        option: String,
        /// The second one.
        #[label(primary, "given again here")]
        span: SourceSpan,
        /// The first one.
        #[label("first given here")]
        first: SourceSpan,
    },

    /// Key times that do not strictly increase.
    #[error("{}", time_order_message(*time, *prev))]
    #[diagnostic(
        code(kinema::time_order),
        help("sort the keys by time; two keys may not share a time")
    )]
    TimeOrder {
        /// This key's time (seconds).
        time: f64,
        /// The previous key's time (seconds).
        prev: f64,
        /// This key.
        #[label(primary, "this key is at {time} s")]
        span: SourceSpan,
        /// The previous key (labelled "first declared here" for the same time).
        #[label("{}", if time == prev { "first declared here".to_owned() } else { format!("the previous key is at {prev} s") })]
        prev_span: SourceSpan,
    },

    /// A file imports itself, directly or through others.
    #[error("import cycle: {chain}")]
    #[diagnostic(
        code(kinema::import_cycle),
        help(
            "break the cycle: move shared definitions into a file that imports nothing from the cycle"
        )
    )]
    ImportCycle {
        /// `a.kin -> b.kin -> a.kin`.
        chain: String,
        /// The import that closes the cycle.
        #[label("this import closes the cycle")]
        span: SourceSpan,
    },

    /// An import that cannot be read.
    #[error("cannot import `{path}`: {reason}")]
    #[diagnostic(code(kinema::import))]
    Import {
        /// The path as written.
        path: String,
        /// The I/O error (never a byte of the file).
        reason: String,
        /// The import.
        #[label("cannot read this file")]
        span: SourceSpan,
        /// How to fix it: where paths start, or how to allow a folder.
        #[help]
        help: String,
    },

    /// The main file cannot be read or is not text (an import that cannot be read is
    /// [`LangError::Import`]).
    #[error("cannot read `{path}`: {reason}")]
    #[diagnostic(code(kinema::read))]
    Read {
        /// The path given.
        path: String,
        /// What is wrong ("the file is not UTF-8 text: ...").
        reason: String,
        /// How to fix it.
        #[help]
        help: Option<String>,
    },

    /// A value outside a joint limit (warning).
    #[error("`{joint}` {value} is outside its limit {limit}")]
    #[diagnostic(code(kinema::limit), severity(Warning))]
    Limit {
        /// The joint (and coordinate).
        joint: String,
        /// The value, with its unit.
        value: String,
        /// The limit `lo..hi`.
        limit: String,
        /// The value.
        #[label("outside {limit}")]
        span: SourceSpan,
        /// What the evaluator does with it.
        #[help]
        help: Option<String>,
    },

    /// A gimbal joint at or near gimbal lock (warning).
    #[error(
        "gimbal `{joint}` ({order}) is {distance} from gimbal lock: its middle angle is {middle}"
    )]
    #[diagnostic(code(kinema::gimbal_lock), severity(Warning))]
    GimbalLock {
        /// The joint.
        joint: String,
        /// Its rotation order.
        order: String,
        /// The middle angle (degrees, formatted).
        middle: String,
        /// How far from lock (degrees, formatted).
        distance: String,
        /// The value.
        #[label("first and third axes line up here; one degree of freedom is lost")]
        span: SourceSpan,
        /// Advice.
        #[help]
        help: Option<String>,
    },

    /// A bad axis: zero length, not perpendicular, not orthonormal.
    #[error("{message}")]
    #[diagnostic(code(kinema::axis))]
    Axis {
        /// What is wrong.
        message: String,
        /// Where.
        #[label("this axis")]
        span: SourceSpan,
        /// How to fix it.
        #[help]
        help: Option<String>,
    },

    /// A range with its ends the wrong way round or empty.
    #[error("{message}")]
    #[diagnostic(code(kinema::range), help("write the smaller end first: `lo..hi`"))]
    Range {
        /// What is wrong.
        message: String,
        /// The range.
        #[label("this range")]
        span: SourceSpan,
    },

    /// A value that is not allowed here (negative weight, zero fps, division by zero, ...).
    #[error("{message}")]
    #[diagnostic(code(kinema::value))]
    Value {
        /// What is wrong.
        message: String,
        /// Label text.
        label: String,
        /// Where.
        #[label("{label}")]
        span: SourceSpan,
        /// How to fix it.
        #[help]
        help: Option<String>,
    },

    /// An interpolant that does not fit the joint (slerp on a hinge, ...).
    #[error("{message}")]
    #[diagnostic(code(kinema::interpolation))]
    Interpolation {
        /// What is wrong.
        message: String,
        /// The mode.
        #[label("not for this joint")]
        span: SourceSpan,
        /// What fits.
        #[help]
        help: Option<String>,
    },

    /// A frame time (`12f`) where no `fps` is known.
    #[error("`f` (frames) needs the animation's `fps`")]
    #[diagnostic(
        code(kinema::no_fps),
        help("add `fps 30` (before the keys) to the animation, or write the time in `s` or `ms`")
    )]
    NoFps {
        /// The frame count.
        #[label("frames, but no fps is declared before here")]
        span: SourceSpan,
    },

    /// An animation whose sampling would exceed the frame budget
    /// ([`crate::anim::check_joint_frames`]).
    #[error("{message}")]
    #[diagnostic(
        code(kinema::frame_budget),
        help(
            "lower `fps` or the time range; a longer take can raise the budget with \
             `--max-frames N` (joint-frames: frames times joints)"
        )
    )]
    FrameBudget {
        /// How many joint-frames were asked for, and the budget.
        message: String,
        /// The last key (where the time range ends).
        #[label("the animation ends here")]
        span: SourceSpan,
        /// The `fps` value, when the animation declares one.
        #[label("sampled at this rate")]
        fps: Option<SourceSpan>,
    },

    /// A pose or goal used with a skeleton it does not belong to.
    #[error("{message}")]
    #[diagnostic(code(kinema::skeleton_mismatch))]
    SkeletonMismatch {
        /// What is wrong.
        message: String,
        /// Where.
        #[label("{label}")]
        span: SourceSpan,
        /// Label text.
        label: String,
        /// How to fix it.
        #[help]
        help: Option<String>,
    },

    /// Goals of one solve asking for different IK methods.
    #[error("the goals of one solve must use one IK method")]
    #[diagnostic(
        code(kinema::solver_conflict),
        help(
            "goals are solved together (stacked); use the same method, or split them into two solves"
        )
    )]
    SolverConflict {
        /// The second method.
        #[label(primary, "this method")]
        span: SourceSpan,
        /// The first method.
        #[label("differs from this one")]
        first: SourceSpan,
    },

    /// A name that file formats cannot carry.
    #[error("the name `{name}` is {len} bytes long; names are at most 63 bytes")]
    #[diagnostic(
        code(kinema::name),
        help("glTF and BVH tools keep names up to 63 bytes unchanged; shorten it")
    )]
    Name {
        /// The name.
        name: String,
        /// Its length in bytes.
        len: usize,
        /// Where.
        #[label("too long")]
        span: SourceSpan,
    },

    /// An animation without keys.
    #[error("animation `{name}` has no keys")]
    #[diagnostic(
        code(kinema::no_keys),
        help("add a key such as `0s: rest_pose` or `0s: {{ elbow = 0deg }}`")
    )]
    NoKeys {
        /// The animation.
        name: String,
        /// Its name.
        #[label("no `TIME: POSE` line in this animation")]
        span: SourceSpan,
    },

    /// A quaternion that is not unit length (warning; it is normalised).
    #[error("quaternion has length {norm}; it is normalised")]
    #[diagnostic(
        code(kinema::quat_norm),
        severity(Warning),
        help("write a unit quaternion (w, x, y, z), or use rot(axis, angle)")
    )]
    QuatNorm {
        /// Its length (formatted).
        norm: String,
        /// Where.
        #[label("not unit length")]
        span: SourceSpan,
    },

    /// A gimbal joint near lock in a sampled frame or an IK result (warning): the checker's
    /// [`LangError::GimbalLock`] sees key values, this one what the evaluator made of them.
    #[error("{message}")]
    #[diagnostic(code(kinema::gimbal_lock), severity(Warning))]
    GimbalLockAt {
        /// What came near lock, where and when.
        message: String,
        /// The animation or pose.
        #[label("here")]
        span: SourceSpan,
        /// Why it matters.
        #[help]
        help: Option<String>,
    },

    /// A pin or IK range that lies (partly) outside the animation's keys (warning).
    #[error("{message}")]
    #[diagnostic(code(kinema::anim_range), severity(Warning))]
    TrackRange {
        /// Which range, and the animation's.
        message: String,
        /// The statement.
        #[label("{label}")]
        span: SourceSpan,
        /// The label.
        label: String,
        /// What happens there.
        #[help]
        help: Option<String>,
    },

    /// Two goals (a pin and an IK goal, say) on one effector at overlapping times (warning).
    #[error("{message}")]
    #[diagnostic(code(kinema::goal_overlap), severity(Warning))]
    GoalOverlap {
        /// Which goals and when.
        message: String,
        /// The later statement.
        #[label("overlaps the other goal")]
        span: SourceSpan,
        /// The earlier statement.
        #[label("this one")]
        other: SourceSpan,
        /// What the solver does then.
        #[help]
        help: Option<String>,
    },

    /// An animation IK goal out of reach at some frames (warning).
    #[error("{message}")]
    #[diagnostic(code(kinema::ik_unreached), severity(Warning))]
    GoalUnreached {
        /// The goal, its worst error and when.
        message: String,
        /// The goal.
        #[label("not reached at every frame")]
        span: SourceSpan,
        /// What to change.
        #[help]
        help: Option<String>,
    },

    /// A construct the kinematics core does not support (yet).
    #[error("{message}")]
    #[diagnostic(code(kinema::unsupported))]
    Unsupported {
        /// What is not supported.
        message: String,
        /// Where.
        #[label("not supported here")]
        span: SourceSpan,
        /// What to use instead.
        #[help]
        help: Option<String>,
    },

    /// A `retarget` file that cannot be read, or a motion that cannot be moved.
    #[error("cannot retarget `{path}`: {message}")]
    #[diagnostic(code(kinema::retarget))]
    Retarget {
        /// The file as written (the motion file, or the map file).
        path: String,
        /// Why.
        message: String,
        /// What the label calls the string: `this file`, `this map file`.
        label: &'static str,
        #[label("{label}")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    /// A `generate` script failed (or no generator runs in this context).
    #[error("generator `{path}` failed: {message}")]
    #[diagnostic(code(kinema::generate))]
    Generate {
        /// The script's path as written.
        path: String,
        /// The script's own diagnostic (with its file, line and column when known).
        message: String,
        /// Where.
        #[label("this script")]
        span: SourceSpan,
        /// The script's hint.
        #[help]
        help: Option<String>,
    },

    /// The kinematics core refused the lowered data.
    #[error("{message}")]
    #[diagnostic(code(kinema::eval))]
    Eval {
        /// The core's message.
        message: String,
        /// The item that failed.
        #[label("while evaluating this")]
        span: SourceSpan,
    },
}

/// "duplicate key time 0.5 s" for two keys at one time, else the order that is wrong.
fn time_order_message(time: f64, prev: f64) -> String {
    if time == prev {
        format!("duplicate key time {time} s")
    } else {
        format!("key times must strictly increase: {time} s comes after {prev} s")
    }
}

impl LangError {
    /// The `kinema::import` diagnostic of `import "rel"` failing with `e`: a refused read
    /// hints at `--allow-path`, any other at how paths resolve.
    #[must_use]
    pub fn import(rel: &str, e: &std::io::Error, span: crate::lang::ast::Span) -> Self {
        let help = if crate::files::OutsideScope::is(e) {
            crate::files::ALLOW_PATH_HELP
        } else {
            "import paths are relative to the importing file"
        };
        LangError::Import {
            path: rel.to_owned(),
            reason: e.to_string(),
            span: span.into(),
            help: help.to_owned(),
        }
    }

    /// True for warnings (`kinema::limit`, `kinema::gimbal_lock`, `kinema::quat_norm`,
    /// `kinema::anim_range`, `kinema::goal_overlap`, `kinema::ik_unreached`).
    #[must_use]
    pub fn is_warning(&self) -> bool {
        matches!(
            self,
            LangError::Limit { .. }
                | LangError::GimbalLock { .. }
                | LangError::QuatNorm { .. }
                | LangError::GimbalLockAt { .. }
                | LangError::TrackRange { .. }
                | LangError::GoalOverlap { .. }
                | LangError::GoalUnreached { .. }
        )
    }

    /// The offset of the primary span (used to sort diagnostics in source order).
    #[must_use]
    pub fn offset(&self) -> usize {
        use miette::Diagnostic as _;
        self.labels()
            .and_then(|mut l| l.next())
            .map_or(0, |l| l.offset())
    }
}

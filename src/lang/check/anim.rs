//! Checking `animation` items: keys in strictly increasing time, easing, interpolation
//! choices that fit the joint, IK and pin goals over time ranges.

use foldhash::{HashMap, HashMapExt as _};

use crate::lang::ast::{
    AnimStmt, Animation, Easing, Expr, Held, Ident, InterpMode, Key, KeyValue, Path, Range, Span,
    Track,
};
use crate::lang::check::anim_tracks::{TrackSpan, warn_tracks};
use crate::lang::check::contact::contact_params;
use crate::lang::check::expr::{Env, Poison, Sink, V, scalar, time, vec3};
use crate::lang::check::fits;
use crate::lang::check::goal::{goal, positive};
use crate::lang::check::pose::{REST, body, find_joint};
use crate::lang::check::program::{
    AnimationDef, AutoPinDef, IkTrackDef, JointKindDef, KeyDef, KeyValueDef, Origin, PinDef,
    SkeletonDef, TargetDef, Timed,
};
use crate::lang::check::value::fmt_num;
use crate::lang::check::{Checker, Namespace};
use crate::lang::diag::LangError;

impl Checker<'_> {
    /// Checks an `animation` item: its options once each, its keys in time order, its
    /// interpolations against the joints, its IK and pin tracks, then the whole clip.
    /// A retargeted one (`= retarget "FILE"`) takes its keys and rate from the file
    /// (`retarget.rs`), and its body may not add keys.
    pub(crate) fn animation(
        &mut self,
        a: &Animation,
        file: usize,
        from: &std::path::Path,
        sink: &mut Sink,
    ) {
        let name_ok = self.name_ok(&a.name, "animation", sink);
        let fresh = self.claim(Namespace::Animation, &a.name, file, sink);
        let Some(si) = self.find_skeleton(&a.skeleton, sink) else {
            // Still check the expressions we can, without the skeleton.
            return;
        };
        let mut st = AnimState::new(a, si, file);
        if let Some(r) = &a.source {
            if let Some(got) = self.retargeted(r, si, file, from, sink) {
                // The file's frames, each a key: the first that does not fit is said at the
                // file's name.
                for k in &got.keys {
                    if let KeyValueDef::Partial(values) = &k.value {
                        let before = sink.errors.len();
                        let what =
                            format!("the frame of `{}` at {} s", st.def.name, fmt_num(k.time));
                        self.key_fits(si, what, values, &[], r.path_span, sink);
                        if sink.errors.len() > before {
                            break;
                        }
                    }
                }
                st.def.keys = got.keys;
                st.def.fps = Some(got.fps);
                st.def.default_interp = Some(InterpMode::Linear);
            }
            for stmt in &a.stmts {
                if let AnimStmt::Key(k) = stmt {
                    sink.errors.push(LangError::Value {
                        message: "a retargeted animation takes its keys from its file".to_owned(),
                        label: "a key".to_owned(),
                        span: k.span.into(),
                        help: Some(
                            "pin or solve on top of the motion (`pin`, `ik`), or key a new `animation`"
                                .to_owned(),
                        ),
                    });
                }
            }
        }
        for stmt in &a.stmts {
            if a.source.is_some() && matches!(stmt, AnimStmt::Key(_)) {
                continue;
            }
            self.anim_stmt(stmt, &mut st, sink);
        }
        self.finish_animation(a, st, sink);
        if name_ok && fresh {
            self.anim_names
                .insert(a.name.name.clone(), self.program.animations.len() - 1);
        }
    }

    /// Checks one statement of an animation body against its skeleton and the options so far.
    fn anim_stmt(&self, stmt: &AnimStmt, st: &mut AnimState, sink: &mut Sink) {
        let env = Env {
            lets: &self.lets,
            failed_lets: &self.failed_lets,
            fps: st.def.fps,
        };
        let sk = &self.program.skeletons[st.def.skeleton];
        match stmt {
            AnimStmt::Fps(e, span) => st.fps(e, *span, &env, sink),
            AnimStmt::Loop(span) | AnimStmt::Clamp(span) => {
                if st.once("loop/clamp".to_owned(), *span, sink) {
                    st.def.looping = matches!(stmt, AnimStmt::Loop(_));
                }
            }
            AnimStmt::Interpolate {
                joint,
                mode,
                mode_span,
                span,
            } => st.interpolate(sk, joint.as_ref(), (*mode, *mode_span), *span, sink),
            AnimStmt::Key(k) => self.key(k, st, &env, sink),
            AnimStmt::Track(t) => self.track(t, st, &env, sink),
            AnimStmt::PinAuto {
                effectors,
                params,
                span,
            } => {
                let mut points: Vec<V<usize>> =
                    effectors.iter().map(|e| find_joint(sk, e, sink)).collect();
                // One effector twice would be two pins pulling it at once.
                for (i, e) in effectors.iter().enumerate() {
                    if let Some(first) = effectors[..i].iter().find(|f| f.name == e.name) {
                        sink.errors.push(LangError::DuplicateOption {
                            option: e.name.clone(),
                            span: e.span.into(),
                            first: first.span.into(),
                        });
                        points[i] = Err(Poison);
                    }
                }
                let params = contact_params(params, &env, sink);
                let points: Option<Vec<usize>> = points.into_iter().map(Result::ok).collect();
                if let (Some(effectors), Ok(params)) = (points, params) {
                    st.def.auto_pins.push(AutoPinDef {
                        effectors,
                        params,
                        origin: Origin {
                            file: st.file,
                            span: *span,
                        },
                    });
                }
            }
        }
    }

    /// Checks an `ik`, `pin` or `balance` held over a time range: what it holds (against
    /// the skeleton), then the range, then the blend (a balance's must fit in its range).
    fn track(&self, t: &Track, st: &mut AnimState, env: &Env<'_>, sink: &mut Sink) {
        let sk = &self.program.skeletons[st.def.skeleton];
        let stmt_span = written(t.span, &t.during, t.blend.as_ref());
        match &t.what {
            Held::Ik(g) => {
                let r = goal(sk, g, st.file, env, sink);
                crate::lang::check::balance::no_priority_in_animation(g, sink);
                let range = time_range(&t.during, env, sink);
                let blend = blend_time(t.blend.as_ref(), env, sink);
                if let (Ok((goal, m)), Ok(range), Ok(blend)) = (r, range, blend) {
                    st.track(false, goal.effector, range, blend, stmt_span);
                    let what = IkTrackDef {
                        goal,
                        method: m.map(|m| m.0),
                    };
                    st.def.ik.push(Timed { what, range, blend });
                }
            }
            Held::Pin(effector) => {
                let j = find_joint(sk, effector, sink);
                let range = time_range(&t.during, env, sink);
                let blend = blend_time(t.blend.as_ref(), env, sink);
                if let (Ok(effector), Ok(range), Ok(blend)) = (j, range, blend) {
                    st.track(true, effector, range, blend, stmt_span);
                    let origin = Origin {
                        file: st.file,
                        span: t.span,
                    };
                    let what = PinDef { effector, origin };
                    st.def.pins.push(Timed { what, range, blend });
                }
            }
            Held::Balance(balance) => {
                let b = crate::lang::check::balance::balance(sk, balance, st.file, env, sink);
                let only = crate::lang::check::balance::animation_options(balance, sink);
                let range = time_range(&t.during, env, sink);
                let blend = balance_blend(t.blend.as_ref(), range.as_ref().ok(), env, sink);
                if let (Ok(b), Ok(()), Ok(range), Ok(blend)) = (b, only, range, blend) {
                    let _ = crate::lang::check::balance::no_overlap(
                        &st.def.balance,
                        range,
                        t.during.span,
                        sink,
                    );
                    st.def.balance.push(Timed {
                        what: b,
                        range,
                        blend,
                    });
                }
            }
        }
    }

    /// Checks a keyframe: its time after the previous key's, its pose on the animation's
    /// skeleton, its easing.
    fn key(&self, k: &Key, st: &mut AnimState, env: &Env<'_>, sink: &mut Sink) {
        let si = st.def.skeleton;
        let t = time(&k.time, env, sink);
        let value = match &k.value {
            KeyValue::Pose(id) if id.name == REST => Some(KeyValueDef::Rest),
            KeyValue::Pose(id) => self
                .find_pose(id, sink)
                .filter(|&p| self.same_skeleton(p, Some(si), id, sink))
                .map(KeyValueDef::Pose),
            KeyValue::Partial(b) => Some(KeyValueDef::Partial(body(
                &self.program.skeletons[si],
                b,
                st.file,
                env,
                sink,
            ))),
        };
        let ease = k
            .ease
            .as_ref()
            .and_then(|(e, s)| easing(e, *s, env, sink).ok());
        let Ok(t) = t else { return };
        if let (Some(KeyValueDef::Partial(values)), KeyValue::Partial(b)) = (&value, &k.value) {
            let what = format!("the key of `{}` at {} s", st.def.name, fmt_num(t));
            self.key_fits(
                si,
                what,
                values,
                &fits::value_spans(b, values),
                k.span,
                sink,
            );
        }
        key_order(st.prev_key, t, k.time.span, sink);
        st.prev_key = Some((t, k.time.span));
        if let Some(value) = value {
            st.time_spans.push(k.time.span);
            st.def.keys.push(KeyDef {
                time: t,
                value,
                ease,
                interp: k.interp.map(|(m, _)| m),
                origin: Origin {
                    file: st.file,
                    span: k.span,
                },
            });
        }
    }

    /// Checks that a key setting `values` fits what the files hold on its own (over the
    /// rest pose, the other joints at rest): the frame at its time holds these values, and
    /// a slide of `1e308` there overflows whatever the other keys do (`fits.rs`). What the
    /// interpolation between keys makes is the evaluator's to check.
    fn key_fits(
        &self,
        si: usize,
        what: String,
        values: &[crate::lang::check::program::Assigned],
        spans: &[Span],
        fallback: Span,
        sink: &mut Sink,
    ) {
        let Some(sk) = self.cores.get(si).and_then(Option::as_ref) else {
            return;
        };
        let key = fits::Posed {
            what,
            values,
            spans,
            fallback,
        };
        let rest = crate::pose::Pose::rest(sk);
        let _ = fits::pose(sk, &self.program.skeletons[si], rest, &key, sink);
    }

    /// The checks on the whole clip (frame budget, tracks against the key range, at least one
    /// key), then the clip joins the program.
    fn finish_animation(&mut self, a: &Animation, st: AnimState, sink: &mut Sink) {
        let def = st.def;
        let sk = &self.program.skeletons[def.skeleton];
        if frame_budget(&def, sk, st.fps_span, sink) {
            crate::lang::check::anim_times::file_times(&def, &st.time_spans, st.fps_span, sink);
        }
        let key_times = def.keys.iter().map(|k| k.time);
        let first = key_times.clone().fold(f64::INFINITY, f64::min);
        let last = key_times.fold(f64::NEG_INFINITY, f64::max);
        if first <= last {
            warn_tracks(sk, &st.tracks, (first, last), def.looping, sink);
        }
        if a.source.is_none() && !a.stmts.iter().any(|s| matches!(s, AnimStmt::Key(_))) {
            sink.errors.push(LangError::NoKeys {
                name: a.name.name.clone(),
                span: a.name.span.into(),
            });
        }
        self.program.animations.push(def);
    }
}

/// What the statements of one `animation` gather while they are checked in order.
struct AnimState {
    /// The clip being built.
    def: AnimationDef,
    /// The file the animation is in.
    file: usize,
    /// Options given once (`fps`, `loop`/`clamp`, `interpolate J`), at their first span.
    seen: HashMap<String, Span>,
    /// The previous key's time (s) and span.
    prev_key: Option<(f64, Span)>,
    /// Where `fps` was written.
    fps_span: Option<Span>,
    /// The time expression of each key of `def.keys`, by key (none for a retargeted clip's).
    time_spans: Vec<Span>,
    /// The IK and pin tracks, for the overlap warnings.
    tracks: Vec<TrackSpan>,
}

impl AnimState {
    fn new(a: &Animation, skeleton: usize, file: usize) -> Self {
        let def = AnimationDef {
            name: a.name.name.clone(),
            skeleton,
            fps: None,
            looping: false,
            keys: Vec::new(),
            default_interp: None,
            interp: Vec::new(),
            ik: Vec::new(),
            pins: Vec::new(),
            auto_pins: Vec::new(),
            balance: Vec::new(),
            origin: Origin {
                file,
                span: a.name.span,
            },
        };
        AnimState {
            def,
            file,
            seen: HashMap::new(),
            prev_key: None,
            fps_span: None,
            time_spans: Vec::new(),
            tracks: Vec::new(),
        }
    }

    /// True the first time option `key` is given; reports `kinema::duplicate_option` after.
    fn once(&mut self, key: String, span: Span, sink: &mut Sink) -> bool {
        if let Some(first) = self.seen.get(&key) {
            sink.errors.push(LangError::DuplicateOption {
                option: key,
                span: span.into(),
                first: (*first).into(),
            });
            return false;
        }
        self.seen.insert(key, span);
        true
    }

    /// `fps N`.
    fn fps(&mut self, e: &Expr, span: Span, env: &Env<'_>, sink: &mut Sink) {
        if self.once("fps".to_owned(), span, sink) {
            self.fps_span = Some(e.span);
            // A bad fps (reported) still stands for one, so that frame times do not report
            // "no fps"; any positive rate keeps the keys' order, and the program has an
            // error, so it is never sampled.
            let fps = positive(scalar(e, env, sink), "`fps`", e.span, sink)
                .and_then(|fps| slow_enough(fps, e.span, sink));
            self.def.fps = Some(fps.unwrap_or(1.0));
        }
    }

    /// `interpolate * MODE` or `interpolate JOINT MODE`.
    fn interpolate(
        &mut self,
        sk: &SkeletonDef,
        joint: Option<&Ident>,
        (mode, mode_span): (InterpMode, Span),
        span: Span,
        sink: &mut Sink,
    ) {
        let Some(id) = joint else {
            if self.once("interpolate *".to_owned(), span, sink) {
                self.def.default_interp = Some(mode);
            }
            return;
        };
        let Ok(j) = find_joint(sk, id, sink) else {
            return;
        };
        if self.once(format!("interpolate {}", id.name), span, sink)
            && interp_fits(sk, j, mode, mode_span, sink).is_ok()
        {
            self.def.interp.push((j, mode));
        }
    }

    /// Records an IK goal's or a pin's time span for the overlap warnings.
    fn track(&mut self, pin: bool, effector: usize, range: (f64, f64), blend: f64, span: Span) {
        self.tracks.push(TrackSpan {
            pin,
            effector,
            range,
            blend,
            span,
        });
    }
}

/// Reports a key at or before the previous one (`kinema::time_order`), or less than
/// [`crate::anim::MIN_KEY_GAP`] after it.
fn key_order(prev_key: Option<(f64, Span)>, t: f64, span: Span, sink: &mut Sink) {
    let Some((pt, ps)) = prev_key else { return };
    if t <= pt {
        sink.errors.push(LangError::TimeOrder {
            time: round(t),
            prev: round(pt),
            span: span.into(),
            prev_span: ps.into(),
        });
    } else if t - pt < crate::anim::MIN_KEY_GAP {
        sink.errors.push(LangError::Value {
            message: format!(
                "this key is {:e} s after the previous one; keys must be at least 1 ns apart",
                t - pt
            ),
            label: "less than 1 ns after the previous key".to_owned(),
            span: span.into(),
            help: Some("move the key later, or merge it with the previous one".to_owned()),
        });
    }
}

/// A positive `fps` of at least [`crate::anim::MIN_FPS`]: `fps 1e-320` is positive, but
/// its frame time `1 / fps` is infinite (a BVH's `Frame Time: inf`). Too high a rate is the
/// frame budget's to refuse ([`frame_budget`]), as it depends on the time range.
fn slow_enough(fps: f64, span: Span, sink: &mut Sink) -> V<f64> {
    if fps >= crate::anim::MIN_FPS {
        return Ok(fps);
    }
    sink.push(LangError::Value {
        message: format!(
            "`fps` must be at least {} (one frame every {} s), found {}",
            crate::anim::MIN_FPS,
            fmt_num(1.0 / crate::anim::MIN_FPS),
            fmt_num(fps)
        ),
        label: "too low a rate".to_owned(),
        span: span.into(),
        help: Some("use a rate such as 24, 30 or 60 frames per second".to_owned()),
    })
}

/// Reports an animation whose frames (at its `fps`, or the evaluator's default rate) times
/// its skeleton's joints exceed the frame budget, as `eval` would refuse it.
/// True when the budget holds (or there is nothing to sample).
fn frame_budget(
    def: &AnimationDef,
    sk: &SkeletonDef,
    fps_span: Option<Span>,
    sink: &mut Sink,
) -> bool {
    let (Some(first), Some(last)) = (def.keys.first(), def.keys.last()) else {
        return true;
    };
    let fps = def
        .fps
        .unwrap_or(crate::lang::eval::core_backend::DEFAULT_FPS);
    let joints = sk
        .joints
        .iter()
        .filter(|j| !matches!(j.kind, JointKindDef::Effector))
        .count();
    let frames = crate::anim::grid_frames(first.time, last.time, fps);
    if let Err(e) = crate::anim::check_joint_frames(frames, joints) {
        sink.errors.push(LangError::FrameBudget {
            message: format!("animation `{}`: {e}", def.name),
            span: last.origin.span.into(),
            fps: fps_span.map(Into::into),
        });
        return false;
    }
    true
}

/// A goal statement's span from its start to the end of its range or blend time (the
/// statement's own span runs on to the next one).
fn written(stmt: Span, during: &Range, blend: Option<&Expr>) -> Span {
    let end = blend.map_or(during.hi.span.end, |b| b.span.end.max(during.hi.span.end));
    Span::new(stmt.start, end.max(stmt.start))
}

/// Rounds a time for messages (microseconds).
fn round(t: f64) -> f64 {
    (t * 1e6).round() / 1e6
}

/// Whether `mode` can interpolate joint `j`.
fn interp_fits(sk: &SkeletonDef, j: usize, mode: InterpMode, span: Span, sink: &mut Sink) -> V<()> {
    let Some(jd) = sk.joints.get(j) else {
        return Err(Poison);
    };
    let kind = &jd.kind;
    let rotational = matches!(
        kind,
        JointKindDef::Free | JointKindDef::Gimbal(_) | JointKindDef::Root
    );
    let (ok, help) = match (mode, kind) {
        (_, JointKindDef::Effector) => (
            false,
            "an effector has no channels to interpolate".to_owned(),
        ),
        (InterpMode::Euler, JointKindDef::Gimbal(_)) => (true, String::new()),
        (InterpMode::Euler, _) => (
            false,
            "`euler` interpolates the three angles of a gimbal joint".to_owned(),
        ),
        (m, _) if m.is_rotational() && !rotational => (
            false,
            format!(
                "`{}` interpolates rotations (free, gimbal and root joints); a {} joint's coordinates take step, linear, bezier, catmull-rom or bspline",
                m.as_str(),
                kind.name()
            ),
        ),
        (m, JointKindDef::Free) if !m.is_rotational() && m != InterpMode::Step => (
            false,
            "a free joint's rotation takes slerp, nlerp, squad or step".to_owned(),
        ),
        _ => (true, String::new()),
    };
    if ok {
        return Ok(());
    }
    sink.push(LangError::Interpolation {
        message: format!(
            "`{}` cannot interpolate {} joint `{}`",
            mode.as_str(),
            kind.name(),
            jd.name
        ),
        span: span.into(),
        help: Some(help),
    })
}

fn easing(e: &Easing, span: Span, env: &Env<'_>, sink: &mut Sink) -> V<[f64; 4]> {
    Ok(match e {
        Easing::In => [0.42, 0.0, 1.0, 1.0],
        Easing::Out => [0.0, 0.0, 0.58, 1.0],
        Easing::InOut => [0.42, 0.0, 0.58, 1.0],
        Easing::CubicBezier(args) => {
            let mut out = [0.0; 4];
            let mut bad = false;
            for (i, (slot, a)) in out.iter_mut().zip(args.iter()).enumerate() {
                match scalar(a, env, sink) {
                    Ok(v) if (i == 0 || i == 2) && !(0.0..=1.0).contains(&v) => {
                        bad = true;
                        sink.errors.push(LangError::Value {
                            message: format!("cubic-bezier x{} must be within 0..1, found {}", i / 2 + 1, fmt_num(v)),
                            label: "outside 0..1".to_owned(),
                            span: a.span.into(),
                            help: Some("as in CSS, the x coordinates of the handles are times within the segment".to_owned()),
                        });
                    }
                    Ok(v) => *slot = v,
                    Err(Poison) => bad = true,
                }
            }
            let _ = span;
            if bad {
                return Err(Poison);
            }
            out
        }
    })
}

fn time_range(r: &Range, env: &Env<'_>, sink: &mut Sink) -> V<(f64, f64)> {
    let a = time(&r.lo, env, sink);
    let b = time(&r.hi, env, sink);
    let (a, b) = (a?, b?);
    if b <= a {
        return sink.push(LangError::Range {
            message: format!("time range {} s..{} s is empty", fmt_num(a), fmt_num(b)),
            span: r.span.into(),
        });
    }
    Ok((a, b))
}

fn blend_time(e: Option<&Expr>, env: &Env<'_>, sink: &mut Sink) -> V<f64> {
    blend_time_with(
        e,
        "the goal holds over its whole range and ramps in over the blend time before it and \
         out over the same time after it",
        env,
        sink,
    )
}

/// [`blend_time`] with its own `help` for a negative blend.
fn blend_time_with(e: Option<&Expr>, help: &str, env: &Env<'_>, sink: &mut Sink) -> V<f64> {
    let Some(e) = e else { return Ok(0.0) };
    let b = time(e, env, sink)?;
    if b < 0.0 {
        return sink.push(LangError::Value {
            message: format!("blend {} s must not be negative", fmt_num(b)),
            label: "blend time".to_owned(),
            span: e.span.into(),
            help: Some(help.to_owned()),
        });
    }
    Ok(b)
}

/// Checks a balance's `blend T`: a time, not negative (the pins' rule), whose two ramps fit
/// inside the range `range` (they are inside it: [`crate::anim::BalanceTrack`]).
fn balance_blend(
    e: Option<&Expr>,
    range: Option<&(f64, f64)>,
    env: &Env<'_>,
    sink: &mut Sink,
) -> V<f64> {
    const HELP: &str = "a balance ramps in over the blend time after the range's start and out \
                        over the same time before its end; both ramps must fit in the range";
    let b = blend_time_with(e, HELP, env, sink)?;
    if let (Some(e), Some(&(t0, t1))) = (e, range)
        && 2.0 * b > t1 - t0
    {
        return sink.push(LangError::Value {
            message: format!(
                "blend {} s is longer than half the range {}s..{}s",
                fmt_num(b),
                fmt_num(t0),
                fmt_num(t1)
            ),
            label: "blend time".to_owned(),
            span: e.span.into(),
            help: Some(HELP.to_owned()),
        });
    }
    Ok(b)
}

/// Checks a moving target `path { t: (x, y, z) ... }`.
pub(crate) fn path(p: &Path, env: &Env<'_>, sink: &mut Sink) -> V<TargetDef> {
    let mut keys = Vec::with_capacity(p.keys.len());
    let mut prev: Option<(f64, Span)> = None;
    let mut bad = false;
    for (t, v) in &p.keys {
        let tv = time(t, env, sink);
        let pv = vec3(v, &"a path point takes", env, sink);
        match (tv, pv) {
            (Ok(tv), Ok(pv)) => {
                // In order and at least 1 ns apart, as an animation's keys: the path's curves
                // refused keys closer than that at `eval` where `check` had passed them.
                let before = sink.errors.len();
                key_order(prev, tv, t.span, sink);
                bad |= sink.errors.len() > before;
                prev = Some((tv, t.span));
                keys.push((tv, pv));
            }
            _ => bad = true,
        }
    }
    if keys.is_empty() && !bad {
        return sink.push(LangError::Arity {
            message: "a path needs at least one key".to_owned(),
            label: "empty path".to_owned(),
            span: p.span.into(),
            help: Some("e.g. `path { 0s: (0, 1, 0), 1s: (0.2, 1, 0) }`".to_owned()),
        });
    }
    if bad {
        return Err(Poison);
    }
    let mode = p.mode.map_or(InterpMode::Linear, |(m, _)| m);
    Ok(TargetDef::Path { mode, keys })
}

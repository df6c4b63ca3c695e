//! Checking `pose` and `solve` items: joint values by joint type (arity and units),
//! limits (warnings naming the limit), gimbal lock (warnings), IK goals and methods.

use foldhash::{HashMap, HashMapExt as _};

use glam::DQuat;

use crate::lang::ast::{Assignment, Ident, Pose, PoseBase, PoseBody, Solve, Span, Target};
use crate::lang::check::expr::{Env, Poison, Sink, V, eval, rotation, tuple_of, vec3};
use crate::lang::check::fits;
use crate::lang::check::goal::{goal, using};
use crate::lang::check::program::{
    Assigned, JointDef, JointKindDef, JointValue, Origin, PoseDef, SkeletonDef, SolveDef,
};
use crate::lang::check::value::{Dim, Rotation, Shown, Value};
use crate::lang::check::{Checker, Namespace};
use crate::lang::diag::LangError;
use crate::lang::suggest::did_you_mean;
use crate::skeleton::SwingTwist;

/// The name of every skeleton's rest pose, which `from rest`, `solve .. from rest` and an
/// animation key `0s: rest` name; no pose may take it.
pub(crate) const REST: &str = "rest";

/// Distance from gimbal lock (radians) below which `kinema::gimbal_lock` warns: 5 degrees.
pub const GIMBAL_LOCK_TOLERANCE: f64 = 5.0 * std::f64::consts::PI / 180.0;

impl Checker<'_> {
    pub(crate) fn pose(&mut self, p: &Pose, file: usize, sink: &mut Sink) {
        let skel = self.find_skeleton(&p.skeleton, sink);
        let base = match &p.base {
            Some(PoseBase::Pose(id)) => self
                .find_pose(id, sink)
                .filter(|&b| self.same_skeleton(b, skel, id, sink)),
            _ => None,
        };
        let values = match skel {
            Some(s) => {
                let env = Env {
                    lets: &self.lets,
                    failed_lets: &self.failed_lets,
                    fps: None,
                };
                body(&self.program.skeletons[s], &p.body, file, &env, sink)
            }
            None => Vec::new(),
        };
        // Its base unknown (reported), the pose is not computed.
        let based = base.is_some() || !matches!(p.base, Some(PoseBase::Pose(_)));
        let computed = skel
            .filter(|_| based)
            .and_then(|s| self.static_pose(s, base, &p.name, &p.body, &values, sink));
        self.register_pose(&p.name, skel, base, values, None, computed, file, sink);
    }

    /// Pose `name` as the evaluator will make it on skeleton `s` (its `values` on `base`,
    /// or on the rest), when that is known without solving and every point of it fits what
    /// the files hold; the value that does not fit is reported (`fits.rs`).
    fn static_pose(
        &self,
        s: usize,
        base: Option<usize>,
        name: &Ident,
        b: &PoseBody,
        values: &[Assigned],
        sink: &mut Sink,
    ) -> Option<crate::pose::Pose> {
        let sk = self.cores.get(s)?.as_ref()?;
        let start = match base {
            Some(b) => self.static_poses.get(b)?.clone()?,
            None => crate::pose::Pose::rest(sk),
        };
        let spans = fits::value_spans(b, values);
        let posed = fits::Posed {
            what: format!("pose `{}`", name.name),
            values,
            spans: &spans,
            fallback: name.span,
        };
        fits::pose(sk, &self.program.skeletons[s], start, &posed, sink)
    }

    pub(crate) fn solve(&mut self, s: &Solve, file: usize, sink: &mut Sink) {
        if s.from.name == REST {
            // `from rest`: the rest pose of the named (or only) skeleton.
            let skel = match &s.skeleton {
                Some(id) => self.find_skeleton(id, sink),
                None if self.program.skeletons.len() == 1 => Some(0),
                None => {
                    sink.errors.push(LangError::Value {
                        message: "`from rest` needs a skeleton: every skeleton has a rest pose"
                            .to_owned(),
                        label: "the rest pose of which skeleton?".to_owned(),
                        span: s.from.span.into(),
                        help: Some(format!(
                            "write `solve {} from rest on SKELETON`",
                            s.name.name
                        )),
                    });
                    None
                }
            };
            let solve = skel.map(|si| self.solve_def(s, si, file, sink));
            self.register_pose(&s.name, skel, None, Vec::new(), solve, None, file, sink);
            return;
        }
        let from = self.find_pose(&s.from, sink);
        let mut skel = from.map(|f| self.program.poses[f].skeleton);
        if let Some(id) = &s.skeleton {
            let named = self.find_skeleton(id, sink);
            if let (Some(n), Some(f)) = (named, from)
                && !self.same_skeleton(f, Some(n), &s.from, sink)
            {
                skel = None;
            }
        }
        let solve = skel.map(|si| self.solve_def(s, si, file, sink));
        self.register_pose(&s.name, skel, from, Vec::new(), solve, None, file, sink);
    }

    /// The goals and method of solve `s` on skeleton `si`.
    fn solve_def(&self, s: &Solve, si: usize, file: usize, sink: &mut Sink) -> SolveDef {
        {
            let env = Env {
                lets: &self.lets,
                failed_lets: &self.failed_lets,
                fps: None,
            };
            let sk = &self.program.skeletons[si];
            let mut method = s.using.as_ref().and_then(|u| using(u, &env, sink).ok());
            let mut method_span = s.using.as_ref().map(|u| u.method.span);
            let mut goals = Vec::new();
            for g in &s.goals {
                if let Target::Path(p) = &g.target {
                    sink.errors.push(LangError::TypeMismatch {
                        expected: "a position (x, y, z)".to_owned(),
                        found: "a path".to_owned(),
                        span: p.span.into(),
                        help: Some("a path moves over time: use it in an animation's `ik ... during t0..t1`".to_owned()),
                    });
                    continue;
                }
                let Ok((goal, m)) = goal(sk, g, file, &env, sink) else {
                    continue;
                };
                if let Some((m, span)) = m {
                    match (&method, method_span) {
                        (Some(prev), Some(first)) if *prev != m => {
                            sink.errors.push(LangError::SolverConflict {
                                span: span.into(),
                                first: first.into(),
                            });
                        }
                        (None, _) => {
                            method = Some(m);
                            method_span = Some(span);
                        }
                        _ => {}
                    }
                }
                goals.push(goal);
            }
            let mut balance = None;
            for (i, b) in s.balance.iter().enumerate() {
                if i > 0 {
                    sink.errors.push(LangError::DuplicateOption {
                        option: "balance".to_owned(),
                        span: crate::lang::check::balance::keyword_span(b).into(),
                        first: crate::lang::check::balance::keyword_span(&s.balance[0]).into(),
                    });
                    continue;
                }
                balance = crate::lang::check::balance::balance(sk, b, file, &env, sink).ok();
            }
            let def = SolveDef {
                method,
                goals,
                balance,
            };
            refuse_usings(s, sink);
            def
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn register_pose(
        &mut self,
        name: &Ident,
        skel: Option<usize>,
        base: Option<usize>,
        values: Vec<Assigned>,
        solve: Option<SolveDef>,
        computed: Option<crate::pose::Pose>,
        file: usize,
        sink: &mut Sink,
    ) {
        let mut ok = self.name_ok(name, "pose", sink);
        if name.name == REST {
            sink.errors.push(LangError::Value {
                message: "`rest` is the rest pose of every skeleton and cannot be redefined"
                    .to_owned(),
                label: "a reserved pose name".to_owned(),
                span: name.span.into(),
                help: Some("pick another name, e.g. `neutral`".to_owned()),
            });
            ok = false;
        }
        let fresh = self.claim(Namespace::Pose, name, file, sink);
        let Some(skeleton) = skel else {
            // Its skeleton or base failed (reported): uses of the pose stay quiet.
            self.failed_poses.insert(name.name.clone());
            return;
        };
        if ok && fresh {
            self.pose_names
                .insert(name.name.clone(), self.program.poses.len());
        }
        self.static_poses.push(computed);
        self.program.poses.push(PoseDef {
            name: name.name.clone(),
            skeleton,
            base,
            values,
            solve,
            origin: Origin {
                file,
                span: name.span,
            },
        });
    }

    /// True when pose `p` is on skeleton `skel`; reports `kinema::skeleton_mismatch` otherwise.
    pub(crate) fn same_skeleton(
        &self,
        p: usize,
        skel: Option<usize>,
        id: &Ident,
        sink: &mut Sink,
    ) -> bool {
        let Some(s) = skel else { return true };
        let ps = self.program.poses[p].skeleton;
        if ps == s {
            return true;
        }
        let (a, b) = (
            &self.program.skeletons[ps].name,
            &self.program.skeletons[s].name,
        );
        sink.errors.push(LangError::SkeletonMismatch {
            message: format!("pose `{}` is on skeleton `{a}`, not `{b}`", id.name),
            label: format!("a pose of `{a}`"),
            span: id.span.into(),
            help: Some(format!("use a pose declared `on {b}`")),
        });
        false
    }
}

/// Checks `{ joint = value ... }` against a skeleton.
pub(crate) fn body(
    sk: &SkeletonDef,
    b: &PoseBody,
    file: usize,
    env: &Env<'_>,
    sink: &mut Sink,
) -> Vec<Assigned> {
    let mut seen: HashMap<(usize, Option<&str>), Span> = HashMap::new();
    let mut out = Vec::with_capacity(b.assignments.len());
    for a in &b.assignments {
        let Ok(v) = assign(sk, a, file, env, sink) else {
            continue;
        };
        let key = (v.joint, a.field.as_ref().map(|f| f.name.as_str()));
        if let Some(first) = seen.get(&key) {
            let what = match &a.field {
                Some(f) => format!("{}.{}", a.joint.name, f.name),
                None => a.joint.name.clone(),
            };
            sink.errors.push(LangError::DuplicateOption {
                option: what,
                span: a.span.into(),
                first: (*first).into(),
            });
            continue;
        }
        seen.insert(key, a.span);
        out.push(v);
    }
    out
}

/// Resolves a joint name in a skeleton, with a suggestion.
pub(crate) fn find_joint(sk: &SkeletonDef, id: &Ident, sink: &mut Sink) -> V<usize> {
    if let Some(i) = sk.find(&id.name) {
        return Ok(i);
    }
    let help = crate::lang::suggest::did_you_mean_or_list(
        &id.name,
        sk.joints.iter().map(|j| j.name.as_str()),
        &format!("the joints and effectors of `{}` are", sk.name),
    );
    sink.push(LangError::UnknownJoint {
        name: id.name.clone(),
        skeleton: sk.name.clone(),
        span: id.span.into(),
        help,
    })
}

/// Checks `joint = value` or `root.field = value` against the joint's kind.
fn assign(
    sk: &SkeletonDef,
    a: &Assignment,
    file: usize,
    env: &Env<'_>,
    sink: &mut Sink,
) -> V<Assigned> {
    let ji = find_joint(sk, &a.joint, sink)?;
    let Some(j) = sk.joints.get(ji) else {
        return Err(Poison);
    };
    let origin = Origin { file, span: a.span };
    if let JointKindDef::Root = j.kind {
        let value = root_value(j, a, env, sink)?;
        return Ok(Assigned {
            joint: ji,
            value,
            origin,
        });
    }
    if let Some(f) = &a.field {
        let name = &j.name;
        return sink.push(LangError::UnknownField {
            message: format!(
                "`{name}` is a {} joint; only a root has fields",
                j.kind.name()
            ),
            label: "no such field".to_owned(),
            span: f.span.into(),
            help: Some(format!("write `{name} = value`")),
        });
    }
    let value = joint_value(j, a, env, sink)?;
    warn_value(j, &value, &a.value, sink);
    Ok(Assigned {
        joint: ji,
        value,
        origin,
    })
}

/// `root.position = (x, y, z)` or `root.orientation = ROTATION`.
fn root_value(j: &JointDef, a: &Assignment, env: &Env<'_>, sink: &mut Sink) -> V<JointValue> {
    let name = &j.name;
    let e = &a.value;
    match a.field.as_ref().map(|f| f.name.as_str()) {
        Some("position") => Ok(JointValue::RootPosition(vec3(
            e,
            &format_args!("`{name}.position` takes"),
            env,
            sink,
        )?)),
        Some("orientation") => Ok(JointValue::RootOrientation(rotation(e, env, sink)?)),
        _ => {
            let (span, label, help) = match &a.field {
                Some(f) => (
                    f.span,
                    "not a field of a root",
                    did_you_mean(&f.name, ["position", "orientation"]),
                ),
                None => (a.joint.span, "a root has two fields", None),
            };
            sink.push(LangError::UnknownField {
                message: format!(
                    "set the root `{name}` by `{name}.position` or `{name}.orientation`"
                ),
                label: label.to_owned(),
                span: span.into(),
                help: help.or_else(|| Some(format!("e.g. `{name}.position = (0, 1, 0)`"))),
            })
        }
    }
}

/// The value of a non-root joint: its coordinates by kind (angles for hinge, universal and
/// gimbal, lengths for translational), or a rotation for a free joint.
fn joint_value(j: &JointDef, a: &Assignment, env: &Env<'_>, sink: &mut Sink) -> V<JointValue> {
    let name = &j.name;
    let e = &a.value;
    let coords = |n: usize, dim: Dim, what: &dyn std::fmt::Display, sink: &mut Sink| {
        Ok(JointValue::Coords(
            tuple_of(e, n, dim, what, env, sink)?.to_vec(),
        ))
    };
    match &j.kind {
        JointKindDef::Hinge(_) => coords(
            1,
            Dim::Angle,
            &format_args!("hinge joint `{name}` takes"),
            sink,
        ),
        JointKindDef::Universal(..) => coords(
            2,
            Dim::Angle,
            &format_args!("universal joint `{name}` takes"),
            sink,
        ),
        JointKindDef::Translational(ax) => coords(
            ax.len(),
            Dim::Length,
            &format_args!("translational joint `{name}` takes"),
            sink,
        ),
        JointKindDef::Gimbal(order) => match eval(e, env, sink)? {
            Value::Rot(Rotation::Euler(o, angles)) if o == *order => {
                Ok(JointValue::Coords(angles.to_vec()))
            }
            Value::Rot(r) => Ok(JointValue::Coords(
                gimbal_angles(*order, r.to_quat()).to_vec(),
            )),
            _ => coords(
                3,
                Dim::Angle,
                &format_args!("gimbal joint `{name}` takes euler({}, ..) or", order.name()),
                sink,
            ),
        },
        JointKindDef::Free => match eval(e, env, sink)? {
            Value::Rot(r) => Ok(JointValue::Rotation(r.to_quat())),
            other => sink.push(LangError::TypeMismatch {
                expected: "a rotation".to_owned(),
                found: other.describe(),
                span: e.span.into(),
                help: Some(format!(
                    "`{name}` is a free joint: write quat(w, x, y, z), rot(axis, angle) or euler(ORDER, a, b, c)"
                )),
            }),
        },
        JointKindDef::Effector => sink.push(LangError::TypeMismatch {
            expected: "a joint with coordinates".to_owned(),
            found: format!("effector `{name}`"),
            span: a.joint.span.into(),
            help: Some("an effector is fixed to its parent; pose the parent joint, or use `solve` with `ik`".to_owned()),
        }),
        JointKindDef::Root => Err(Poison),
    }
}

/// The angles of a gimbal joint with Tait-Bryan `order` for rotation `q`, by the core's
/// lock-safe conversion ([`crate::math::quat_to_euler`]).
pub(crate) fn gimbal_angles(order: crate::lang::ast::RotOrder, q: DQuat) -> [f64; 3] {
    let axes = order.axes.map(usize::from);
    match crate::math::EulerOrder::from_axes(axes) {
        Some(o) => crate::math::quat_to_euler(o, q),
        // The skeleton checker admits Tait-Bryan orders only.
        None => [0.0; 3],
    }
}

/// Limit and gimbal-lock warnings for one joint value.
pub(crate) fn warn_value(
    j: &JointDef,
    value: &JointValue,
    e: &crate::lang::ast::Expr,
    sink: &mut Sink,
) {
    let spans: Vec<Span> = match &e.kind {
        crate::lang::ast::ExprKind::Tuple(items) => items.iter().map(|i| i.span).collect(),
        crate::lang::ast::ExprKind::Euler { angles, .. } => angles.iter().map(|i| i.span).collect(),
        _ => Vec::new(),
    };
    match value {
        JointValue::Coords(c) => {
            let dim = if matches!(j.kind, JointKindDef::Translational(_)) {
                Dim::Length
            } else {
                Dim::Angle
            };
            for (i, (&v, &(lo, hi))) in c.iter().zip(&j.limits).enumerate() {
                if v < lo - 1e-12 || v > hi + 1e-12 {
                    let coord = if c.len() > 1 {
                        format!("{}[{i}]", j.name)
                    } else {
                        j.name.clone()
                    };
                    sink.warn(LangError::Limit {
                        joint: coord,
                        value: Shown(v, dim).to_string(),
                        limit: format!("{}..{}", Shown(lo, dim), Shown(hi, dim)),
                        span: spans.get(i).copied().unwrap_or(e.span).into(),
                        help: Some("the evaluator clamps it to the limit".to_owned()),
                    });
                }
            }
            if let JointKindDef::Gimbal(order) = j.kind
                && let Some(&b) = c.get(1)
            {
                gimbal_lock(j, order, b, spans.get(1).copied().unwrap_or(e.span), sink);
            }
        }
        JointValue::Rotation(q) => free_limits(j, *q, e.span, sink),
        _ => {}
    }
}

/// Warns when the middle Euler angle `b` of a gimbal joint is within
/// [`GIMBAL_LOCK_TOLERANCE`] of lock: ±90° for Tait-Bryan orders, 0° or 180° for proper
/// Euler orders (CONVENTIONS.md).
pub(crate) fn gimbal_lock(
    j: &JointDef,
    order: crate::lang::ast::RotOrder,
    b: f64,
    span: Span,
    sink: &mut Sink,
) {
    use std::f64::consts::{FRAC_PI_2, PI};
    let b = (b + PI).rem_euclid(2.0 * PI) - PI;
    let dist = if order.is_tait_bryan() {
        (b.abs() - FRAC_PI_2).abs()
    } else {
        b.abs().min(PI - b.abs())
    };
    if dist <= GIMBAL_LOCK_TOLERANCE {
        let axes = ['X', 'Y', 'Z'];
        let [a0, a1, a2] = order.axes.map(|a| axes[usize::from(a % 3)]);
        let lock = if order.is_tait_bryan() {
            "±90deg"
        } else {
            "0deg or 180deg"
        };
        sink.warn(LangError::GimbalLock {
            joint: j.name.clone(),
            order: order.name(),
            middle: Shown(b, Dim::Angle).to_string(),
            distance: Shown(dist, Dim::Angle).to_string(),
            span: span.into(),
            help: Some(format!(
                "order {} locks when its middle angle (about {a1}) is {lock}: {a0} and {a2} then turn about one axis; \
                 pick an order whose middle axis moves less, or make the joint `free`",
                order.name()
            )),
        });
    }
}

/// What the evaluator does with a rotation outside a free joint's limits.
const SWING_TWIST_HELP: &str =
    "the evaluator moves it onto the nearest edge of the cone and twist range";

/// Swing-twist check of a free joint's rotation, with the core's decomposition
/// ([`SwingTwist`]: twist about the local Y axis, `q = swing * twist`).
fn free_limits(j: &JointDef, q: DQuat, span: Span, sink: &mut Sink) {
    let limits = SwingTwist {
        swing: j.swing,
        twist: j.twist.map(|(lo, hi)| crate::skeleton::Limit::new(lo, hi)),
    };
    let (swing, twist_angle) = SwingTwist::decompose(q);
    let swing_angle = swing.length();
    let ratio = limits.swing_ratio(swing);
    if let Some((ax, az)) = j.swing
        && ratio > 1.0 + 1e-9
    {
        let cone = if ax == az {
            Shown(ax, Dim::Angle).to_string()
        } else {
            format!("({}, {})", Shown(ax, Dim::Angle), Shown(az, Dim::Angle))
        };
        sink.warn(LangError::Limit {
            joint: format!("{} swing", j.name),
            value: Shown(swing_angle, Dim::Angle).to_string(),
            limit: format!("swing: {cone}"),
            span: span.into(),
            help: Some(SWING_TWIST_HELP.to_owned()),
        });
    }
    if let Some((lo, hi)) = j.twist
        && (twist_angle < lo - 1e-9 || twist_angle > hi + 1e-9)
    {
        sink.warn(LangError::Limit {
            joint: format!("{} twist", j.name),
            value: Shown(twist_angle, Dim::Angle).to_string(),
            limit: format!(
                "twist: {}..{}",
                Shown(lo, Dim::Angle),
                Shown(hi, Dim::Angle)
            ),
            span: span.into(),
            help: Some(SWING_TWIST_HELP.to_owned()),
        });
    }
}

/// A solve with priorities (a balance, or a goal's `priority`) is solved by the priority
/// solver alone: each `using` in it (the solve's or a goal's) is refused.
fn refuse_usings(s: &Solve, sink: &mut Sink) {
    let prioritized = !s.balance.is_empty()
        || s.goals.iter().any(|g| {
            g.options
                .iter()
                .any(|o| matches!(o, crate::lang::ast::GoalOption::Priority(..)))
        });
    if prioritized {
        let usings = s
            .using
            .iter()
            .map(|u| u.span)
            .chain(s.goals.iter().flat_map(|g| {
                g.options.iter().filter_map(|o| match o {
                    crate::lang::ast::GoalOption::Using(u) => Some(u.span),
                    _ => None,
                })
            }));
        for span in usings {
            crate::lang::check::balance::using_refused(span, sink);
        }
    }
}

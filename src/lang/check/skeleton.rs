//! Checking `skeleton` items: names, joint types and their axes, offsets, rest
//! orientations and limits. The joint tree is walked with an explicit stack, so a chain
//! 2,000 levels deep needs no deep recursion.

use glam::{DQuat, DVec3};

use crate::lang::ast::{
    Expr, ExprKind, Ident, Joint, JointKind, JointTypeKind, LimitItem, Limits, RotOrder, Skeleton,
    Span,
};
use crate::lang::check::expr::{Env, Sink, V, angle, axis, quantity, vec3};
use crate::lang::check::program::{JointDef, JointKindDef, Origin, SkeletonDef};
use crate::lang::check::value::{Dim, Shown};
use crate::lang::check::{Checker, Namespace, dup};
use crate::lang::diag::LangError;
use crate::skeleton::name_index::NameIndex;

impl Checker<'_> {
    /// Checks a skeleton's name: valid, and not taken (each is reported). True when the
    /// skeleton may be registered under it ([`Checker::add_skeleton`]).
    pub(crate) fn claim_skeleton(&mut self, name: &Ident, file: usize, sink: &mut Sink) -> bool {
        let name_ok = self.name_ok(name, "skeleton", sink);
        let fresh = self.claim(Namespace::Skeleton, name, file, sink);
        name_ok && fresh
    }

    /// Adds a checked skeleton to the program, with its core skeleton when it builds and
    /// fits (`fits.rs`); names it when `claimed`.
    pub(crate) fn add_skeleton(
        &mut self,
        def: SkeletonDef,
        core: Option<crate::skeleton::Skeleton>,
        claimed: bool,
    ) {
        if claimed {
            self.skeleton_names
                .insert(def.name.clone(), self.program.skeletons.len());
        }
        self.program.skeletons.push(def);
        self.cores.push(core);
    }

    pub(crate) fn skeleton(&mut self, s: &Skeleton, file: usize, sink: &mut Sink) {
        let claimed = self.claim_skeleton(&s.name, file, sink);
        let env = Env {
            lets: &self.lets,
            failed_lets: &self.failed_lets,
            fps: None,
        };
        let mut joints: Vec<JointDef> = Vec::new();
        // Indexed as they come: a name already there is a duplicate.
        let mut by_name = NameIndex::default();
        let mut stack: Vec<(&Joint, Option<usize>)> = vec![(&s.root, None)];
        // Where each joint's offset is written, for an error of the rest (`fits.rs`).
        let mut offsets: Vec<Span> = Vec::new();
        while let Some((j, parent)) = stack.pop() {
            let origin = Origin {
                file,
                span: j.name.span,
            };
            self.name_ok(&j.name, "joint", sink);
            let def = joint(j, parent, origin, &env, sink);
            offsets.push(j.offset.as_ref().map_or(j.name.span, |e| e.span));
            let idx = joints.len();
            joints.push(def);
            let name_at = |k: usize| joints.get(k).map_or("", |d: &JointDef| d.name.as_str());
            if let Some(first) = by_name.insert(idx, name_at)
                && let Some(first) = joints.get(first)
            {
                sink.errors.push(dup("joint", &j.name, first.origin, file));
            }
            for c in j.children.iter().rev() {
                stack.push((c, Some(idx)));
            }
        }
        let def = SkeletonDef {
            name: s.name.name.clone(),
            joints,
            by_name,
            origin: Origin {
                file,
                span: s.name.span,
            },
        };
        let core = crate::lang::check::fits::rest(
            &def,
            crate::lang::check::fits::RestSpans::Offsets(&offsets),
            sink,
        );
        self.add_skeleton(def, core, claimed);
    }
}

/// Checks one declaration (not its children).
fn joint(
    j: &Joint,
    parent: Option<usize>,
    origin: Origin,
    env: &Env<'_>,
    sink: &mut Sink,
) -> JointDef {
    let offset_parent = j
        .offset
        .as_ref()
        .and_then(|e| {
            vec3(
                e,
                &format_args!("the offset of `{}` takes", j.name.name),
                env,
                sink,
            )
            .ok()
        })
        .unwrap_or(DVec3::ZERO);
    let rest = j
        .rest
        .as_ref()
        .and_then(|e| crate::lang::check::expr::rotation(e, env, sink).ok())
        .unwrap_or(DQuat::IDENTITY);
    let kind = match &j.kind {
        JointKind::Root => JointKindDef::Root,
        JointKind::Effector => JointKindDef::Effector,
        // A type that failed (reported) keeps its shape, so that its limits and the poses
        // that set it report nothing more; the program has an error and is never run.
        JointKind::Joint(t) => {
            joint_type(&t.kind, t.span, env, sink).unwrap_or_else(|_| poisoned(&t.kind))
        }
    };
    let mut def = JointDef {
        name: j.name.name.clone(),
        parent,
        kind,
        offset_parent,
        rest,
        limits: Vec::new(),
        swing: None,
        twist: None,
        mass: None,
        origin,
    };
    if let Some(l) = &j.limits {
        limits(&mut def, l, env, sink);
    }
    if let Some(m) = &j.mass {
        def.mass = crate::lang::check::balance::mass(m, &j.name.name, env, sink).ok();
    }
    def
}

/// The stand-in for a joint type that failed: the same kind with as many coordinates.
fn poisoned(t: &JointTypeKind) -> JointKindDef {
    match t {
        JointTypeKind::Hinge(_) => JointKindDef::Hinge(DVec3::X),
        JointTypeKind::Universal(..) => JointKindDef::Universal(DVec3::X, DVec3::Z),
        // A proper order was refused: a Tait-Bryan stand-in warns of no gimbal lock.
        JointTypeKind::Gimbal(order, _) => JointKindDef::Gimbal(if order.is_tait_bryan() {
            *order
        } else {
            RotOrder::parse("ZXY").unwrap_or(*order)
        }),
        JointTypeKind::Free => JointKindDef::Free,
        JointTypeKind::Translational(axes) => JointKindDef::Translational(
            [DVec3::X, DVec3::Y, DVec3::Z]
                .into_iter()
                .take(axes.len().clamp(1, 3))
                .collect(),
        ),
    }
}

/// The angle between unit axes `u` and `v` for a message, or `None` when they are
/// perpendicular (to 1e-6 in the cosine, what the joint types need).
fn askew(u: DVec3, v: DVec3) -> Option<Shown> {
    let cos = u.dot(v);
    (cos.abs() > 1e-6).then(|| Shown(cos.clamp(-1.0, 1.0).acos(), Dim::Angle))
}

fn joint_type(t: &JointTypeKind, span: Span, env: &Env<'_>, sink: &mut Sink) -> V<JointKindDef> {
    Ok(match t {
        JointTypeKind::Hinge(a) => JointKindDef::Hinge(axis(a, env, sink)?),
        JointTypeKind::Universal(a, b) => {
            let (u, v) = (axis(a, env, sink), axis(b, env, sink));
            let (u, v) = (u?, v?);
            if let Some(angle) = askew(u, v) {
                return sink.push(LangError::Axis {
                    message: format!(
                        "the axes of a universal joint must be perpendicular; these meet at {angle}"
                    ),
                    span: b.span().into(),
                    help: Some("e.g. `universal(x, z)`".to_owned()),
                });
            }
            JointKindDef::Universal(u, v)
        }
        JointTypeKind::Gimbal(order, ospan) => {
            if !order.is_tait_bryan() {
                return sink.push(LangError::Unsupported {
                    message: format!("gimbal joints take a Tait-Bryan order; `{}` is a proper Euler order", order.name()),
                    span: (*ospan).into(),
                    help: Some("use one of XYZ, XZY, YXZ, YZX, ZXY, ZYX (proper orders are fine in `euler(...)` values)".to_owned()),
                });
            }
            JointKindDef::Gimbal(*order)
        }
        JointTypeKind::Free => JointKindDef::Free,
        JointTypeKind::Translational(axes) => {
            if axes.is_empty() || axes.len() > 3 {
                return sink.push(LangError::Arity {
                    message: format!(
                        "a translational joint takes 1 to 3 axes, found {}",
                        axes.len()
                    ),
                    label: format!("{} axes", axes.len()),
                    span: span.into(),
                    help: Some("e.g. `translational(y)` or `translational(x, z)`".to_owned()),
                });
            }
            let mut out: Vec<DVec3> = Vec::with_capacity(axes.len());
            for a in axes {
                let v = axis(a, env, sink)?;
                if let Some(angle) = out.iter().find_map(|&p| askew(p, v)) {
                    return sink.push(LangError::Axis {
                        message: format!("the axes of a translational joint must be orthonormal; this one is {angle} from an earlier one"),
                        span: a.span().into(),
                        help: Some("use perpendicular axes such as `translational(x, y)`".to_owned()),
                    });
                }
                out.push(v);
            }
            JointKindDef::Translational(out)
        }
    })
}

/// Checks a joint's `limits { .. }`: one `lo..hi` per coordinate (radians or metres), or
/// for a free joint a swing cone and a twist range.
fn limits(def: &mut JointDef, l: &Limits, env: &Env<'_>, sink: &mut Sink) {
    let name = def.name.clone();
    let (want, dim) = match &def.kind {
        JointKindDef::Hinge(_) => (1, Dim::Angle),
        JointKindDef::Universal(..) => (2, Dim::Angle),
        JointKindDef::Gimbal(_) => (3, Dim::Angle),
        JointKindDef::Translational(a) => (a.len(), Dim::Length),
        JointKindDef::Free => (0, Dim::Angle),
        JointKindDef::Root | JointKindDef::Effector => return,
    };
    let is_free = matches!(def.kind, JointKindDef::Free);
    let mut ranges = 0usize;
    let mut out: Vec<(f64, f64)> = Vec::new();
    for item in &l.items {
        match item {
            LimitItem::Range(r) if is_free => {
                ranges += 1;
                sink.errors.push(LangError::TypeMismatch {
                    expected: "`swing: ANGLE` or `twist: lo..hi`".to_owned(),
                    found: "a coordinate range".to_owned(),
                    span: r.span.into(),
                    help: Some(format!(
                        "`{name}` is a free joint: its limits are a swing cone and a twist range"
                    )),
                });
            }
            LimitItem::Range(r) => {
                ranges += 1;
                if let Some(range) = limit_range(r, dim, "limit", &name, env, sink) {
                    out.push(range);
                }
            }
            LimitItem::Swing(_, s) | LimitItem::Twist(_, s) if !is_free => {
                sink.errors.push(LangError::TypeMismatch {
                    expected: format!("a range `lo..hi` per coordinate of `{name}`"),
                    found: "a swing or twist limit".to_owned(),
                    span: (*s).into(),
                    help: Some("`swing:` and `twist:` limit free joints only".to_owned()),
                });
            }
            LimitItem::Swing(e, _) => def.swing = swing(e, &name, env, sink),
            LimitItem::Twist(r, _) => {
                if let Some((lo, hi)) = limit_range(r, Dim::Angle, "twist limit", &name, env, sink)
                {
                    let pi = std::f64::consts::PI;
                    if lo < -pi - 1e-12 || hi > pi + 1e-12 {
                        sink.errors.push(LangError::Range {
                            message: format!(
                                "the twist limit of `{name}` must be within -180deg..180deg"
                            ),
                            span: r.span.into(),
                        });
                    }
                    def.twist = Some((lo.max(-pi), hi.min(pi)));
                }
            }
        }
    }
    if !is_free && ranges != want {
        let kind = def.kind.name();
        let plural = if want == 1 { "range" } else { "ranges" };
        sink.errors.push(LangError::Arity {
            message: format!("{kind} joint `{name}` takes {want} limit {plural}, found {ranges}"),
            label: crate::plural::count(ranges, "range"),
            span: l.span.into(),
            help: Some(format!(
                "one `lo..hi` per coordinate: a {kind} joint here has {want}"
            )),
        });
        return;
    }
    if out.len() == want {
        def.limits = out;
    }
}

/// A swing limit: one half-angle (a circular cone) or two, `(about x, about z)`, an
/// elliptical cone; each within `0deg..180deg`.
fn swing(e: &Expr, name: &str, env: &Env<'_>, sink: &mut Sink) -> Option<(f64, f64)> {
    let parts: Vec<&Expr> = match &e.kind {
        ExprKind::Tuple(items) => items.iter().collect(),
        _ => vec![e],
    };
    if parts.len() > 2 {
        sink.errors.push(LangError::Arity {
            message: format!(
                "a swing limit takes one half-angle or two, found {}",
                parts.len()
            ),
            label: crate::plural::count(parts.len(), "angle"),
            span: e.span.into(),
            help: Some(
                "`swing: 60deg` (a circular cone) or `swing: (60deg, 30deg)` (half-angles about x and z)"
                    .to_owned(),
            ),
        });
        return None;
    }
    let mut out = Vec::with_capacity(2);
    for part in parts {
        let a = angle(part, env, sink).ok()?;
        if !(0.0..=std::f64::consts::PI).contains(&a) {
            sink.errors.push(LangError::Range {
                message: format!("the swing limit of `{name}` must be within 0deg..180deg"),
                span: part.span.into(),
            });
        }
        out.push(a);
    }
    match out.as_slice() {
        [a] => Some((*a, *a)),
        [a, b] => Some((*a, *b)),
        _ => None,
    }
}

/// A limit range `lo..hi` of dimension `dim`; an empty one (`lo > hi`) is reported and
/// still returned, so that one mistake gives one diagnostic.
fn limit_range(
    r: &crate::lang::ast::Range,
    dim: Dim,
    what: &str,
    name: &str,
    env: &Env<'_>,
    sink: &mut Sink,
) -> Option<(f64, f64)> {
    let lo = quantity(&r.lo, dim, env, sink);
    let hi = quantity(&r.hi, dim, env, sink);
    let (Ok(lo), Ok(hi)) = (lo, hi) else {
        return None;
    };
    if lo > hi {
        sink.errors.push(LangError::Range {
            message: format!(
                "{what} {}..{} of `{name}` is empty",
                Shown(lo, dim),
                Shown(hi, dim)
            ),
            span: r.span.into(),
        });
    }
    Some((lo, hi))
}

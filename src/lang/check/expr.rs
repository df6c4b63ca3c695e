//! Constant evaluation of expressions with dimension checks, and the "expect a ..."
//! helpers the item checkers use. Every problem is pushed to the sink; a `Poison` result
//! means "already reported", so one mistake gives one diagnostic.

use foldhash::HashMap;

use glam::{DQuat, DVec3};

use crate::lang::ast::{Axis, BinOp, Expr, ExprKind, Ident, Span, Unit};
use crate::lang::check::call::call;
use crate::lang::check::value::{Dim, Numbers, Rotation, Value, fmt_num};
use crate::lang::diag::LangError;
use crate::lang::suggest::did_you_mean;

/// The error was reported already.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Poison;

/// Result of a checking step.
pub(crate) type V<T> = Result<T, Poison>;

/// Diagnostics of the file being checked.
#[derive(Default)]
pub(crate) struct Sink {
    pub(crate) errors: Vec<LangError>,
}

impl Sink {
    pub(crate) fn push<T>(&mut self, e: LangError) -> V<T> {
        self.errors.push(e);
        Err(Poison)
    }
    pub(crate) fn warn(&mut self, e: LangError) {
        self.errors.push(e);
    }
}

/// What names an expression can see.
pub(crate) struct Env<'a> {
    /// `let` constants declared so far (in this file and its imports).
    pub(crate) lets: &'a HashMap<String, Value>,
    /// Constants declared but broken (reported where declared; uses stay quiet).
    pub(crate) failed_lets: &'a foldhash::HashSet<String>,
    /// The animation's rate, for `f` times.
    pub(crate) fps: Option<f64>,
}

/// Which of the two codes a value that does not fit reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Mismatch {
    /// `kinema::unit_mismatch`: a number of another dimension.
    Unit,
    /// `kinema::type_mismatch`: another kind of value.
    Type,
}

/// Reports that `found` stands where `expected` belongs, under the code `kind` names (two
/// codes with the same words, so that a unit error can be told from a type error).
pub(crate) fn mismatch<T>(
    sink: &mut Sink,
    kind: Mismatch,
    expected: &str,
    found: &str,
    span: Span,
    help: Option<String>,
) -> V<T> {
    let (expected, found, span) = (expected.to_owned(), found.to_owned(), span.into());
    sink.push(match kind {
        Mismatch::Unit => LangError::UnitMismatch {
            expected,
            found,
            span,
            help,
        },
        Mismatch::Type => LangError::TypeMismatch {
            expected,
            found,
            span,
            help,
        },
    })
}

pub(crate) fn finite(v: f64, span: Span, sink: &mut Sink) -> V<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        sink.push(LangError::Value {
            message: "this value is not a finite number".to_owned(),
            label: "infinite or not a number".to_owned(),
            span: span.into(),
            help: Some("check for a division by zero or a number too large for f64".to_owned()),
        })
    }
}

/// Evaluates an expression.
pub(crate) fn eval(e: &Expr, env: &Env<'_>, sink: &mut Sink) -> V<Value> {
    match &e.kind {
        ExprKind::Number { value, unit } => number(*value, *unit, e.span, env, sink),
        ExprKind::Var(id) => constant(id, env, sink),
        ExprKind::Neg(inner) => match eval(inner, env, sink)? {
            Value::Num(v, d) => Ok(Value::Num(-v, d)),
            Value::Tuple(v) => Ok(Value::Tuple(v.into_iter().map(|(x, d)| (-x, d)).collect())),
            Value::Rot(_) => mismatch(
                sink,
                Mismatch::Type,
                "a number or a tuple",
                "a rotation",
                inner.span,
                Some("to invert a rotation, negate its angle: rot(x, -30deg)".to_owned()),
            ),
        },
        ExprKind::Binary { op, lhs, rhs } => {
            let a = eval(lhs, env, sink);
            let b = eval(rhs, env, sink);
            binary(*op, a?, b?, lhs.span, rhs.span, e.span, sink)
        }
        ExprKind::Call { name, args } => {
            call(name.name.as_str(), name.span, args, e.span, env, sink)
        }
        ExprKind::Tuple(items) => {
            let mut out = Numbers::from_elem((0.0, Dim::Scalar), items.len());
            fill(&mut out, items, sink, |it, sink| {
                match eval(it, env, sink)? {
                    Value::Num(v, d) => Ok((v, d)),
                    other => mismatch(
                        sink,
                        Mismatch::Type,
                        "a number",
                        &other.describe(),
                        it.span,
                        None,
                    ),
                }
            })?;
            Ok(Value::Tuple(out))
        }
        ExprKind::Quat(parts) => {
            let mut c = [0.0; 4];
            fill(&mut c, &parts[..], sink, |p, sink| scalar(p, env, sink))?;
            quat(c, e.span, sink)
        }
        ExprKind::Rot {
            axis: ax,
            angle: an,
        } => {
            let a = axis(ax, env, sink);
            let t = angle(an, env, sink);
            Ok(Value::Rot(Rotation::Quat(DQuat::from_axis_angle(a?, t?))))
        }
        ExprKind::Euler { order, angles, .. } => {
            let mut out = [0.0; 3];
            fill(&mut out, &angles[..], sink, |a, sink| angle(a, env, sink))?;
            Ok(Value::Rot(Rotation::Euler(*order, out)))
        }
    }
}

/// Evaluates each of `items` into its slot of `out`, reporting every failure, not only the
/// first; `Poison` when any failed.
pub(crate) fn fill<T>(
    out: &mut [T],
    items: &[Expr],
    sink: &mut Sink,
    mut one: impl FnMut(&Expr, &mut Sink) -> V<T>,
) -> V<()> {
    let mut bad = false;
    for (slot, it) in out.iter_mut().zip(items) {
        match one(it, sink) {
            Ok(v) => *slot = v,
            Err(Poison) => bad = true,
        }
    }
    if bad { Err(Poison) } else { Ok(()) }
}

/// A number with its unit, converted to seconds, metres or radians; frames (`f`) take the
/// animation's rate.
fn number(value: f64, unit: Option<Unit>, span: Span, env: &Env<'_>, sink: &mut Sink) -> V<Value> {
    let (v, d) = match unit {
        None => (value, Dim::Scalar),
        Some(Unit::Deg) => (value.to_radians(), Dim::Angle),
        Some(Unit::Rad) => (value, Dim::Angle),
        Some(Unit::S) => (value, Dim::Time),
        Some(Unit::Ms) => (value / 1000.0, Dim::Time),
        Some(Unit::F) => match env.fps {
            Some(fps) => (value / fps, Dim::Time),
            None => return sink.push(LangError::NoFps { span: span.into() }),
        },
        Some(Unit::M) => (value, Dim::Length),
        Some(Unit::Cm) => (value / 100.0, Dim::Length),
        Some(Unit::Mm) => (value / 1000.0, Dim::Length),
        Some(Unit::MPerS) => (value, Dim::Speed),
        Some(Unit::CmPerS) => (value / 100.0, Dim::Speed),
        Some(Unit::Kg) => (value, Dim::Mass),
        Some(Unit::G) => (value / 1000.0, Dim::Mass),
    };
    Ok(Value::Num(finite(v, span, sink)?, d))
}

/// A `let` constant, or `pi`.
fn constant(id: &Ident, env: &Env<'_>, sink: &mut Sink) -> V<Value> {
    match env.lets.get(&id.name) {
        Some(v) => Ok(v.clone()),
        None if id.name == "pi" => Ok(Value::Num(std::f64::consts::PI, Dim::Scalar)),
        None if env.failed_lets.contains(&id.name) => Err(Poison),
        None => {
            let mut names: Vec<&str> = env.lets.keys().map(String::as_str).collect();
            names.sort_unstable();
            names.push("pi");
            sink.push(LangError::UnknownConstant {
                name: id.name.clone(),
                span: id.span.into(),
                help: did_you_mean(&id.name, names),
            })
        }
    }
}

/// `quat(w, x, y, z)`, normalised (kept as written when unit to rounding); a zero quaternion
/// is an error, one far from unit length a warning.
fn quat(c: [f64; 4], span: Span, sink: &mut Sink) -> V<Value> {
    // Written (w, x, y, z); glam stores (x, y, z, w).
    let q = DQuat::from_xyzw(c[1], c[2], c[3], c[0]);
    // Scaled by the largest component first, so that no square overflows (a length of
    // 1e200 is normalised, as `eval` needs it) or underflows.
    let big = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (q, n) = if big > 0.0 && big.is_finite() {
        let s = q / big;
        (s, s.length() * big)
    } else {
        (q, q.length())
    };
    if n < 1e-12 {
        return sink.push(LangError::Value {
            message: "a zero quaternion is not a rotation".to_owned(),
            label: "length 0".to_owned(),
            span: span.into(),
            help: Some("the identity is quat(1, 0, 0, 0)".to_owned()),
        });
    }
    if (n - 1.0).abs() > 1e-6 {
        sink.warn(LangError::QuatNorm {
            norm: fmt_num(n),
            span: span.into(),
        });
    }
    // A quaternion that is unit to rounding stays as written, so that the emitter's text
    // (`lang::emit`) reads back to the very same bits.
    let written = DQuat::from_xyzw(c[1], c[2], c[3], c[0]);
    let q = if (n - 1.0).abs() <= UNIT_AS_WRITTEN {
        written
    } else {
        q.normalize()
    };
    Ok(Value::Rot(Rotation::Quat(q)))
}

fn binary(
    op: BinOp,
    a: Value,
    b: Value,
    ls: Span,
    rs: Span,
    span: Span,
    sink: &mut Sink,
) -> V<Value> {
    use Value::{Num, Rot, Tuple};
    let res = match (op, a, b) {
        (_, Num(x, dx), Num(y, dy)) => {
            let d = num_dim(op, (x, dx), (y, dy), rs, sink)?;
            if op == BinOp::Div && y == 0.0 {
                return division_by_zero(rs, sink);
            }
            Num(apply(op, x, y), d)
        }
        (BinOp::Add | BinOp::Sub, Tuple(x), Tuple(y)) => Tuple(tuple_sum(op, x, y, rs, sink)?),
        (BinOp::Mul, Num(s, Dim::Scalar), Tuple(v))
        | (BinOp::Mul | BinOp::Div, Tuple(v), Num(s, Dim::Scalar)) => {
            if op == BinOp::Div && s == 0.0 {
                return division_by_zero(rs, sink);
            }
            Tuple(v.into_iter().map(|(x, d)| (apply(op, x, s), d)).collect())
        }
        (BinOp::Mul, Rot(p), Rot(q)) => {
            Rot(Rotation::Quat((p.to_quat() * q.to_quat()).normalize()))
        }
        (op, a, b) => {
            let (bad, at) = if matches!(a, Num(..)) {
                (b, rs)
            } else {
                (a, ls)
            };
            return mismatch(
                sink,
                Mismatch::Type,
                &format!("something to {}", verb(op)),
                &bad.describe(),
                at,
                Some("tuples add and subtract element-wise and scale by bare numbers; rotations compose with `*`".to_owned()),
            );
        }
    };
    match &res {
        Num(v, _) => {
            finite(*v, span, sink)?;
        }
        Tuple(v) => {
            for (x, _) in v {
                finite(*x, span, sink)?;
            }
        }
        Rot(_) => {}
    }
    Ok(res)
}

fn division_by_zero<T>(rs: Span, sink: &mut Sink) -> V<T> {
    sink.push(LangError::Value {
        message: "division by zero".to_owned(),
        label: "this is zero".to_owned(),
        span: rs.into(),
        help: None,
    })
}

/// `x + y` or `x - y` of two tuples, element by element; they must have the same length.
fn tuple_sum(op: BinOp, x: Numbers, y: Numbers, rs: Span, sink: &mut Sink) -> V<Numbers> {
    if x.len() != y.len() {
        return sink.push(LangError::Arity {
            message: format!(
                "cannot {} tuples of {} and {} values",
                verb(op),
                x.len(),
                y.len()
            ),
            label: format!("{} values", y.len()),
            span: rs.into(),
            help: None,
        });
    }
    let mut out = Numbers::with_capacity(x.len());
    for (p, q) in x.into_iter().zip(y) {
        out.push((apply(op, p.0, q.0), num_dim(op, p, q, rs, sink)?));
    }
    Ok(out)
}

const fn verb(op: BinOp) -> &'static str {
    match op {
        BinOp::Add => "add",
        BinOp::Sub => "subtract",
        BinOp::Mul => "multiply",
        BinOp::Div => "divide",
    }
}

fn apply(op: BinOp, x: f64, y: f64) -> f64 {
    match op {
        BinOp::Add => x + y,
        BinOp::Sub => x - y,
        BinOp::Mul => x * y,
        BinOp::Div => x / y,
    }
}

/// The dimension of `x op y`. A bare number adds to a length (metres); an exact zero
/// adds to anything.
pub(crate) fn num_dim(
    op: BinOp,
    (x, dx): (f64, Dim),
    (y, dy): (f64, Dim),
    rs: Span,
    sink: &mut Sink,
) -> V<Dim> {
    use Dim::{Length, Scalar};
    match op {
        BinOp::Add | BinOp::Sub => match (dx, dy) {
            _ if dx == dy => Ok(dx),
            (Scalar, Length) | (Length, Scalar) => Ok(Length),
            (Scalar, d) if x == 0.0 => Ok(d),
            (d, Scalar) if y == 0.0 => Ok(d),
            (d, Scalar) => mismatch(
                sink,
                Mismatch::Unit,
                d.article(),
                dy.article(),
                rs,
                unit_help(d),
            ),
            _ => mismatch(sink, Mismatch::Unit, dx.article(), dy.article(), rs, None),
        },
        BinOp::Mul => match (dx, dy) {
            (Scalar, d) | (d, Scalar) => Ok(d),
            _ => mismatch(
                sink,
                Mismatch::Unit,
                "a bare number",
                dy.article(),
                rs,
                Some(format!(
                    "{} times {} has no unit in Kinema",
                    dx.article(),
                    dy.article()
                )),
            ),
        },
        BinOp::Div => match (dx, dy) {
            (d, Scalar) => Ok(d),
            _ if dx == dy => Ok(Scalar),
            _ => mismatch(
                sink,
                Mismatch::Unit,
                &format!("a bare number or {}", dx.article()),
                dy.article(),
                rs,
                None,
            ),
        },
    }
}

fn unit_help(d: Dim) -> Option<String> {
    match d {
        Dim::Angle => Some("give the number a unit: `30deg` or `0.5rad`".to_owned()),
        Dim::Time => Some("give the number a unit: `0.5s`, `250ms` or `12f`".to_owned()),
        Dim::Speed => Some("give the number a unit: `0.3m/s` or `30cm/s`".to_owned()),
        Dim::Mass => Some("give the number a unit: `8kg` or `450g`".to_owned()),
        _ => None,
    }
}

/// A number of dimension `want`; a bare number is accepted as metres where a length
/// belongs, and a bare 0 everywhere. A bare number where an angle or time belongs is
/// `kinema::missing_unit` (never a silent guess, CONVENTIONS.md).
pub(crate) fn quantity(e: &Expr, want: Dim, env: &Env<'_>, sink: &mut Sink) -> V<f64> {
    match eval(e, env, sink)? {
        Value::Num(x, d) => dim_ok(x, d, want, e.span, sink),
        other => mismatch(
            sink,
            Mismatch::Type,
            want.article(),
            &other.describe(),
            e.span,
            None,
        ),
    }
}

/// `x` written with each unit of [`Unit::ALL`] that measures `d`, for `missing_unit`'s
/// help: "`2s`, `2ms` or `2f`".
pub(crate) fn with_units(x: f64, d: Dim) -> String {
    let n = fmt_num(x);
    let written: Vec<String> = Unit::ALL
        .into_iter()
        .filter(|&u| Dim::of_unit(u) == d)
        .map(|u| format!("`{n}{}`", u.as_str()))
        .collect();
    match written.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => format!("`{n}`"),
    }
}

/// Checks one number's dimension against `want`.
pub(crate) fn dim_ok(x: f64, d: Dim, want: Dim, span: Span, sink: &mut Sink) -> V<f64> {
    match (d, want) {
        _ if d == want => Ok(x),
        (Dim::Scalar, Dim::Length) => Ok(x),
        (Dim::Scalar, _) if x == 0.0 => Ok(x),
        (Dim::Scalar, Dim::Angle | Dim::Time | Dim::Speed | Dim::Mass) => {
            sink.push(LangError::MissingUnit {
                expected: want.article(),
                span: span.into(),
                help: Some(format!("write {}", with_units(x, want))),
            })
        }
        _ => mismatch(
            sink,
            Mismatch::Unit,
            want.article(),
            d.article(),
            span,
            unit_help(want),
        ),
    }
}

/// An angle in radians.
pub(crate) fn angle(e: &Expr, env: &Env<'_>, sink: &mut Sink) -> V<f64> {
    quantity(e, Dim::Angle, env, sink)
}

/// A length in metres.
pub(crate) fn length(e: &Expr, env: &Env<'_>, sink: &mut Sink) -> V<f64> {
    quantity(e, Dim::Length, env, sink)
}

/// A time in seconds.
pub(crate) fn time(e: &Expr, env: &Env<'_>, sink: &mut Sink) -> V<f64> {
    quantity(e, Dim::Time, env, sink)
}

/// A bare number.
pub(crate) fn scalar(e: &Expr, env: &Env<'_>, sink: &mut Sink) -> V<f64> {
    quantity(e, Dim::Scalar, env, sink)
}

/// A tuple of exactly `n` numbers of dimension `want`. `what` names the thing for the
/// arity message ("hinge joint `elbow` takes").
pub(crate) fn tuple_of(
    e: &Expr,
    n: usize,
    want: Dim,
    what: &dyn std::fmt::Display,
    env: &Env<'_>,
    sink: &mut Sink,
) -> V<Coords> {
    let noun = match want {
        Dim::Angle => "angle",
        Dim::Length => "length",
        Dim::Time => "time",
        Dim::Speed => "speed",
        Dim::Mass => "mass",
        Dim::Scalar => "number",
    };
    let plural = |k: usize| {
        if k == 1 {
            format!("one {noun}")
        } else {
            format!("{k} {noun}s")
        }
    };
    match eval(e, env, sink)? {
        Value::Num(x, d) if n == 1 => Ok(smallvec::smallvec![dim_ok(x, d, want, e.span, sink)?]),
        Value::Tuple(v) if v.len() == n => {
            let items = match &e.kind {
                ExprKind::Tuple(items) => items.as_slice(),
                _ => &[],
            };
            let mut out = Coords::with_capacity(n);
            let mut bad = false;
            for (i, (x, d)) in v.into_iter().enumerate() {
                let s = items.get(i).map_or(e.span, |item| item.span);
                match dim_ok(x, d, want, s, sink) {
                    Ok(x) => out.push(x),
                    Err(Poison) => bad = true,
                }
            }
            if bad { Err(Poison) } else { Ok(out) }
        }
        Value::Num(..) => sink.push(LangError::Arity {
            message: format!("{what} {}, found one value", plural(n)),
            label: "one value".to_owned(),
            span: e.span.into(),
            help: Some(format!(
                "write a tuple of {}: ({})",
                plural(n),
                vec!["..".to_owned(); n].join(", ")
            )),
        }),
        Value::Tuple(v) => sink.push(LangError::Arity {
            message: format!("{what} {}, found {} values", plural(n), v.len()),
            label: format!("{} values", v.len()),
            span: e.span.into(),
            help: None,
        }),
        Value::Rot(_) => mismatch(sink, Mismatch::Type, &plural(n), "a rotation", e.span, None),
    }
}

/// Numbers of one dimension; up to four stay inline.
pub(crate) type Coords = smallvec::SmallVec<[f64; 4]>;

/// A position `(x, y, z)` in metres.
pub(crate) fn vec3(
    e: &Expr,
    what: &dyn std::fmt::Display,
    env: &Env<'_>,
    sink: &mut Sink,
) -> V<DVec3> {
    let v = tuple_of(e, 3, Dim::Length, what, env, sink)?;
    Ok(DVec3::new(v[0], v[1], v[2]))
}

/// A rotation as a unit quaternion.
pub(crate) fn rotation(e: &Expr, env: &Env<'_>, sink: &mut Sink) -> V<DQuat> {
    match eval(e, env, sink)? {
        Value::Rot(r) => Ok(r.to_quat()),
        other => mismatch(
            sink,
            Mismatch::Type,
            "a rotation",
            &other.describe(),
            e.span,
            Some("write quat(w, x, y, z), rot(axis, angle) or euler(ORDER, a, b, c)".to_owned()),
        ),
    }
}

/// A unit axis: `x`, `-z`, or a non-zero vector (normalised).
pub(crate) fn axis(a: &Axis, env: &Env<'_>, sink: &mut Sink) -> V<DVec3> {
    match a {
        Axis::Named {
            index, negative, ..
        } => {
            let mut v = DVec3::ZERO;
            v[usize::from(*index % 3)] = if *negative { -1.0 } else { 1.0 };
            Ok(v)
        }
        // A lone name that is no constant (`hinge(w)`): a misspelt axis, said once.
        Axis::Vector(Expr {
            kind: ExprKind::Var(id),
            span,
        }) if !env.lets.contains_key(&id.name) && !env.failed_lets.contains(&id.name) => {
            let names = crate::lang::ast::AXIS_NAMES;
            let close = crate::lang::suggest::did_you_mean(&id.name, names.iter().copied());
            sink.push(LangError::Axis {
                message: format!("`{}` is not an axis, nor a constant", id.name),
                span: (*span).into(),
                help: Some(format!(
                    "{}an axis is {} or a direction such as (1, 1, 0)",
                    close.map_or_else(String::new, |c| format!("{c} ")),
                    names.join(", ")
                )),
            })
        }
        Axis::Vector(e) => {
            let v = tuple_of(e, 3, Dim::Scalar, &"an axis takes", env, sink)?;
            let v = DVec3::new(v[0], v[1], v[2]);
            // Scaled by the largest component first, as the quaternions above: the square
            // of `(0, 1e308, 1)` overflows, and `v / inf` was a zero axis that the core
            // refused where `check` had passed it.
            let big = v.abs().max_element();
            let plain = v.length();
            let n = if plain.is_finite() || big == 0.0 {
                plain
            } else {
                (v / big).length() * big
            };
            if n < 1e-9 {
                return sink.push(LangError::Axis {
                    message: "an axis must not be the zero vector".to_owned(),
                    span: e.span.into(),
                    help: Some(
                        "write `x`, `y`, `z` or a non-zero direction such as (1, 1, 0)".to_owned(),
                    ),
                });
            }
            // Unit to rounding: as written (see the quaternions above).
            Ok(if (n - 1.0).abs() <= UNIT_AS_WRITTEN {
                v
            } else if plain.is_finite() {
                v / plain
            } else {
                (v / big).normalize()
            })
        }
    }
}

/// How far from 1 the length of a written quaternion or axis may be for it to be kept as
/// written rather than normalised: a few rounding steps of `f64`.
const UNIT_AS_WRITTEN: f64 = 8.0 * f64::EPSILON;

//! Constant evaluation of expressions with dimension checks, and the "expect a ..."
//! helpers the item checkers use. Every problem is pushed to the sink; a `Poison` result
//! means "already reported", so one mistake gives one diagnostic.

use foldhash::HashMap;

use glam::{DQuat, DVec3};

use crate::lang::ast::{Axis, BinOp, Expr, ExprKind, Span, Unit};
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

/// The functions an expression may call, with their arity (min, max).
pub(crate) const FUNCTIONS: [(&str, usize, usize); 14] = [
    ("sin", 1, 1),
    ("cos", 1, 1),
    ("tan", 1, 1),
    ("asin", 1, 1),
    ("acos", 1, 1),
    ("atan", 1, 1),
    ("atan2", 2, 2),
    ("sqrt", 1, 1),
    ("abs", 1, 1),
    ("min", 2, usize::MAX),
    ("max", 2, usize::MAX),
    ("deg", 1, 1),
    ("rad", 1, 1),
    ("pi", 0, 0),
];

fn mismatch<T>(
    sink: &mut Sink,
    expected: &str,
    found: &str,
    span: Span,
    help: Option<String>,
) -> V<T> {
    sink.push(LangError::UnitMismatch {
        expected: expected.to_owned(),
        found: found.to_owned(),
        span: span.into(),
        help,
    })
}

fn type_mismatch<T>(
    sink: &mut Sink,
    expected: &str,
    found: &str,
    span: Span,
    help: Option<String>,
) -> V<T> {
    sink.push(LangError::TypeMismatch {
        expected: expected.to_owned(),
        found: found.to_owned(),
        span: span.into(),
        help,
    })
}

fn finite(v: f64, span: Span, sink: &mut Sink) -> V<f64> {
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
        ExprKind::Number { value, unit } => {
            let (v, d) = match unit {
                None => (*value, Dim::Scalar),
                Some(Unit::Deg) => (value.to_radians(), Dim::Angle),
                Some(Unit::Rad) => (*value, Dim::Angle),
                Some(Unit::S) => (*value, Dim::Time),
                Some(Unit::Ms) => (value / 1000.0, Dim::Time),
                Some(Unit::F) => match env.fps {
                    Some(fps) => (value / fps, Dim::Time),
                    None => {
                        return sink.push(LangError::NoFps {
                            span: e.span.into(),
                        });
                    }
                },
                Some(Unit::M) => (*value, Dim::Length),
                Some(Unit::Cm) => (value / 100.0, Dim::Length),
                Some(Unit::Mm) => (value / 1000.0, Dim::Length),
            };
            Ok(Value::Num(finite(v, e.span, sink)?, d))
        }
        ExprKind::Var(id) => match env.lets.get(&id.name) {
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
        },
        ExprKind::Neg(inner) => match eval(inner, env, sink)? {
            Value::Num(v, d) => Ok(Value::Num(-v, d)),
            Value::Tuple(v) => Ok(Value::Tuple(v.into_iter().map(|(x, d)| (-x, d)).collect())),
            Value::Rot(_) => type_mismatch(
                sink,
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
            let mut out = Numbers::with_capacity(items.len());
            let mut bad = false;
            for it in items {
                match eval(it, env, sink) {
                    Ok(Value::Num(v, d)) => out.push((v, d)),
                    Ok(other) => {
                        bad = true;
                        let _ =
                            type_mismatch::<()>(sink, "a number", &other.describe(), it.span, None);
                    }
                    Err(Poison) => bad = true,
                }
            }
            if bad {
                Err(Poison)
            } else {
                Ok(Value::Tuple(out))
            }
        }
        ExprKind::Quat(parts) => {
            let mut c = [0.0; 4];
            let mut bad = false;
            for (slot, p) in c.iter_mut().zip(parts.iter()) {
                match scalar(p, env, sink) {
                    Ok(v) => *slot = v,
                    Err(Poison) => bad = true,
                }
            }
            if bad {
                return Err(Poison);
            }
            // Written (w, x, y, z); glam stores (x, y, z, w).
            let q = DQuat::from_xyzw(c[1], c[2], c[3], c[0]);
            // Scaled by the largest component first, so that no square overflows (a
            // length of 1e200 is normalised, as `eval` needs it) or underflows.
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
                    span: e.span.into(),
                    help: Some("the identity is quat(1, 0, 0, 0)".to_owned()),
                });
            }
            if (n - 1.0).abs() > 1e-6 {
                sink.warn(LangError::QuatNorm {
                    norm: fmt_num(n),
                    span: e.span.into(),
                });
            }
            Ok(Value::Rot(Rotation::Quat(q.normalize())))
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
            let mut bad = false;
            for (slot, a) in out.iter_mut().zip(angles.iter()) {
                match angle(a, env, sink) {
                    Ok(v) => *slot = v,
                    Err(Poison) => bad = true,
                }
            }
            if bad {
                Err(Poison)
            } else {
                Ok(Value::Rot(Rotation::Euler(*order, out)))
            }
        }
    }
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
                return sink.push(LangError::Value {
                    message: "division by zero".to_owned(),
                    label: "this is zero".to_owned(),
                    span: rs.into(),
                    help: None,
                });
            }
            Num(apply(op, x, y), d)
        }
        (BinOp::Add | BinOp::Sub, Tuple(x), Tuple(y)) => {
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
            Tuple(out)
        }
        (BinOp::Mul, Num(s, Dim::Scalar), Tuple(v))
        | (BinOp::Mul | BinOp::Div, Tuple(v), Num(s, Dim::Scalar)) => {
            if op == BinOp::Div && s == 0.0 {
                return sink.push(LangError::Value {
                    message: "division by zero".to_owned(),
                    label: "this is zero".to_owned(),
                    span: rs.into(),
                    help: None,
                });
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
            return type_mismatch(
                sink,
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
fn num_dim(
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
            (d, Scalar) => mismatch(sink, d.article(), dy.article(), rs, unit_help(d)),
            _ => mismatch(sink, dx.article(), dy.article(), rs, None),
        },
        BinOp::Mul => match (dx, dy) {
            (Scalar, d) | (d, Scalar) => Ok(d),
            _ => mismatch(
                sink,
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
        _ => None,
    }
}

fn call(
    name: &str,
    name_span: Span,
    args: &[Expr],
    span: Span,
    env: &Env<'_>,
    sink: &mut Sink,
) -> V<Value> {
    let Some(&(_, lo, hi)) = FUNCTIONS.iter().find(|f| f.0 == name) else {
        let mut names: Vec<&str> = FUNCTIONS.iter().map(|f| f.0).collect();
        names.extend(["quat", "rot", "euler"]);
        let list = names.join(", ");
        let help = match did_you_mean(name, names) {
            Some(d) => format!("{d} the functions are: {list}"),
            None => format!("the functions are: {list}"),
        };
        return sink.push(LangError::UnknownFunction {
            name: name.to_owned(),
            span: name_span.into(),
            help: Some(help),
        });
    };
    if args.len() < lo || args.len() > hi {
        let want = match (lo, hi) {
            (0, 0) => "no arguments".to_owned(),
            (1, 1) => "one argument".to_owned(),
            (2, 2) => "two arguments".to_owned(),
            (l, _) => format!("at least {l} arguments"),
        };
        return sink.push(LangError::Arity {
            message: format!("`{name}` takes {want}, found {}", args.len()),
            label: crate::plural::count(args.len(), "argument"),
            span: span.into(),
            help: None,
        });
    }
    let vals: Vec<V<Value>> = args.iter().map(|a| eval(a, env, sink)).collect();
    let mut nums = Vec::with_capacity(vals.len());
    for (v, a) in vals.into_iter().zip(args) {
        match v? {
            Value::Num(x, d) => nums.push((x, d, a.span)),
            other => return type_mismatch(sink, "a number", &other.describe(), a.span, None),
        }
    }
    let need = |sink: &mut Sink, (x, d, s): (f64, Dim, Span), want: Dim| -> V<f64> {
        if d == want || (x == 0.0 && d == Dim::Scalar) {
            Ok(x)
        } else if d == Dim::Scalar && want == Dim::Angle {
            sink.push(LangError::MissingUnit {
                expected: "an angle",
                span: s.into(),
                help: Some(format!(
                    "write `{}deg` or `{}rad`; `{name}` takes an angle",
                    fmt_num(x),
                    fmt_num(x)
                )),
            })
        } else {
            mismatch(sink, want.article(), d.article(), s, None)
        }
    };
    let first = nums.first().copied().unwrap_or((0.0, Dim::Scalar, span));
    let out = match name {
        "sin" => Value::Num(need(sink, first, Dim::Angle)?.sin(), Dim::Scalar),
        "cos" => Value::Num(need(sink, first, Dim::Angle)?.cos(), Dim::Scalar),
        "tan" => Value::Num(need(sink, first, Dim::Angle)?.tan(), Dim::Scalar),
        "asin" | "acos" => {
            let x = need(sink, first, Dim::Scalar)?;
            if !(-1.0..=1.0).contains(&x) {
                return sink.push(LangError::Value {
                    message: format!("`{name}` takes a number in -1..1, found {}", fmt_num(x)),
                    label: "out of range".to_owned(),
                    span: first.2.into(),
                    help: None,
                });
            }
            Value::Num(if name == "asin" { x.asin() } else { x.acos() }, Dim::Angle)
        }
        "atan" => Value::Num(need(sink, first, Dim::Scalar)?.atan(), Dim::Angle),
        "atan2" => {
            let (y, x) = (first, nums.get(1).copied().unwrap_or(first));
            let xv = need(sink, x, y.1)?;
            Value::Num(y.0.atan2(xv), Dim::Angle)
        }
        "sqrt" => {
            let x = need(sink, first, Dim::Scalar)?;
            if x < 0.0 {
                return sink.push(LangError::Value {
                    message: format!("`sqrt` of a negative number ({})", fmt_num(x)),
                    label: "negative".to_owned(),
                    span: first.2.into(),
                    help: None,
                });
            }
            Value::Num(x.sqrt(), Dim::Scalar)
        }
        "abs" => Value::Num(first.0.abs(), first.1),
        "min" | "max" => {
            let mut dim = first.1;
            let mut acc = first.0;
            for &n in nums.iter().skip(1) {
                let d = num_dim(BinOp::Add, (acc, dim), (n.0, n.1), n.2, sink)?;
                dim = d;
                acc = if name == "min" {
                    acc.min(n.0)
                } else {
                    acc.max(n.0)
                };
            }
            Value::Num(acc, dim)
        }
        "deg" => Value::Num(need(sink, first, Dim::Scalar)?.to_radians(), Dim::Angle),
        "rad" => Value::Num(need(sink, first, Dim::Scalar)?, Dim::Angle),
        _ => Value::Num(std::f64::consts::PI, Dim::Scalar),
    };
    if let Value::Num(v, _) = out {
        finite(v, span, sink)?;
    }
    Ok(out)
}

/// A number of dimension `want`; a bare number is accepted as metres where a length
/// belongs, and a bare 0 everywhere. A bare number where an angle or time belongs is
/// `kinema::missing_unit` (never a silent guess, CONVENTIONS.md).
pub(crate) fn quantity(e: &Expr, want: Dim, env: &Env<'_>, sink: &mut Sink) -> V<f64> {
    match eval(e, env, sink)? {
        Value::Num(x, d) => dim_ok(x, d, want, e.span, sink),
        other => type_mismatch(sink, want.article(), &other.describe(), e.span, None),
    }
}

/// Checks one number's dimension against `want`.
pub(crate) fn dim_ok(x: f64, d: Dim, want: Dim, span: Span, sink: &mut Sink) -> V<f64> {
    match (d, want) {
        _ if d == want => Ok(x),
        (Dim::Scalar, Dim::Length) => Ok(x),
        (Dim::Scalar, _) if x == 0.0 => Ok(x),
        (Dim::Scalar, Dim::Angle) => sink.push(LangError::MissingUnit {
            expected: "an angle",
            span: span.into(),
            help: Some(format!("write `{0}deg` or `{0}rad`", fmt_num(x))),
        }),
        (Dim::Scalar, Dim::Time) => sink.push(LangError::MissingUnit {
            expected: "a time",
            span: span.into(),
            help: Some(format!("write `{0}s`, `{0}ms` or `{0}f`", fmt_num(x))),
        }),
        _ => mismatch(sink, want.article(), d.article(), span, unit_help(want)),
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
        Value::Rot(_) => type_mismatch(sink, &plural(n), "a rotation", e.span, None),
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
        other => type_mismatch(
            sink,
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
            let n = v.length();
            if n < 1e-9 {
                return sink.push(LangError::Axis {
                    message: "an axis must not be the zero vector".to_owned(),
                    span: e.span.into(),
                    help: Some(
                        "write `x`, `y`, `z` or a non-zero direction such as (1, 1, 0)".to_owned(),
                    ),
                });
            }
            Ok(v / n)
        }
    }
}

//! The built-in functions of expressions (`sin(30deg)`, `min(a, b, c)`, `pi()`): their one
//! table, and their calls checked for name, arity and the dimension of each argument.

use crate::lang::ast::{BinOp, Expr, Span};
use crate::lang::check::expr::{
    Env, Mismatch, Sink, V, eval, finite, mismatch, num_dim, with_units,
};
use crate::lang::check::value::{Dim, Value, fmt_num};
use crate::lang::diag::LangError;
use crate::lang::suggest::did_you_mean_then;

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

/// One argument: its value (in base units), dimension and span.
type Arg = (f64, Dim, Span);

/// Checks and evaluates `name(args)`: a known function, the right number of arguments, each
/// a number of the dimension the function takes.
pub(crate) fn call(
    name: &str,
    name_span: Span,
    args: &[Expr],
    span: Span,
    env: &Env<'_>,
    sink: &mut Sink,
) -> V<Value> {
    let (lo, hi) = function(name, name_span, sink)?;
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
            other => {
                return mismatch(
                    sink,
                    Mismatch::Type,
                    "a number",
                    &other.describe(),
                    a.span,
                    None,
                );
            }
        }
    }
    let out = apply(name, &nums, span, sink)?;
    if let Value::Num(v, _) = out {
        finite(v, span, sink)?;
    }
    Ok(out)
}

/// The arity (min, max) of function `name`, or `kinema::unknown_function` with the list.
fn function(name: &str, name_span: Span, sink: &mut Sink) -> V<(usize, usize)> {
    if let Some(&(_, lo, hi)) = FUNCTIONS.iter().find(|f| f.0 == name) {
        return Ok((lo, hi));
    }
    let mut names: Vec<&str> = FUNCTIONS.iter().map(|f| f.0).collect();
    names.extend(["quat", "rot", "euler"]);
    let list = format!("the functions are: {}", names.join(", "));
    let help = did_you_mean_then(name, names, list);
    sink.push(LangError::UnknownFunction {
        name: name.to_owned(),
        span: name_span.into(),
        help: Some(help),
    })
}

/// Function `name` on arguments whose count is checked already.
fn apply(name: &str, nums: &[Arg], span: Span, sink: &mut Sink) -> V<Value> {
    let first = nums.first().copied().unwrap_or((0.0, Dim::Scalar, span));
    let first_as = |sink: &mut Sink, want: Dim| need(name, sink, first, want);
    Ok(match name {
        "sin" => Value::Num(first_as(sink, Dim::Angle)?.sin(), Dim::Scalar),
        "cos" => Value::Num(first_as(sink, Dim::Angle)?.cos(), Dim::Scalar),
        "tan" => Value::Num(first_as(sink, Dim::Angle)?.tan(), Dim::Scalar),
        "asin" | "acos" => {
            let x = first_as(sink, Dim::Scalar)?;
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
        "atan" => Value::Num(first_as(sink, Dim::Scalar)?.atan(), Dim::Angle),
        "atan2" => {
            let (y, x) = (first, nums.get(1).copied().unwrap_or(first));
            let xv = need(name, sink, x, y.1)?;
            Value::Num(y.0.atan2(xv), Dim::Angle)
        }
        "sqrt" => {
            let x = first_as(sink, Dim::Scalar)?;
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
        "min" | "max" => extremum(name == "min", first, &nums[1.min(nums.len())..], sink)?,
        "deg" => Value::Num(first_as(sink, Dim::Scalar)?.to_radians(), Dim::Angle),
        "rad" => Value::Num(first_as(sink, Dim::Scalar)?, Dim::Angle),
        _ => Value::Num(std::f64::consts::PI, Dim::Scalar),
    })
}

/// Argument `(x, d, s)` of function `name` as a number of dimension `want` (a bare 0 fits
/// any); a bare number where an angle belongs is `kinema::missing_unit`.
fn need(name: &str, sink: &mut Sink, (x, d, s): Arg, want: Dim) -> V<f64> {
    if d == want || (x == 0.0 && d == Dim::Scalar) {
        Ok(x)
    } else if d == Dim::Scalar && want == Dim::Angle {
        sink.push(LangError::MissingUnit {
            expected: "an angle",
            span: s.into(),
            help: Some(format!(
                "write {}; `{name}` takes an angle",
                with_units(x, Dim::Angle)
            )),
        })
    } else {
        mismatch(sink, Mismatch::Unit, want.article(), d.article(), s, None)
    }
}

/// `min` or `max` of `first` and `rest`, which must have dimensions that add.
fn extremum(min: bool, first: Arg, rest: &[Arg], sink: &mut Sink) -> V<Value> {
    let (mut acc, mut dim) = (first.0, first.1);
    for &(x, d, s) in rest {
        dim = num_dim(BinOp::Add, (acc, dim), (x, d), s, sink)?;
        acc = if min { acc.min(x) } else { acc.max(x) };
    }
    Ok(Value::Num(acc, dim))
}

//! Canonical text of expressions: minimal parentheses by precedence, numbers in their
//! shortest round-trip form.

use crate::lang::ast::{Axis, Expr, ExprKind};

/// Writes a number so that it parses back to the same `f64`.
pub(crate) fn number(v: f64) -> String {
    if !v.is_finite() {
        // Only an overflowing literal gets here; it parses back to infinity.
        return "1e999".to_owned();
    }
    let a = v.abs();
    if a != 0.0 && !(1e-6..1e15).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Appends the canonical text of `e` to `out`.
pub(crate) fn expr(e: &Expr, out: &mut String) {
    write(e, 0, false, out);
}

/// `prec`: binding power of the context (0 none, 1 `+ -`, 2 `* /`, 3 unary minus);
/// `right`: whether `e` is the right operand (left-associative operators).
fn write(e: &Expr, prec: u8, right: bool, out: &mut String) {
    match &e.kind {
        ExprKind::Number { value, unit } => {
            out.push_str(&number(*value));
            if let Some(u) = unit {
                out.push_str(u.as_str());
            }
        }
        ExprKind::Var(id) => out.push_str(&id.name),
        ExprKind::Neg(inner) => {
            out.push('-');
            let paren = matches!(inner.kind, ExprKind::Neg(_) | ExprKind::Binary { .. });
            if paren {
                out.push('(');
                write(inner, 0, false, out);
                out.push(')');
            } else {
                write(inner, 3, false, out);
            }
        }
        ExprKind::Binary { op, lhs, rhs } => {
            let p = op.precedence();
            let paren = p < prec || (p == prec && right);
            if paren {
                out.push('(');
            }
            write(lhs, p, false, out);
            out.push(' ');
            out.push_str(op.as_str());
            out.push(' ');
            write(rhs, p, true, out);
            if paren {
                out.push(')');
            }
        }
        ExprKind::Call { name, args } => {
            out.push_str(&name.name);
            list(args.iter(), out);
        }
        ExprKind::Tuple(items) => list(items.iter(), out),
        ExprKind::Quat(parts) => {
            out.push_str("quat");
            list(parts.iter(), out);
        }
        ExprKind::Rot { axis: a, angle } => {
            out.push_str("rot(");
            axis(a, out);
            out.push_str(", ");
            expr(angle, out);
            out.push(')');
        }
        ExprKind::Euler { order, angles, .. } => {
            out.push_str("euler(");
            out.push_str(&order.name());
            for a in angles.iter() {
                out.push_str(", ");
                expr(a, out);
            }
            out.push(')');
        }
    }
}

fn list<'a>(items: impl Iterator<Item = &'a Expr>, out: &mut String) {
    out.push('(');
    for (i, e) in items.enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        expr(e, out);
    }
    out.push(')');
}

/// Appends an axis (`x`, `-z` or a vector).
pub(crate) fn axis(a: &Axis, out: &mut String) {
    match a {
        Axis::Named {
            index, negative, ..
        } => {
            if *negative {
                out.push('-');
            }
            out.push(['x', 'y', 'z'][usize::from(*index % 3)]);
        }
        Axis::Vector(e) => {
            let mut s = String::new();
            expr(e, &mut s);
            // `- x` written with a space is an expression, `-x` an axis name: keep it one.
            if matches!(s.trim_start_matches('-'), "x" | "y" | "z") {
                out.push('(');
                out.push_str(&s);
                out.push(')');
            } else {
                out.push_str(&s);
            }
        }
    }
}

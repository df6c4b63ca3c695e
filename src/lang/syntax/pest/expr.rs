//! Lowering of expression pairs (pest's Pratt parser) into [`Expr`] trees.

use std::sync::LazyLock;

use pest::pratt_parser::{Assoc, Op, PrattParser};

use crate::lang::ast::{Axis, BinOp, Expr, ExprKind, Range, RotOrder, Span, Unit};
use crate::lang::diag::LangError;
use crate::lang::syntax::limits::MAX_EXPR_DEPTH;
use crate::lang::syntax::pest::grammar::{P, Rule, children, ident, next, span_of};

static PRATT: LazyLock<PrattParser<Rule>> = LazyLock::new(|| {
    PrattParser::new()
        .op(Op::infix(Rule::add, Assoc::Left) | Op::infix(Rule::sub, Assoc::Left))
        .op(Op::infix(Rule::mul, Assoc::Left) | Op::infix(Rule::div, Assoc::Left))
        .op(Op::prefix(Rule::neg))
});

/// An expression and its tree depth, or the nesting error that stopped it.
type Built = Result<(Expr, usize), Box<LangError>>;

fn deep(span: Span) -> Built {
    Err(Box::new(LangError::Nesting {
        what: "expression",
        limit: MAX_EXPR_DEPTH,
        span: span.into(),
    }))
}

/// Lowers an `expr` pair.
///
/// # Errors
/// `kinema::nesting` when the tree would be deeper than [`MAX_EXPR_DEPTH`].
pub(crate) fn expr(p: P<'_>) -> Result<Expr, Box<LangError>> {
    build(p).map(|(e, _)| e)
}

fn build(p: P<'_>) -> Built {
    PRATT
        .map_primary(primary)
        .map_prefix(|op, rhs| {
            let (rhs, d) = rhs?;
            let span = span_of(&op).join(rhs.span);
            if d + 1 > MAX_EXPR_DEPTH {
                return deep(span);
            }
            Ok((
                Expr {
                    kind: ExprKind::Neg(Box::new(rhs)),
                    span,
                },
                d + 1,
            ))
        })
        .map_infix(|lhs, op, rhs| {
            let (lhs, dl) = lhs?;
            let (rhs, dr) = rhs?;
            let d = dl.max(dr) + 1;
            let span = lhs.span.join(rhs.span);
            if d > MAX_EXPR_DEPTH {
                return deep(span);
            }
            let op = match op.as_rule() {
                Rule::add => BinOp::Add,
                Rule::sub => BinOp::Sub,
                Rule::mul => BinOp::Mul,
                Rule::div => BinOp::Div,
                r => unreachable!("infix operator rule {r:?}"),
            };
            Ok((
                Expr {
                    kind: ExprKind::Binary {
                        op,
                        lhs: Box::new(lhs),
                        rhs: Box::new(rhs),
                    },
                    span,
                },
                d,
            ))
        })
        .parse(p.into_inner())
}

/// `kinema::syntax` for letters after a number that are no unit.
fn unknown_unit(u: &P<'_>) -> LangError {
    LangError::Syntax {
        message: format!("unknown unit `{}`", u.as_str()),
        label: "not a unit".to_owned(),
        span: span_of(u).into(),
        help: Some(
            "units: deg, rad (angles), s, ms, f (times), m, cm, mm (lengths); \
             a name after a number needs an operator: `2 * x`"
                .to_owned(),
        ),
    }
}

/// A primary expression: a number with its unit, a constant, a call, a tuple or
/// parenthesised expression, or a rotation literal; with the depth of its tree.
fn primary(p: P<'_>) -> Built {
    let span = span_of(&p);
    // A node over children `d` deep.
    let node = |kind, d: usize| Ok((Expr { kind, span }, d + 1));
    match p.as_rule() {
        Rule::quantity => node(quantity(p)?, 0),
        Rule::variable => {
            let mut it = p.into_inner();
            node(ExprKind::Var(ident(&next(&mut it, "variable"))), 0)
        }
        Rule::call => {
            let mut it = children(p);
            let name = ident(&next(&mut it, "call"));
            let (args, d) = exprs(it)?;
            node(ExprKind::Call { name, args }, d)
        }
        Rule::tuple => {
            let (mut items, d) = exprs(p.into_inner())?;
            if items.len() == 1 {
                // A parenthesised expression: the parentheses leave no trace in the tree.
                let Some(inner) = items.pop() else {
                    unreachable!("one tuple element")
                };
                return Ok((inner, d));
            }
            node(ExprKind::Tuple(items), d)
        }
        Rule::quat_lit => {
            let (items, d) = exprs(children(p))?;
            let Ok(arr) = <[Expr; 4]>::try_from(items) else {
                unreachable!("quat_lit has four expressions")
            };
            node(ExprKind::Quat(Box::new(arr)), d)
        }
        Rule::rot_lit => {
            let mut it = children(p);
            let (axis, da) = axis_built(next(&mut it, "rot_lit"))?;
            let (angle, dn) = build(next(&mut it, "rot_lit"))?;
            let kind = ExprKind::Rot {
                axis: Box::new(axis),
                angle: Box::new(angle),
            };
            node(kind, da.max(dn))
        }
        Rule::euler_lit => {
            let mut it = children(p);
            let o = next(&mut it, "euler_lit");
            let (order, order_span) = order(&o);
            let (items, d) = exprs(it)?;
            let Ok(angles) = <[Expr; 3]>::try_from(items) else {
                unreachable!("euler_lit has three angles")
            };
            let kind = ExprKind::Euler {
                order,
                order_span,
                angles: Box::new(angles),
            };
            node(kind, d)
        }
        r => unreachable!("primary rule {r:?}"),
    }
}

/// `NUMBER [UNIT]`; a number too large for f64 reads as infinity (the checker reports it).
fn quantity(p: P<'_>) -> Result<ExprKind, Box<LangError>> {
    let mut it = p.into_inner();
    let num = next(&mut it, "quantity");
    let value = num.as_str().parse::<f64>().unwrap_or(f64::INFINITY);
    let unit = match it.next() {
        None => None,
        Some(u) => match Unit::from_suffix(u.as_str()) {
            Some(unit) => Some(unit),
            None => return Err(Box::new(unknown_unit(&u))),
        },
    };
    Ok(ExprKind::Number { value, unit })
}

fn exprs<'i>(it: impl Iterator<Item = P<'i>>) -> Result<(Vec<Expr>, usize), Box<LangError>> {
    let mut out = Vec::new();
    let mut depth = 0;
    for p in it {
        let (e, d) = build(p)?;
        depth = depth.max(d);
        out.push(e);
    }
    Ok((out, depth))
}

/// Lowers an `order` pair (`XYZ`, ...).
pub(crate) fn order(p: &P<'_>) -> (RotOrder, Span) {
    match RotOrder::parse(p.as_str()) {
        Some(o) => (o, span_of(p)),
        None => unreachable!("grammar rule `order` accepted {}", p.as_str()),
    }
}

fn axis_built(p: P<'_>) -> Result<(Axis, usize), Box<LangError>> {
    let mut it = p.into_inner();
    let inner = next(&mut it, "axis");
    if inner.as_rule() == Rule::axis_name {
        let s = inner.as_str();
        let negative = s.starts_with('-');
        let index = match s.trim_start_matches('-') {
            "x" => 0,
            "y" => 1,
            _ => 2,
        };
        return Ok((
            Axis::Named {
                index,
                negative,
                span: span_of(&inner),
            },
            1,
        ));
    }
    let (e, d) = build(inner)?;
    Ok((Axis::Vector(e), d))
}

/// Lowers an `axis` pair.
pub(crate) fn axis(p: P<'_>) -> Result<Axis, Box<LangError>> {
    axis_built(p).map(|(a, _)| a)
}

/// Lowers a `range` pair (`lo..hi`).
pub(crate) fn range(p: P<'_>) -> Result<Range, Box<LangError>> {
    let span = span_of(&p);
    let mut it = p.into_inner();
    let lo = expr(next(&mut it, "range"))?;
    let hi = expr(next(&mut it, "range"))?;
    Ok(Range { lo, hi, span })
}

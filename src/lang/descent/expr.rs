//! Expressions: `expr = { prefix* ~ primary ~ (infix ~ prefix* ~ primary)* }` with its
//! primaries, built into the same [`Expr`] trees (spans and depth limit included) as the
//! pest path's Pratt lowering in `parse_expr.rs`.

use crate::lang::ast::{Axis, BinOp, Expr, ExprKind, Range, RotOrder, Span, Unit};
use crate::lang::descent::cursor::Cursor;
use crate::lang::limits::MAX_EXPR_DEPTH;

/// An expression and its tree depth (leaves are 1), as `parse_expr.rs` counts it.
type Built = (Expr, usize);

/// `expr`.
pub(crate) fn expr(c: &mut Cursor<'_>) -> Option<Expr> {
    built(c).map(|(e, _)| e)
}

fn built(c: &mut Cursor<'_>) -> Option<Built> {
    let first = operand(c)?;
    // The skip between the first operand and the repetition stays in the span even when
    // no operator follows (pest's sequence), as it does in the pest path.
    c.skip();
    let Some((op, rhs)) = c.attempt(infix_operand) else {
        return Some(first);
    };
    // Precedence climbing over `first (op operand)*` with the two levels of the grammar:
    // `sum` holds the left side of a pending `+`/`-`, `term` the product being built.
    // Both are left-associative, so the tree is the one pest's `PrattParser` builds.
    let mut sum: Option<(Built, BinOp)> = None;
    let mut term = first;
    let mut next = Some((op, rhs));
    while let Some((op, rhs)) = next {
        if op.precedence() == 2 {
            term = combine(c, term, op, rhs)?;
        } else {
            if let Some((lhs, lop)) = sum.take() {
                term = combine(c, lhs, lop, term)?;
            }
            sum = Some((term, op));
            term = rhs;
        }
        let save = c.pos;
        c.skip();
        next = c.attempt(infix_operand);
        if next.is_none() {
            c.pos = save;
        }
    }
    match sum {
        Some((lhs, lop)) => combine(c, lhs, lop, term),
        None => Some(term),
    }
}

/// `infix ~ prefix* ~ primary`.
fn infix_operand(c: &mut Cursor<'_>) -> Option<(BinOp, Built)> {
    let op = match c.peek() {
        b'+' => BinOp::Add,
        b'-' => BinOp::Sub,
        b'*' => BinOp::Mul,
        b'/' => BinOp::Div,
        _ => return None,
    };
    c.pos += 1;
    c.skip();
    Some((op, operand(c)?))
}

/// `lhs op rhs`, or a bail when the tree grows deeper than [`MAX_EXPR_DEPTH`].
fn combine(c: &mut Cursor<'_>, (lhs, dl): Built, op: BinOp, (rhs, dr): Built) -> Option<Built> {
    let d = dl.max(dr) + 1;
    if d > MAX_EXPR_DEPTH {
        c.bail = true;
        return None;
    }
    let span = lhs.span.join(rhs.span);
    let kind = ExprKind::Binary {
        op,
        lhs: Box::new(lhs),
        rhs: Box::new(rhs),
    };
    Some((Expr { kind, span }, d))
}

/// `prefix* ~ primary`: unary minus signs bind only the primary (the Pratt parser's
/// prefix has the highest precedence). The recursion is bounded by the pre-scan's
/// [`crate::lang::limits::MAX_UNARY_RUN`].
fn operand(c: &mut Cursor<'_>) -> Option<Built> {
    if c.peek() != b'-' {
        return primary(c);
    }
    let at = c.pos;
    c.pos += 1;
    c.skip();
    let (e, d) = operand(c)?;
    if d + 1 > MAX_EXPR_DEPTH {
        c.bail = true;
        return None;
    }
    let span = Span::new(at, at + 1).join(e.span);
    let kind = ExprKind::Neg(Box::new(e));
    Some((Expr { kind, span }, d + 1))
}

/// `primary = quantity | tuple | quat_lit | rot_lit | euler_lit | call | variable`, each
/// alternative tried only where its first byte can stand.
fn primary(c: &mut Cursor<'_>) -> Option<Built> {
    match c.peek() {
        b'0'..=b'9' => quantity(c),
        b'(' => tuple(c),
        b if b.is_ascii_alphabetic() || b == b'_' => {
            let literal = if c.at_keyword("quat") {
                c.attempt(quat_lit)
            } else if c.at_keyword("rot") {
                c.attempt(rot_lit)
            } else if c.at_keyword("euler") {
                c.attempt(euler_lit)
            } else {
                c.attempt(call)
            };
            if literal.is_some() || c.bail {
                return literal;
            }
            let name = c.ident()?;
            let span = name.span;
            Some((
                Expr {
                    kind: ExprKind::Var(name),
                    span,
                },
                1,
            ))
        }
        _ => None,
    }
}

/// `quantity = ${ number ~ unit? }`; an unknown unit bails (pest's path names it).
fn quantity(c: &mut Cursor<'_>) -> Option<Built> {
    let start = c.pos;
    let value = c.number()?.parse::<f64>().unwrap_or(f64::INFINITY);
    let unit = match c.name_end() {
        None => None,
        Some(end) => {
            let unit = Unit::from_suffix(&c.src[c.pos..end]);
            if unit.is_none() {
                c.bail = true;
                return None;
            }
            c.pos = end;
            unit
        }
    };
    let span = Span::new(start, c.pos);
    Some((
        Expr {
            kind: ExprKind::Number { value, unit },
            span,
        },
        1,
    ))
}

/// The expressions of `x ~ ("," ~ x)*` and their deepest depth.
fn exprs(c: &mut Cursor<'_>) -> Option<(Vec<Expr>, usize)> {
    let mut depth = 0;
    let items = c.comma_list(|c| {
        let (e, d) = built(c)?;
        depth = depth.max(d);
        Some(e)
    })?;
    Some((items, depth))
}

/// `tuple = { "(" ~ expr ~ ("," ~ expr)* ~ ","? ~ ")" }`; one element is a parenthesised
/// expression and leaves no trace.
fn tuple(c: &mut Cursor<'_>) -> Option<Built> {
    let start = c.pos;
    if !c.eat(b'(') {
        return None;
    }
    c.skip();
    let (mut items, d) = exprs(c)?;
    c.skip();
    c.eat(b',');
    c.skip();
    if !c.eat(b')') {
        return None;
    }
    if items.len() == 1 {
        return items.pop().map(|e| (e, d));
    }
    let span = Span::new(start, c.pos);
    Some((
        Expr {
            kind: ExprKind::Tuple(items),
            span,
        },
        d + 1,
    ))
}

/// `call = { ident ~ "(" ~ (expr ~ ("," ~ expr)* ~ ","?)? ~ ")" }`.
fn call(c: &mut Cursor<'_>) -> Option<Built> {
    let start = c.pos;
    let name_end = c.name_end()?;
    c.pos = name_end;
    c.skip();
    if !c.eat(b'(') {
        return None;
    }
    let name = crate::lang::ast::Ident {
        name: c.src[start..name_end].to_owned(),
        span: Span::new(start, name_end),
    };
    c.skip();
    let (args, d) = c
        .attempt(|c| {
            let list = exprs(c)?;
            c.skip();
            c.eat(b',');
            Some(list)
        })
        .unwrap_or_default();
    c.skip();
    if !c.eat(b')') {
        return None;
    }
    let span = Span::new(start, c.pos);
    Some((
        Expr {
            kind: ExprKind::Call { name, args },
            span,
        },
        d + 1,
    ))
}

/// Matches `"," ~ x` after a skip (the separators of the fixed-arity literals).
fn comma<T>(c: &mut Cursor<'_>, f: impl FnOnce(&mut Cursor<'_>) -> Option<T>) -> Option<T> {
    c.skip();
    if !c.eat(b',') {
        return None;
    }
    c.skip();
    f(c)
}

/// `KEYWORD ~ "("`, then a skip.
fn open(c: &mut Cursor<'_>, keyword: &str) -> Option<usize> {
    let start = c.pos;
    c.keyword(keyword)?;
    c.skip();
    if !c.eat(b'(') {
        return None;
    }
    c.skip();
    Some(start)
}

/// A skip, then `")"`.
fn close(c: &mut Cursor<'_>) -> Option<()> {
    c.skip();
    c.eat(b')').then_some(())
}

/// `quat_lit = { kw_quat ~ "(" ~ expr ~ "," ~ expr ~ "," ~ expr ~ "," ~ expr ~ ")" }`.
fn quat_lit(c: &mut Cursor<'_>) -> Option<Built> {
    let start = open(c, "quat")?;
    let w = built(c)?;
    let x = comma(c, built)?;
    let y = comma(c, built)?;
    let z = comma(c, built)?;
    close(c)?;
    let d = w.1.max(x.1).max(y.1).max(z.1) + 1;
    let kind = ExprKind::Quat(Box::new([w.0, x.0, y.0, z.0]));
    let span = Span::new(start, c.pos);
    Some((Expr { kind, span }, d))
}

/// `rot_lit = { kw_rot ~ "(" ~ axis ~ "," ~ expr ~ ")" }`.
fn rot_lit(c: &mut Cursor<'_>) -> Option<Built> {
    let start = open(c, "rot")?;
    let (axis, da) = axis_built(c)?;
    let (angle, dn) = comma(c, built)?;
    close(c)?;
    let kind = ExprKind::Rot {
        axis: Box::new(axis),
        angle: Box::new(angle),
    };
    let span = Span::new(start, c.pos);
    Some((Expr { kind, span }, da.max(dn) + 1))
}

/// `euler_lit = { kw_euler ~ "(" ~ order ~ "," ~ expr ~ "," ~ expr ~ "," ~ expr ~ ")" }`.
fn euler_lit(c: &mut Cursor<'_>) -> Option<Built> {
    let start = open(c, "euler")?;
    let (order, order_span) = order(c)?;
    let a = comma(c, built)?;
    let b = comma(c, built)?;
    let g = comma(c, built)?;
    close(c)?;
    let d = a.1.max(b.1).max(g.1) + 1;
    let kind = ExprKind::Euler {
        order,
        order_span,
        angles: Box::new([a.0, b.0, g.0]),
    };
    let span = Span::new(start, c.pos);
    Some((Expr { kind, span }, d))
}

/// `order = @{ ("XYZ" | ... | "ZYZ") ~ !ident_char }`: the twelve orders are exactly the
/// three-letter words [`RotOrder::parse`] takes.
pub(crate) fn order(c: &mut Cursor<'_>) -> Option<(RotOrder, Span)> {
    let start = c.pos;
    let word = c.src.get(start..start + 3)?;
    let o = RotOrder::parse(word)?;
    if crate::lang::descent::cursor::is_ident_char(c.peek_at(3)) {
        return None;
    }
    c.pos += 3;
    Some((o, Span::new(start, c.pos)))
}

/// `axis = { axis_name | expr }` with `axis_name = @{ "-"? ~ ("x" | "y" | "z") ~
/// !ident_char }`.
fn axis_built(c: &mut Cursor<'_>) -> Option<(Axis, usize)> {
    let start = c.pos;
    let negative = c.peek() == b'-';
    let at = usize::from(negative);
    let index = match c.peek_at(at) {
        b'x' => Some(0),
        b'y' => Some(1),
        b'z' => Some(2),
        _ => None,
    };
    if let Some(index) = index
        && !crate::lang::descent::cursor::is_ident_char(c.peek_at(at + 1))
    {
        c.pos += at + 1;
        let span = Span::new(start, c.pos);
        return Some((
            Axis::Named {
                index,
                negative,
                span,
            },
            1,
        ));
    }
    let (e, d) = built(c)?;
    Some((Axis::Vector(e), d))
}

/// `axis`.
pub(crate) fn axis(c: &mut Cursor<'_>) -> Option<Axis> {
    axis_built(c).map(|(a, _)| a)
}

/// `range = { expr ~ ".." ~ expr }`.
pub(crate) fn range(c: &mut Cursor<'_>) -> Option<Range> {
    let start = c.pos;
    let lo = expr(c)?;
    c.skip();
    if !c.eat2(b"..") {
        return None;
    }
    c.skip();
    let hi = expr(c)?;
    Some(Range {
        lo,
        hi,
        span: Span::new(start, c.pos),
    })
}

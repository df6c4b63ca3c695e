//! Expressions: `expr = { prefix* ~ primary ~ (infix ~ prefix* ~ primary)* }` with its
//! primaries, built into the same [`Expr`] trees (spans and depth limit included) as the
//! pest path's Pratt lowering in `parse_expr.rs`.

use crate::lang::ast::{Axis, BinOp, Expr, ExprKind, Range, RotOrder, Span, Unit};
use crate::lang::syntax::descent::cursor::Cursor;
use crate::lang::syntax::limits::{MAX_EXPR_DEPTH, MAX_UNARY_RUN};

/// An expression and its tree depth (leaves are 1), as `parse_expr.rs` counts it.
type Built = (Expr, usize);

/// `expr`.
pub(crate) fn expr(c: &mut Cursor<'_>) -> Option<Expr> {
    built(c).map(|(e, _)| e)
}

fn built(c: &mut Cursor<'_>) -> Option<Built> {
    let first = operand(c, 0)?;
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
    let at = c.pos;
    c.pos += 1;
    c.skip();
    let run = usize::from(op == BinOp::Sub && !ends_run(c, at));
    Some((op, operand(c, run)?))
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
/// prefix has the highest precedence).
///
/// `run` counts the minus signs just before (a `-` operator): in a script that parses,
/// a run of minus signs is one optional `-` operator and the prefixes after it, so
/// bailing past [`MAX_UNARY_RUN`] refuses what the pre-scan refuses, and bounds the
/// recursion.
fn operand(c: &mut Cursor<'_>, run: usize) -> Option<Built> {
    if c.peek() != b'-' {
        return primary(c);
    }
    if run + 1 > MAX_UNARY_RUN {
        c.bail = true;
        return None;
    }
    let at = c.pos;
    c.pos += 1;
    c.skip();
    let next = if ends_run(c, at) { 0 } else { run + 1 };
    let (e, d) = operand(c, next)?;
    if d + 1 > MAX_EXPR_DEPTH {
        c.bail = true;
        return None;
    }
    let span = Span::new(at, at + 1).join(e.span);
    let kind = ExprKind::Neg(Box::new(e));
    Some((Expr { kind, span }, d + 1))
}

/// True when the gap skipped after the `-` at `at` holds a vertical tab: whitespace to
/// the grammar, but the end of a run of minus signs to the pre-scan.
/// Comments in the gap do not count (the pre-scan steps over them whole).
fn ends_run(c: &Cursor<'_>, at: usize) -> bool {
    let gap = c.b.get(at + 1..c.pos).unwrap_or_default();
    if !gap.contains(&0x0B) {
        return false;
    }
    let mut g = Cursor::new(c.src);
    g.pos = at + 1;
    while g.pos < c.pos {
        if g.peek() == 0x0B {
            return true;
        }
        let before = g.pos;
        g.skip_comment();
        if g.pos == before {
            g.pos += 1;
        }
    }
    false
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
    let value = number_value(c.number()?);
    let unit = match c.name_end() {
        None => None,
        Some(end) => {
            // `unit = @{ (ASCII_ALPHA | "_") ~ ident_char* ~ ("/s" ~ !ident_char)? }`.
            let rest = &c.src.as_bytes()[end..];
            let per_s = rest.starts_with(b"/s")
                && !rest
                    .get(2)
                    .is_some_and(|b| b.is_ascii_alphanumeric() || *b == b'_');
            let end = if per_s { end + 2 } else { end };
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

/// The value of a number as written, equal to `str::parse::<f64>` (infinite when too
/// large, as the pest path has it).
///
/// Fast path (Clinger 1990, "How to read floating point numbers accurately"): with at
/// most 15 digits and no exponent, the digits are an exact integer `m < 2^53` and the
/// scale an exact power `10^k` (`k <= 15`), so the one rounding of `m / 10^k` is the
/// correctly rounded value that `parse` returns.
fn number_value(text: &str) -> f64 {
    const POW10: [f64; 16] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
    ];
    let b = text.as_bytes();
    if b.len() <= 16 && !b.iter().any(|&c| c == b'e' || c == b'E') {
        let mut m: u64 = 0;
        let mut digits = 0usize;
        let mut frac = None;
        for (i, &c) in b.iter().enumerate() {
            if c == b'.' {
                frac = Some(b.len() - i - 1);
            } else {
                m = m * 10 + u64::from(c - b'0');
                digits += 1;
            }
        }
        let k = frac.unwrap_or(0);
        if digits <= 15 && k < POW10.len() {
            #[allow(clippy::cast_precision_loss)] // m < 10^15 < 2^53: exact
            return m as f64 / POW10[k];
        }
    }
    text.parse::<f64>().unwrap_or(f64::INFINITY)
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
    c.close(b')')?;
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
    c.close(b')')?;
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

/// `quat_lit = { kw_quat ~ "(" ~ expr ~ "," ~ expr ~ "," ~ expr ~ "," ~ expr ~ ")" }`.
fn quat_lit(c: &mut Cursor<'_>) -> Option<Built> {
    let start = open(c, "quat")?;
    let w = built(c)?;
    let x = comma(c, built)?;
    let y = comma(c, built)?;
    let z = comma(c, built)?;
    c.close(b')')?;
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
    c.close(b')')?;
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
    c.close(b')')?;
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
    if crate::lang::syntax::descent::cursor::is_ident_char(c.peek_at(3)) {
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
        && !crate::lang::syntax::descent::cursor::is_ident_char(c.peek_at(at + 1))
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

#[cfg(test)]
mod tests {
    use super::number_value;

    #[test]
    fn fast_numbers_equal_parse() {
        let cases = [
            "0",
            "1",
            "0.1",
            "0.3",
            "1.5",
            "3.14159265358979",
            "123456789012345",
            "0.000000000000001",
            "999999999999999",
            "0.02",
            "2.675",
            "1.0000000000000002",
            "1234567890123456",
            "12345678901234567890",
            "1e309",
            "7e-3",
            "1.5E2",
        ];
        for t in cases {
            let want = t.parse::<f64>().unwrap_or(f64::INFINITY);
            assert_eq!(number_value(t).to_bits(), want.to_bits(), "{t}");
        }
        // Every short decimal with up to 6 digits and any point position.
        for m in (0..1_000_000u32).step_by(7) {
            let s = m.to_string();
            for k in 0..s.len() {
                let t = format!("{}.{}", &s[..s.len() - k], &s[s.len() - k..]);
                let t = t.trim_end_matches('.');
                if t.starts_with('.') {
                    continue;
                }
                assert_eq!(
                    number_value(t).to_bits(),
                    t.parse::<f64>().map(f64::to_bits).unwrap_or(0),
                    "{t}"
                );
            }
        }
    }
}

//! What several items share: pose bodies `{ joint = value }`, IK goal heads and their
//! options, `using METHOD(params)`, `KEYWORD expr` attributes and interpolation names.
//! `items` and `anim` use this file; it uses only `tokens` and `expr`.

use crate::lang::ast::*;
use crate::lang::syntax::descent::cursor::Cursor;
use crate::lang::syntax::descent::expr::expr;
use crate::lang::syntax::descent::tokens::{ident, kw, lit, word};

/// `pose_body = { "{" ~ assignment* ~ "}" }` with `assignment = { joint_ref ~ "=" ~ expr }`
/// and `joint_ref = ${ ident ~ ("." ~ ident)? }`.
pub(crate) fn pose_body(c: &mut Cursor<'_>) -> Option<PoseBody> {
    let start = c.pos;
    lit(c, b'{')?;
    let mut assignments = c.many(|c| {
        let start = c.pos;
        let joint = c.ident()?;
        let field = c.attempt(|c| {
            if !c.eat(b'.') {
                return None;
            }
            c.ident()
        });
        c.skip();
        lit(c, b'=')?;
        let value = expr(c)?;
        Some(Assignment {
            joint,
            field,
            value,
            span: Span::new(start, c.pos),
        })
    });
    c.close(b'}')?;
    // Grown by doubling, a long body (a key of 100,000 joints) held up to twice its room
    // while the rest of the file was read and checked.
    assignments.shrink_to_fit();
    Some(PoseBody {
        assignments,
        span: Span::new(start, c.pos),
    })
}

/// `kw_ik ~ ident ~ "->" ~ target ~ goal_opt*`, shared by `ik_goal` and `ik_track`.
pub(crate) fn goal_head(c: &mut Cursor<'_>) -> Option<(Ident, Target, Vec<GoalOption>)> {
    kw(c, "ik")?;
    let effector = ident(c)?;
    if !c.eat2(b"->") {
        return None;
    }
    c.skip();
    let target = match c.attempt(path_target) {
        Some(p) => Target::Path(p),
        None if c.bail => return None,
        None => Target::Point(expr(c)?),
    };
    c.skip();
    let options = c.many(goal_opt);
    Some((effector, target, options))
}

/// `path_target = { kw_path ~ interp_mode? ~ "{" ~ path_key* ~ "}" }` with
/// `path_key = { expr ~ ":" ~ expr ~ ","? }`.
pub(crate) fn path_target(c: &mut Cursor<'_>) -> Option<Path> {
    let start = c.pos;
    kw(c, "path")?;
    let mode = c.attempt(interp_mode);
    c.skip();
    lit(c, b'{')?;
    let keys = c.many(|c| {
        let t = expr(c)?;
        c.skip();
        lit(c, b':')?;
        let v = expr(c)?;
        c.skip();
        c.eat(b',');
        Some((t, v))
    });
    c.close(b'}')?;
    Some(Path {
        mode,
        keys,
        span: Span::new(start, c.pos),
    })
}

/// `goal_opt = _{ orient_opt | weight_opt | tolerance_opt | chain_opt | using_opt |
/// priority_opt }`.
pub(crate) fn goal_opt(c: &mut Cursor<'_>) -> Option<GoalOption> {
    let start = c.pos;
    let span = |c: &Cursor<'_>| Span::new(start, c.pos);
    match c.peek() {
        b'o' => {
            let e = keyword_expr(c, "orient")?;
            Some(GoalOption::Orient(e, span(c)))
        }
        b'w' => {
            let e = keyword_expr(c, "weight")?;
            Some(GoalOption::Weight(e, span(c)))
        }
        b't' => {
            let e = keyword_expr(c, "tolerance")?;
            Some(GoalOption::Tolerance(e, span(c)))
        }
        b'c' => {
            kw(c, "chain")?;
            let j = c.ident()?;
            Some(GoalOption::Chain(j, span(c)))
        }
        b'u' => using(c).map(GoalOption::Using),
        b'p' => {
            let e = keyword_expr(c, "priority")?;
            Some(GoalOption::Priority(e, span(c)))
        }
        _ => None,
    }
}

/// `using_opt = { kw_using ~ ident ~ ("(" ~ (param ~ ("," ~ param)* ~ ","?)? ~ ")")? }`.
pub(crate) fn using(c: &mut Cursor<'_>) -> Option<Using> {
    let start = c.pos;
    kw(c, "using")?;
    let method = ident(c)?;
    let params = c.attempt(paren_params);
    Some(Using {
        method,
        has_parens: params.is_some(),
        params: params.unwrap_or_default(),
        span: Span::new(start, c.pos),
    })
}

/// `"(" ~ (param ~ ("," ~ param)* ~ ","?)? ~ ")"` with `param = { ident ~ ":" ~ expr }`.
pub(crate) fn paren_params(c: &mut Cursor<'_>) -> Option<Vec<(Ident, Expr)>> {
    paren_list(c, |c| {
        let n = ident(c)?;
        lit(c, b':')?;
        Some((n, expr(c)?))
    })
}

/// `"(" ~ (one ~ ("," ~ one)* ~ ","?)? ~ ")"`.
pub(crate) fn paren_list<'s, T>(
    c: &mut Cursor<'s>,
    one: impl FnMut(&mut Cursor<'s>) -> Option<T>,
) -> Option<Vec<T>> {
    lit(c, b'(')?;
    let list = c
        .attempt(|c| {
            let list = c.comma_list(one)?;
            c.skip();
            c.eat(b',');
            Some(list)
        })
        .unwrap_or_default();
    c.skip();
    c.eat(b')').then_some(list)
}

/// `KEYWORD ~ expr` (`at_attr`, `rest_attr`).
pub(crate) fn keyword_expr(c: &mut Cursor<'_>, word: &str) -> Option<Expr> {
    kw(c, word)?;
    expr(c)
}

/// `interp_mode = @{ ("step" | "linear" | ... | "euler") ~ !(ident_char | "-") }`; no
/// mode name is a prefix of another, so [`word`]'s trying on past a refused word never
/// finds a second match, and this is the grammar's ordered choice.
pub(crate) fn interp_mode(c: &mut Cursor<'_>) -> Option<(InterpMode, Span)> {
    let start = c.pos;
    let mode = InterpMode::parse(word(c, &InterpMode::ALL.map(InterpMode::as_str))?)?;
    Some((mode, Span::new(start, c.pos)))
}

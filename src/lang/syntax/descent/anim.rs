//! Animations: `animation_item` and its statements, rule by rule as
//! `grammar/kinema.pest` writes them.

use crate::lang::ast::*;
use crate::lang::syntax::descent::body::{
    goal_head, interp_mode, paren_list, paren_params, pose_body,
};
use crate::lang::syntax::descent::cursor::Cursor;
use crate::lang::syntax::descent::expr::{expr, range};
use crate::lang::syntax::descent::tokens::{ident, kw, lit, word};

/// `animation_item = { kw_animation ~ ident ~ kw_on ~ ident ~ (anim_body | retarget_src ~
/// anim_body?) }` with `anim_body = { "{" ~ anim_stmt* ~ "}" }`.
pub(crate) fn animation_item(c: &mut Cursor<'_>) -> Option<Animation> {
    let start = c.pos;
    kw(c, "animation")?;
    let name = ident(c)?;
    kw(c, "on")?;
    let skeleton = ident(c)?;
    c.skip();
    let source = if c.peek() == b'=' {
        Some(Box::new(retarget_src(c)?))
    } else {
        None
    };
    let stmts = if source.is_some() {
        c.skip();
        if c.peek() == b'{' {
            anim_body(c)?
        } else {
            Vec::new()
        }
    } else {
        anim_body(c)?
    };
    Some(Animation {
        name,
        skeleton,
        stmts,
        source,
        span: Span::new(start, c.pos),
    })
}

/// `anim_body = { "{" ~ anim_stmt* ~ "}" }`.
fn anim_body(c: &mut Cursor<'_>) -> Option<Vec<AnimStmt>> {
    lit(c, b'{')?;
    let stmts = c.many(stmt);
    c.close(b'}')?;
    Some(stmts)
}

/// `retarget_src = { "=" ~ kw_retarget ~ string ~ ("(" ~ (retarget_opt ~ ("," ~
/// retarget_opt)* ~ ","?)? ~ ")")? }` with `retarget_opt = { ident ~ ":" ~ (string | expr) }`.
fn retarget_src(c: &mut Cursor<'_>) -> Option<Retarget> {
    let start = c.pos;
    lit(c, b'=')?;
    kw(c, "retarget")?;
    let (path, path_span) = c.string()?;
    c.skip();
    let options = c.attempt(|c| {
        paren_list(c, |c| {
            let n = ident(c)?;
            lit(c, b':')?;
            c.skip();
            let value = match c.string() {
                Some((text, span)) => RetargetValue::Text(text, span),
                None => RetargetValue::Expr(expr(c)?),
            };
            Some((n, value))
        })
    });
    Some(Retarget {
        path,
        path_span,
        has_parens: options.is_some(),
        options: options.unwrap_or_default(),
        span: Span::new(start, c.pos),
    })
}

/// `anim_stmt = _{ fps_stmt | loop_stmt | clamp_stmt | interp_stmt | ik_track |
/// pin_track | pin_auto | balance_track | key }`: a keyword statement is tried where its keyword stands, and a key
/// (whose time may be a name such as `fps`) after it fails.
fn stmt(c: &mut Cursor<'_>) -> Option<AnimStmt> {
    let start = c.pos;
    let span = |c: &Cursor<'_>| Span::new(start, c.pos);
    let keyword = match c.peek() {
        b'f' if c.at_keyword("fps") => c.attempt(|c| {
            kw(c, "fps")?;
            let e = expr(c)?;
            Some(AnimStmt::Fps(e, span(c)))
        }),
        b'l' if c.at_keyword("loop") => return c.keyword("loop").map(AnimStmt::Loop),
        b'c' if c.at_keyword("clamp") => return c.keyword("clamp").map(AnimStmt::Clamp),
        b'i' if c.at_keyword("interpolate") => c.attempt(|c| {
            kw(c, "interpolate")?;
            let joint = if c.eat(b'*') { None } else { Some(c.ident()?) };
            c.skip();
            let (mode, mode_span) = interp_mode(c)?;
            Some(AnimStmt::Interpolate {
                joint,
                mode,
                mode_span,
                span: span(c),
            })
        }),
        b'i' if c.at_keyword("ik") => c.attempt(|c| {
            let (effector, target, options) = goal_head(c)?;
            c.skip();
            track(c, start, |span| {
                Held::Ik(Goal {
                    effector,
                    target,
                    options,
                    span,
                })
            })
        }),
        b'p' if c.at_keyword("pin") => c
            .attempt(|c| {
                kw(c, "pin")?;
                let effector = ident(c)?;
                track(c, start, |_| Held::Pin(effector))
            })
            .or_else(|| c.attempt(|c| pin_auto(c, start))),
        b'b' if c.at_keyword("balance") => c.attempt(|c| {
            // `balance_track = { kw_balance ~ kw_over ~ balance_support ~ balance_opt* ~
            // during ~ blend_opt? }`.
            let (support, options) = crate::lang::syntax::descent::items::balance_head(c)?;
            c.skip();
            track(c, start, |span| {
                Held::Balance(Balance {
                    support,
                    options,
                    span,
                })
            })
        }),
        _ => None,
    };
    if keyword.is_some() || c.bail {
        return keyword;
    }
    key(c).map(AnimStmt::Key)
}

/// `pin_auto = { kw_pin ~ ident ~ ("," ~ ident)* ~ kw_auto ~ ("(" ~ (param ~ ("," ~
/// param)* ~ ","?)? ~ ")")? }`, the statement starting at `start`.
fn pin_auto(c: &mut Cursor<'_>, start: usize) -> Option<AnimStmt> {
    kw(c, "pin")?;
    let effectors = c.comma_list(ident)?;
    c.skip();
    // As pest has it: the skip after `auto` belongs to the statement even without `(..)`.
    kw(c, "auto")?;
    let params = c.attempt(paren_params).unwrap_or_default();
    Some(AnimStmt::PinAuto {
        effectors,
        params,
        span: Span::new(start, c.pos),
    })
}

/// `during ~ blend_opt?` with `during = { kw_during ~ range }` and
/// `blend_opt = { kw_blend ~ expr }`, ending the [`Track`] that starts at `start`; `what`
/// gets the statement's span (a goal's and a balance's span is the statement's).
fn track(c: &mut Cursor<'_>, start: usize, what: impl FnOnce(Span) -> Held) -> Option<AnimStmt> {
    kw(c, "during")?;
    let during = range(c)?;
    c.skip();
    let blend = c.attempt(|c| {
        kw(c, "blend")?;
        expr(c)
    });
    let span = Span::new(start, c.pos);
    Some(AnimStmt::Track(Box::new(Track {
        what: what(span),
        during,
        blend,
        span,
    })))
}

/// `key = { expr ~ ":" ~ (key_pose | pose_body) ~ (ease_opt ~ key_interp? | key_interp ~
/// ease_opt?)? }`.
fn key(c: &mut Cursor<'_>) -> Option<Key> {
    let start = c.pos;
    let time = expr(c)?;
    c.skip();
    lit(c, b':')?;
    let value = if c.peek() == b'{' {
        KeyValue::Partial(pose_body(c)?)
    } else {
        KeyValue::Pose(c.ident()?)
    };
    c.skip();
    let mut key = Key {
        time,
        value,
        ease: None,
        interp: None,
        span: Span::default(),
    };
    if c.at_keyword("ease") {
        if let Some(e) = c.attempt(ease_opt) {
            key.ease = Some(e);
            c.skip();
            key.interp = c.attempt(key_interp);
        }
    } else if c.at_keyword("interpolate")
        && let Some(i) = c.attempt(key_interp)
    {
        key.interp = Some(i);
        c.skip();
        key.ease = c.attempt(ease_opt);
    }
    if c.bail {
        return None;
    }
    key.span = Span::new(start, c.pos);
    Some(key)
}

/// `key_interp = { kw_interpolate ~ interp_mode }`.
fn key_interp(c: &mut Cursor<'_>) -> Option<(InterpMode, Span)> {
    let start = c.pos;
    kw(c, "interpolate")?;
    let (mode, _) = interp_mode(c)?;
    Some((mode, Span::new(start, c.pos)))
}

/// `ease_opt = { kw_ease ~ easing }`.
fn ease_opt(c: &mut Cursor<'_>) -> Option<(Easing, Span)> {
    let start = c.pos;
    kw(c, "ease")?;
    let easing = if let Some(e) = word(c, &["in-out", "in", "out"]) {
        match e {
            "in-out" => Easing::InOut,
            "in" => Easing::In,
            _ => Easing::Out,
        }
    } else {
        kw(c, "cubic-bezier")?;
        lit(c, b'(')?;
        let a = expr(c)?;
        let mut next = || -> Option<Expr> {
            c.skip();
            lit(c, b',')?;
            expr(c)
        };
        let (b, x, y) = (next()?, next()?, next()?);
        c.close(b')')?;
        Easing::CubicBezier(Box::new([a, b, x, y]))
    };
    Some((easing, Span::new(start, c.pos)))
}

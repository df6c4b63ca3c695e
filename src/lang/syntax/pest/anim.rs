//! Lowering of `animation` items.

use crate::lang::ast::*;
use crate::lang::diag::LangError;
use crate::lang::syntax::descent::Cursor;
use crate::lang::syntax::pest::body::{goal, interp_mode, pose_body};
use crate::lang::syntax::pest::expr::{expr, range};
use crate::lang::syntax::pest::grammar::{P, Rule, children, ident, next, span_of};

type R<T> = Result<T, Box<LangError>>;

/// Lowers an `animation_item` pair.
pub(crate) fn animation(p: P<'_>) -> R<Animation> {
    let span = span_of(&p);
    let mut it = children(p);
    let name = ident(&next(&mut it, "animation_item"));
    let skeleton = ident(&next(&mut it, "animation_item"));
    let mut stmts = Vec::new();
    let mut source = None;
    for part in it {
        match part.as_rule() {
            Rule::retarget_src => source = Some(Box::new(retarget_src(part)?)),
            Rule::anim_body => {
                for s in part.into_inner() {
                    stmts.push(stmt(s)?);
                }
            }
            r => unreachable!("animation_item rule {r:?}"),
        }
    }
    Ok(Animation {
        name,
        skeleton,
        stmts,
        source,
        span,
    })
}

/// Lowers `= retarget "FILE" (name: value, ...)`.
fn retarget_src(p: P<'_>) -> R<Retarget> {
    let span = span_of(&p);
    let mut it = children(p);
    let s = next(&mut it, "retarget_src");
    let path_span = span_of(&s);
    let has_parens = Cursor::paren_follows(s.get_input(), path_span.end);
    let path = string_text(s);
    let mut options = Vec::new();
    for o in it {
        let mut ot = children(o);
        let name = ident(&next(&mut ot, "retarget_opt"));
        let v = next(&mut ot, "retarget_opt");
        let value = if v.as_rule() == Rule::string {
            let vs = span_of(&v);
            RetargetValue::Text(string_text(v), vs)
        } else {
            RetargetValue::Expr(expr(v)?)
        };
        options.push((name, value));
    }
    Ok(Retarget {
        path,
        path_span,
        options,
        has_parens,
        span,
    })
}

/// The text of a `string` pair, without its quotes.
fn string_text(s: P<'_>) -> String {
    s.into_inner()
        .next()
        .map(|t| t.as_str().to_owned())
        .unwrap_or_default()
}

/// The [`Track`] holding `what` over the `during` and `blend_opt` pairs in `rest`.
fn track(what: Held, rest: Vec<P<'_>>, span: Span) -> R<AnimStmt> {
    let mut during = None;
    let mut blend = None;
    for p in rest {
        match p.as_rule() {
            Rule::during => during = Some(range(next(&mut children(p), "during"))?),
            Rule::blend_opt => blend = Some(expr(next(&mut children(p), "blend_opt"))?),
            r => unreachable!("time range rule {r:?}"),
        }
    }
    match during {
        Some(during) => Ok(AnimStmt::Track(Box::new(Track {
            what,
            during,
            blend,
            span,
        }))),
        None => unreachable!("ik_track, pin_track and balance_track have `during`"),
    }
}

fn stmt(p: P<'_>) -> R<AnimStmt> {
    let span = span_of(&p);
    Ok(match p.as_rule() {
        Rule::fps_stmt => AnimStmt::Fps(expr(next(&mut children(p), "fps_stmt"))?, span),
        Rule::loop_stmt => AnimStmt::Loop(span),
        Rule::clamp_stmt => AnimStmt::Clamp(span),
        Rule::interp_stmt => {
            let mut it = children(p);
            let target = next(&mut it, "interp_stmt");
            let joint = target
                .into_inner()
                .next()
                .filter(|t| t.as_rule() == Rule::ident)
                .map(|t| ident(&t));
            let (mode, mode_span) = interp_mode(&next(&mut it, "interp_stmt"));
            AnimStmt::Interpolate {
                joint,
                mode,
                mode_span,
                span,
            }
        }
        Rule::ik_track => {
            let (goal, rest) = goal(p)?;
            track(Held::Ik(goal), rest, span)?
        }
        Rule::pin_track => {
            let mut it = children(p);
            let effector = ident(&next(&mut it, "pin_track"));
            track(Held::Pin(effector), it.collect(), span)?
        }
        Rule::balance_track => {
            let (balance, rest) = super::body::balance_parts(span, children(p))?;
            track(Held::Balance(balance), rest, span)?
        }
        Rule::pin_auto => {
            let mut effectors = Vec::new();
            let mut params = Vec::new();
            for c in children(p) {
                match c.as_rule() {
                    Rule::ident => effectors.push(ident(&c)),
                    Rule::param => params.push(c),
                    r => unreachable!("pin_auto rule {r:?}"),
                }
            }
            AnimStmt::PinAuto {
                effectors,
                params: super::body::params(params.into_iter())?,
                span,
            }
        }
        Rule::key => AnimStmt::Key(key(p)?),
        r => unreachable!("animation statement rule {r:?}"),
    })
}

fn key(p: P<'_>) -> R<Key> {
    let span = span_of(&p);
    let mut it = children(p);
    let time = expr(next(&mut it, "key"))?;
    let v = next(&mut it, "key");
    let value = match v.as_rule() {
        Rule::key_pose => KeyValue::Pose(ident(&next(&mut v.into_inner(), "key_pose"))),
        _ => KeyValue::Partial(pose_body(v)?),
    };
    let mut key = Key {
        time,
        value,
        ease: None,
        interp: None,
        span,
    };
    for o in it {
        let s = span_of(&o);
        match o.as_rule() {
            Rule::key_interp => {
                key.interp = Some((interp_mode(&next(&mut children(o), "key_interp")).0, s))
            }
            Rule::ease_opt => {
                let e = next(&mut children(o), "ease_opt");
                let e = next(&mut e.into_inner(), "easing");
                let easing = match e.as_rule() {
                    Rule::ease_in => Easing::In,
                    Rule::ease_out => Easing::Out,
                    Rule::ease_in_out => Easing::InOut,
                    _ => {
                        let args = children(e).map(expr).collect::<R<Vec<_>>>()?;
                        let Ok(arr) = <[Expr; 4]>::try_from(args) else {
                            unreachable!("cubic_bezier has four numbers")
                        };
                        Easing::CubicBezier(Box::new(arr))
                    }
                };
                key.ease = Some((easing, s));
            }
            r => unreachable!("key option rule {r:?}"),
        }
    }
    Ok(key)
}

//! The bodies that several items share, lowered from pest pairs: pose bodies
//! `{ joint = value }`, IK goals with their options, `using METHOD(params)` and the
//! interpolation names. `items` and `anim` use this file; it uses only `expr` and `grammar`.

use crate::lang::ast::*;
use crate::lang::diag::LangError;
use crate::lang::syntax::descent::Cursor;
use crate::lang::syntax::pest::expr::expr;
use crate::lang::syntax::pest::grammar::{P, Rule, children, ident, next, span_of};

type R<T> = Result<T, Box<LangError>>;

/// Lowers `{ joint = value ... }`.
pub(crate) fn pose_body(p: P<'_>) -> R<PoseBody> {
    let span = span_of(&p);
    let mut assignments = Vec::new();
    for a in p.into_inner() {
        let aspan = span_of(&a);
        let mut it = a.into_inner();
        let jr = next(&mut it, "assignment");
        let mut names = jr.into_inner();
        let joint = ident(&next(&mut names, "joint_ref"));
        let field = names.next().map(|f| ident(&f));
        let value = expr(next(&mut it, "assignment"))?;
        assignments.push(Assignment {
            joint,
            field,
            value,
            span: aspan,
        });
    }
    Ok(PoseBody { assignments, span })
}

/// Lowers `ik EFF -> TARGET options...`; also returns the pairs after the options
/// (`during`, `blend_opt` of an animation's `ik`).
pub(crate) fn goal(p: P<'_>) -> R<(Goal, Vec<P<'_>>)> {
    let span = span_of(&p);
    let mut it = children(p);
    let effector = ident(&next(&mut it, "ik_goal"));
    let target = target(next(&mut it, "ik_goal"))?;
    let mut options = Vec::new();
    let mut rest = Vec::new();
    for o in it {
        let s = span_of(&o);
        let opt = match o.as_rule() {
            Rule::orient_opt => GoalOption::Orient(expr(next(&mut children(o), "orient_opt"))?, s),
            Rule::weight_opt => GoalOption::Weight(expr(next(&mut children(o), "weight_opt"))?, s),
            Rule::tolerance_opt => {
                GoalOption::Tolerance(expr(next(&mut children(o), "tolerance_opt"))?, s)
            }
            Rule::chain_opt => GoalOption::Chain(ident(&next(&mut children(o), "chain_opt")), s),
            Rule::using_opt => GoalOption::Using(using(o)?),
            Rule::priority_opt => {
                GoalOption::Priority(expr(next(&mut children(o), "priority_opt"))?, s)
            }
            _ => {
                rest.push(o);
                continue;
            }
        };
        options.push(opt);
    }
    Ok((
        Goal {
            effector,
            target,
            options,
            span,
        },
        rest,
    ))
}

/// Lowers `balance over SUPPORT options...`.
pub(crate) fn balance(p: P<'_>) -> R<Balance> {
    let span = span_of(&p);
    Ok(balance_parts(span, children(p))?.0)
}

/// The support and options of a `balance over ..` of span `span` from its children
/// (`balance_support`, then options), and the children after the options (a
/// `balance_track`'s `during`).
pub(crate) fn balance_parts<'i>(
    span: Span,
    mut it: impl Iterator<Item = P<'i>>,
) -> R<(Balance, Vec<P<'i>>)> {
    let sup = next(
        &mut next(&mut it, "balance_support").into_inner(),
        "balance_support",
    );
    let support = match sup.as_rule() {
        Rule::balance_point => {
            BalanceSupport::Point(expr(next(&mut children(sup), "balance_point"))?)
        }
        _ => BalanceSupport::Points(children(sup).map(|i| ident(&i)).collect()),
    };
    let mut options = Vec::new();
    let mut rest = Vec::new();
    for o in it {
        let s = span_of(&o);
        options.push(match o.as_rule() {
            Rule::weight_opt => GoalOption::Weight(expr(next(&mut children(o), "weight_opt"))?, s),
            Rule::tolerance_opt => {
                GoalOption::Tolerance(expr(next(&mut children(o), "tolerance_opt"))?, s)
            }
            Rule::priority_opt => {
                GoalOption::Priority(expr(next(&mut children(o), "priority_opt"))?, s)
            }
            _ => {
                rest.push(o);
                continue;
            }
        });
    }
    Ok((
        Balance {
            support,
            options,
            span,
        },
        rest,
    ))
}

pub(crate) fn target(p: P<'_>) -> R<Target> {
    let inner = next(&mut p.into_inner(), "target");
    if inner.as_rule() != Rule::path_target {
        return Ok(Target::Point(expr(inner)?));
    }
    let span = span_of(&inner);
    let mut mode = None;
    let mut keys = Vec::new();
    for c in children(inner) {
        match c.as_rule() {
            Rule::interp_mode => mode = Some(interp_mode(&c)),
            Rule::path_key => {
                let mut kt = c.into_inner();
                let t = expr(next(&mut kt, "path_key"))?;
                let v = expr(next(&mut kt, "path_key"))?;
                keys.push((t, v));
            }
            r => unreachable!("path rule {r:?}"),
        }
    }
    Ok(Target::Path(Path { mode, keys, span }))
}

pub(crate) fn using(p: P<'_>) -> R<Using> {
    let span = span_of(&p);
    let input = p.get_input();
    let mut it = children(p);
    let method = ident(&next(&mut it, "using_opt"));
    // The parentheses may enclose nothing, so look for them after the name (a comment
    // that ends in `)` is no parenthesis).
    let has_parens = Cursor::paren_follows(input, method.span.end);
    Ok(Using {
        method,
        params: params(it)?,
        has_parens,
        span,
    })
}

/// `name: value` pairs (`param` rules).
pub(crate) fn params<'i>(pairs: impl Iterator<Item = P<'i>>) -> R<Vec<(Ident, Expr)>> {
    let mut out = Vec::new();
    for prm in pairs {
        let mut pt = prm.into_inner();
        let name = ident(&next(&mut pt, "param"));
        let value = expr(next(&mut pt, "param"))?;
        out.push((name, value));
    }
    Ok(out)
}

/// Lowers an `interp_mode` pair.
pub(crate) fn interp_mode(p: &P<'_>) -> (InterpMode, Span) {
    match InterpMode::parse(p.as_str()) {
        Some(m) => (m, span_of(p)),
        None => unreachable!("grammar rule `interp_mode` accepted {}", p.as_str()),
    }
}

//! Lowering of item pairs (imports, lets, skeletons, poses, solves, animations).

use crate::lang::ast::*;
use crate::lang::diag::LangError;
use crate::lang::syntax::descent::Cursor;
use crate::lang::syntax::pest::anim::animation;
use crate::lang::syntax::pest::body::{balance, goal, params, pose_body, using};
use crate::lang::syntax::pest::expr::{axis, expr, order, range};
use crate::lang::syntax::pest::grammar::{P, Rule, children, ident, next, span_of};

type R<T> = Result<T, Box<LangError>>;

/// Lowers one child of `file` (`None` for `EOI`).
pub(crate) fn item(p: P<'_>) -> R<Option<Item>> {
    let span = span_of(&p);
    Ok(Some(match p.as_rule() {
        Rule::import_item => {
            let mut it = children(p);
            let s = next(&mut it, "import_item");
            let path_span = span_of(&s);
            let text = s
                .into_inner()
                .next()
                .map(|t| t.as_str().to_owned())
                .unwrap_or_default();
            Item::Import(Import {
                path: text,
                path_span,
                span,
            })
        }
        Rule::let_item => {
            let mut it = children(p);
            let name = ident(&next(&mut it, "let_item"));
            let value = expr(next(&mut it, "let_item"))?;
            Item::Let(Let { name, value, span })
        }
        Rule::skeleton_item => {
            let mut it = children(p);
            let name = ident(&next(&mut it, "skeleton_item"));
            let body = next(&mut it, "skeleton_item");
            if body.as_rule() == Rule::generator {
                Item::Generate(generator(name, body, span)?)
            } else {
                let root = joint_tree(body)?;
                Item::Skeleton(Box::new(Skeleton { name, root, span }))
            }
        }
        Rule::pose_item => Item::Pose(pose(p)?),
        Rule::solve_item => Item::Solve(solve(p)?),
        Rule::animation_item => Item::Animation(animation(p)?),
        Rule::EOI => return Ok(None),
        r => unreachable!("item rule {r:?}"),
    }))
}

/// Lowers a declaration and its subtree. The recursion is as deep as the joint tree,
/// which the pre-scan bounds by [`crate::lang::syntax::limits::MAX_BRACE_DEPTH`].
fn joint_tree(p: P<'_>) -> R<Joint> {
    let span = span_of(&p);
    let rule = p.as_rule();
    let mut it = children(p).peekable();
    let name = ident(&next(&mut it, "joint_decl"));
    let kind = match rule {
        Rule::root_decl => JointKind::Root,
        Rule::effector_decl => JointKind::Effector,
        Rule::joint_decl => JointKind::Joint(joint_type(next(&mut it, "joint_decl"))?),
        r => unreachable!("joint rule {r:?}"),
    };
    let mut joint = Joint::new(name, kind, span);
    for attr in it {
        match attr.as_rule() {
            Rule::at_attr => joint.offset = Some(expr(next(&mut children(attr), "at_attr"))?),
            Rule::rest_attr => joint.rest = Some(expr(next(&mut children(attr), "rest_attr"))?),
            Rule::limits_attr => joint.limits = Some(limits(attr)?),
            Rule::mass_attr => joint.mass = Some(mass(attr)?),
            Rule::joint_body => {
                joint.has_body = true;
                for c in attr.into_inner() {
                    joint.children.push(joint_tree(c)?);
                }
            }
            r => unreachable!("joint attribute rule {r:?}"),
        }
    }
    Ok(joint)
}

fn joint_type(p: P<'_>) -> R<JointType> {
    let span = span_of(&p);
    let inner = next(&mut p.into_inner(), "joint_type");
    let rule = inner.as_rule();
    let mut it = children(inner);
    let kind = match rule {
        Rule::hinge_type => JointTypeKind::Hinge(axis(next(&mut it, "hinge_type"))?),
        Rule::universal_type => {
            let a = axis(next(&mut it, "universal_type"))?;
            let b = axis(next(&mut it, "universal_type"))?;
            JointTypeKind::Universal(a, b)
        }
        Rule::gimbal_type => {
            let (o, s) = order(&next(&mut it, "gimbal_type"));
            JointTypeKind::Gimbal(o, s)
        }
        Rule::free_type => JointTypeKind::Free,
        Rule::translational_type => JointTypeKind::Translational(it.map(axis).collect::<R<_>>()?),
        r => unreachable!("joint type rule {r:?}"),
    };
    Ok(JointType { kind, span })
}

/// `mass_attr = { kw_mass ~ expr ~ com_attr? }` with `com_attr = { kw_com ~ kw_at ~ expr }`.
fn mass(p: P<'_>) -> R<Mass> {
    let span = span_of(&p);
    let mut it = children(p);
    let value = expr(next(&mut it, "mass_attr"))?;
    let com = match it.next() {
        Some(c) => Some(expr(next(&mut children(c), "com_attr"))?),
        None => None,
    };
    Ok(Mass { value, com, span })
}

fn limits(p: P<'_>) -> R<Limits> {
    let span = span_of(&p);
    let mut items = Vec::new();
    for l in children(p) {
        let inner = next(&mut l.into_inner(), "limit");
        let s = span_of(&inner);
        items.push(match inner.as_rule() {
            Rule::range => LimitItem::Range(range(inner)?),
            Rule::swing_limit => {
                LimitItem::Swing(expr(next(&mut children(inner), "swing_limit"))?, s)
            }
            Rule::twist_limit => {
                LimitItem::Twist(range(next(&mut children(inner), "twist_limit"))?, s)
            }
            r => unreachable!("limit rule {r:?}"),
        });
    }
    Ok(Limits { items, span })
}

fn pose(p: P<'_>) -> R<Pose> {
    let span = span_of(&p);
    let mut it = children(p);
    let name = ident(&next(&mut it, "pose_item"));
    let skeleton = ident(&next(&mut it, "pose_item"));
    let mut base = None;
    let mut body = None;
    for c in it {
        match c.as_rule() {
            Rule::pose_base => {
                let b = next(&mut children(c), "pose_base");
                base = Some(match b.as_rule() {
                    Rule::base_rest => PoseBase::Rest(span_of(&b)),
                    _ => PoseBase::Pose(ident(&b)),
                });
            }
            Rule::pose_body => body = Some(pose_body(c)?),
            r => unreachable!("pose rule {r:?}"),
        }
    }
    let Some(body) = body else {
        unreachable!("pose_item has a body")
    };
    Ok(Pose {
        name,
        skeleton,
        base,
        body,
        span,
    })
}

fn solve(p: P<'_>) -> R<Solve> {
    let span = span_of(&p);
    let mut it = children(p);
    let name = ident(&next(&mut it, "solve_item"));
    let from = ident(&next(&mut it, "solve_item"));
    let mut solve = Solve {
        name,
        from,
        skeleton: None,
        using: None,
        goals: Vec::new(),
        balance: Vec::new(),
        span,
    };
    for c in it {
        match c.as_rule() {
            Rule::ident => solve.skeleton = Some(ident(&c)),
            Rule::using_opt => solve.using = Some(using(c)?),
            Rule::solve_body => {
                for g in c.into_inner() {
                    if g.as_rule() == Rule::balance_goal {
                        solve.balance.push(balance(g)?);
                    } else {
                        solve.goals.push(goal(g)?.0);
                    }
                }
            }
            r => unreachable!("solve rule {r:?}"),
        }
    }
    Ok(solve)
}

/// `= generate "FILE" (name: value, ...)`.
fn generator(name: Ident, p: P<'_>, span: Span) -> R<Generate> {
    let mut it = children(p);
    let s = next(&mut it, "generator");
    let path_span = span_of(&s);
    let has_parens = Cursor::paren_follows(s.get_input(), path_span.end);
    let path = s
        .into_inner()
        .next()
        .map(|t| t.as_str().to_owned())
        .unwrap_or_default();
    let args = params(it)?;
    Ok(Generate {
        name,
        path,
        path_span,
        args,
        has_parens,
        span,
    })
}

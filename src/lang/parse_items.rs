//! Lowering of item pairs (imports, lets, skeletons, poses, solves, animations).

use crate::lang::ast::*;
use crate::lang::descent::Cursor;
use crate::lang::diag::LangError;
use crate::lang::parse_expr::{axis, expr, order, range};
use crate::lang::parser::{P, Rule, children, ident, next, span_of};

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
        Rule::animation_item => Item::Animation(crate::lang::parse_anim::animation(p)?),
        Rule::EOI => return Ok(None),
        r => unreachable!("item rule {r:?}"),
    }))
}

/// Lowers a declaration and its subtree. The recursion is as deep as the joint tree,
/// which the pre-scan bounds by [`crate::lang::limits::MAX_BRACE_DEPTH`].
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
        span,
    };
    for c in it {
        match c.as_rule() {
            Rule::ident => solve.skeleton = Some(ident(&c)),
            Rule::using_opt => solve.using = Some(using(c)?),
            Rule::solve_body => {
                for g in c.into_inner() {
                    solve.goals.push(goal(g)?.0);
                }
            }
            r => unreachable!("solve rule {r:?}"),
        }
    }
    Ok(solve)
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

fn target(p: P<'_>) -> R<Target> {
    let inner = next(&mut p.into_inner(), "target");
    if inner.as_rule() != Rule::path_target {
        return Ok(Target::Point(expr(inner)?));
    }
    let span = span_of(&inner);
    let mut mode = None;
    let mut keys = Vec::new();
    for c in children(inner) {
        match c.as_rule() {
            Rule::interp_mode => mode = Some(crate::lang::parse_anim::interp_mode(&c)),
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

fn using(p: P<'_>) -> R<Using> {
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
fn params<'i>(pairs: impl Iterator<Item = P<'i>>) -> R<Vec<(Ident, Expr)>> {
    let mut out = Vec::new();
    for prm in pairs {
        let mut pt = prm.into_inner();
        let name = ident(&next(&mut pt, "param"));
        let value = expr(next(&mut pt, "param"))?;
        out.push((name, value));
    }
    Ok(out)
}

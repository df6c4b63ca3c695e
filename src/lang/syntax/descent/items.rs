//! Items: imports, lets, skeletons (declared or generated), poses and solves, rule by rule
//! as `grammar/kinema.pest` writes them.

use crate::lang::ast::*;
use crate::lang::syntax::descent::anim::animation_item;
use crate::lang::syntax::descent::body::{
    goal_head, goal_opt, keyword_expr, paren_params, pose_body, using,
};
use crate::lang::syntax::descent::cursor::Cursor;
use crate::lang::syntax::descent::expr::{axis, expr, order, range};
use crate::lang::syntax::descent::tokens::{ident, kw, lit};

/// `file = { SOI ~ item* ~ EOI }`.
pub(crate) fn file(c: &mut Cursor<'_>) -> Option<File> {
    // `SOI ~ BOM?`: a UTF-8 byte-order mark, as editors on Windows write it (pest's
    // implicit whitespace and comments may come before it too).
    c.skip();
    if c.b[c.pos..].starts_with("\u{feff}".as_bytes()) {
        c.pos += 3;
    }
    c.skip();
    let items = c.many(item);
    c.skip();
    if !c.at_end() || c.bail {
        return None;
    }
    Some(File {
        items,
        span: Span::new(0, c.b.len()),
    })
}

/// `item = _{ import_item | let_item | skeleton_item | pose_item | solve_item |
/// animation_item }`: each starts with its own keyword, so one is tried.
pub(crate) fn item(c: &mut Cursor<'_>) -> Option<Item> {
    match c.peek() {
        b'i' => import_item(c),
        b'l' => let_item(c),
        b's' if c.at_keyword("skeleton") => skeleton_item(c),
        b's' => solve_item(c).map(Item::Solve),
        b'p' => pose_item(c).map(Item::Pose),
        b'a' => animation_item(c).map(Item::Animation),
        _ => None,
    }
}

fn import_item(c: &mut Cursor<'_>) -> Option<Item> {
    let start = c.pos;
    kw(c, "import")?;
    let (path, path_span) = c.string()?;
    Some(Item::Import(Import {
        path,
        path_span,
        span: Span::new(start, c.pos),
    }))
}

fn let_item(c: &mut Cursor<'_>) -> Option<Item> {
    let start = c.pos;
    kw(c, "let")?;
    let name = ident(c)?;
    lit(c, b'=')?;
    let value = expr(c)?;
    Some(Item::Let(Let {
        name,
        value,
        span: Span::new(start, c.pos),
    }))
}

/// `skeleton_item = { kw_skeleton ~ ident ~ (("{" ~ root_decl ~ "}") | generator) }`.
fn skeleton_item(c: &mut Cursor<'_>) -> Option<Item> {
    let start = c.pos;
    kw(c, "skeleton")?;
    let name = ident(c)?;
    let root = c.attempt(|c| {
        lit(c, b'{')?;
        let root = root_decl(c)?;
        c.skip();
        c.eat(b'}').then_some(root)
    });
    if let Some(root) = root {
        let span = Span::new(start, c.pos);
        return Some(Item::Skeleton(Box::new(Skeleton { name, root, span })));
    }
    // generator = { "=" ~ kw_generate ~ string ~ ("(" ~ params ~ ")")? }
    lit(c, b'=')?;
    kw(c, "generate")?;
    let (path, path_span) = c.string()?;
    c.skip();
    let args = c.attempt(paren_params);
    Some(Item::Generate(Generate {
        name,
        path,
        path_span,
        has_parens: args.is_some(),
        args: args.unwrap_or_default(),
        span: Span::new(start, c.pos),
    }))
}

/// `root_decl = { kw_root ~ ident ~ at_attr? ~ rest_attr? ~ mass_attr? ~ joint_body? }`.
fn root_decl(c: &mut Cursor<'_>) -> Option<Joint> {
    let start = c.pos;
    kw(c, "root")?;
    let n = c.ident()?;
    let mut j = Joint::new(n, JointKind::Root, Span::default());
    joint_tail(c, start, &mut j);
    Some(j)
}

// A joint's children are parsed by recursion, one level per joint, on the language's big
// stack (`limits.rs`): each level's frames are what a chain's depth multiplies. Joints are
// built where they end up (pushed into their parent's list, then filled in), and the
// attributes' temporaries live in frames of their own, not on the recursive path: passing
// each `Joint` (640 bytes) up by value through the parse functions took 4 KB of stack a
// level, 400 MB for a chain of 100,000 joints.

/// The attributes after a declaration's head, in the grammar's order
/// `at_attr? ~ rest_attr? ~ limits_attr? ~ mass_attr? ~ joint_body?`, as far as `j`'s kind
/// has them: an effector only `at` (a point, no DOF, no children), a root no `limits` (its 6
/// DOF are free); `j`'s span then runs from `start` to the last one read.
fn joint_tail(c: &mut Cursor<'_>, start: usize, j: &mut Joint) {
    if attributes(c, j) {
        c.skip();
        body(c, j);
    }
    j.span = Span::new(start, c.pos);
}

/// `at_attr? ~ rest_attr? ~ limits_attr? ~ mass_attr?` into `j`, as far as its kind has
/// them; whether a `joint_body?` may follow (not for an effector).
#[inline(never)]
fn attributes(c: &mut Cursor<'_>, j: &mut Joint) -> bool {
    c.skip();
    j.offset = c.attempt(|c| keyword_expr(c, "at"));
    if j.kind == JointKind::Effector {
        return false;
    }
    c.skip();
    j.rest = c.attempt(|c| keyword_expr(c, "rest"));
    if matches!(j.kind, JointKind::Joint(_)) {
        c.skip();
        j.limits = c.attempt(limits);
    }
    c.skip();
    j.mass = c.attempt(mass);
    true
}

/// `mass_attr = { kw_mass ~ expr ~ com_attr? }` with `com_attr = { kw_com ~ kw_at ~ expr }`.
fn mass(c: &mut Cursor<'_>) -> Option<Mass> {
    let start = c.pos;
    let value = keyword_expr(c, "mass")?;
    c.skip();
    let com = c.attempt(|c| {
        kw(c, "com")?;
        keyword_expr(c, "at")
    });
    Some(Mass {
        value,
        com,
        span: Span::new(start, c.pos),
    })
}

/// The head of `joint_decl = { kw_joint ~ ident ~ ":" ~ joint_type ~ at_attr? ~
/// rest_attr? ~ limits_attr? ~ mass_attr? ~ joint_body? }` or of `effector_decl = {
/// kw_effector ~ ident ~ at_attr? }`, as the joint it starts, pushed onto `out`.
#[inline(never)]
fn child_head<'v>(c: &mut Cursor<'_>, out: &'v mut Vec<Joint>) -> Option<&'v mut Joint> {
    let (n, kind) = match c.peek() {
        b'j' => {
            kw(c, "joint")?;
            let n = ident(c)?;
            lit(c, b':')?;
            (n, JointKind::Joint(joint_type(c)?))
        }
        b'e' => {
            kw(c, "effector")?;
            (c.ident()?, JointKind::Effector)
        }
        _ => return None,
    };
    // Room for one at first (a first push makes room for four, and a chain joint's list
    // stays open, holding that room, until the chain's end is parsed).
    if out.capacity() == 0 {
        out.reserve_exact(1);
    }
    out.push(Joint::new(n, kind, Span::default()));
    out.last_mut()
}

/// `(joint_decl | effector_decl)`, pushed onto `out`.
fn child(c: &mut Cursor<'_>, out: &mut Vec<Joint>) -> Option<()> {
    let start = c.pos;
    let j = child_head(c, out)?;
    joint_tail(c, start, j);
    Some(())
}

/// `joint_body? = ("{" ~ (joint_decl | effector_decl)* ~ "}")?` into `j`.
fn body(c: &mut Cursor<'_>, j: &mut Joint) {
    let mut children = Vec::new();
    let braced = c.attempt(|c| {
        lit(c, b'{')?;
        // `x*` as `Cursor::many`: the first try right here, the later ones after a skip
        // that a failed try undoes.
        if c.attempt(|c| child(c, &mut children)).is_some() {
            loop {
                let save = c.pos;
                c.skip();
                if c.attempt(|c| child(c, &mut children)).is_none() {
                    c.pos = save;
                    break;
                }
            }
        }
        c.skip();
        c.eat(b'}').then_some(())
    });
    if braced.is_some() {
        children.shrink_to_fit();
        j.children = children;
        j.has_body = true;
    }
}

/// `joint_type = { hinge_type | universal_type | gimbal_type | free_type |
/// translational_type }`.
fn joint_type(c: &mut Cursor<'_>) -> Option<JointType> {
    let start = c.pos;
    let kind = if c.at_keyword("free") {
        c.pos += 4;
        JointTypeKind::Free
    } else {
        let word = if c.at_keyword("hinge") {
            "hinge"
        } else if c.at_keyword("universal") {
            "universal"
        } else if c.at_keyword("gimbal") {
            "gimbal"
        } else {
            "translational"
        };
        kw(c, word)?;
        lit(c, b'(')?;
        let kind = match word {
            "hinge" => JointTypeKind::Hinge(axis(c)?),
            "universal" => {
                let a = axis(c)?;
                c.skip();
                lit(c, b',')?;
                JointTypeKind::Universal(a, axis(c)?)
            }
            "gimbal" => {
                let (o, s) = order(c)?;
                JointTypeKind::Gimbal(o, s)
            }
            _ => JointTypeKind::Translational(c.comma_list(axis)?),
        };
        c.close(b')')?;
        kind
    };
    Some(JointType {
        kind,
        span: Span::new(start, c.pos),
    })
}

/// `limits_attr = { kw_limits ~ "(" ~ limit ~ ("," ~ limit)* ~ ","? ~ ")" }`.
fn limits(c: &mut Cursor<'_>) -> Option<Limits> {
    let start = c.pos;
    kw(c, "limits")?;
    lit(c, b'(')?;
    let items = c.comma_list(limit)?;
    c.skip();
    c.eat(b',');
    c.close(b')')?;
    Some(Limits {
        items,
        span: Span::new(start, c.pos),
    })
}

/// `limit = { swing_limit | twist_limit | range }`; `swing` and `twist` may also be
/// names in a range, so each alternative is tried in turn.
fn limit(c: &mut Cursor<'_>) -> Option<LimitItem> {
    let start = c.pos;
    if c.at_keyword("swing")
        && let Some(e) = c.attempt(|c| {
            kw(c, "swing")?;
            lit(c, b':')?;
            expr(c)
        })
    {
        return Some(LimitItem::Swing(e, Span::new(start, c.pos)));
    }
    if c.at_keyword("twist")
        && let Some(r) = c.attempt(|c| {
            kw(c, "twist")?;
            lit(c, b':')?;
            range(c)
        })
    {
        return Some(LimitItem::Twist(r, Span::new(start, c.pos)));
    }
    range(c).map(LimitItem::Range)
}

/// `pose_item = { kw_pose ~ ident ~ kw_on ~ ident ~ pose_base? ~ pose_body }`.
fn pose_item(c: &mut Cursor<'_>) -> Option<Pose> {
    let start = c.pos;
    kw(c, "pose")?;
    let name = ident(c)?;
    kw(c, "on")?;
    let skeleton = ident(c)?;
    let base = c.attempt(|c| {
        kw(c, "from")?;
        match c.keyword("rest") {
            Some(s) => Some(PoseBase::Rest(s)),
            None => c.ident().map(PoseBase::Pose),
        }
    });
    c.skip();
    let body = pose_body(c)?;
    Some(Pose {
        name,
        skeleton,
        base,
        body,
        span: Span::new(start, c.pos),
    })
}

/// `solve_item = { kw_solve ~ ident ~ kw_from ~ ident ~ (kw_on ~ ident)? ~ using_opt? ~
/// solve_body }`.
fn solve_item(c: &mut Cursor<'_>) -> Option<Solve> {
    let start = c.pos;
    kw(c, "solve")?;
    let solve_name = ident(c)?;
    kw(c, "from")?;
    let from = ident(c)?;
    let skeleton = c.attempt(|c| {
        kw(c, "on")?;
        c.ident()
    });
    c.skip();
    let using = c.attempt(using);
    c.skip();
    lit(c, b'{')?;
    let mut goals = Vec::new();
    let mut balance = Vec::new();
    // `solve_body = { "{" ~ (ik_goal | balance_goal)* ~ "}" }`.
    let _: Vec<()> = c.many(|c| {
        let start = c.pos;
        if c.at_keyword("balance") {
            balance.push(balance_goal(c)?);
            return Some(());
        }
        let (effector, target, options) = goal_head(c)?;
        goals.push(Goal {
            effector,
            target,
            options,
            span: Span::new(start, c.pos),
        });
        Some(())
    });
    c.close(b'}')?;
    Some(Solve {
        name: solve_name,
        from,
        skeleton,
        using,
        goals,
        balance,
        span: Span::new(start, c.pos),
    })
}

/// `balance_goal = { kw_balance ~ kw_over ~ balance_support ~ balance_opt* }` with
/// `balance_support = { balance_point | balance_points }`, `balance_point = { &"(" ~ expr }`,
/// `balance_points = { ident ~ ("," ~ ident)* }` and `balance_opt = _{ weight_opt |
/// tolerance_opt | priority_opt }`.
fn balance_goal(c: &mut Cursor<'_>) -> Option<Balance> {
    let start = c.pos;
    let (support, options) = balance_head(c)?;
    Some(Balance {
        support,
        options,
        span: Span::new(start, c.pos),
    })
}

/// `kw_balance ~ kw_over ~ balance_support ~ balance_opt*`, the part a `balance_goal` and a
/// `balance_track` share.
pub(crate) fn balance_head(c: &mut Cursor<'_>) -> Option<(BalanceSupport, Vec<GoalOption>)> {
    kw(c, "balance")?;
    kw(c, "over")?;
    let support = if c.peek() == b'(' {
        BalanceSupport::Point(expr(c)?)
    } else {
        BalanceSupport::Points(c.comma_list(ident)?)
    };
    c.skip();
    let options = c.many(|c| match goal_opt(c)? {
        o @ (GoalOption::Weight(..) | GoalOption::Tolerance(..) | GoalOption::Priority(..)) => {
            Some(o)
        }
        _ => None,
    });
    Some((support, options))
}

//! Checking balance: `mass M [com at (x, y, z)]` on joints, `priority N` on goals and
//! `balance over A, B | (x, y, z) [weight W] [tolerance T] [priority N]` in solves. What
//! passes here is what [`crate::ik::balance::MassModel::new`], [`crate::ik::BalanceTask`]
//! and [`crate::ik::PrioritySolver`] accept: positive finite masses, finite centres, at
//! least one mass on the skeleton, support points of the skeleton, one balance per solve.
//! In an animation (`balance over A, B [tolerance T] during t0..t1`,
//! [`crate::anim::BalanceTrack`]) the balance is solved below the pins and goals, so it takes
//! a tolerance only, and two balances may not hold at the same time.

use glam::DVec3;

use crate::lang::ast::{Balance, BalanceSupport, Expr, GoalOption, Mass, Span};
use crate::lang::check::expr::{Env, Poison, Sink, V, length, quantity, scalar, vec3};
use crate::lang::check::goal::{positive, positive_weight};
use crate::lang::check::pose::find_joint;
use crate::lang::check::program::{BalanceDef, Origin, SkeletonDef, SupportDef, Timed};
use crate::lang::check::value::{Dim, fmt_num};
use crate::lang::diag::LangError;

/// Largest priority level a goal may take: levels are solved one after another, and more
/// than a handful is never needed (Baerlocher & Boulic use four).
pub const MAX_PRIORITY: u32 = 100;

/// `mass M [com at C]` on joint `joint`: the mass in kg (> 0) and the centre in the joint's
/// frame (metres), if given.
pub(crate) fn mass(
    m: &Mass,
    joint: &str,
    env: &Env<'_>,
    sink: &mut Sink,
) -> V<(f64, Option<DVec3>)> {
    let kg = positive(
        quantity(&m.value, Dim::Mass, env, sink),
        "a segment's mass",
        m.value.span,
        sink,
    );
    let com = match &m.com {
        Some(e) => vec3(
            e,
            &format_args!("the centre of mass of `{joint}` takes"),
            env,
            sink,
        )
        .map(Some),
        None => Ok(None),
    };
    Ok((kg?, com?))
}

/// `priority N`: a whole number from 0 to [`MAX_PRIORITY`].
pub(crate) fn priority(e: &Expr, env: &Env<'_>, sink: &mut Sink) -> V<u32> {
    let v = scalar(e, env, sink)?;
    if v.fract() == 0.0 && (0.0..=f64::from(MAX_PRIORITY)).contains(&v) {
        // A whole number in 0..=MAX_PRIORITY: exact as a u32.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        return Ok(v as u32);
    }
    sink.push(LangError::Value {
        message: format!(
            "a priority is a whole number from 0 to {MAX_PRIORITY}, found {}",
            fmt_num(v)
        ),
        label: "not a priority level".to_owned(),
        span: e.span.into(),
        help: Some(
            "0 (the default) is solved first; a goal of priority 1 moves only in ways that \
             leave the priority-0 goals where they are"
                .to_owned(),
        ),
    })
}

/// Checks one `balance over ..` of a solve on `sk`.
pub(crate) fn balance(
    sk: &SkeletonDef,
    b: &Balance,
    file: usize,
    env: &Env<'_>,
    sink: &mut Sink,
) -> V<BalanceDef> {
    let mut bad = false;
    if !sk.joints.iter().any(|j| j.mass.is_some()) {
        sink.errors.push(LangError::Value {
            message: format!("`balance` needs the masses of `{}`'s segments", sk.name),
            label: "no joint of the skeleton has a mass".to_owned(),
            span: keyword_span(b).into(),
            help: Some(
                "write `mass 8kg` on the joints (scripts/humanoid.kin has a table)".to_owned(),
            ),
        });
        bad = true;
    }
    let support = match &b.support {
        BalanceSupport::Points(names) => {
            let mut points = Vec::with_capacity(names.len());
            for n in names {
                match find_joint(sk, n, sink) {
                    Ok(i) => points.push(i),
                    Err(Poison) => bad = true,
                }
            }
            SupportDef::Points(points)
        }
        BalanceSupport::Point(e) => match vec3(e, &"a support point takes", env, sink) {
            Ok(p) => SupportDef::Point(p),
            Err(Poison) => {
                bad = true;
                SupportDef::Point(DVec3::ZERO)
            }
        },
    };
    let mut def = BalanceDef {
        support,
        weight: 1.0,
        tolerance: None,
        priority: 0,
        origin: Origin { file, span: b.span },
    };
    let mut seen: Vec<(&str, Span)> = Vec::new();
    for o in &b.options {
        if let Some((_, first)) = seen.iter().find(|(k, _)| *k == o.keyword()) {
            sink.errors.push(LangError::DuplicateOption {
                option: o.keyword().to_owned(),
                span: o.span().into(),
                first: (*first).into(),
            });
            bad = true;
            continue;
        }
        seen.push((o.keyword(), o.span()));
        let r: V<()> = match o {
            GoalOption::Weight(e, _) => {
                positive_weight(scalar(e, env, sink), e.span, sink).map(|w| def.weight = w)
            }
            GoalOption::Tolerance(e, _) => {
                positive(length(e, env, sink), "a tolerance", e.span, sink)
                    .map(|t| def.tolerance = Some(t))
            }
            GoalOption::Priority(e, _) => priority(e, env, sink).map(|p| def.priority = p),
            // The grammar's `balance_opt` takes the three above only.
            _ => Ok(()),
        };
        bad |= r.is_err();
    }
    if bad { Err(Poison) } else { Ok(def) }
}

/// The span of a balance statement's `balance` keyword, where its diagnostics point (the
/// statement's own span runs on to the next token).
pub(crate) fn keyword_span(b: &Balance) -> Span {
    Span::new(b.span.start, b.span.start + "balance".len())
}

/// The refusal of `using` on a solve that the task-priority solver runs (a balance, or a
/// goal with a priority): it has no method to choose.
pub(crate) fn using_refused(using: Span, sink: &mut Sink) {
    sink.errors.push(LangError::Value {
        message: "`balance` and `priority` are solved by the task-priority solver: `using` \
                  does not apply"
            .to_owned(),
        label: "no method to choose here".to_owned(),
        span: using.into(),
        help: Some(
            "remove `using`, or the solve's `balance` and `priority` to choose a method".to_owned(),
        ),
    });
}

/// The refusal of `priority` on an animation's goal: its goals are solved frame by frame
/// together, without levels.
pub(crate) fn no_priority_in_animation(g: &crate::lang::ast::Goal, sink: &mut Sink) {
    for o in &g.options {
        if let GoalOption::Priority(_, span) = o {
            sink.errors.push(LangError::Value {
                message: "`priority` orders the goals of a `solve`; an animation's goals are \
                          solved together frame by frame"
                    .to_owned(),
                label: "not in an animation".to_owned(),
                span: (*span).into(),
                help: Some("remove `priority`, or solve the pose in a `solve` item".to_owned()),
            });
        }
    }
}

/// The options an animation's balance takes: those of [`crate::anim::BALANCE_OPTIONS`] marked
/// `in_animation` (`tolerance`; `blend` is written after `during`). Its level is fixed (below
/// the animation's pins and goals) and it is alone on it, so `weight` and `priority` would be
/// accepted and do nothing.
pub(crate) fn animation_options(b: &Balance, sink: &mut Sink) -> V<()> {
    let mut bad = false;
    for o in &b.options {
        if !crate::anim::balance_option(o.keyword()).is_some_and(|row| row.in_animation) {
            sink.errors.push(LangError::Value {
                message: format!(
                    "`{}` does not apply to an animation's `balance`: it is solved below the \
                     animation's pins and goals, alone on its level",
                    o.keyword()
                ),
                label: "not in an animation".to_owned(),
                span: o.span().into(),
                help: Some(format!(
                    "remove `{}`; `tolerance` sets how far outside the support counts as \
                     balanced",
                    o.keyword()
                )),
            });
            bad = true;
        }
    }
    if bad { Err(Poison) } else { Ok(()) }
}

/// Two balances of one animation may not hold at the same time: the later one's solve would
/// undo the earlier one's.
pub(crate) fn no_overlap(
    earlier: &[Timed<BalanceDef>],
    range: (f64, f64),
    span: Span,
    sink: &mut Sink,
) -> V<()> {
    let Some(other) = earlier
        .iter()
        .find(|o| o.range.0 < range.1 && range.0 < o.range.1)
    else {
        return Ok(());
    };
    sink.push(LangError::Value {
        message: format!(
            "this balance's range {} s..{} s overlaps another balance's {} s..{} s",
            fmt_num(range.0),
            fmt_num(range.1),
            fmt_num(other.range.0),
            fmt_num(other.range.1)
        ),
        label: "overlapping balance".to_owned(),
        span: span.into(),
        help: Some(
            "one balance holds at a time: split the ranges, or list every support point in one \
             `balance over`"
                .to_owned(),
        ),
    })
}

//! IK goals and solver choices as syntax: `ik EFFECTOR -> TARGET [orient ..] [weight ..]
//! [tolerance ..] [chain ..] [using METHOD(..)]`, for `solve` items and animations.

use super::number::Numbers;
use super::skeleton::ident;
use crate::ik::params::{ParamUnit, ParamValue};
use crate::lang::ast::{Balance, BalanceSupport, Goal, GoalOption, Path, Span, Target, Using};
use crate::lang::check::program::{BalanceDef, GoalDef, SolverSpec, SupportDef, TargetDef};

/// `using METHOD(name: value, ...)` with the parameters that were set, in the table's order
/// and units ([`crate::ik::params::METHODS`]).
pub(super) fn using(spec: &SolverSpec, nums: &mut Numbers) -> Using {
    let params: Vec<_> = spec
        .values()
        .map(|(p, v)| {
            let value = match (v, p.unit) {
                (ParamValue::Direction(d), _) => nums.vec3(d),
                (ParamValue::Number(x), ParamUnit::Angle) => nums.angle(x),
                (ParamValue::Number(x), _) => nums.scalar(x),
            };
            (ident(p.name), value)
        })
        .collect();
    Using {
        method: ident(spec.spec().name),
        has_parens: !params.is_empty(),
        params,
        span: Span::default(),
    }
}

/// One goal; `method` is the goal's own solver (animations) or `None`.
pub(super) fn goal(
    g: &GoalDef,
    method: Option<&SolverSpec>,
    joints: &[String],
    nums: &mut Numbers,
    span: Span,
) -> Goal {
    let name = |i: usize| ident(joints.get(i).map_or("", String::as_str));
    let target = match &g.target {
        TargetDef::Point(p) => Target::Point(nums.vec3(*p)),
        TargetDef::Path { mode, keys } => Target::Path(Path {
            mode: Some((*mode, Span::default())),
            keys: keys
                .iter()
                .map(|(t, p)| (nums.seconds(*t), nums.vec3(*p)))
                .collect(),
            span: Span::default(),
        }),
    };
    let mut options = Vec::new();
    if let Some(q) = g.orient {
        options.push(GoalOption::Orient(nums.quat(q), Span::default()));
    }
    if g.weight != 1.0 {
        options.push(GoalOption::Weight(nums.scalar(g.weight), Span::default()));
    }
    if let Some(t) = g.tolerance {
        options.push(GoalOption::Tolerance(nums.scalar(t), Span::default()));
    }
    if let Some(c) = g.chain_from {
        options.push(GoalOption::Chain(name(c), Span::default()));
    }
    if let Some(m) = method {
        options.push(GoalOption::Using(using(m, nums)));
    }
    if g.priority != 0 {
        options.push(GoalOption::Priority(
            nums.scalar(f64::from(g.priority)),
            Span::default(),
        ));
    }
    Goal {
        effector: name(g.effector),
        target,
        options,
        span,
    }
}

/// `balance over A, B [weight ..] [tolerance ..] [priority ..]` or `balance over (x, y, z) ..`.
pub(super) fn balance(
    b: &BalanceDef,
    joints: &[String],
    nums: &mut Numbers,
    span: Span,
) -> Balance {
    let support = match &b.support {
        SupportDef::Points(points) => BalanceSupport::Points(
            points
                .iter()
                .map(|&i| ident(joints.get(i).map_or("", String::as_str)))
                .collect(),
        ),
        SupportDef::Point(p) => BalanceSupport::Point(nums.vec3(*p)),
    };
    let mut options = Vec::new();
    if b.weight != 1.0 {
        options.push(GoalOption::Weight(nums.scalar(b.weight), Span::default()));
    }
    if let Some(t) = b.tolerance {
        options.push(GoalOption::Tolerance(nums.scalar(t), Span::default()));
    }
    if b.priority != 0 {
        options.push(GoalOption::Priority(
            nums.scalar(f64::from(b.priority)),
            Span::default(),
        ));
    }
    Balance {
        support,
        options,
        span,
    }
}

//! Checking IK goals (`ik EFF -> TARGET weight .. tolerance .. chain .. using ..`) and
//! `using METHOD(params)` against the one table of methods and parameters.

use foldhash::{HashMap, HashMapExt as _};

use crate::ik::params::{
    METHODS, MethodSpec, ParamSpec, ParamUnit, ParamValue, find_language_method, method_list,
};
use crate::lang::ast::{Expr, Goal, GoalOption, Ident, Span, Target, Using};
use crate::lang::check::expr::{Env, Poison, Sink, V, length, quantity, rotation, scalar, vec3};
use crate::lang::check::pose::find_joint;
use crate::lang::check::program::{GoalDef, Origin, SkeletonDef, SolverSpec, TargetDef};
use crate::lang::check::value::{Dim, fmt_num};
use crate::lang::diag::LangError;
use crate::lang::suggest::did_you_mean_then;

/// Checks an IK goal (not its time range); returns the goal's own `using`, if any.
pub(crate) fn goal(
    sk: &SkeletonDef,
    g: &Goal,
    file: usize,
    env: &Env<'_>,
    sink: &mut Sink,
) -> V<(GoalDef, Option<(SolverSpec, Span)>)> {
    let effector = find_joint(sk, &g.effector, sink);
    let target = match &g.target {
        Target::Point(e) => vec3(e, &"an IK target takes", env, sink).map(TargetDef::Point),
        Target::Path(p) => crate::lang::check::anim::path(p, env, sink),
    };
    let mut def = GoalDef {
        effector: effector.unwrap_or(0),
        target: TargetDef::Point(glam::DVec3::ZERO),
        orient: None,
        weight: 1.0,
        tolerance: None,
        chain_from: None,
        priority: 0,
        origin: Origin { file, span: g.span },
    };
    let mut method = None;
    let mut seen: HashMap<&str, Span> = HashMap::new();
    let mut bad = effector.is_err();
    for o in &g.options {
        if let Some(first) = seen.get(o.keyword()) {
            sink.errors.push(LangError::DuplicateOption {
                option: o.keyword().to_owned(),
                span: o.span().into(),
                first: (*first).into(),
            });
            continue;
        }
        seen.insert(o.keyword(), o.span());
        let r: V<()> = match o {
            GoalOption::Orient(e, _) => rotation(e, env, sink).map(|q| def.orient = Some(q)),
            GoalOption::Weight(e, _) => {
                positive_weight(scalar(e, env, sink), e.span, sink).map(|w| def.weight = w)
            }
            GoalOption::Tolerance(e, _) => {
                positive(length(e, env, sink), "a tolerance", e.span, sink)
                    .map(|t| def.tolerance = Some(t))
            }
            GoalOption::Chain(id, _) => find_joint(sk, id, sink).and_then(|c| match effector {
                Ok(eff) if !sk.is_ancestor(c, eff) => sink.push(LangError::SkeletonMismatch {
                    message: format!(
                        "`chain {}`: `{}` is not on the path from `{}` to the root",
                        id.name, id.name, g.effector.name
                    ),
                    label: "not an ancestor of the effector".to_owned(),
                    span: id.span.into(),
                    help: Some("name a joint between the effector and the root".to_owned()),
                }),
                _ => {
                    def.chain_from = Some(c);
                    Ok(())
                }
            }),
            GoalOption::Using(u) => using(u, env, sink).map(|m| method = Some((m, u.method.span))),
            GoalOption::Priority(e, _) => {
                crate::lang::check::balance::priority(e, env, sink).map(|p| def.priority = p)
            }
        };
        bad |= r.is_err();
    }
    match target {
        Ok(t) => def.target = t,
        Err(Poison) => bad = true,
    }
    if bad { Err(Poison) } else { Ok((def, method)) }
}

/// `v`, refused when negative.
fn non_negative(v: V<f64>, what: &str, span: Span, sink: &mut Sink) -> V<f64> {
    refuse_if(
        v?,
        |v| v < 0.0,
        (what, "must not be negative", "negative"),
        span,
        sink,
    )
}

/// `v`, refused (with `what`, the rule and a label) when `bad` says so.
fn refuse_if(
    v: f64,
    bad: impl Fn(f64) -> bool,
    (what, rule, label): (&str, &str, &str),
    span: Span,
    sink: &mut Sink,
) -> V<f64> {
    if !bad(v) {
        return Ok(v);
    }
    sink.push(LangError::Value {
        message: format!("{what} {rule}, found {}", fmt_num(v)),
        label: label.to_owned(),
        span: span.into(),
        help: None,
    })
}

/// A goal's weight: positive. Weight 0 would switch the goal off while its report still
/// counted it, so it is refused (drop the goal instead).
pub(crate) fn positive_weight(v: V<f64>, span: Span, sink: &mut Sink) -> V<f64> {
    let v = non_negative(v, "a weight", span, sink)?;
    if v == 0.0 {
        return sink.push(LangError::Value {
            message: "a weight must be positive, found 0".to_owned(),
            label: "zero weight".to_owned(),
            span: span.into(),
            help: Some(
                "a goal of weight 0 is never solved; remove the goal instead, or give it a \
                 small weight such as 0.1"
                    .to_owned(),
            ),
        });
    }
    Ok(v)
}

/// `v`, refused when zero or negative.
pub(crate) fn positive(v: V<f64>, what: &str, span: Span, sink: &mut Sink) -> V<f64> {
    refuse_if(
        v?,
        |v| v <= 0.0,
        (what, "must be positive", "not positive"),
        span,
        sink,
    )
}

/// Checks `using METHOD(params)` against the one table of methods and parameters
/// ([`crate::ik::params::METHODS`]): names, units, ranges and conflicts.
pub(crate) fn using(u: &Using, env: &Env<'_>, sink: &mut Sink) -> V<SolverSpec> {
    let row = method_row(&u.method, sink)?;
    let name = row.name;
    let mut spec = SolverSpec::new(row.method);
    table_params(
        &u.params,
        sink,
        |pname| {
            row.param(&pname.name)
                .ok_or_else(|| LangError::UnknownParam {
                    method: name.to_owned(),
                    name: pname.name.clone(),
                    span: pname.span.into(),
                    help: Some(did_you_mean_then(
                        &pname.name,
                        row.params.iter().map(|p| p.name),
                        format!("`{name}` takes: {}", row.param_list()),
                    )),
                })
        },
        |param, e, sink| {
            let value = param_value(param, e, env, sink)?;
            spec.set(param.name, value).or_else(|message| {
                let label = if message.contains("together") {
                    "conflicting parameter"
                } else {
                    "out of range"
                };
                sink.push(LangError::Value {
                    message,
                    label: label.to_owned(),
                    span: e.span.into(),
                    help: Some(format!(
                        "`{name}.{}`: {} ({}), default {}",
                        param.name,
                        param.range_text(),
                        param.unit.name(),
                        param.default
                    )),
                })
            })
        },
    )?;
    Ok(spec)
}

/// Checks `name: value` parameters against one table, reporting every bad one: `row` finds
/// a name's row (else the unknown-name error to report), a name given twice is
/// `kinema::duplicate_option`, and `apply` checks the value and keeps it. `Err(Poison)`
/// when any was bad.
pub(crate) fn table_params<'a, T, R>(
    params: &'a [(Ident, T)],
    sink: &mut Sink,
    row: impl Fn(&'a Ident) -> Result<R, LangError>,
    mut apply: impl FnMut(R, &'a T, &mut Sink) -> V<()>,
) -> V<()> {
    let mut seen: HashMap<&str, Span> = HashMap::new();
    let mut bad = false;
    for (name, value) in params {
        let found = match row(name) {
            Ok(found) => found,
            Err(unknown) => {
                sink.errors.push(unknown);
                bad = true;
                continue;
            }
        };
        if !given_once(&mut seen, name, sink) {
            bad = true;
            continue;
        }
        bad |= apply(found, value, sink).is_err();
    }
    if bad { Err(Poison) } else { Ok(()) }
}

/// Records the option `name` as given; `false` (after `kinema::duplicate_option`, pointing
/// at both) when `seen` holds it already.
pub(crate) fn given_once<'a>(
    seen: &mut HashMap<&'a str, Span>,
    name: &'a Ident,
    sink: &mut Sink,
) -> bool {
    let Some(first) = seen.insert(name.name.as_str(), name.span) else {
        return true;
    };
    sink.errors.push(LangError::DuplicateOption {
        option: name.name.clone(),
        span: name.span.into(),
        first: first.into(),
    });
    false
}

/// The row of the one table of IK methods that `method` names, or
/// `kinema::unknown_method` with the list.
fn method_row(method: &Ident, sink: &mut Sink) -> V<&'static MethodSpec> {
    if let Some(row) = find_language_method(&method.name) {
        return Ok(row);
    }
    let names = METHODS
        .iter()
        .flat_map(|m| std::iter::once(m.name).chain(m.aliases.iter().copied()));
    let help = did_you_mean_then(
        &method.name,
        names,
        format!("the methods are: {}", method_list()),
    );
    sink.push(LangError::UnknownMethod {
        name: method.name.clone(),
        span: method.span.into(),
        help: Some(help),
    })
}

/// A method parameter's value in the unit its row declares.
fn param_value(param: &ParamSpec, e: &Expr, env: &Env<'_>, sink: &mut Sink) -> V<ParamValue> {
    match param.unit {
        ParamUnit::Direction => {
            vec3(e, &"a pole vector takes", env, sink).map(ParamValue::Direction)
        }
        ParamUnit::Length => quantity(e, Dim::Length, env, sink).map(ParamValue::Number),
        ParamUnit::Angle => quantity(e, Dim::Angle, env, sink).map(ParamValue::Number),
        ParamUnit::Count | ParamUnit::Ratio | ParamUnit::Coordinate | ParamUnit::ReachStep => {
            let first = sink.errors.len();
            let v = quantity(e, Dim::Scalar, env, sink);
            // A number with a unit: say what the bare number means (a fixed damping is a
            // fraction of the reach, not a length).
            if let Some(LangError::UnitMismatch {
                help: help @ None, ..
            }) = sink.errors.get_mut(first)
            {
                *help = Some(format!(
                    "`{}` is a bare number ({}): {}",
                    param.name,
                    param.unit.name(),
                    param.doc
                ));
            }
            v.map(ParamValue::Number)
        }
    }
}

//! Solving IK goals from Rhai: `let r = solve(p, [goal("hand", vec3(0.3, 1.2, 0.1))]);`
//! returns the solved pose and the solver's report (CONVENTIONS.md: every solve reports,
//! not reaching a target is `converged: false`, not an error).

use std::time::Instant;

use rhai::{Array, Dynamic, Engine, INT, Map};

use super::api_error::{RhaiResult, api, type_error};
use super::api_ik::GoalValue;
use super::api_pose::PoseValue;
use super::value::{describe, to_angle, to_f64, to_str, to_vec3};
use crate::ik::params::{ParamUnit, find_language_method, method_list};
use crate::ik::{
    Cancel, IkError, IkGoal, IkProblem, Method, MethodConfig, ParamValue, StopReason, WithGoalTerms,
};

/// The goals, and for each whether it gave its own tolerance.
fn goals_of(p: &PoseValue, goals: &Dynamic) -> RhaiResult<Vec<(IkGoal, bool)>> {
    let list: Array = match goals.clone().try_cast::<Array>() {
        Some(a) => a,
        None => vec![goals.clone()],
    };
    let sk = &p.skeleton.skeleton;
    list.iter()
        .map(|g| {
            let Some(g) = g.clone().try_cast::<GoalValue>() else {
                return type_error(
                    format!("solve() takes goals, got {}", describe(g)),
                    "make goals with goal(\"hand\", vec3(x, y, z))",
                );
            };
            let point = sk
                .find_point(&g.point)
                .map_err(|e| super::api_error::from_skeleton(&e))?;
            let mut goal = match g.orientation {
                Some(q) => IkGoal::pose(point, g.target, q),
                None => IkGoal::position(point, g.target),
            }
            .with_weight(g.weight);
            if let Some(t) = g.tolerance {
                goal.terms.position_tolerance = t;
            }
            Ok((goal, g.tolerance.is_some()))
        })
        .collect()
}

/// `solve(pose, goals, #{method: "ccd", max_iters: 50, ..})`: the method and its
/// parameters from the one table ([`crate::ik::params::METHODS`]); `max_iterations` is the
/// older spelling of `max_iters`. The solve stops at the run's `deadline` like the script
/// itself: Rhai's limit counts operations, and one native solve is a single operation.
fn solve(p: &PoseValue, goals: &Dynamic, options: &Map, deadline: Instant) -> RhaiResult<Map> {
    let method = match options.get("method") {
        Some(v) => {
            let name = to_str(v, "the method")?;
            match find_language_method(&name) {
                Some(row) => row.method,
                None => {
                    return api(
                        format!("`{name}` is not an IK method"),
                        format!("use one of {}", method_list()),
                    );
                }
            }
        }
        None => Method::Dls,
    };
    let mut config = MethodConfig::new(method);
    for (k, v) in options {
        let key = match k.as_str() {
            "method" => continue,
            "max_iterations" => "max_iters",
            other => other,
        };
        let Some(param) = config.spec().param(key) else {
            return api(
                format!("solve() with `{}` has no option `{k}`", config.spec().name),
                format!("options are `method` and: {}", config.spec().param_list()),
            );
        };
        let value = match param.unit {
            ParamUnit::Direction => ParamValue::Direction(to_vec3(v, param.name)?),
            ParamUnit::Angle => ParamValue::Number(to_angle(v, param.name)?),
            _ => ParamValue::Number(to_f64(v, param.name)?),
        };
        if let Err(m) = config.set(key, value) {
            return api(
                m,
                format!("`{key}`: {}, default {}", param.range_text(), param.default),
            );
        }
    }
    let (mut goals, explicit): (Vec<IkGoal>, Vec<bool>) = goals_of(p, goals)?.into_iter().unzip();
    config.apply_tolerance(&mut goals, &explicit);
    let mut pose = p.clone();
    let solver = config.solver();
    let report = IkProblem::new(&p.skeleton.skeleton, &goals)
        .and_then(|mut problem| {
            problem.set_cancel(Cancel::never().with_deadline(deadline));
            solver.solve_problem(&mut problem, &mut pose.pose)
        })
        .map_err(|e: IkError| {
            super::api_error::ApiError::new(
                super::ScriptErrorKind::Api,
                format!("IK cannot solve these goals: {e}"),
                "check the goals' effectors and that a joint above each can move",
            )
            .into_rhai()
        })?;
    if report.stop == StopReason::Cancelled {
        // The run's time limit passed inside the solve: end the run as `on_progress` does.
        return Err(Box::new(rhai::EvalAltResult::ErrorTerminated(
            Dynamic::from(super::map_error::TimeLimitHit),
            rhai::Position::NONE,
        )));
    }
    let mut out = Map::new();
    out.insert("pose".into(), Dynamic::from(pose));
    out.insert("converged".into(), report.converged.into());
    out.insert("iterations".into(), (report.iterations as INT).into());
    out.insert("position_error".into(), report.position_error.into());
    out.insert("orientation_error".into(), report.orientation_error.into());
    out.insert("stop".into(), report.stop.name().to_string().into());
    out.insert("limited".into(), report.limited.into());
    out.insert("method".into(), config.spec().name.to_string().into());
    Ok(out)
}

/// Registers `solve(pose, goals)` and `solve(pose, goals, options)`.
pub(crate) fn register(engine: &mut Engine, deadline: Instant) {
    engine.register_fn("solve", move |p: PoseValue, goals: Dynamic| {
        solve(&p, &goals, &Map::new(), deadline)
    });
    engine.register_fn(
        "solve",
        move |p: PoseValue, goals: Dynamic, options: Map| solve(&p, &goals, &options, deadline),
    );
}

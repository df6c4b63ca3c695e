//! Solving IK goals from Rhai: `let r = solve(p, [goal("hand", vec3(0.3, 1.2, 0.1))]);`
//! returns the solved pose and the solver's report (CONVENTIONS.md: every solve reports,
//! not reaching a target is `converged: false`, not an error).

use std::time::Instant;

use rhai::{Array, Dynamic, Engine, INT, Map};

use super::api_error::{RhaiResult, api, type_error};
use super::api_ik::GoalValue;
use super::api_pose::PoseValue;
use super::value::{describe, to_count, to_str};
use crate::ik::{Cancel, IkError, IkGoal, IkProblem, Method, StopReason};

/// Most iterations a script may ask of one solve (a native call does not count Rhai
/// operations, so it is capped here).
const MAX_ITERATIONS: usize = 10_000;

fn goals_of(p: &PoseValue, goals: &Dynamic) -> RhaiResult<Vec<IkGoal>> {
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
                goal = goal.with_tolerances(t, goal.orientation_tolerance);
            }
            Ok(goal)
        })
        .collect()
}

/// `solve(...)`, stopped at the run's `deadline` like the script itself: Rhai's limit
/// counts operations, and one native solve is a single operation.
fn solve(p: &PoseValue, goals: &Dynamic, options: &Map, deadline: Instant) -> RhaiResult<Map> {
    let mut method = Method::Dls;
    let mut max_iterations = 200;
    for (k, v) in options {
        match k.as_str() {
            "method" => {
                let name = to_str(v, "the method")?;
                method = Method::from_name(&name).map_or_else(
                    || {
                        api(
                            format!("`{name}` is not an IK method"),
                            format!(
                                "use one of {}",
                                Method::ALL
                                    .iter()
                                    .map(|m| format!("\"{}\"", m.name()))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        )
                    },
                    Ok,
                )?;
            }
            "max_iterations" => {
                max_iterations = to_count(v, "max_iterations")?;
                if max_iterations == 0 || max_iterations > MAX_ITERATIONS {
                    return api(
                        format!(
                            "max_iterations must be 1 to {MAX_ITERATIONS}, got {max_iterations}"
                        ),
                        "the default, 200, suits most rigs",
                    );
                }
            }
            other => {
                return api(
                    format!("solve() has no option `{other}`"),
                    "options are `method` and `max_iterations`",
                );
            }
        }
    }
    let goals = goals_of(p, goals)?;
    let mut pose = p.clone();
    let solver = method.solver(max_iterations);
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
    out.insert("method".into(), method.name().to_string().into());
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

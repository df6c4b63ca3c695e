//! IK goals from Rhai: `goal("hand", vec3(0.4, 1.5, 0.2)).weight(0.5)`.
//!
//! A goal names an effector or a joint and a target position in world space (metres),
//! optionally a target orientation, a weight and a tolerance (CONVENTIONS.md, Inverse
//! kinematics).

use glam::{DQuat, DVec3};
use rhai::{Dynamic, Engine};

use super::api_error::{RhaiResult, api};
use super::api_math::{fmt_quat, fmt_vec3};
use super::value::{fmt_num, to_f64, to_quat, to_str, to_vec3};

/// An IK goal as a script declares it; names are resolved when it is solved against a
/// skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalValue {
    /// The effector or joint to move.
    pub point: String,
    /// Target position, world space (metres).
    pub target: DVec3,
    /// Target orientation, world space, if any.
    pub orientation: Option<DQuat>,
    /// Relative weight (default 1).
    pub weight: f64,
    /// Position tolerance in metres, if not the solver's default.
    pub tolerance: Option<f64>,
}

fn goal_to_string(g: &GoalValue) -> String {
    let mut s = format!("goal `{}` -> {}", g.point, fmt_vec3(g.target));
    if let Some(q) = g.orientation {
        s.push_str(&format!(" oriented {}", fmt_quat(q)));
    }
    if g.weight != 1.0 {
        s.push_str(&format!(" weight {}", fmt_num(g.weight)));
    }
    s
}

/// Registers `goal` and its modifiers.
pub(crate) fn register(engine: &mut Engine) {
    engine.register_type_with_name::<GoalValue>("Goal");
    engine.register_fn(
        "goal",
        |point: Dynamic, target: Dynamic| -> RhaiResult<GoalValue> {
            let target = to_vec3(&target, "the target")?;
            if !target.is_finite() {
                return api(
                    "the target is not finite",
                    "give a finite position in metres",
                );
            }
            Ok(GoalValue {
                point: to_str(&point, "the effector name")?,
                target,
                orientation: None,
                weight: 1.0,
                tolerance: None,
            })
        },
    );
    engine.register_fn(
        "orient",
        |g: &mut GoalValue, q: Dynamic| -> RhaiResult<GoalValue> {
            let mut out = g.clone();
            out.orientation = Some(to_quat(&q, "the target orientation")?);
            Ok(out)
        },
    );
    engine.register_fn(
        "weight",
        |g: &mut GoalValue, w: Dynamic| -> RhaiResult<GoalValue> {
            let refused = "a goal's weight must be positive";
            let help = "a goal of weight 0 is never solved: leave the goal out instead; weights \
                        are relative, 1 by default";
            let w = positive(&w, "the weight", refused, help)?;
            Ok(GoalValue {
                weight: w,
                ..g.clone()
            })
        },
    );
    engine.register_fn(
        "tolerance",
        |g: &mut GoalValue, t: Dynamic| -> RhaiResult<GoalValue> {
            let refused = "a tolerance must be > 0 metres";
            let t = positive(&t, "the tolerance", refused, "e.g. 0.001 (1 mm)")?;
            Ok(GoalValue {
                tolerance: Some(t),
                ..g.clone()
            })
        },
    );
    engine.register_get("point", |g: &mut GoalValue| g.point.clone());
    engine.register_get("target", |g: &mut GoalValue| g.target);
    engine.register_fn("to_string", |g: &mut GoalValue| goal_to_string(g));
    engine.register_fn("to_debug", |g: &mut GoalValue| goal_to_string(g));
}

/// `v` as a finite positive number; otherwise "`refused`, got `v`" with `help`.
fn positive(v: &Dynamic, what: &str, refused: &str, help: &str) -> RhaiResult<f64> {
    let x = to_f64(v, what)?;
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        api(format!("{refused}, got {x}"), help)
    }
}

//! Balance along time in Rhai: `a.balance(support, t0, t1 [, options])` on a keyed
//! animation is the language's `balance over SUPPORT [tolerance T] during t0..t1 [blend T]`.
//! `support` is an array of joint or effector names (inside the support polygon of their
//! ground projections) or a `vec3` (above that point); times are seconds; `options` is a
//! map whose keys are the rows of [`crate::anim::BALANCE_OPTIONS`] an animation's balance
//! takes (`tolerance` in metres, `blend` in seconds), the table the language's checker reads.
//! The rules are the language's: the skeleton has masses, the points are its own, the range
//! is not empty, both blend ramps fit in it, two balances do not overlap, and `weight` and
//! `priority` are refused (they would do nothing there). [`crate::anim::BalanceTrack::new`]
//! holds the range, tolerance, support and blend rules, so what it refuses here it refuses
//! for the language too.
//!
//! Saving bakes with the balance step ([`crate::anim::Balanced`]) and the animation carries
//! how each balance held ([`crate::model::BalanceMetric`]), which `kinema run` reports.

use std::sync::Arc;

use rhai::{Array, Dynamic, Engine, Map};

use super::api_anim::{AnimHandle, AnimState};
use super::api_error::{RhaiResult, api, type_error};
use super::sink::{SharedSink, lock};
use super::value::{describe, to_f64, to_str, to_vec3};
use crate::anim::{
    BalanceDrift, BalanceOptionUnit, BalancePass, BalanceTrack, Balanced, PositionDls,
    animation_balance_options, balance_option,
};
use crate::ik::balance::{MassModel, Support};

/// The example the hints show.
const EXAMPLE: &str =
    "a.balance([\"l_sole\", \"r_sole\"], 0.0, 2.0, #{tolerance: 0.001, blend: 0.2})";

/// Registers `a.balance(support, t0, t1)` and `a.balance(support, t0, t1, options)`.
pub(crate) fn register(engine: &mut Engine, sink: &SharedSink) {
    let s = Arc::clone(sink);
    engine.register_fn(
        "balance",
        move |a: &mut AnimHandle, support: Dynamic, t0: Dynamic, t1: Dynamic| {
            add(a, &s, &support, (&t0, &t1), &Map::new())
        },
    );
    let s = Arc::clone(sink);
    engine.register_fn(
        "balance",
        move |a: &mut AnimHandle, support: Dynamic, t0: Dynamic, t1: Dynamic, options: Map| {
            add(a, &s, &support, (&t0, &t1), &options)
        },
    );
}

/// The support of `a.balance(..)`: names, or a point.
fn support_of(st: &AnimState, support: &Dynamic) -> RhaiResult<Support> {
    let sk = &st.skeleton.skeleton;
    if let Some(names) = support.clone().try_cast::<Array>()
        && names.iter().all(|n| n.is_string())
    {
        if names.is_empty() {
            return api(
                "a support polygon needs at least one point",
                format!("name the points the body stands on: {EXAMPLE}"),
            );
        }
        return names
            .iter()
            .map(|n| {
                let name = to_str(n, "a support point")?;
                sk.find_point(&name).or_else(|e| {
                    api(
                        e.to_string(),
                        format!(
                            "support points are joints or effectors of `{}`, e.g. {EXAMPLE}",
                            sk.name()
                        ),
                    )
                })
            })
            .collect::<RhaiResult<Vec<_>>>()
            .map(Support::Polygon);
    }
    if support.is::<glam::DVec3>() || support.is_array() {
        return to_vec3(support, "a support point").map(Support::Point);
    }
    type_error(
        format!(
            "the support is an array of point names or a vec3, got {}",
            describe(support)
        ),
        format!("e.g. {EXAMPLE}, or a.balance(vec3(0, 0, 0.1), 0.0, 2.0)"),
    )
}

/// A number option (`tolerance`, `blend`) of `options`, checked against its row's unit.
fn option_value(name: &str, value: &Dynamic, unit: BalanceOptionUnit) -> RhaiResult<f64> {
    let what = match unit {
        BalanceOptionUnit::Length => format!("the balance's `{name}` (metres)"),
        BalanceOptionUnit::Time => format!("the balance's `{name}` (seconds)"),
        BalanceOptionUnit::Number | BalanceOptionUnit::Level => format!("the balance's `{name}`"),
    };
    to_f64(value, &what)
}

/// `a.balance(support, t0, t1, options)`: checks it by the language's rules and adds it.
fn add(
    a: &AnimHandle,
    sink: &SharedSink,
    support: &Dynamic,
    (t0, t1): (&Dynamic, &Dynamic),
    options: &Map,
) -> RhaiResult<()> {
    let (t0, t1) = (
        to_f64(t0, "the range's start (s)")?,
        to_f64(t1, "the range's end (s)")?,
    );
    let mut st = lock(&a.0);
    st.not_saved("add balances before save_animation(a)")?;
    if !st.frames.is_empty() {
        return api(
            format!(
                "animation `{}` has pushed frames; a balance applies to a keyed animation",
                st.name
            ),
            "key poses with a.key(t, pose), then a.balance(..)",
        );
    }
    let sk = Arc::clone(&st.skeleton.skeleton);
    if lock(sink).model.masses_of(st.skeleton.index).is_none() {
        return api(
            format!("`balance` needs the masses of `{}`'s segments", sk.name()),
            "give the joints masses: free().mass(8) on a joint spec or b.mass(joint, kg)",
        );
    }
    let support = support_of(&st, support)?;
    let (mut tolerance, mut blend) = (None, 0.0);
    for (key, value) in options {
        let Some(row) = balance_option(key) else {
            return api(
                format!("an animation's balance has no option `{key}`"),
                format!("options: {}", animation_balance_options()),
            );
        };
        if !row.in_animation {
            return api(
                format!(
                    "`{key}` does not apply to an animation's balance: {}",
                    row.doc
                ),
                format!(
                    "remove `{key}`; an animation's balance takes {}",
                    animation_balance_options()
                ),
            );
        }
        let v = option_value(key, value, row.unit)?;
        match row.unit {
            BalanceOptionUnit::Length => tolerance = Some(v),
            _ => blend = v,
        }
    }
    let track = BalanceTrack::new(&sk, t0, t1, support, tolerance)
        .and_then(|t| t.with_blend(blend))
        .or_else(|e| {
            api(
                e.to_string(),
                "times are seconds with t0 < t1; the tolerance is a positive number of metres; \
                 the blend is 0 or more seconds, at most half the range",
            )
        })?;
    if let Some(other) = st.balance.iter().find(|o| o.overlaps(&track)) {
        let [o0, o1] = other.range();
        return api(
            format!(
                "this balance's range {t0} s..{t1} s overlaps another balance's {o0} s..{o1} s"
            ),
            "one balance holds at a time: split the ranges, or list every support point in one \
             a.balance(..)",
        );
    }
    st.balance.push(track);
    Ok(())
}

/// Bakes `clip` of `st` with its balances (the keys are sampled, then every frame of a
/// balance's range is balanced, as the language's bake does); stops at `deadline`.
pub(super) fn bake(
    st: &AnimState,
    clip: &crate::anim::Clip,
    sink: &SharedSink,
    deadline: std::time::Instant,
) -> RhaiResult<(crate::anim::Baked, Vec<BalanceDrift>)> {
    let sk = &st.skeleton.skeleton;
    let segments = lock(sink)
        .model
        .masses_of(st.skeleton.index)
        .map(|m| m.segments.clone())
        .unwrap_or_default();
    let masses = MassModel::new(sk, &segments).or_else(|e| {
        api(
            e.to_string(),
            "give the joints masses: free().mass(8) on a joint spec or b.mass(joint, kg)",
        )
    })?;
    let mut solver = Balanced {
        solver: PositionDls::default(),
        pass: Some(BalancePass::new(sk, masses, st.balance.clone())),
    };
    let cancel = crate::ik::Cancel::never().with_deadline(deadline);
    match crate::anim::bake_until(sk, clip, st.fps(), &[], &mut solver, &cancel) {
        Ok(baked) => Ok((
            baked,
            solver.pass.map(BalancePass::into_drift).unwrap_or_default(),
        )),
        // The run's time limit passed inside the bake: end the run as `on_progress` does.
        Err(crate::anim::AnimError::Cancelled { .. }) => {
            Err(Box::new(rhai::EvalAltResult::ErrorTerminated(
                Dynamic::from(super::map_error::TimeLimitHit),
                rhai::Position::NONE,
            )))
        }
        Err(e) => api(
            format!("the animation cannot be baked with its balance: {e}"),
            "keys need finite, distinct times; the balance's support points must be the skeleton's",
        ),
    }
}

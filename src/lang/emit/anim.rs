//! A checked animation ([`AnimationDef`]) as an `animation NAME on SKELETON { ... }` item:
//! `fps`, `loop`, the interpolation statements, the keys (with their easing and segment
//! interpolation), then the IK goals, pins and balances over their time ranges.

use super::goal::goal;
use super::layout::{Layout, quoted_name};
use super::number::Numbers;
use super::skeleton::ident;
use super::values::body;
use crate::anim::{CONTACT_PARAMS, ContactParams, ContactUnit};
use crate::lang::ast::{
    AnimStmt, Animation, Easing, Expr, Held, Ident, Key, KeyValue, Range, Span, Track,
};
use crate::lang::check::program::{AnimationDef, KeyValueDef, SkeletonDef};

/// Identifiers the animation refers to.
pub(super) struct AnimNames<'a> {
    /// The animation's identifier.
    pub ident: &'a str,
    /// Its skeleton's identifier.
    pub skeleton: &'a str,
    /// The skeleton's joint identifiers, by index.
    pub joints: &'a [String],
    /// Every pose's identifier, by program index.
    pub poses: &'a [String],
}

/// The `animation` item.
pub(super) fn animation(
    a: &AnimationDef,
    def: &SkeletonDef,
    names: &AnimNames<'_>,
    nums: &mut Numbers,
    layout: &mut Layout,
) -> Animation {
    if names.ident != a.name {
        layout.comment(&format!(
            "Animation `{}` in the file.",
            quoted_name(&a.name)
        ));
    }
    let start = layout.mark();
    let mut stmts = Vec::new();
    nums.here = format!("animation {}, fps", a.name);
    if let Some(fps) = a.fps {
        stmts.push(AnimStmt::Fps(nums.scalar(fps), layout.leaf()));
    }
    if a.looping {
        stmts.push(AnimStmt::Loop(layout.leaf()));
    }
    let joint = |i: usize| names.joints.get(i).map(|n| ident(n));
    if let Some(mode) = a.default_interp {
        stmts.push(AnimStmt::Interpolate {
            joint: None,
            mode,
            mode_span: Span::default(),
            span: layout.leaf(),
        });
    }
    for &(j, mode) in &a.interp {
        stmts.push(AnimStmt::Interpolate {
            joint: joint(j),
            mode,
            mode_span: Span::default(),
            span: layout.leaf(),
        });
    }
    for (k, key) in a.keys.iter().enumerate() {
        nums.here = format!("animation {}, key {k}", a.name);
        let value = match &key.value {
            KeyValueDef::Rest => KeyValue::Pose(ident(crate::lang::check::REST_POSE)),
            KeyValueDef::Pose(p) => {
                KeyValue::Pose(ident(names.poses.get(*p).map_or("", String::as_str)))
            }
            KeyValueDef::Partial(values) => {
                KeyValue::Partial(body(values, def, names.joints, nums, Span::default()))
            }
        };
        let ease = key.ease.map(|e| {
            let args: [Expr; 4] = e.map(|x| nums.scalar(x));
            (Easing::CubicBezier(Box::new(args)), Span::default())
        });
        stmts.push(AnimStmt::Key(Key {
            time: nums.seconds(key.time),
            value,
            ease,
            interp: key.interp.map(|m| (m, Span::default())),
            span: layout.leaf(),
        }));
    }
    tracks(a, names, nums, layout, &mut stmts);
    Animation {
        source: None,
        name: ident(names.ident),
        skeleton: ident(names.skeleton),
        stmts,
        span: layout.since(start),
    }
}

/// The IK goals, pins and balances over their time ranges.
fn tracks(
    a: &AnimationDef,
    names: &AnimNames<'_>,
    nums: &mut Numbers,
    layout: &mut Layout,
    stmts: &mut Vec<AnimStmt>,
) {
    let joint = |i: usize| names.joints.get(i).map(|n| ident(n));
    for (k, track) in a.ik.iter().enumerate() {
        nums.here = format!("animation {}, goal {k}", a.name);
        let span = layout.leaf();
        let (g, method) = (&track.what.goal, track.what.method.as_ref());
        let goal = goal(g, method, names.joints, nums, span);
        stmts.push(held(Held::Ik(goal), track.range, track.blend, nums, span));
    }
    for (k, pin) in a.pins.iter().enumerate() {
        nums.here = format!("animation {}, pin {k}", a.name);
        let effector = joint(pin.what.effector).unwrap_or_else(|| ident(""));
        let span = layout.leaf();
        stmts.push(held(Held::Pin(effector), pin.range, pin.blend, nums, span));
    }
    for (k, b) in a.balance.iter().enumerate() {
        nums.here = format!("animation {}, balance {k}", a.name);
        let span = layout.leaf();
        let balance = super::goal::balance(&b.what, names.joints, nums, span);
        stmts.push(held(Held::Balance(balance), b.range, b.blend, nums, span));
    }
    for (k, auto) in a.auto_pins.iter().enumerate() {
        nums.here = format!("animation {}, auto pin {k}", a.name);
        stmts.push(AnimStmt::PinAuto {
            effectors: auto
                .effectors
                .iter()
                .map(|&e| joint(e).unwrap_or_else(|| ident("")))
                .collect(),
            params: contact_params(&auto.params, nums),
            span: layout.leaf(),
        });
    }
}

/// The parameters that differ from the table's defaults, in the table's order, each in
/// its row's unit (metres bare, speeds `m/s`, times `s`).
fn contact_params(params: &ContactParams, nums: &mut Numbers) -> Vec<(Ident, Expr)> {
    let default = ContactParams::default();
    CONTACT_PARAMS
        .iter()
        .filter(|spec| params.get(spec.name) != default.get(spec.name))
        .map(|spec| {
            let v = params.get(spec.name);
            let e = match spec.unit {
                ContactUnit::Length => nums.scalar(v),
                ContactUnit::Speed => nums.speed(v),
                ContactUnit::Time => nums.seconds(v),
            };
            (ident(spec.name), e)
        })
        .collect()
}

/// `t0..t1` in seconds.
/// `what` held over `range` (seconds), with `blend T` written when the blend is not 0.
fn held(what: Held, range: (f64, f64), blend: f64, nums: &mut Numbers, span: Span) -> AnimStmt {
    AnimStmt::Track(Box::new(Track {
        what,
        during: self::range(range, nums),
        blend: (blend != 0.0).then(|| nums.seconds(blend)),
        span,
    }))
}

fn range((lo, hi): (f64, f64), nums: &mut Numbers) -> Range {
    Range {
        lo: nums.seconds(lo),
        hi: nums.seconds(hi),
        span: Span::default(),
    }
}

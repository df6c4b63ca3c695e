//! Comparisons for the emitter's round trip: two models agree when their skeletons are the
//! same (joint by joint, by name: the emitted tree is in depth-first order, the original
//! need not be) and every sampled frame of every animation, and every pose, puts every joint
//! and effector at the same world transform (1e-12).
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use glam::{DAffine3, DQuat, DVec3};
use kinema::fk::WorldTransforms;
use kinema::lang::check::program::Program;
use kinema::lang::emit::{EmitOptions, script};
use kinema::model::Model;
use kinema::pose::Pose;
use kinema::skeleton::{JointKind, Skeleton};

/// Largest difference allowed (metres, or matrix entries).
pub const TOL: f64 = 1e-12;

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).abs().max_element() <= TOL
}

fn same_rotation(a: DQuat, b: DQuat) -> bool {
    a.dot(b).abs() >= 1.0 - TOL
}

/// The skeletons agree joint by joint (found by name).
pub fn same_skeleton(a: &Skeleton, b: &Skeleton) -> Result<(), String> {
    if a.len() != b.len() || a.effectors().len() != b.effectors().len() {
        return Err(format!(
            "{} joints, {} effectors vs {} and {}",
            a.len(),
            a.effectors().len(),
            b.len(),
            b.effectors().len()
        ));
    }
    for ja in a.joints() {
        let id = b.find(ja.name()).map_err(|e| e.to_string())?;
        let jb = b.joint(id);
        let parent = |s: &Skeleton, j: &kinema::skeleton::Joint| {
            j.parent().map(|p| s.joint(p).name().to_owned())
        };
        let kinds_agree = match (ja.kind(), jb.kind()) {
            (JointKind::Hinge { axis: x }, JointKind::Hinge { axis: y }) => close(*x, *y),
            (
                JointKind::Universal { axis1, axis2 },
                JointKind::Universal {
                    axis1: b1,
                    axis2: b2,
                },
            ) => close(*axis1, *b1) && close(*axis2, *b2),
            (
                JointKind::Translational { axes, count },
                JointKind::Translational {
                    axes: bx,
                    count: bc,
                },
            ) => count == bc && axes.iter().zip(bx).take(*count).all(|(x, y)| close(*x, *y)),
            (x, y) => x == y,
        };
        let limits_agree = (0..3).all(|i| match (ja.limit(i), jb.limit(i)) {
            (Some(x), Some(y)) => {
                (x.lo - y.lo).abs() <= TOL * x.lo.abs().max(1.0)
                    && (x.hi - y.hi).abs() <= TOL * x.hi.abs().max(1.0)
            }
            (None, None) => true,
            // An unlimited coordinate among limited ones is written as the widest range.
            (None, Some(y)) | (Some(y), None) => y.lo <= -f64::MAX && y.hi >= f64::MAX,
        });
        if parent(a, ja) != parent(b, jb)
            || !kinds_agree
            || !close(ja.offset(), jb.offset())
            || !same_rotation(ja.rest(), jb.rest())
            || !limits_agree
        {
            return Err(format!("joint `{}`: {ja:?} vs {jb:?}", ja.name()));
        }
    }
    for ea in a.effectors() {
        let eb = b
            .effectors()
            .iter()
            .find(|e| e.name() == ea.name())
            .ok_or_else(|| format!("no effector `{}`", ea.name()))?;
        if a.joint(ea.joint()).name() != b.joint(eb.joint()).name()
            || !close(ea.offset(), eb.offset())
        {
            return Err(format!("effector `{}`", ea.name()));
        }
    }
    Ok(())
}

fn same_transform(a: &DAffine3, b: &DAffine3) -> bool {
    close(a.translation, b.translation)
        && (a.matrix3 - b.matrix3)
            .to_cols_array()
            .iter()
            .all(|v| v.abs() <= TOL)
}

/// Every joint and effector of pose `pa` (of `a`) and `pb` (of `b`) at the same world
/// transform, joints matched by name.
pub fn same_pose(a: &Skeleton, pa: &Pose, b: &Skeleton, pb: &Pose) -> Result<(), String> {
    let wa = WorldTransforms::compute(a, pa);
    let wb = WorldTransforms::compute(b, pb);
    for (ja, ta) in a.joints().iter().zip(wa.joints()) {
        let id = b.find(ja.name()).map_err(|e| e.to_string())?;
        let tb = &wb.joints()[id.index()];
        if !same_transform(ta, tb) {
            return Err(format!("joint `{}`: {ta:?} vs {tb:?}", ja.name()));
        }
    }
    for (ea, ta) in a.effectors().iter().zip(wa.effectors()) {
        let k = b.effectors().iter().position(|e| e.name() == ea.name());
        let tb = k.and_then(|k| wb.effectors().get(k));
        if !tb.is_some_and(|tb| same_transform(ta, tb)) {
            return Err(format!("effector `{}`", ea.name()));
        }
    }
    Ok(())
}

/// The models agree: skeletons, poses, and every animation's frame times and frames.
pub fn same_model(a: &Model, b: &Model) -> Result<(), String> {
    if a.skeletons.len() != b.skeletons.len()
        || a.poses.len() != b.poses.len()
        || a.animations.len() != b.animations.len()
    {
        return Err("different numbers of skeletons, poses or animations".into());
    }
    for (sa, sb) in a.skeletons.iter().zip(&b.skeletons) {
        same_skeleton(sa, sb).map_err(|e| format!("skeleton `{}`: {e}", sa.name()))?;
    }
    for (pa, pb) in a.poses.iter().zip(&b.poses) {
        let (sa, sb) = (&a.skeletons[pa.skeleton.0], &b.skeletons[pb.skeleton.0]);
        same_pose(sa, &pa.pose, sb, &pb.pose).map_err(|e| format!("pose `{}`: {e}", pa.name))?;
    }
    for (xa, xb) in a.animations.iter().zip(&b.animations) {
        let (sa, sb) = (&a.skeletons[xa.skeleton.0], &b.skeletons[xb.skeleton.0]);
        if xa.times.len() != xb.times.len()
            || xa
                .times
                .iter()
                .zip(&xb.times)
                .any(|(x, y)| (x - y).abs() > TOL)
        {
            return Err(format!("animation `{}`: frame times differ", xa.name));
        }
        for (k, (fa, fb)) in xa.frames.iter().zip(&xb.frames).enumerate() {
            same_pose(sa, fa, sb, fb)
                .map_err(|e| format!("animation `{}`, frame {k}: {e}", xa.name))?;
        }
    }
    Ok(())
}

/// Evaluates a program with the core backend, on the language's big stack.
pub fn evaluate(program: &Program) -> Model {
    kinema::lang::syntax::limits::on_big_stack(|| {
        kinema::lang::eval::evaluate(
            program,
            &kinema::lang::eval::backend::CoreBackend::default(),
        )
        .map_err(|d| kinema::lang::render_diagnostics(&d.items))
        .expect("the program evaluates")
    })
}

/// `eval(parse(script(program)))`, with the text.
pub fn round_trip(program: &Program) -> Result<(String, Model), String> {
    let text = script(program, &EmitOptions::default()).map_err(|e| e.to_string())?;
    let model = kinema::lang::eval_source("emitted.kin", &text)
        .map_err(|d| {
            format!(
                "{}\n{}",
                kinema::lang::render_diagnostics(&d.items),
                head(&text)
            )
        })?
        .0;
    Ok((text, model))
}

/// The first lines of a script, for a failure message.
pub fn head(text: &str) -> String {
    text.lines().take(80).collect::<Vec<_>>().join("\n")
}

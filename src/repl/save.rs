//! The session as Kinema source (`:save`, and the text the session evaluates its takes and
//! generated models from), written by the language's one emitter ([`crate::lang::emit`]):
//! the REPL only says which items to write.

use crate::lang::ast::InterpMode;
use crate::lang::check::program::Program;
use crate::lang::emit::{
    EmitError, EmitOptions, keyed_animation, pose_def, program_from_model, script, skeleton_def,
};
use crate::model::Model;
use crate::pose::Pose;
use crate::skeleton::{JointId, Skeleton};

/// A fragment about one skeleton that the session's script declares already.
fn fragment(skeleton: &Skeleton, program: impl FnOnce(&mut Program)) -> Result<String, EmitError> {
    let mut p = Program {
        skeletons: vec![skeleton_def(skeleton)],
        ..Program::default()
    };
    program(&mut p);
    let options = EmitOptions {
        skeletons: false,
        ..EmitOptions::default()
    };
    script(&p, &options)
}

/// A `pose NAME on SKELETON from rest { ... }` item naming the joints off rest.
///
/// # Errors
/// [`EmitError`] when the pose holds a number that is not finite.
pub fn pose_text(name: &str, skeleton: &Skeleton, pose: &Pose) -> Result<String, EmitError> {
    fragment(skeleton, |p| {
        p.poses.push(pose_def(name, 0, skeleton, pose))
    })
}

/// An `animation NAME on SKELETON { fps F  interpolate * linear  t: { ... } ... }` item
/// with one key per `(time in seconds, pose)`, each key naming EVERY joint: a key sets only
/// the joints it names and the others interpolate through it, so a key at the rest pose
/// naming only the joints off rest would hold nothing. Linear (slerp for rotations) is how
/// the REPL means its keys: the session bakes its takes from this text.
///
/// The statements in `body` (the take's `balance over .. during ..`, language source) go at
/// the end of the item, where the language reads them like any animation statement.
///
/// # Errors
/// [`EmitError`] when a key holds a number that is not finite.
pub fn animation_text(
    name: &str,
    skeleton: &Skeleton,
    fps: f64,
    keys: &[(f64, Pose)],
    body: &[String],
) -> Result<String, EmitError> {
    let (head, tail) = animation_parts(name, skeleton, fps, keys, body)?;
    Ok(format!("{head}{tail}"))
}

/// [`animation_text`] cut where one more statement would go: before the item's closing
/// `}` (which starts the second part).
///
/// # Errors
/// [`EmitError`] when a key holds a number that is not finite.
pub fn animation_parts(
    name: &str,
    skeleton: &Skeleton,
    fps: f64,
    keys: &[(f64, Pose)],
    body: &[String],
) -> Result<(String, String), EmitError> {
    let joints: Vec<JointId> = skeleton.joint_ids().collect();
    let keys: Vec<(f64, &Pose)> = keys.iter().map(|(t, p)| (*t, p)).collect();
    let text = fragment(skeleton, |p| {
        p.animations.push(keyed_animation(
            name,
            0,
            skeleton,
            Some(fps),
            &keys,
            InterpMode::Linear,
            &joints,
        ));
    })?;
    // The fragment is this one item: its last `}` closes it.
    let close = text.rfind('}').unwrap_or(text.len());
    let mut head = text[..close].to_string();
    for stmt in body {
        head.push_str("  ");
        head.push_str(stmt.trim());
        head.push('\n');
    }
    Ok((head, text[close..].to_string()))
}

/// Source text for a model: its skeletons, named poses and baked animations (one key per
/// frame, which evaluates back to the same frames).
///
/// # Errors
/// [`EmitError`] when the model holds a number that is not finite.
pub fn model_text(model: &Model) -> Result<String, EmitError> {
    script(&program_from_model(model), &EmitOptions::default())
}

//! The core's types as the program the emitter writes: a [`Skeleton`] as a
//! [`SkeletonDef`], a [`Pose`] as joint values, a list of keyed poses as an
//! [`AnimationDef`], and a whole evaluated [`Model`] as a [`Program`] (its baked animations
//! as one key per frame). `kinema import`, the REPL's `:save` and the commands that write
//! scripts build their program with these, then call [`super::script`].
//!
//! Joint indices: a skeleton's joints keep their [`JointId`] index; its effectors follow,
//! the `k`-th effector at index `len + k`.

use glam::DVec3;

use crate::lang::ast::{InterpMode, Span};
use crate::lang::check::program::{
    AnimationDef, Assigned, JointValue, KeyDef, KeyValueDef, Origin, PoseDef, Program, SkeletonDef,
};
use crate::model::Model;
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// Where a definition made from the core's types is "written": nowhere.
const NOWHERE: Origin = Origin {
    file: usize::MAX,
    span: Span { start: 0, end: 0 },
};

/// `skeleton` as a checked definition: joints by [`JointId`] index, then effectors (the
/// checker's view of a generated skeleton, `lang/check/generate.rs`). An unlimited
/// coordinate among limited ones is `(-inf, inf)`.
#[must_use]
pub fn skeleton_def(skeleton: &Skeleton) -> SkeletonDef {
    crate::lang::check::built_skeleton_def(skeleton.name(), skeleton, NOWHERE)
}

/// Whether joint `id` of `pose` differs from the rest pose.
#[must_use]
pub fn is_off_rest(skeleton: &Skeleton, pose: &Pose, id: JointId) -> bool {
    differs_from(skeleton, pose, &Pose::rest(skeleton), id)
}

/// Whether joint `id` of `pose` differs from `rest` (the skeleton's rest pose, made once by
/// the caller that asks for every joint: one rest pose per joint and frame made importing a
/// 2-frame BVH of 50,000 joints take 3.2 s, quadratic in the joints).
fn differs_from(skeleton: &Skeleton, pose: &Pose, rest: &Pose, id: JointId) -> bool {
    pose.coords(skeleton, id) != rest.coords(skeleton, id)
        || (skeleton.joint(id).kind().has_rotation()
            && pose.rotation(skeleton, id) != rest.rotation(skeleton, id))
}

/// The values of `joints` in `pose`, as a script writes them: a root's world position
/// `offset + rest * p` and world orientation `rest * q` (the evaluator's inverse,
/// `lang/eval/mod.rs`), a free joint's rotation, the other joints' coordinates.
#[must_use]
pub fn pose_values(skeleton: &Skeleton, pose: &Pose, joints: &[JointId]) -> Vec<Assigned> {
    let mut out = Vec::with_capacity(joints.len() + 1);
    for &id in joints {
        let j = skeleton.joint(id);
        let coords = pose.coords(skeleton, id);
        let assign = |value| Assigned {
            joint: id.index(),
            value,
            origin: NOWHERE,
        };
        match j.kind() {
            JointKind::Root => {
                let c = |i: usize| coords.get(i).copied().unwrap_or(0.0);
                let p = DVec3::new(c(0), c(1), c(2));
                out.push(assign(JointValue::RootPosition(j.offset() + j.rest() * p)));
                out.push(assign(JointValue::RootOrientation(
                    j.rest() * pose.rotation(skeleton, id),
                )));
            }
            JointKind::Free => out.push(assign(JointValue::Rotation(pose.rotation(skeleton, id)))),
            _ => out.push(assign(JointValue::Coords(coords.to_vec()))),
        }
    }
    out
}

/// The joints of `pose` that are off rest (a `pose NAME from rest` names only these).
#[must_use]
pub fn off_rest_joints(skeleton: &Skeleton, pose: &Pose) -> Vec<JointId> {
    let rest = Pose::rest(skeleton);
    skeleton
        .joint_ids()
        .filter(|&id| differs_from(skeleton, pose, &rest, id))
        .collect()
}

/// A pose of skeleton `skeleton_index` from rest, naming the joints off rest.
#[must_use]
pub fn pose_def(name: &str, skeleton_index: usize, skeleton: &Skeleton, pose: &Pose) -> PoseDef {
    PoseDef {
        name: name.to_owned(),
        skeleton: skeleton_index,
        base: None,
        values: pose_values(skeleton, pose, &off_rest_joints(skeleton, pose)),
        solve: None,
        origin: NOWHERE,
    }
}

/// An animation whose keys are whole poses `(time s, pose)`, each key setting `joints`
/// (a key sets only the joints it names; the others interpolate through it, so a key
/// meant to hold a joint must name it), every channel interpolated by `mode`.
#[must_use]
pub fn keyed_animation(
    name: &str,
    skeleton_index: usize,
    skeleton: &Skeleton,
    fps: Option<f64>,
    keys: &[(f64, &Pose)],
    mode: InterpMode,
    joints: &[JointId],
) -> AnimationDef {
    AnimationDef {
        name: name.to_owned(),
        skeleton: skeleton_index,
        fps,
        looping: false,
        keys: keys
            .iter()
            .map(|&(time, pose)| KeyDef {
                time,
                value: KeyValueDef::Partial(pose_values(skeleton, pose, joints)),
                ease: None,
                interp: None,
                origin: NOWHERE,
            })
            .collect(),
        default_interp: Some(mode),
        interp: Vec::new(),
        ik: Vec::new(),
        pins: Vec::new(),
        auto_pins: Vec::new(),
        balance: Vec::new(),
        origin: NOWHERE,
    }
}

/// The joints that leave their rest in any of `poses`, and the root always (it places the
/// skeleton).
#[must_use]
pub fn moving_joints<'p>(
    skeleton: &Skeleton,
    poses: impl Iterator<Item = &'p Pose> + Clone,
) -> Vec<JointId> {
    let rest = Pose::rest(skeleton);
    skeleton
        .joint_ids()
        .filter(|&id| {
            skeleton.joint(id).parent().is_none()
                || poses.clone().any(|p| differs_from(skeleton, p, &rest, id))
        })
        .collect()
}

/// An evaluated model as a program: its skeletons with their masses, its poses (from rest), and each baked
/// animation as one linear key per frame over the joints that move (sampling it again at
/// its rate gives back its frames).
#[must_use]
pub fn program_from_model(model: &Model) -> Program {
    let mut program = Program {
        skeletons: model.skeletons.iter().map(skeleton_def).collect(),
        ..Program::default()
    };
    // The segment masses (`mass` on joints) go with their skeletons.
    for m in &model.masses {
        if let Some(def) = program.skeletons.get_mut(m.skeleton.0) {
            crate::lang::check::with_masses(def, &m.segments);
        }
    }
    for p in &model.poses {
        if let Some(s) = model.skeleton(p.skeleton) {
            program
                .poses
                .push(pose_def(&p.name, p.skeleton.0, s, &p.pose));
        }
    }
    for a in &model.animations {
        let Some(s) = model.skeleton(a.skeleton) else {
            continue;
        };
        let keys: Vec<(f64, &Pose)> = a.times.iter().copied().zip(&a.frames).collect();
        let joints = moving_joints(s, a.frames.iter());
        program.animations.push(keyed_animation(
            &a.name,
            a.skeleton.0,
            s,
            Some(a.fps),
            &keys,
            InterpMode::Linear,
            &joints,
        ));
    }
    program
}

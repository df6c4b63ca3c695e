//! A checked [`Program`] as a syntax tree ([`File`]): skeletons, then poses and solves in
//! their order, then animations. Imports and `let`s are gone by then (the program holds
//! their values), and a generated skeleton is written out joint by joint.

use std::collections::HashMap;

use super::anim::{AnimNames, animation};
use super::goal::{goal, using};
use super::layout::{Layout, quoted_name};
use super::names::Idents;
use super::number::Numbers;
use super::skeleton::{SkeletonNames, ident, skeleton};
use super::values::body;
use super::{EmitOptions, FileName, JointNote};
use crate::lang::ast::{File, Item, Pose, PoseBase, Solve, Span};
use crate::lang::check::program::{PoseDef, Program, SkeletonDef};

/// Identifiers of everything the program names.
struct Names {
    skeletons: Vec<String>,
    joints: Vec<Vec<String>>,
    poses: Vec<String>,
    animations: Vec<String>,
}

impl Names {
    fn of(program: &Program) -> Self {
        let assign = |names: Vec<&str>, fallback: &str| Idents::new().assign(&names, fallback);
        let rest = crate::lang::check::REST_POSE;
        Names {
            skeletons: assign(
                program.skeletons.iter().map(|s| s.name.as_str()).collect(),
                "skeleton",
            ),
            joints: program
                .skeletons
                .iter()
                .map(|s| assign(s.joints.iter().map(|j| j.name.as_str()).collect(), "joint"))
                .collect(),
            poses: Idents::with_taken(&[rest]).assign(
                &program
                    .poses
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>(),
                "pose",
            ),
            animations: assign(
                program.animations.iter().map(|a| a.name.as_str()).collect(),
                "animation",
            ),
        }
    }
}

/// The notes of `options` by skeleton and joint index (a note goes to the first joint of
/// its name).
fn notes_by_joint(program: &Program, notes: &[JointNote]) -> Vec<Vec<Vec<String>>> {
    by_joint(
        program,
        notes.iter().map(|n| (n.skeleton, n.joint.as_str(), n)),
        Vec::new(),
        |slot, n| slot.push(n.text.clone()),
    )
}

/// The file names of `names` by skeleton and joint index: `(file's name, why)`.
fn file_names_by_joint(
    program: &Program,
    names: &[FileName],
) -> Vec<Vec<Option<(String, String)>>> {
    by_joint(
        program,
        names.iter().map(|n| (n.skeleton, n.joint.as_str(), n)),
        None,
        |slot, n| *slot = Some((n.file.clone(), n.why.clone())),
    )
}

/// One `empty` slot per joint of each skeleton of `program`, and each item `(skeleton,
/// joint name, item)` put into the slot of the first joint of that name. Joints are found
/// through one name index per skeleton, made when a skeleton's first item comes: a search
/// through the joints for every item made an import of 50,000 joints with a note each take
/// 7 s.
fn by_joint<'i, T: Clone, I: 'i>(
    program: &Program,
    items: impl Iterator<Item = (usize, &'i str, &'i I)>,
    empty: T,
    mut put: impl FnMut(&mut T, &I),
) -> Vec<Vec<T>> {
    let mut out: Vec<Vec<T>> = program
        .skeletons
        .iter()
        .map(|s| vec![empty.clone(); s.joints.len()])
        .collect();
    let mut index: Vec<Option<HashMap<&str, usize>>> = vec![None; program.skeletons.len()];
    for (skeleton, joint, item) in items {
        let Some(def) = program.skeletons.get(skeleton) else {
            continue;
        };
        let by_name = index[skeleton].get_or_insert_with(|| {
            let mut m = HashMap::with_capacity(def.joints.len());
            for (j, joint) in def.joints.iter().enumerate() {
                m.entry(joint.name.as_str()).or_insert(j);
            }
            m
        });
        if let Some(&j) = by_name.get(joint) {
            put(&mut out[skeleton][j], item);
        }
    }
    out
}

/// The tree of `program`, and the [`Layout`] that places its comments.
pub(super) fn file(program: &Program, options: &EmitOptions, nums: &mut Numbers) -> (File, Layout) {
    let mut layout = Layout::default();
    for line in &options.header {
        layout.comment(line);
    }
    let names = Names::of(program);
    let notes = notes_by_joint(program, &options.notes);
    let file_names = file_names_by_joint(program, &options.file_names);
    let mut items = Vec::new();
    for (si, def) in program.skeletons.iter().enumerate() {
        if !options.skeletons {
            break;
        }
        let sk = SkeletonNames {
            ident: &names.skeletons[si],
            joints: &names.joints[si],
            notes: &notes[si],
            file_names: &file_names[si],
        };
        let s = skeleton(def, &sk, nums, &mut layout);
        items.push(Item::Skeleton(Box::new(s)));
    }
    for (pi, p) in program.poses.iter().enumerate() {
        let Some(def) = program.skeletons.get(p.skeleton) else {
            continue;
        };
        items.push(pose(p, def, p.skeleton, pi, &names, nums, &mut layout));
    }
    for (ai, a) in program.animations.iter().enumerate() {
        let Some(def) = program.skeletons.get(a.skeleton) else {
            continue;
        };
        let an = AnimNames {
            ident: &names.animations[ai],
            skeleton: &names.skeletons[a.skeleton],
            joints: &names.joints[a.skeleton],
            poses: &names.poses,
        };
        items.push(Item::Animation(animation(a, def, &an, nums, &mut layout)));
    }
    let end = layout.mark() + 1;
    (
        File {
            items,
            span: Span::new(0, end),
        },
        layout,
    )
}

/// A `pose` item, or a `solve` item for a pose made by IK.
fn pose(
    p: &PoseDef,
    def: &SkeletonDef,
    si: usize,
    pi: usize,
    names: &Names,
    nums: &mut Numbers,
    layout: &mut Layout,
) -> Item {
    let ident_text = &names.poses[pi];
    if *ident_text != p.name {
        layout.comment(&format!("Pose `{}` in the file.", quoted_name(&p.name)));
    }
    let start = layout.mark();
    nums.here = format!("pose {}", p.name);
    let joints = &names.joints[si];
    let base_name = p.base.and_then(|b| names.poses.get(b));
    if let Some(solve) = &p.solve {
        let goals = solve
            .goals
            .iter()
            .map(|g| {
                let span = layout.leaf();
                goal(g, None, joints, nums, span)
            })
            .collect();
        let balance = solve
            .balance
            .iter()
            .map(|b| {
                let span = layout.leaf();
                super::goal::balance(b, joints, nums, span)
            })
            .collect();
        return Item::Solve(Solve {
            name: ident(ident_text),
            from: ident(base_name.map_or(crate::lang::check::REST_POSE, String::as_str)),
            skeleton: Some(ident(&names.skeletons[si])),
            using: solve.method.as_ref().map(|m| using(m, nums)),
            goals,
            balance,
            span: layout.since(start),
        });
    }
    let body_start = layout.mark();
    let pose_body = body(
        &p.values,
        def,
        joints,
        nums,
        Span::new(body_start, body_start),
    );
    Item::Pose(Pose {
        name: ident(ident_text),
        skeleton: ident(&names.skeletons[si]),
        base: Some(match base_name {
            Some(b) => PoseBase::Pose(ident(b)),
            None => PoseBase::Rest(Span::default()),
        }),
        body: pose_body,
        span: layout.since(start),
    })
}

//! The `.kin` writer of `kinema import`: turns an [`Imported`] result (skeletons and keyed
//! poses, from the export layer) into the source text of a script in the real language
//! syntax. The text is then formatted by [`crate::lang::format_source`] and checked before it
//! is written (see `import.rs`), so this file only has to produce valid, exact source.
//!
//! It lives in the CLI, above both `export` and `lang`: the export layer never uses the
//! language (STYLE.md, layering).
//!
//! Exactness: numbers are written in their shortest round-trip form, angles in `rad`,
//! lengths in metres, rotations as `quat(w, x, y, z)`, so evaluating the script gives back
//! the imported poses to rounding. The root is written as the language sets it: its world
//! position `offset + rest * p` and world orientation `rest * q` (see `lang/eval.rs`,
//! `root_coords`).

use std::collections::HashMap;
use std::fmt::Write as _;

use glam::{DQuat, DVec3};

use super::kin_names::Idents;
use super::kin_text::{
    Out, comment_line, kind_text, limits_text, quat_text, quoted_names, vec3_text,
};
use crate::export::{Imported, ImportedAnimation, Interpolation};
use crate::fk::{WorldTransforms, forward};
use crate::lang::fmt::MAX_INDENT;
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// How to write the script.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KinOptions {
    /// The imported file's name, for the header comment.
    pub source: String,
    /// Keep only the keys needed to reproduce every frame's world joint and effector
    /// positions within this many metres (`--reduce TOL`); `None`: one key per frame.
    pub reduce: Option<f64>,
}

/// What the script holds, for the command's summary line.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct KinSummary {
    /// Skeletons written.
    pub skeletons: usize,
    /// Joints written, over all skeletons.
    pub joints: usize,
    /// Effectors written, over all skeletons.
    pub effectors: usize,
    /// Animations written.
    pub animations: usize,
    /// Keys written, over all animations.
    pub keys: usize,
    /// Frames in the file, over all animations.
    pub frames: usize,
}

/// Why no script could be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinEmitError {
    /// The file holds no skeleton.
    #[error("the file holds no skeleton to import")]
    NoSkeleton,
    /// A number read from the file is NaN or infinite.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Where, e.g. `animation walk, key 3, joint knee`.
        what: String,
    },
    /// An animation's frame rate is not a positive number.
    #[error("animation `{name}` has the frame rate {fps}, not a positive number")]
    FrameRate {
        /// The animation.
        name: String,
        /// Its rate, frames per second.
        fps: f64,
    },
    /// An animation refers to a skeleton the import does not have.
    #[error("animation `{name}` refers to a missing skeleton")]
    MissingSkeleton {
        /// The animation.
        name: String,
    },
}

/// Identifiers of one skeleton's joints (by index) and effectors (by index).
struct Names {
    skeleton: String,
    joints: Vec<String>,
    effectors: Vec<String>,
}

fn claim_names(s: &Skeleton, skeletons: &mut Idents) -> Names {
    let mut ids = Idents::new();
    Names {
        skeleton: skeletons.claim(s.name()),
        joints: s.joints().iter().map(|j| ids.claim(j.name())).collect(),
        effectors: s.effectors().iter().map(|e| ids.claim(e.name())).collect(),
    }
}

/// Writes `imported` as `.kin` source (not yet formatted).
///
/// # Errors
/// [`KinEmitError`] when there is nothing to write or a number is not finite.
pub fn kin_source(
    imported: &Imported,
    options: &KinOptions,
) -> Result<(String, KinSummary), KinEmitError> {
    if imported.skeletons.is_empty() {
        return Err(KinEmitError::NoSkeleton);
    }
    let mut out = Out::default();
    let mut summary = KinSummary::default();
    let mut skeleton_ids = Idents::new();
    let names: Vec<Names> = imported
        .skeletons
        .iter()
        .map(|s| claim_names(s, &mut skeleton_ids))
        .collect();

    // Notes that name a joint go above that joint; the others into the header.
    let mut joint_notes: HashMap<(usize, String), Vec<String>> = HashMap::new();
    let mut header_notes = Vec::new();
    for note in &imported.notes {
        let target = quoted_names(note).into_iter().find_map(|n| {
            imported
                .skeletons
                .iter()
                .position(|s| s.find_point(n).is_ok())
                .map(|si| (si, n.to_owned()))
        });
        match target {
            Some(key) => joint_notes.entry(key).or_default().push(comment_line(note)),
            None => header_notes.push(comment_line(note)),
        }
    }

    let _ = writeln!(
        out.text,
        "// Imported by `kinema import` from {}.",
        comment_line(&options.source)
    );
    let _ = writeln!(
        out.text,
        "// Lengths in metres, angles in radians, rotations quat(w, x, y, z) relative to each joint's rest."
    );
    for n in &header_notes {
        let _ = writeln!(out.text, "// Note: {n}");
    }
    for (si, s) in imported.skeletons.iter().enumerate() {
        out.text.push('\n');
        write_skeleton(&mut out, si, s, &names[si], &joint_notes);
        summary.skeletons += 1;
        summary.joints += s.len();
        summary.effectors += s.effectors().len();
    }
    let mut anim_ids = Idents::new();
    for a in &imported.animations {
        let Some(s) = imported.skeletons.get(a.skeleton.0) else {
            return Err(KinEmitError::MissingSkeleton {
                name: a.name.clone(),
            });
        };
        out.text.push('\n');
        if a.times.is_empty() || a.frames.is_empty() {
            let _ = writeln!(
                out.text,
                "// Animation `{}` has no keys in the file: not written.",
                comment_line(&a.name)
            );
            continue;
        }
        if !(a.fps.is_finite() && a.fps > 0.0) {
            return Err(KinEmitError::FrameRate {
                name: a.name.clone(),
                fps: a.fps,
            });
        }
        let name = anim_ids.claim(&a.name);
        let keys = write_animation(&mut out, a, &name, s, &names[a.skeleton.0], options);
        summary.animations += 1;
        summary.keys += keys;
        summary.frames += a.times.len().min(a.frames.len());
    }
    match out.bad {
        Some(what) => Err(KinEmitError::NonFinite { what }),
        None => Ok((out.text, summary)),
    }
}

fn write_skeleton(
    out: &mut Out,
    si: usize,
    s: &Skeleton,
    names: &Names,
    notes: &HashMap<(usize, String), Vec<String>>,
) {
    if names.skeleton != s.name() {
        let _ = writeln!(out.text, "// Skeleton `{}` in the file.", s.name());
    }
    let _ = writeln!(out.text, "skeleton {} {{", names.skeleton);
    // Depth-first with an explicit stack (a joint chain can be thousands deep).
    enum Step {
        Open(JointId, usize),
        Close(usize),
    }
    let mut effectors_of: Vec<Vec<usize>> = vec![Vec::new(); s.len()];
    for (k, e) in s.effectors().iter().enumerate() {
        if let Some(list) = effectors_of.get_mut(e.joint().index()) {
            list.push(k);
        }
    }
    let Some(root) = s.joint_ids().next() else {
        let _ = writeln!(out.text, "}}");
        return;
    };
    let mut stack = vec![Step::Open(root, 1)];
    while let Some(step) = stack.pop() {
        let (id, depth) = match step {
            Step::Open(id, depth) => (id, depth),
            Step::Close(depth) => {
                let _ = writeln!(out.text, "{}}}", "  ".repeat(depth.min(MAX_INDENT)));
                continue;
            }
        };
        let j = s.joint(id);
        let pad = "  ".repeat(depth.min(MAX_INDENT));
        let ident = &names.joints[id.index()];
        for n in notes.get(&(si, j.name().to_owned())).into_iter().flatten() {
            let _ = writeln!(out.text, "{pad}// {n}");
        }
        if ident != j.name() {
            let _ = writeln!(out.text, "{pad}// Named `{}` in the file.", j.name());
        }
        let what = || format!("skeleton {}, joint {}", s.name(), j.name());
        let mut line = if j.parent().is_none() {
            format!("{pad}root {ident}")
        } else {
            format!("{pad}joint {ident}: {}", kind_text(out, j.kind(), &what))
        };
        if j.offset() != DVec3::ZERO {
            line.push_str(&format!(" at {}", vec3_text(out, j.offset(), &what)));
        }
        if j.rest() != DQuat::IDENTITY {
            line.push_str(&format!(" rest {}", quat_text(out, j.rest(), &what)));
        }
        if let Some(limits) = limits_text(out, j, &what) {
            line.push_str(&format!(" limits({limits})"));
        }
        let children = s.children(id);
        let effectors = &effectors_of[id.index()];
        if children.is_empty() && effectors.is_empty() && j.parent().is_some() {
            let _ = writeln!(out.text, "{line}");
            continue;
        }
        let _ = writeln!(out.text, "{line} {{");
        for &k in effectors {
            let e = &s.effectors()[k];
            let eid = &names.effectors[k];
            if eid != e.name() {
                let _ = writeln!(out.text, "{pad}  // Named `{}` in the file.", e.name());
            }
            let what = || format!("skeleton {}, effector {}", s.name(), e.name());
            let at = if e.offset() == DVec3::ZERO {
                String::new()
            } else {
                format!(" at {}", vec3_text(out, e.offset(), &what))
            };
            let _ = writeln!(out.text, "{pad}  effector {eid}{at}");
        }
        stack.push(Step::Close(depth));
        for &c in children.iter().rev() {
            stack.push(Step::Open(c, depth + 1));
        }
    }
    let _ = writeln!(out.text, "}}");
}

/// The frames to key: all of them, or those [`ImportedAnimation::reduce`] keeps (LINEAR animations), or
/// those that differ from the last kept one by more than the tolerance (STEP animations,
/// which hold each key until the next).
fn kept_frames(s: &Skeleton, a: &ImportedAnimation, reduce: Option<f64>) -> Vec<usize> {
    let n = a.times.len().min(a.frames.len());
    let Some(tol) = reduce else {
        return (0..n).collect();
    };
    if a.interpolation != Interpolation::Step {
        return a.reduce(s, tol);
    }
    let mut world = WorldTransforms::new(s);
    let mut points = |p: &Pose| {
        forward(s, p, &mut world);
        world
            .joints()
            .iter()
            .chain(world.effectors())
            .map(|m| m.translation)
            .collect::<Vec<_>>()
    };
    let mut keep = Vec::new();
    let mut last: Option<Vec<DVec3>> = None;
    for (k, frame) in a.frames.iter().take(n).enumerate() {
        let p = points(frame);
        let moved = last
            .as_ref()
            .is_none_or(|l| l.iter().zip(&p).any(|(a, b)| (*a - *b).length() > tol));
        if moved {
            keep.push(k);
            last = Some(p);
        }
    }
    keep
}

/// Writes one animation; returns the number of keys written.
fn write_animation(
    out: &mut Out,
    a: &ImportedAnimation,
    ident: &str,
    s: &Skeleton,
    names: &Names,
    options: &KinOptions,
) -> usize {
    if ident != a.name {
        let _ = writeln!(out.text, "// Animation `{}` in the file.", a.name);
    }
    let _ = writeln!(out.text, "animation {ident} on {} {{", names.skeleton);
    let what = || format!("animation {}, fps", a.name);
    let fps = out.num(a.fps, &what);
    let _ = writeln!(out.text, "  fps {fps}");
    let mode = if a.interpolation == Interpolation::Step {
        "step"
    } else {
        "linear"
    };
    let _ = writeln!(out.text, "  interpolate * {mode}");
    let kept = kept_frames(s, a, options.reduce);
    // Joints that never leave their rest are not keyed: they stay at rest.
    let rest = Pose::rest(s);
    let moving: Vec<JointId> = s
        .joint_ids()
        .filter(|&id| {
            let j = s.joint(id);
            j.parent().is_none()
                || kept.iter().filter_map(|&k| a.frames.get(k)).any(|f| {
                    f.coords(s, id) != rest.coords(s, id)
                        || (j.kind().has_rotation() && f.rotation(s, id) != rest.rotation(s, id))
                })
        })
        .collect();
    // Joints keyed otherwise than the animation's default (glTF STEP and LINEAR channels
    // in one animation).
    for &id in &moving {
        let own = a.joint_mode(id.index());
        if own != a.interpolation {
            let m = if own == Interpolation::Step {
                "step"
            } else {
                "linear"
            };
            let _ = writeln!(out.text, "  interpolate {} {m}", names.joints[id.index()]);
        }
    }
    for &k in &kept {
        let (Some(t), Some(frame)) = (a.times.get(k), a.frames.get(k)) else {
            continue;
        };
        let what = || format!("animation {}, key time {k}", a.name);
        let time = out.num(*t, &what);
        let _ = writeln!(out.text, "  {time}s: {{");
        for &id in &moving {
            write_value(out, s, id, frame, &names.joints[id.index()], &a.name, k);
        }
        let _ = writeln!(out.text, "  }}");
    }
    let _ = writeln!(out.text, "}}");
    kept.len()
}

/// One assignment (two for the root) of joint `id` in a key.
fn write_value(
    out: &mut Out,
    s: &Skeleton,
    id: JointId,
    frame: &Pose,
    ident: &str,
    anim: &str,
    key: usize,
) {
    let j = s.joint(id);
    let what = || format!("animation {anim}, frame {key}, joint {}", j.name());
    let coords = frame.coords(s, id);
    let c = |i: usize| coords.get(i).copied().unwrap_or(0.0);
    let value = match j.kind() {
        JointKind::Root => {
            let p = DVec3::new(c(0), c(1), c(2));
            let world_position = j.offset() + j.rest() * p;
            let world_rotation = j.rest() * frame.rotation(s, id);
            let pos = vec3_text(out, world_position, &what);
            let rot = quat_text(out, world_rotation, &what);
            let _ = writeln!(out.text, "    {ident}.position = {pos}");
            let _ = writeln!(out.text, "    {ident}.orientation = {rot}");
            return;
        }
        JointKind::Free => quat_text(out, frame.rotation(s, id), &what),
        kind => {
            let unit = if kind.coord_is_angle() { "rad" } else { "" };
            let parts: Vec<String> = (0..kind.coord_count())
                .map(|i| format!("{}{unit}", out.num(c(i), &what)))
                .collect();
            match parts.as_slice() {
                [one] => one.clone(),
                _ => format!("({})", parts.join(", ")),
            }
        }
    };
    let _ = writeln!(out.text, "    {ident} = {value}");
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    use crate::export::ImportedAnimation;
    use crate::math::EulerOrder;
    use crate::model::SkeletonIndex;
    use crate::skeleton::{JointDef, Limit, SkeletonBuilder};

    /// A skeleton with every joint kind, a rotated root, unusual axes, limits and names
    /// that are not identifiers.
    fn rig() -> Skeleton {
        let mut b = SkeletonBuilder::new("my-rig");
        let root = b
            .add_root_def(
                JointDef::new("Hips", JointKind::Root, DVec3::new(0.1, 0.9, -0.2))
                    .with_rest(DQuat::from_rotation_x(-0.5)),
            )
            .unwrap();
        let g = b
            .add_joint(
                root,
                JointDef::new(
                    "Bone-1",
                    JointKind::Gimbal {
                        order: EulerOrder::ZXY,
                    },
                    DVec3::new(0.0, 0.2, 0.0),
                ),
            )
            .unwrap();
        let h = b
            .add_joint(
                g,
                JointDef::new(
                    "1knee",
                    JointKind::Hinge {
                        axis: DVec3::new(0.6, 0.8, 0.0),
                    },
                    DVec3::new(0.0, 0.3, 0.1),
                )
                .with_rest(DQuat::from_rotation_y(0.3))
                .with_limits(vec![Some(Limit::new(-1.0, 2.0))]),
            )
            .unwrap();
        let u = b
            .add_joint(
                h,
                JointDef::new(
                    "wrist",
                    JointKind::Universal {
                        axis1: -DVec3::Z,
                        axis2: DVec3::Y,
                    },
                    DVec3::new(0.0, 0.25, 0.0),
                ),
            )
            .unwrap();
        let t = b
            .add_joint(
                u,
                JointDef::new(
                    "slide",
                    JointKind::translational(&[DVec3::X, DVec3::Z]),
                    DVec3::ZERO,
                ),
            )
            .unwrap();
        let f = b
            .add_joint(
                t,
                JointDef::new("ball", JointKind::Free, DVec3::new(0.0, 0.1, 0.0)),
            )
            .unwrap();
        b.add_effector(f, "tip-end", DVec3::new(0.0, 0.05, 0.0))
            .unwrap();
        b.add_joint(
            root,
            JointDef::new("still", JointKind::Free, DVec3::new(0.2, 0.0, 0.0)),
        )
        .unwrap();
        b.build().unwrap()
    }

    fn frame(s: &Skeleton, k: usize) -> Pose {
        let mut p = Pose::rest(s);
        let x = k as f64;
        for id in s.joint_ids() {
            let j = s.joint(id);
            if j.name() == "still" {
                continue;
            }
            let n = j.kind().coord_count();
            let c: Vec<f64> = (0..n)
                .map(|i| 0.3 * (x + i as f64).sin() + 0.01 * x)
                .collect();
            p.set_coords(s, id, &c).unwrap();
            if j.kind().has_rotation() {
                let q = DQuat::from_rotation_y(0.4 * x) * DQuat::from_rotation_z(-0.2 * x);
                p.set_rotation(s, id, q).unwrap();
            }
        }
        p
    }

    fn imported(interpolation: Interpolation) -> Imported {
        let s = rig();
        let frames: Vec<Pose> = (0..6).map(|k| frame(&s, k)).collect();
        Imported {
            animations: vec![ImportedAnimation {
                name: "take 1".into(),
                skeleton: SkeletonIndex(0),
                fps: 5.0,
                times: (0..6).map(|k| k as f64 / 5.0).collect(),
                frames,
                interpolation,
                joint_interpolation: Vec::new(),
            }],
            skeletons: vec![s],
            notes: vec!["`1knee` was guessed\nover two lines".into()],
            lossy: Vec::new(),
        }
    }

    fn points(s: &Skeleton, p: &Pose) -> Vec<DVec3> {
        let w = WorldTransforms::compute(s, p);
        w.joints()
            .iter()
            .chain(w.effectors())
            .map(|m| m.translation)
            .collect()
    }

    #[test]
    fn the_script_checks_and_evaluates_to_the_imported_frames() {
        for interpolation in [Interpolation::Linear, Interpolation::Step] {
            let imp = imported(interpolation);
            let (src, summary) = kin_source(&imp, &KinOptions::default()).unwrap();
            assert_eq!(summary.keys, 6);
            let text = crate::lang::format_source(&src).unwrap();
            assert!(text.contains("// Named `Bone-1` in the file."), "{text}");
            assert!(
                text.contains("// `1knee` was guessed over two lines"),
                "{text}"
            );
            assert!(text.contains("limits(-1rad..2rad)"), "{text}");
            assert!(
                !text.contains("still ="),
                "an unmoved joint is not keyed: {text}"
            );
            let (model, _) = crate::lang::eval_source("t.kin", &text).unwrap();
            let s = &imp.skeletons[0];
            let back = &model.animations[0];
            let t = &model.skeletons[0];
            assert_eq!(back.name, "take_1");
            assert_eq!(back.frames.len(), 6);
            for (k, f) in imp.animations[0].frames.iter().enumerate() {
                let err = points(s, f)
                    .iter()
                    .zip(points(t, &back.frames[k]))
                    .map(|(a, b)| (*a - b).length())
                    .fold(0.0, f64::max);
                assert!(err < 1e-12, "frame {k}: {err}");
            }
        }
    }

    #[test]
    fn reduction_keeps_the_ends_and_what_moves() {
        for interpolation in [Interpolation::Linear, Interpolation::Step] {
            let mut imp = imported(interpolation);
            // Frames 2..=4 equal frame 1: a hold.
            let held = imp.animations[0].frames[1].clone();
            for k in 2..=4 {
                imp.animations[0].frames[k] = held.clone();
            }
            let opts = KinOptions {
                reduce: Some(1e-9),
                ..KinOptions::default()
            };
            let (_, summary) = kin_source(&imp, &opts).unwrap();
            // Linear: 0, 1, 4, 5 (the hold needs both ends); step: 0, 1, 5.
            let expected = if interpolation == Interpolation::Step {
                3
            } else {
                4
            };
            assert_eq!(summary.keys, expected, "{interpolation:?}");
        }
    }

    #[test]
    fn non_finite_numbers_and_empty_imports_are_errors() {
        let mut imp = imported(Interpolation::Linear);
        // A NaN straight into the pose's storage (the setters refuse it).
        imp.animations[0].frames[3].coords_all_mut()[4] = f64::NAN;
        assert!(matches!(
            kin_source(&imp, &KinOptions::default()),
            Err(KinEmitError::NonFinite { .. })
        ));
        assert_eq!(
            kin_source(&Imported::default(), &KinOptions::default()),
            Err(KinEmitError::NoSkeleton)
        );
        let mut imp = imported(Interpolation::Linear);
        imp.animations[0].fps = 0.0;
        assert!(matches!(
            kin_source(&imp, &KinOptions::default()),
            Err(KinEmitError::FrameRate { .. })
        ));
        imp.animations[0].times.clear();
        let (text, summary) = kin_source(&imp, &KinOptions::default()).unwrap();
        assert_eq!(summary.animations, 0);
        assert!(text.contains("has no keys in the file"), "{text}");
    }
}

//! Writing the session as Kinema source: skeletons, poses and keyframed takes as `.kin`
//! text that the language reads back to the same model (`:save`).
//!
//! Numbers are written so they read back to the same `f64`: lengths in metres by Rust's
//! shortest round-trip form, angles in degrees when a short degree value converts back to
//! the same radians, else in radians.

use std::fmt::Write;

use glam::DQuat;

use super::inspect::{kind_text, num};
use crate::math::quat_to_wxyz;
use crate::model::Model;
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// An angle in radians as source text: `-45deg` when that is exact, else `0.123rad`.
#[must_use]
pub fn angle_text(rad: f64) -> String {
    if rad == 0.0 {
        return "0deg".into();
    }
    let deg = (rad.to_degrees() * 1e6).round() / 1e6;
    if deg.to_radians() == rad || deg * std::f64::consts::PI / 180.0 == rad {
        format!("{}deg", num(deg))
    } else {
        format!("{}rad", num(rad))
    }
}

fn vec_text(v: glam::DVec3) -> String {
    format!("({}, {}, {})", num(v.x), num(v.y), num(v.z))
}

fn quat_text(q: DQuat) -> String {
    let [w, x, y, z] = quat_to_wxyz(q);
    format!("quat({}, {}, {}, {})", num(w), num(x), num(y), num(z))
}

fn value_list(values: &[f64], angle: bool) -> String {
    let items: Vec<String> = values
        .iter()
        .map(|&v| if angle { angle_text(v) } else { num(v) })
        .collect();
    match items.as_slice() {
        [one] => one.clone(),
        many => format!("({})", many.join(", ")),
    }
}

/// The `skeleton NAME { ... }` item for `skeleton`, indented by two spaces per level.
#[must_use]
pub fn skeleton_text(skeleton: &Skeleton) -> String {
    let mut out = format!("skeleton {} {{\n", skeleton.name());
    // Iterative pre-order walk with explicit close markers, so any depth is fine.
    enum Step {
        Open(JointId),
        Close(usize),
    }
    let mut stack = vec![Step::Open(JointId::ROOT)];
    while let Some(step) = stack.pop() {
        match step {
            Step::Close(depth) => {
                let _ = writeln!(out, "{}}}", "  ".repeat(depth + 1));
            }
            Step::Open(id) => {
                let Some(joint) = skeleton.get(id) else {
                    continue;
                };
                let depth = joint.depth();
                let pad = "  ".repeat(depth + 1);
                let mut line = if joint.parent().is_none() {
                    format!("{pad}root {} at {}", joint.name(), vec_text(joint.offset()))
                } else {
                    format!(
                        "{pad}joint {}: {} at {}",
                        joint.name(),
                        kind_text(joint.kind()),
                        vec_text(joint.offset())
                    )
                };
                if joint.rest() != DQuat::IDENTITY {
                    let _ = write!(line, " rest {}", quat_text(joint.rest()));
                }
                let n = joint.kind().coord_count();
                if joint.parent().is_some() && (0..n).any(|k| joint.limit(k).is_some()) {
                    let angle = joint.kind().coord_is_angle();
                    let ranges: Vec<String> = (0..n)
                        .map(|k| {
                            // An unlimited coordinate between limited ones: a range wider
                            // than any motion.
                            let l = joint
                                .limit(k)
                                .unwrap_or(crate::skeleton::Limit::new(-1e9, 1e9));
                            if angle {
                                format!("{}..{}", angle_text(l.lo), angle_text(l.hi))
                            } else {
                                format!("{}..{}", num(l.lo), num(l.hi))
                            }
                        })
                        .collect();
                    let _ = write!(line, " limits({})", ranges.join(", "));
                }
                let kids = skeleton.children(id);
                let effectors: Vec<_> = skeleton
                    .effectors()
                    .iter()
                    .filter(|e| e.joint() == id)
                    .collect();
                if kids.is_empty() && effectors.is_empty() {
                    out.push_str(&line);
                    out.push('\n');
                    continue;
                }
                out.push_str(&line);
                out.push_str(" {\n");
                for e in effectors {
                    let _ = writeln!(
                        out,
                        "{pad}  effector {} at {}",
                        e.name(),
                        vec_text(e.offset())
                    );
                }
                stack.push(Step::Close(depth));
                for &c in kids.iter().rev() {
                    stack.push(Step::Open(c));
                }
            }
        }
    }
    out.push_str("}\n");
    out
}

/// The assignments of a pose block that set `pose` from rest: one line per joint that is
/// not at rest, indented by `indent`.
#[must_use]
pub fn assignments_text(skeleton: &Skeleton, pose: &Pose, indent: &str) -> String {
    assignments(skeleton, pose, indent, false)
}

/// The assignments of a keyframe: one line for EVERY joint, at rest or not. A key sets only
/// the joints it names and the others interpolate through it, so a key at the rest pose
/// written with only the joints off rest would be `{}` and hold nothing.
#[must_use]
pub fn key_assignments_text(skeleton: &Skeleton, pose: &Pose, indent: &str) -> String {
    assignments(skeleton, pose, indent, true)
}

fn assignments(skeleton: &Skeleton, pose: &Pose, indent: &str, all: bool) -> String {
    let mut out = String::new();
    for id in skeleton.joint_ids() {
        let joint = skeleton.joint(id);
        let coords = pose.coords(skeleton, id);
        let rot = pose.rotation(skeleton, id);
        let name = joint.name();
        match joint.kind() {
            JointKind::Root => {
                if all || coords.iter().any(|&c| c != 0.0) {
                    let p = glam::DVec3::new(
                        coords.first().copied().unwrap_or(0.0),
                        coords.get(1).copied().unwrap_or(0.0),
                        coords.get(2).copied().unwrap_or(0.0),
                    );
                    // `root.position` is where the root is: its rest offset plus the motion.
                    let p = joint.offset() + joint.rest() * p;
                    let _ = writeln!(out, "{indent}{name}.position = {}", vec_text(p));
                }
                if all || rot != DQuat::IDENTITY {
                    let _ = writeln!(out, "{indent}{name}.orientation = {}", quat_text(rot));
                }
            }
            JointKind::Free => {
                if all || rot != DQuat::IDENTITY {
                    let _ = writeln!(out, "{indent}{name} = {}", quat_text(rot));
                }
            }
            kind => {
                if all || coords.iter().any(|&c| c != 0.0) {
                    let _ = writeln!(
                        out,
                        "{indent}{name} = {}",
                        value_list(coords, kind.coord_is_angle())
                    );
                }
            }
        }
    }
    out
}

/// A `pose NAME on SKELETON from rest { ... }` item.
#[must_use]
pub fn pose_text(name: &str, skeleton: &Skeleton, pose: &Pose) -> String {
    format!(
        "pose {name} on {} from rest {{\n{}}}\n",
        skeleton.name(),
        assignments_text(skeleton, pose, "  ")
    )
}

/// An `animation NAME on SKELETON { fps F  interpolate * linear  t: { ... } ... }` item
/// with one key per `(time in seconds, pose)`, each key naming every joint. Linear (slerp for
/// rotations) is how the REPL means its keys: the session bakes its takes from this text.
#[must_use]
pub fn animation_text(name: &str, skeleton: &Skeleton, fps: f64, keys: &[(f64, Pose)]) -> String {
    let mut out = format!(
        "animation {name} on {} {{\n  fps {}\n  interpolate * linear\n",
        skeleton.name(),
        num(fps)
    );
    for (t, pose) in keys {
        let _ = writeln!(
            out,
            "  {}s: {{\n{}  }}",
            num(*t),
            key_assignments_text(skeleton, pose, "    ")
        );
    }
    out.push_str("}\n");
    out
}

/// Source text for a model: its skeletons and named poses (baked animations have no keys to
/// write, so they are listed in a comment).
#[must_use]
pub fn model_text(model: &Model) -> String {
    let mut out = String::new();
    for s in &model.skeletons {
        out.push_str(&skeleton_text(s));
        out.push('\n');
    }
    for p in &model.poses {
        if let Some(s) = model.skeleton(p.skeleton) {
            out.push_str(&pose_text(&p.name, s, &p.pose));
            out.push('\n');
        }
    }
    for a in &model.animations {
        let _ = writeln!(
            out,
            "// animation `{}`: {} baked frames, not written",
            a.name,
            a.frames.len()
        );
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::skeleton::{JointDef, Limit, SkeletonBuilder};
    use glam::DVec3;

    #[test]
    fn angles_round_trip() {
        for v in [
            -45f64.to_radians(),
            0.1234567,
            80f64.to_radians(),
            1e-300,
            -std::f64::consts::PI,
        ] {
            let t = angle_text(v);
            let back = if let Some(d) = t.strip_suffix("deg") {
                d.parse::<f64>().unwrap().to_radians()
            } else {
                t.strip_suffix("rad").unwrap().parse().unwrap()
            };
            assert!((back - v).abs() <= 1e-15 * v.abs().max(1.0), "{v} -> {t}");
        }
        assert_eq!(angle_text(-45f64.to_radians()), "-45deg");
    }

    #[test]
    fn skeleton_and_pose_text() {
        let mut b = SkeletonBuilder::new("arm");
        let root = b.add_root("pelvis", DVec3::Y).unwrap();
        let e = b
            .add_joint(
                root,
                JointDef::new(
                    "elbow",
                    JointKind::Hinge { axis: DVec3::X },
                    DVec3::new(0.0, -0.3, 0.0),
                )
                .with_limits(vec![Some(Limit::new(-150f64.to_radians(), 0.0))]),
            )
            .unwrap();
        b.add_effector(e, "hand", DVec3::new(0.0, -0.25, 0.0))
            .unwrap();
        b.add_joint(
            root,
            JointDef::new("lift", JointKind::translational(&[DVec3::Y]), DVec3::ZERO),
        )
        .unwrap();
        let s = b.build().unwrap();
        assert_eq!(
            skeleton_text(&s),
            "skeleton arm {\n  root pelvis at (0, 1, 0) {\n    joint elbow: hinge(x) at (0, -0.3, 0) limits(-150deg..0deg) {\n      effector hand at (0, -0.25, 0)\n    }\n    joint lift: translational(y) at (0, 0, 0)\n  }\n}\n"
        );
        let mut pose = Pose::rest(&s);
        pose.set_coords(&s, s.find("elbow").unwrap(), &[-45f64.to_radians()])
            .unwrap();
        pose.set_coords(&s, s.find("pelvis").unwrap(), &[0.0, 0.5, 0.0])
            .unwrap();
        assert_eq!(
            pose_text("p", &s, &pose),
            "pose p on arm from rest {\n  pelvis.position = (0, 1.5, 0)\n  elbow = -45deg\n}\n"
        );
    }
}

//! Read-only views of the session: the joint tree (`:joints`), the generalized coordinates
//! (`:coords`) and world transforms (`:fk`). Pure functions from a skeleton and pose to text.

use std::fmt::Write;

use glam::DVec3;

use crate::fk::WorldTransforms;
use crate::math::quat_to_wxyz;
use crate::pose::{Pose, QKind, q_layout};
use crate::skeleton::{JointId, JointKind, PointId, Skeleton};

/// An axis as the language writes it: `x`, `-y`, or `(0.6, 0.8, 0)`.
#[must_use]
pub fn axis_text(a: DVec3) -> String {
    for (v, name) in [(DVec3::X, "x"), (DVec3::Y, "y"), (DVec3::Z, "z")] {
        if a == v {
            return name.into();
        }
        if a == -v {
            return format!("-{name}");
        }
    }
    format!("({}, {}, {})", num(a.x), num(a.y), num(a.z))
}

/// A number in the shortest form that reads back to the same `f64` (Rust's `Display`).
#[must_use]
pub fn num(v: f64) -> String {
    if v == 0.0 { "0".into() } else { format!("{v}") }
}

/// The joint kind with its parameters, as the language writes it: `hinge(x)`,
/// `universal(x, z)`, `gimbal(ZXY)`, `translational(y)`, `free`, `root`.
#[must_use]
pub fn kind_text(kind: &JointKind) -> String {
    match kind {
        JointKind::Root => "root".into(),
        JointKind::Free => "free".into(),
        JointKind::Hinge { axis } => format!("hinge({})", axis_text(*axis)),
        JointKind::Universal { axis1, axis2 } => {
            format!("universal({}, {})", axis_text(*axis1), axis_text(*axis2))
        }
        JointKind::Gimbal { order } => format!("gimbal({})", order.name()),
        JointKind::Translational { axes, count } => format!(
            "translational({})",
            axes.iter()
                .take(*count)
                .map(|a| axis_text(*a))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A coordinate value with its unit for display: degrees for angles, metres for lengths.
#[must_use]
pub fn value_text(v: f64, angle: bool) -> String {
    if angle {
        format!("{:.2}deg", v.to_degrees())
    } else {
        format!("{v:.4}m")
    }
}

/// The `:joints` text: one line per joint in depth-first order, drawn as a tree, with the
/// kind, DOF and limits; effectors listed under their joint.
#[must_use]
pub fn joints_text(skeleton: &Skeleton) -> String {
    // Tree prefixes, computed iteratively: for each joint, whether each ancestor level still
    // has siblings to come.
    let n = skeleton.len();
    let mut is_last = vec![true; n];
    for id in skeleton.joint_ids() {
        let kids = skeleton.children(id);
        for (k, c) in kids.iter().enumerate() {
            if let Some(slot) = is_last.get_mut(c.index()) {
                *slot = k + 1 == kids.len();
            }
        }
    }
    let mut rows: Vec<(String, String, String, String)> = Vec::with_capacity(n);
    for id in skeleton.joint_ids() {
        let joint = skeleton.joint(id);
        let path = skeleton.path_from_root(id);
        let mut prefix = String::new();
        // Levels between the root and the joint: a bar where that ancestor has later siblings.
        for anc in path.iter().skip(1).take(path.len().saturating_sub(2)) {
            prefix.push_str(if is_last[anc.index()] { "   " } else { "│  " });
        }
        if joint.parent().is_some() {
            prefix.push_str(if is_last[id.index()] {
                "└─ "
            } else {
                "├─ "
            });
        }
        let limits: Vec<String> = (0..joint.kind().coord_count())
            .filter_map(|k| {
                joint.limit(k).map(|l| {
                    let angle = joint.kind().coord_is_angle();
                    format!("[{}, {}]", value_text(l.lo, angle), value_text(l.hi, angle))
                })
            })
            .collect();
        rows.push((
            format!("{prefix}{}", joint.name()),
            kind_text(joint.kind()),
            format!("{} DOF", joint.dof()),
            if limits.is_empty() {
                String::new()
            } else {
                format!("limits {}", limits.join(" "))
            },
        ));
        for e in skeleton.effectors().iter().filter(|e| e.joint() == id) {
            let mut p = String::new();
            for anc in path.iter().skip(1) {
                p.push_str(if is_last[anc.index()] { "   " } else { "│  " });
            }
            let o = e.offset();
            rows.push((
                format!("{p}· {}", e.name()),
                "effector".into(),
                String::new(),
                format!("at ({}, {}, {})", num(o.x), num(o.y), num(o.z)),
            ));
        }
    }
    let w0 = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    let w1 = rows.iter().map(|r| r.1.len()).max().unwrap_or(0);
    let mut out = format!(
        "skeleton {}: {}, {}, {} DOF\n",
        skeleton.name(),
        crate::plural::count(skeleton.len(), "joint"),
        crate::plural::count(skeleton.effectors().len(), "effector"),
        skeleton.q_len()
    );
    for (name, kind, dof, limits) in rows {
        let pad = w0 - name.chars().count();
        let line = format!("{name}{:pad$}  {kind:<w1$}  {dof:<5}  {limits}", "");
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// The `:coords` text: every entry of `q` with its index, label, kind and value (angles also in
/// degrees).
#[must_use]
pub fn q_text(skeleton: &Skeleton, pose: &Pose) -> String {
    let q = pose.to_q(skeleton);
    let layout = q_layout(skeleton);
    let w = layout
        .iter()
        .map(|e| e.label.len())
        .max()
        .unwrap_or(5)
        .max(5);
    let mut out = format!(
        "q: {} entries (root position, root rotation vector, then joints depth-first)\n",
        q.len()
    );
    let _ = writeln!(out, "{:>4}  {:<w$}  {:<7}  value", "i", "entry", "kind");
    for (e, v) in layout.iter().zip(&q) {
        let (kind, shown) = match e.kind {
            QKind::Length => ("m", format!("{v:>10.5}")),
            QKind::Angle => ("rad", format!("{v:>10.5}  ({:.2}deg)", v.to_degrees())),
            QKind::RotationVector => ("rotvec", format!("{v:>10.5}")),
        };
        let _ = writeln!(out, "{:>4}  {:<w$}  {kind:<7}  {shown}", e.index, e.label);
    }
    out
}

fn fk_row(name: &str, p: DVec3, r: [f64; 4], w: usize) -> String {
    format!(
        "{name:<w$}  ({:>8.4}, {:>8.4}, {:>8.4})  ({:>7.4}, {:>7.4}, {:>7.4}, {:>7.4})\n",
        p.x, p.y, p.z, r[0], r[1], r[2], r[3]
    )
}

/// The `:fk` text for every joint and effector, or for `only` one point.
#[must_use]
pub fn fk_text(skeleton: &Skeleton, pose: &Pose, only: Option<PointId>) -> String {
    let world = WorldTransforms::compute(skeleton, pose);
    let points: Vec<PointId> = match only {
        Some(p) => vec![p],
        None => skeleton
            .joint_ids()
            .map(PointId::Joint)
            .chain(
                (0..skeleton.effectors().len())
                    .filter_map(|i| skeleton.effector_id(i).map(PointId::Effector)),
            )
            .collect(),
    };
    let w = points
        .iter()
        .map(|&p| skeleton.point_name(p).len())
        .max()
        .unwrap_or(5)
        .max(5);
    let mut out = format!(
        "{:<w$}  {:<32}  rotation (w, x, y, z)\n",
        "point", "world position (m)"
    );
    for p in points {
        out.push_str(&fk_row(
            skeleton.point_name(p),
            world.position(p),
            quat_to_wxyz(world.rotation(p)),
            w,
        ));
    }
    out
}

/// The names of the joint's coordinates, as `:set` help shows them (`(a1, a2)` for a
/// universal joint, say).
#[must_use]
pub fn value_shape(skeleton: &Skeleton, joint: JointId) -> &'static str {
    match skeleton.joint(joint).kind() {
        JointKind::Root => "a position (x, y, z) or a rotation",
        JointKind::Free => {
            "a rotation: quat(w, x, y, z), rot(axis, angle) or euler(ORDER, a, b, c)"
        }
        JointKind::Hinge { .. } => "one angle, e.g. -45deg",
        JointKind::Universal { .. } => "two angles (a1, a2)",
        JointKind::Gimbal { .. } => "three angles (a, b, c) or euler(ORDER, a, b, c)",
        JointKind::Translational { .. } => "one length per axis",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::EulerOrder;
    use crate::skeleton::{JointDef, Limit, SkeletonBuilder};

    fn rig() -> Skeleton {
        let mut b = SkeletonBuilder::new("arm");
        let root = b.add_root("pelvis", DVec3::Y).unwrap();
        let spine = b
            .add_joint(
                root,
                JointDef::new(
                    "spine",
                    JointKind::Gimbal {
                        order: EulerOrder::ZXY,
                    },
                    DVec3::Y * 0.1,
                ),
            )
            .unwrap();
        let elbow = b
            .add_joint(
                spine,
                JointDef::new(
                    "elbow",
                    JointKind::Hinge { axis: DVec3::X },
                    DVec3::NEG_Y * 0.3,
                )
                .with_limits(vec![Some(Limit::new(-150f64.to_radians(), 0.0))]),
            )
            .unwrap();
        b.add_effector(elbow, "hand", DVec3::NEG_Y * 0.25).unwrap();
        b.add_joint(
            root,
            JointDef::new("lift", JointKind::translational(&[DVec3::Y]), DVec3::ZERO)
                .with_limits(vec![Some(Limit::new(0.0, 0.1))]),
        )
        .unwrap();
        b.build().unwrap()
    }

    #[test]
    fn joint_tree() {
        let text = joints_text(&rig());
        let expected = "\
skeleton arm: 4 joints, 1 effector, 11 DOF
pelvis        root              6 DOF
├─ spine      gimbal(ZXY)       3 DOF
│  └─ elbow   hinge(x)          1 DOF  limits [-150.00deg, 0.00deg]
│     · hand  effector                 at (0, -0.25, 0)
└─ lift       translational(y)  1 DOF  limits [0.0000m, 0.1000m]
";
        assert_eq!(text, expected);
    }

    #[test]
    fn q_and_fk() {
        let s = rig();
        let mut pose = Pose::rest(&s);
        pose.set_coords(&s, s.find("elbow").unwrap(), &[-0.5])
            .unwrap();
        let q = q_text(&s, &pose);
        assert!(q.contains("elbow.angle"), "{q}");
        assert!(q.contains("-0.50000  (-28.65deg)"), "{q}");
        assert_eq!(q.lines().count(), 2 + s.q_len());
        let fk = fk_text(&s, &pose, Some(s.find_point("pelvis").unwrap()));
        assert!(
            fk.contains(
                "pelvis  (  0.0000,   1.0000,   0.0000)  ( 1.0000,  0.0000,  0.0000,  0.0000)"
            ),
            "{fk}"
        );
        let all = fk_text(&s, &pose, None);
        assert_eq!(all.lines().count(), 1 + s.len() + 1);
    }
}

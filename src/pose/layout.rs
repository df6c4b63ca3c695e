//! The layout table of the generalized coordinates `q`.

use crate::math::euler::unit_axis;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// What one entry of `q` measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QKind {
    /// A length in metres (root position, translational joints).
    Length,
    /// An angle in radians (hinge, universal, gimbal).
    Angle,
    /// A component of a rotation vector in radians (root orientation, free joints).
    RotationVector,
}

/// One entry of `q`: its index, joint, kind and a readable label such as `elbow.angle`.
#[derive(Debug, Clone, PartialEq)]
pub struct QEntry {
    /// Index in `q`.
    pub index: usize,
    /// The joint the entry belongs to.
    pub joint: JointId,
    /// What it measures.
    pub kind: QKind,
    /// `joint.component`: `pelvis.tx`, `pelvis.rx`, `elbow.angle`, `wrist.a1`, `spine.rz`,
    /// `lift.t1`, `shoulder.rx`.
    pub label: String,
}

/// The layout of `q` for `skeleton`, one entry per DOF in order.
#[must_use]
pub fn q_layout(skeleton: &Skeleton) -> Vec<QEntry> {
    const XYZ: [&str; 3] = ["x", "y", "z"];
    let mut out = Vec::with_capacity(skeleton.q_len());
    for id in skeleton.joint_ids() {
        let joint = skeleton.joint(id);
        let name = joint.name();
        let mut push = |kind: QKind, comp: String| {
            out.push(QEntry {
                index: out.len(),
                joint: id,
                kind,
                label: format!("{name}.{comp}"),
            });
        };
        match joint.kind() {
            JointKind::Root => {
                for a in XYZ {
                    push(QKind::Length, format!("t{a}"));
                }
                for a in XYZ {
                    push(QKind::RotationVector, format!("r{a}"));
                }
            }
            JointKind::Free => {
                for a in XYZ {
                    push(QKind::RotationVector, format!("r{a}"));
                }
            }
            JointKind::Translational { axes, count } => {
                for (i, axis) in axes.iter().take(*count).enumerate() {
                    let principal = (0..3).find(|&k| unit_axis(k) == *axis);
                    push(
                        QKind::Length,
                        principal.map_or(format!("t{}", i + 1), |k| format!("t{}", XYZ[k])),
                    );
                }
            }
            JointKind::Hinge { .. } => push(QKind::Angle, "angle".into()),
            JointKind::Universal { .. } => {
                push(QKind::Angle, "a1".into());
                push(QKind::Angle, "a2".into());
            }
            JointKind::Gimbal { order } => {
                for k in order.axes() {
                    push(QKind::Angle, format!("r{}", XYZ[k]));
                }
            }
        }
    }
    out
}

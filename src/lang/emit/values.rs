//! Joint values as `joint = value` lines: coordinates with their units (angles, metres),
//! a free joint's quaternion, and the root's `.position` / `.orientation` (world space, as
//! the evaluator reads them: `lang/eval/mod.rs`).

use super::number::Numbers;
use super::skeleton::ident;
use crate::lang::ast::{Assignment, PoseBody, Span};
use crate::lang::check::program::{Assigned, JointKindDef, JointValue, SkeletonDef};

/// The `{ ... }` of a pose or key: one line per assigned value, in order.
pub(super) fn body(
    values: &[Assigned],
    def: &SkeletonDef,
    joints: &[String],
    nums: &mut Numbers,
    span: Span,
) -> PoseBody {
    // Sized up front: collected from a filter, the list grew by doubling (a key of
    // 100,000 joints moved its values 17 times).
    let mut assignments = Vec::with_capacity(values.len());
    assignments.extend(values.iter().filter_map(|a| {
        let name = joints.get(a.joint)?;
        let angles = def
            .joints
            .get(a.joint)
            .is_some_and(|j| !matches!(j.kind, JointKindDef::Translational(_)));
        let (field, value) = match &a.value {
            JointValue::Coords(c) => (None, nums.coords(c, angles)),
            JointValue::Rotation(q) => (None, nums.quat(*q)),
            JointValue::RootPosition(p) => (Some("position"), nums.vec3(*p)),
            JointValue::RootOrientation(q) => (Some("orientation"), nums.quat(*q)),
        };
        Some(Assignment {
            joint: ident(name),
            field: field.map(ident),
            value,
            span: Span::default(),
        })
    }));
    PoseBody { assignments, span }
}

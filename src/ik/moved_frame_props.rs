//! The IK forward pass's principal-axis path ([`moved_frame`]) against its general formulas
//! ([`general_moved_frame`]): the same frame and the same DOF axes, within 1e-12, for
//! hinges, universal and gimbal joints about principal axes, any angles and any frame.

use proptest::prelude::*;

use super::*;
use crate::math::euler::EulerOrder;

/// A movable chain joint of `kind` whose DOF start at 0.
fn joint(kind: JointKind) -> ChainJoint {
    ChainJoint {
        id: JointId::ROOT,
        parent: None,
        pre: DAffine3::IDENTITY,
        pre_is_translation: true,
        kind,
        movable: true,
        dof_start: 0,
        coord_start: 0,
        rot_slot: None,
        work_rot: None,
        fixed_local: DAffine3::IDENTITY,
        motion: StepMotion::of(&kind),
        swing_twist: None,
    }
}

/// The frame and the `(axis, origin, rotational)` of each of 3 DOF.
type Moved = (DAffine3, [(DVec3, DVec3, bool); 3]);

/// [`moved_frame`] (or, with `general`, [`general_moved_frame`]) of `j` at `x`.
fn run(general: bool, j: &ChainJoint, frame: DAffine3, x: &[f64]) -> Moved {
    let mut axes = [(DVec3::ZERO, DVec3::ZERO, false); 3];
    let mut set = |d: usize, a: DVec3, o: DVec3, r: bool| axes[d] = (a, o, r);
    let w = if general {
        general_moved_frame(j, frame, (x, &[]), &mut set)
    } else {
        moved_frame(j, frame, x, &[], &mut set)
    };
    (w, axes)
}

fn principal_kinds() -> Vec<JointKind> {
    let e = [DVec3::X, DVec3::Y, DVec3::Z];
    let mut kinds: Vec<JointKind> = e.iter().map(|&axis| JointKind::Hinge { axis }).collect();
    for a in e {
        for b in e {
            if a != b {
                kinds.push(JointKind::Universal { axis1: a, axis2: b });
            }
        }
    }
    kinds.extend(
        EulerOrder::ALL
            .iter()
            .map(|&order| JointKind::Gimbal { order }),
    );
    kinds
}

#[test]
fn principal_kinds_take_the_principal_path() {
    for kind in principal_kinds() {
        assert!(
            matches!(
                StepMotion::of(&kind),
                StepMotion::RotX
                    | StepMotion::RotY
                    | StepMotion::RotZ
                    | StepMotion::Principal2(..)
                    | StepMotion::Euler(_)
            ),
            "{kind:?}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]
    #[test]
    fn principal_path_equals_the_general_formulas(
        axis in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
        turn in -3.2f64..3.2,
        t in (-2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0),
        x in prop::array::uniform3(-7.0f64..7.0),
    ) {
        let a = DVec3::new(axis.0, axis.1, axis.2 + 1.5).normalize();
        let frame = DAffine3::from_rotation_translation(
            DQuat::from_axis_angle(a, turn),
            DVec3::new(t.0, t.1, t.2),
        );
        for kind in principal_kinds() {
            let j = joint(kind);
            let (w1, axes1) = run(false, &j, frame, &x);
            let (w2, axes2) = run(true, &j, frame, &x);
            prop_assert!(w1.abs_diff_eq(w2, 1e-12), "{kind:?}: {w1:?} vs {w2:?}");
            for d in 0..3 {
                prop_assert!(axes1[d].0.abs_diff_eq(axes2[d].0, 1e-12), "{kind:?} axis {d}");
                prop_assert!(axes1[d].1.abs_diff_eq(axes2[d].1, 1e-12), "{kind:?} origin {d}");
                prop_assert_eq!(axes1[d].2, axes2[d].2);
            }
        }
    }
}

//! Swing-twist limits in the language: `swing: ANGLE` (a circular cone) or
//! `swing: (ABOUT_X, ABOUT_Z)` (an elliptical one) and `twist: LO..HI` reach the core, a pose
//! outside them is warned about and moved inside, and a solve ends inside them.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use kinema::lang::eval_source;

const ARM: &str = "skeleton arm {
  root base at (0, 1, 0) {
    joint shoulder: free at (0, 0, 0) limits(swing: (40deg, 20deg), twist: -10deg..15deg) {
      joint elbow: hinge(x) at (0, -0.3, 0) limits(-150deg..0deg) {
        effector hand at (0, -0.25, 0)
      }
    }
  }
}
";

#[test]
fn an_elliptical_cone_and_a_twist_reach_the_core() {
    let (model, warnings) = eval_source("arm.kin", ARM).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let s = &model.skeletons[0];
    let st = s.joint(s.find("shoulder").unwrap()).swing_twist().unwrap();
    let d = f64::to_radians;
    let (ax, az) = st.swing.unwrap();
    assert!((ax - d(40.0)).abs() < 1e-12 && (az - d(20.0)).abs() < 1e-12);
    let t = st.twist.unwrap();
    assert!((t.lo - d(-10.0)).abs() < 1e-12 && (t.hi - d(15.0)).abs() < 1e-12);
}

#[test]
fn a_pose_outside_the_cone_warns_and_is_moved_inside() {
    let src = format!(
        "{ARM}pose wide on arm from rest {{\n  shoulder = rot(z, 35deg)\n}}\npose ok on arm from rest {{\n  shoulder = rot(x, 35deg)\n}}\n"
    );
    let (model, warnings) = eval_source("arm.kin", &src).unwrap();
    // About z the cone is 20deg wide: 35deg is out; about x it is 40deg: 35deg is in.
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let text = kinema::lang::render_diagnostics(&warnings);
    assert!(text.contains("shoulder swing"), "{text}");
    assert!(!text.contains("not enforced"), "{text}");
    let s = &model.skeletons[0];
    for name in ["wide", "ok"] {
        let pose = &model.find_pose(name).unwrap().pose;
        assert!(pose.limit_violations(s, 1e-9).is_empty(), "{name}");
    }
}

#[test]
fn a_solve_ends_inside_the_limits() {
    // Straight out to the side: far outside the 20deg cone about z.
    let src =
        format!("{ARM}solve side from rest on arm using dls {{\n  ik hand -> (0.5, 1, 0)\n}}\n");
    let (model, _) = eval_source("arm.kin", &src).unwrap();
    let s = &model.skeletons[0];
    let pose = &model.find_pose("side").unwrap().pose;
    assert!(pose.limit_violations(s, 1e-9).is_empty());
}

#[test]
fn a_swing_of_three_angles_is_an_error() {
    let src = ARM.replace("swing: (40deg, 20deg)", "swing: (40deg, 20deg, 10deg)");
    let err = eval_source("arm.kin", &src).unwrap_err();
    let text = err.render(100);
    assert!(text.contains("one half-angle or two"), "{text}");
    let src = ARM.replace("twist: -10deg..15deg", "twist: -200deg..15deg");
    let text = eval_source("arm.kin", &src).unwrap_err().render(100);
    assert!(text.contains("-180deg..180deg"), "{text}");
}

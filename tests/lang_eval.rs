//! The evaluator against hand-computed forward kinematics, and every script in
//! `scripts/` checks without errors (and evaluates, where it needs no IK or animation); keys
//! clamped to the limits as poses are, and the poses and frames only evaluating finds past
//! what the files hold refused at their item.
#![allow(clippy::unwrap_used)]

use glam::{DQuat, DVec3};
use kinema::fk::WorldTransforms;
use kinema::lang::load_file;

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-12
}

/// `L = T(offset) R(rest) M(q)`, composed by hand for pose `reach` of `scripts/arm.kin`.
#[test]
fn arm_reach_matches_hand_computed_fk() -> Result<(), Box<dyn std::error::Error>> {
    let (model, warnings) =
        load_file(std::path::Path::new("scripts/arm.kin")).map_err(|e| e.render(100))?;
    assert!(warnings.is_empty(), "{warnings:?}");
    let sk = model.find_skeleton("arm").ok_or("no skeleton")?;
    let skeleton = model.skeleton(sk).ok_or("no skeleton")?;
    let reach = model.find_pose("reach").ok_or("no pose")?;
    let world = WorldTransforms::compute(skeleton, &reach.pose);

    let d = f64::to_radians;
    let step = |w: (DQuat, DVec3), offset: DVec3, r: DQuat| (w.0 * r, w.1 + w.0 * offset);
    let root = (DQuat::IDENTITY, DVec3::new(0.0, 1.0, 0.0));
    // spine: gimbal(ZXY) = (5deg, 0deg, 10deg): R = Ry(c) Rx(b) Rz(a).
    let spine_r = DQuat::from_rotation_y(d(10.0))
        * DQuat::from_rotation_x(0.0)
        * DQuat::from_rotation_z(d(5.0));
    let spine = step(root, DVec3::new(0.0, 0.1, 0.0), spine_r);
    // shoulder: free = euler(XYZ, 0, 0, 80deg) = Rz(80deg).
    let shoulder = step(
        spine,
        DVec3::new(0.2, 0.4, 0.0),
        DQuat::from_rotation_z(d(80.0)),
    );
    let elbow = step(
        shoulder,
        DVec3::new(0.0, -0.30, 0.0),
        DQuat::from_rotation_x(d(-45.0)),
    );
    // wrist: universal(x, z) = (10deg, 0deg): R(x, 10deg) R(z, 0).
    let wrist = step(
        elbow,
        DVec3::new(0.0, -0.25, 0.0),
        DQuat::from_rotation_x(d(10.0)),
    );
    let hand = wrist.1 + wrist.0 * DVec3::new(0.0, -0.08, 0.0);
    // lift: translational(y) = 5cm.
    let lift = DVec3::new(0.0, 1.05, 0.0);

    let pos = |name: &str| -> Result<DVec3, Box<dyn std::error::Error>> {
        Ok(world.position(skeleton.find_point(name).map_err(|e| e.to_string())?))
    };
    assert!(close(pos("spine")?, spine.1));
    assert!(close(pos("shoulder")?, shoulder.1));
    assert!(close(pos("elbow")?, elbow.1));
    assert!(close(pos("wrist")?, wrist.1));
    assert!(
        close(pos("hand")?, hand),
        "hand {} vs {}",
        pos("hand")?,
        hand
    );
    assert!(close(pos("lift")?, lift));
    let wrist_rot = world.rotation(skeleton.find_point("wrist").map_err(|e| e.to_string())?);
    assert!((wrist_rot.dot(wrist.0).abs() - 1.0).abs() < 1e-12);

    // `wave_up` starts from `reach` and moves the root: world position as written.
    let wave = model.find_pose("wave_up").ok_or("no pose")?;
    let w2 = WorldTransforms::compute(skeleton, &wave.pose);
    assert!(close(
        w2.position(skeleton.find_point("pelvis").map_err(|e| e.to_string())?),
        DVec3::new(0.0, 1.02, 0.0)
    ));
    Ok(())
}

#[test]
fn every_script_checks() -> Result<(), Box<dyn std::error::Error>> {
    for entry in std::fs::read_dir("scripts")? {
        let path = entry?.path();
        if path.extension().is_none_or(|x| x != "kin") {
            continue;
        }
        let (_, warnings) =
            kinema::lang::check_file_with(&path, &kinema::script::ScriptLoader::default())
                .map_err(|e| format!("{}:\n{}", path.display(), e.render(100)))?;
        let codes: Vec<String> = warnings
            .iter()
            .map(kinema::lang::Diagnostic::code)
            .collect();
        if path.ends_with("gimbal_lock.kin") {
            assert!(
                codes.iter().filter(|c| *c == "kinema::gimbal_lock").count() >= 2,
                "{codes:?}"
            );
        } else {
            assert!(
                warnings.is_empty(),
                "{}: {}",
                path.display(),
                kinema::lang::render_diagnostics(&warnings)
            );
        }
    }
    Ok(())
}

#[test]
fn humanoid_has_real_proportions() -> Result<(), Box<dyn std::error::Error>> {
    let (model, _) =
        load_file(std::path::Path::new("scripts/humanoid.kin")).map_err(|e| e.render(100))?;
    let sk = model
        .skeleton(model.find_skeleton("human").ok_or("no human")?)
        .ok_or("no human")?;
    assert!(sk.len() >= 20, "{} joints", sk.len());
    let rest = kinema::pose::Pose::rest(sk);
    let w = WorldTransforms::compute(sk, &rest);
    let p = |n: &str| -> Result<DVec3, Box<dyn std::error::Error>> {
        Ok(w.position(sk.find_point(n).map_err(|e| e.to_string())?))
    };
    let height = p("head_top")?.y - p("l_sole")?.y;
    assert!((1.6..1.9).contains(&height), "height {height}");
    assert!(
        p("l_hand")?.x > 0.0,
        "the character's left is +X when it faces +Z"
    );
    assert!(
        p("l_toe_tip")?.z > p("l_sole")?.z,
        "toes point forward (+Z)"
    );
    Ok(())
}

/// A one-slide rig, its slide limited to ±0.1 m.
const SLIDE: &str = "skeleton w {\n  root r {\n    joint s: translational(y) at (0, 1, 0) \
                     limits(-0.1..0.1) {\n      effector e at (0, 0.1, 0)\n    }\n  }\n}\n";

/// The slide's coordinate in each frame of the model's first animation.
fn slides(model: &kinema::model::Model) -> Vec<f64> {
    let sk = &model.skeletons[0];
    let id = sk.find("s").unwrap();
    model.animations[0]
        .frames
        .iter()
        .map(|p| p.coords(sk, id)[0])
        .collect()
}

#[test]
fn keys_outside_the_limits_are_clamped_as_poses_are() {
    // The checker warns "the evaluator clamps it to the limit"; a pose's values were
    // clamped, a key's were not (the frame at 0 s slid 5 m on a ±0.1 m slide).
    let src =
        format!("{SLIDE}animation m on w {{\n  fps 2\n  0s: {{ s = 5 }}\n  1s: {{ s = 0 }}\n}}\n");
    let (model, warnings) = kinema::lang::eval_source("clamp.kin", &src).unwrap();
    assert!(warnings.iter().any(|w| w.code() == "kinema::limit"));
    let s = slides(&model);
    assert_eq!(s.first().copied(), Some(0.1), "{s:?}");
    assert!(s.iter().all(|x| x.abs() <= 0.1), "{s:?}");
}

#[test]
fn a_frame_that_interpolation_takes_past_what_files_hold_is_an_eval_error() {
    // Each key fits; the ease's handles overshoot 1e308-fold, past the f32 that a glTF
    // channel holds. `check` passed it, `eval` printed it and `run -o out.glb`
    // refused it; now the evaluation refuses it at the animation, with the frame's time.
    let src = "skeleton w {\n  root r {\n    joint s: translational(y) {\n      effector e at \
               (0, 1, 0)\n    }\n  }\n}\nanimation m on w {\n  0s: { s = 0 }\n  1s: { s = 1 } \
               ease cubic-bezier(0.5, 1e308, 0.5, 1e308)\n}\n";
    assert!(kinema::lang::check_source("ease.kin", src).is_ok());
    let e = kinema::lang::eval_source("ease.kin", src).unwrap_err();
    let text = kinema::lang::render_diagnostics(&e.items);
    assert!(e.codes().contains(&"kinema::eval".to_owned()), "{text}");
    assert!(
        text.contains("animation `m` samples a frame the files cannot hold: at 0.0333"),
        "{text}"
    );
    assert!(text.contains("joint `s`"), "{text}");
    assert!(
        text.contains("ease.kin:8:11"),
        "at the animation's name: {text}"
    );
}

/// A backend whose solves slide every joint 1e39 m (what no file holds), baking as the core.
struct FarSolver;

impl kinema::lang::eval::backend::Backend for FarSolver {
    fn solve(
        &self,
        req: &kinema::lang::eval::backend::SolveRequest<'_>,
    ) -> Result<(kinema::pose::Pose, kinema::model::SolveSummary), String> {
        let mut pose = req.start.clone();
        let id = req.skeleton.find("s").map_err(|e| e.to_string())?;
        pose.set_coords(req.skeleton, id, &[1e39])
            .map_err(|e| e.to_string())?;
        let summary = kinema::model::SolveSummary {
            method: "far".into(),
            converged: false,
            iterations: 1,
            position_error: 1e39,
            orientation_error: 0.0,
            stop_reason: "unreachable".into(),
            balance: None,
        };
        Ok((pose, summary))
    }

    fn bake(
        &self,
        req: &kinema::lang::eval::backend::BakeRequest<'_>,
    ) -> Result<kinema::model::BakedAnimation, String> {
        kinema::lang::eval::backend::CoreBackend::default().bake(req)
    }
}

#[test]
fn a_solve_that_ends_past_what_files_hold_is_an_eval_error() {
    // Only solving tells where a solve ends: the evaluator checks its pose, at the solve.
    let src = "skeleton w {\n  root r {\n    joint s: translational(y) {\n      effector e at \
               (0, 1, 0)\n    }\n  }\n}\nsolve x from rest on w {\n  ik e -> (0, 1e39, 0)\n}\n";
    let e =
        kinema::lang::eval_source_with("far.kin", src, &kinema::lang::source::FsLoader, &FarSolver)
            .unwrap_err();
    let text = kinema::lang::render_diagnostics(&e.items);
    assert!(
        text.contains("solve `x` ends in a pose the files cannot hold: joint `s`: its translation"),
        "{text}"
    );
    assert!(text.contains("far.kin:8:7"), "at the solve's name: {text}");
}

#[test]
fn an_axis_whose_length_squared_overflows_is_normalised_as_the_core_needs() {
    // `(0, 1e308, 1)` is a direction; its squared length is not finite, and the checker made
    // it the zero axis, which the core refused (`axis 2 has zero length`) after `check` had
    // passed it.
    let src = "skeleton w {\n  root r {\n    joint a: translational(x, (0, 1e308, 1)) at (0, 1, \
               0) {\n      effector e at (0, 1, 0)\n    }\n  }\n}\npose p on w { a = (1cm, 2cm) \
               }\n";
    let (model, _) = kinema::lang::eval_source("axis.kin", src).unwrap();
    let sk = &model.skeletons[0];
    let e = sk.find_point("e").unwrap();
    let p = model.find_pose("p").unwrap();
    let at = WorldTransforms::compute(sk, &p.pose).position(e);
    assert!((at - DVec3::new(0.01, 2.02, 0.0)).length() < 1e-12, "{at}");
}

//! The evaluator against hand-computed forward kinematics, and every script in
//! `scripts/` checks without errors (and evaluates, where it needs no IK or animation).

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

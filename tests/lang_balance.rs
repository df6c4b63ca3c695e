//! `mass`, `balance over` and `priority` in the language, end to end: the checked masses
//! give the centre of mass measured here (independently of the solver's report), the
//! shipped `scripts/reach_balance.kin` keeps its feet and its balance, priorities order
//! conflicting goals, and the emitter writes masses, balance and priorities back.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

mod lang_common;

use glam::{DQuat, DVec3};
use kinema::fk::WorldTransforms;
use kinema::ik::balance::{MassModel, support};
use kinema::lang::check::program::{Program, SupportDef};
use kinema::lang::emit::{EmitOptions, script};
use kinema::model::Model;
use kinema::script::ScriptLoader;
use kinema::skeleton::PointId;

fn load(path: &Path) -> (Program, Model) {
    let loader = ScriptLoader::default();
    let (program, _) = kinema::lang::check_file_with(path, &loader)
        .map_err(|d| kinema::lang::render_diagnostics(&d.items))
        .unwrap();
    let (model, _) = kinema::lang::load_file_with(path, None, &loader)
        .map_err(|d| kinema::lang::render_diagnostics(&d.items))
        .unwrap();
    (program, model)
}

fn eval(src: &str) -> (Program, Model) {
    lang_common::check_and_eval("t.kin", src)
}

/// The mass model of program skeleton `si` on the model's skeleton, from the `mass`
/// attributes as checked.
fn masses(program: &Program, model: &Model, si: usize) -> MassModel {
    let sdef = &program.skeletons[si];
    let sk = &model.skeletons[si];
    let segments: Vec<_> = sdef
        .joints
        .iter()
        .filter_map(|j| {
            let (kg, com) = j.mass?;
            Some((sk.find(&j.name).unwrap(), kg, com))
        })
        .collect();
    MassModel::new(sk, &segments).unwrap()
}

#[test]
fn reach_balance_keeps_the_feet_and_the_centre_of_mass_over_them() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/reach_balance.kin");
    let (program, model) = load(&path);
    let sk = &model.skeletons[0];
    let reach = model.find_pose("reach").unwrap();
    let stand = model.find_pose("stand").unwrap();
    let world = WorldTransforms::compute(sk, &reach.pose);
    let rest = WorldTransforms::compute(sk, &stand.pose);
    // The feet are where the script pins them, flat.
    for (name, at) in [
        ("l_sole", DVec3::new(0.09, -0.04, 0.04)),
        ("r_sole", DVec3::new(-0.09, -0.04, 0.04)),
    ] {
        let p = sk.find_point(name).unwrap();
        let err = (world.position(p) - at).length();
        assert!(err < 1e-4, "{name} moved {err} m");
        let q = DQuat::from_affine3(&world.point(p));
        assert!(q.angle_between(DQuat::IDENTITY) < 1e-3, "{name} turned");
    }
    // The centre of mass projects inside the support polygon of the soles and toe tips.
    let solve = program.poses.iter().find(|p| p.name == "reach").unwrap();
    let balance = solve.solve.as_ref().unwrap().balance.as_ref().unwrap();
    let SupportDef::Points(points) = &balance.support else {
        panic!("a polygon")
    };
    let ground: Vec<_> = points
        .iter()
        .map(|&i| {
            let name = &program.skeletons[0].joints[i].name;
            support::ground(world.position(sk.find_point(name).unwrap()))
        })
        .collect();
    let hull = support::convex_hull(&ground);
    assert_eq!(hull.len(), 4, "soles and toe tips make a quadrilateral");
    let m = masses(&program, &model, 0);
    assert!(
        (m.total() - 73.0).abs() < 1e-9,
        "de Leva's fractions sum to 73 kg"
    );
    let com = m.com(&world);
    let d = support::distance(&hull, support::ground(com));
    assert!(d <= 1e-4, "the CoM is {d} m outside the support polygon");
    // The hand reached, or the report says it did not.
    let hand = world.position(sk.find_point("r_hand").unwrap());
    let target = DVec3::new(-0.15, 1.1, 0.7);
    let summary = reach.solve.as_ref().unwrap();
    assert_eq!(summary.method, "priority");
    if summary.converged {
        assert!((hand - target).length() < 1e-4, "hand at {hand}");
    } else {
        assert!(summary.position_error > 1e-5);
    }
    // It is a reach: the hand went far forward from where it hung.
    let hung = rest.position(sk.find_point("r_hand").unwrap());
    assert!(hand.z - hung.z > 0.5, "from {hung} to {hand}");
    // The report's balance is the one measured here.
    let b = summary.balance.as_ref().unwrap();
    assert_eq!(b.support_world.len(), 4, "the four support points");
    assert!((b.com - com).length() < 1e-9);
    assert!(b.met && b.distance <= 1e-4);
}

const LEGS: &str = "skeleton legs {
  root hips at (0, 0.95, 0) mass 8kg {
    joint l_hip: free at (0.09, -0.05, 0) mass 10kg {
      joint l_knee: hinge(x) at (0, -0.43, 0) limits(0deg..150deg) mass 3000g com at (0, -0.2, 0) {
        effector l_sole at (0, -0.43, 0.04)
      }
    }
    joint r_hip: free at (-0.09, -0.05, 0) mass 10kg {
      joint r_knee: hinge(x) at (0, -0.43, 0) limits(0deg..150deg) mass 3kg {
        effector r_sole at (0, -0.43, 0.04)
      }
    }
  }
}
";

#[test]
fn masses_are_checked_in_kilograms_with_their_centres() {
    let (program, _) = eval(LEGS);
    let sdef = &program.skeletons[0];
    let knee = &sdef.joints[sdef.find("l_knee").unwrap()];
    assert_eq!(knee.mass, Some((3.0, Some(DVec3::new(0.0, -0.2, 0.0)))));
    let hip = &sdef.joints[sdef.find("r_hip").unwrap()];
    assert_eq!(hip.mass, Some((10.0, None)));
    let sole = &sdef.joints[sdef.find("l_sole").unwrap()];
    assert_eq!(sole.mass, None);
}

#[test]
fn balance_over_a_point_moves_the_centre_of_mass_above_it() {
    // Hips free to move: the root moves for balance; the feet stay.
    let src = format!(
        "{LEGS}
solve shift from rest on legs {{
  ik l_sole -> (0.09, 0.04, 0.04)
  ik r_sole -> (-0.09, 0.04, 0.04)
  balance over (0.05, 0, 0.06) tolerance 0.5mm
}}
"
    );
    let (program, model) = eval(&src);
    let sk = &model.skeletons[0];
    let pose = &model.find_pose("shift").unwrap().pose;
    let world = WorldTransforms::compute(sk, pose);
    let com = masses(&program, &model, 0).com(&world);
    let off = (support::ground(com) - support::ground(DVec3::new(0.05, 0.0, 0.06))).length();
    assert!(off <= 5e-4, "the CoM is {off} m from the point");
    for (name, at) in [
        ("l_sole", DVec3::new(0.09, 0.04, 0.04)),
        ("r_sole", DVec3::new(-0.09, 0.04, 0.04)),
    ] {
        let p = world.position(PointId::Effector(sk.find_effector(name).unwrap()));
        assert!((p - at).length() < 1e-4, "{name} at {p}");
    }
}

/// Two goals that cannot both be met: the one of the smaller level is met, the other is as
/// close as the first leaves it; at one level both give way.
#[test]
fn a_higher_priority_goal_wins_a_conflict() {
    let arm = "skeleton arm {
  root base at (0, 0, 0) {
    joint shoulder: hinge(z) at (0, 0, 0) {
      joint elbow: hinge(z) at (1, 0, 0) {
        effector tip at (1, 0, 0)
        effector mid at (0, 0, 0)
      }
    }
  }
}
";
    let run = |opts: &str| {
        let src = format!(
            "{arm}solve s from rest on arm {{
  ik mid -> (0, 1, 0) {opts}
  ik tip -> (2, 0, 0)
}}
"
        );
        let (_, model) = eval(&src);
        let sk = &model.skeletons[0];
        let w = WorldTransforms::compute(sk, &model.find_pose("s").unwrap().pose);
        let err = |name: &str, at: DVec3| {
            (w.position(PointId::Effector(sk.find_effector(name).unwrap())) - at).length()
        };
        (err("mid", DVec3::Y), err("tip", DVec3::X * 2.0))
    };
    // `mid` at priority 0 with `tip` pushed down to 1.
    let src_pri = |mid: u32, tip: u32| {
        format!(
            "{arm}solve s from rest on arm {{
  ik mid -> (0, 1, 0) priority {mid}
  ik tip -> (2, 0, 0) priority {tip}
}}
"
        )
    };
    let (_, model) = eval(&src_pri(0, 1));
    let sk = &model.skeletons[0];
    let w = WorldTransforms::compute(sk, &model.find_pose("s").unwrap().pose);
    let mid = w.position(PointId::Effector(sk.find_effector("mid").unwrap()));
    assert!((mid - DVec3::Y).length() < 1e-4, "mid at {mid}");
    let summary = model.find_pose("s").unwrap().solve.clone().unwrap();
    assert!(!summary.converged, "tip cannot be met as well");
    // The other way round: tip met (the arm straight along x).
    let (_, model) = eval(&src_pri(1, 0));
    let sk = &model.skeletons[0];
    let w = WorldTransforms::compute(sk, &model.find_pose("s").unwrap().pose);
    let tip = w.position(PointId::Effector(sk.find_effector("tip").unwrap()));
    assert!((tip - DVec3::X * 2.0).length() < 1e-4, "tip at {tip}");
    // One level: neither is met.
    let (mid_err, tip_err) = run("priority 0");
    assert!(mid_err > 1e-3 && tip_err > 1e-3, "{mid_err} {tip_err}");
}

#[test]
fn the_emitter_writes_masses_balance_and_priorities_back() {
    let src = format!(
        "{LEGS}
solve shift from rest on legs {{
  ik l_sole -> (0.09, 0.04, 0.04) priority 1
  balance over l_sole, r_sole weight 2 tolerance 1mm priority 0
}}
"
    );
    let (program, model) = eval(&src);
    let text = script(&program, &EmitOptions::default()).unwrap();
    for word in [
        "mass 8kg",
        "mass 3kg com at (0, -0.2, 0)",
        "balance over l_sole, r_sole weight 2 tolerance 0.001",
        "priority 1",
    ] {
        assert!(text.contains(word), "`{word}` missing:\n{text}");
    }
    let (again, again_model) = eval(&text);
    assert_eq!(
        again.skeletons[0].joints.len(),
        program.skeletons[0].joints.len()
    );
    for (a, b) in again.skeletons[0]
        .joints
        .iter()
        .zip(&program.skeletons[0].joints)
    {
        assert_eq!(a.mass, b.mass, "{}", a.name);
    }
    let p0 = &model.find_pose("shift").unwrap().pose;
    let p1 = &again_model.find_pose("shift").unwrap().pose;
    assert_eq!(p0, p1, "{text}");
}

#[test]
fn metrics_report_the_distance_of_the_centre_of_mass_from_the_support() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/reach_balance.kin");
    let (_, model) = load(&path);
    let doc = kinema::report::model_json(&model, true);
    let balance = doc["metrics"]["balance"].as_array().unwrap();
    assert_eq!(balance.len(), 1, "{balance:?}");
    assert_eq!(balance[0]["pose"], "reach");
    assert_eq!(balance[0]["unit"], "m");
    assert_eq!(balance[0]["frames"], 1);
    let d = balance[0]["distance_max"].as_f64().unwrap();
    assert!((0.0..=1e-4).contains(&d), "{d}");
    assert_eq!(doc["poses"]["reach"]["solve"]["method"], "priority");
    // Without `--metrics` there is no metrics object; the text says it with metrics only.
    assert!(
        kinema::report::model_json(&model, false)
            .get("metrics")
            .is_none()
    );
    let with = kinema::report::eval_text(&model, true);
    assert!(with.contains("balance: CoM ("), "{with}");
    assert!(with.contains("from the support (met)"), "{with}");
    assert!(!kinema::report::eval_text(&model, false).contains("balance: "));
    assert!(kinema::report::summary(&model).contains("balance: CoM ("));
}

#[test]
fn render_draws_the_centre_of_mass_and_the_support_polygon() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/reach_balance.kin");
    let (_, model) = load(&path);
    let choice = kinema::render::RenderChoice::Pose("reach".into());
    let svg = kinema::render::model_svg(&model, &choice).unwrap();
    // One polygon, plumb line and CoM per view (front, side, top).
    assert_eq!(
        svg.matches("<polygon class=\"support\"").count(),
        3,
        "{svg}"
    );
    assert_eq!(svg.matches("<circle class=\"com\"").count(), 3);
    assert_eq!(svg.matches("class=\"plumb\"").count(), 3);
    assert!(
        svg.contains("ground projection is 0.00 m from it"),
        "inside the polygon"
    );
    // The stand pose has no balanced solve: the CoM only.
    let svg =
        kinema::render::model_svg(&model, &kinema::render::RenderChoice::Pose("stand".into()))
            .unwrap();
    assert_eq!(svg.matches("<circle class=\"com\"").count(), 3);
    assert!(!svg.contains("class=\"support\""));
}

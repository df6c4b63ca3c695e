//! `balance over .. during` in animations, end to end: on every baked frame of
//! `scripts/lean_balance.kin` the centre of mass, recomputed here from the frame's pose and
//! the checked masses (not from the bake's report), projects inside the support polygon of
//! the pinned soles and toe tips, which stay put; without the balance it does not; the
//! metrics agree with the recomputation; the formatter and the emitter write it back.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

mod lang_common;

use glam::{DVec2, DVec3};
use kinema::fk::WorldTransforms;
use kinema::ik::balance::MassModel;
use kinema::lang::check::program::Program;
use kinema::lang::emit::{EmitOptions, script};
use kinema::model::Model;
use kinema::pose::Pose;
use kinema::skeleton::Skeleton;

const SUPPORT: [&str; 4] = ["l_sole", "l_toe_tip", "r_toe_tip", "r_sole"];

fn script_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/lean_balance.kin")
}

fn load_src(src: &str) -> (Program, Model) {
    // Beside the script, so that its `import "humanoid.kin"` resolves.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/lean_balance_variant.kin");
    lang_common::check_and_eval(path.to_str().unwrap(), src)
}

/// `(joint index, kg, centre in the joint's frame)` of every massive segment, from the
/// checked `mass` attributes, the default centre being the segment's midpoint.
fn segments(program: &Program, sk: &Skeleton) -> Vec<(usize, f64, DVec3)> {
    program.skeletons[0]
        .joints
        .iter()
        .filter_map(|j| {
            let (kg, com) = j.mass?;
            let id = sk.find(&j.name).unwrap();
            Some((
                id.index(),
                kg,
                com.unwrap_or_else(|| MassModel::midpoint(sk, id)),
            ))
        })
        .collect()
}

/// The centre of mass `Σ m W c / Σ m` of `pose`, computed here.
fn com(sk: &Skeleton, segs: &[(usize, f64, DVec3)], pose: &Pose) -> DVec3 {
    let w = WorldTransforms::compute(sk, pose);
    let ids: Vec<_> = sk.joint_ids().collect();
    let (sum, total) = segs.iter().fold((DVec3::ZERO, 0.0), |(s, m), &(j, kg, c)| {
        (s + w.joint(ids[j]).transform_point3(c) * kg, m + kg)
    });
    sum / total
}

/// How far `p` lies outside the convex quadrilateral `quad` (in order around it, either
/// way): 0 inside, else the distance to the nearest edge.
fn outside(quad: &[DVec2; 4], p: DVec2) -> f64 {
    let area: f64 = (0..4).map(|i| quad[i].perp_dot(quad[(i + 1) % 4])).sum();
    let inside = (0..4).all(|i| {
        let (a, b) = (quad[i], quad[(i + 1) % 4]);
        (b - a).perp_dot(p - a) * area.signum() >= 0.0
    });
    if inside {
        return 0.0;
    }
    (0..4)
        .map(|i| {
            let (a, b) = (quad[i], quad[(i + 1) % 4]);
            let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            (a + (b - a) * t - p).length()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Per frame: the CoM's distance outside the support, and the support points.
fn per_frame(program: &Program, model: &Model) -> Vec<(f64, [DVec3; 4])> {
    let sk = &model.skeletons[0];
    let segs = segments(program, sk);
    let anim = model.find_animation("lean").unwrap();
    anim.frames
        .iter()
        .map(|pose| {
            let w = WorldTransforms::compute(sk, pose);
            let pts = SUPPORT.map(|n| w.position(sk.find_point(n).unwrap()));
            let quad = pts.map(|p| DVec2::new(p.x, p.z));
            let c = com(sk, &segs, pose);
            (outside(&quad, DVec2::new(c.x, c.z)), pts)
        })
        .collect()
}

#[test]
fn every_frame_keeps_the_centre_of_mass_over_the_planted_feet() {
    let src = std::fs::read_to_string(script_path()).unwrap();
    let (program, model) = load_src(&src);
    let frames = per_frame(&program, &model);
    assert_eq!(frames.len(), 61);
    let first = frames[0].1;
    let mut worst = 0.0_f64;
    for (k, (d, pts)) in frames.iter().enumerate() {
        assert!(*d <= 1e-4 + 1e-9, "frame {k}: CoM {d} m outside");
        worst = worst.max(*d);
        for (p, p0) in pts.iter().zip(&first) {
            assert!(
                p.distance(*p0) < 1e-4,
                "frame {k}: a foot moved {p} vs {p0}"
            );
        }
    }
    // The metric is the same worst distance, over the same frames.
    let m = &model.find_animation("lean").unwrap().balance[0].held;
    assert_eq!(m.frames, 61);
    assert_eq!(m.frames_outside, 0);
    assert!((m.distance_max - worst).abs() < 1e-9, "{m:?} vs {worst}");
    assert!(m.distance_max_without > 0.03, "{m:?}");
    // No pop: the balance's correction of each joint (its position with the balance minus
    // without it) changes by less than 1 cm from one frame to the next (at 30 fps).
    let line = "  balance over l_sole, r_sole, l_toe_tip, r_toe_tip during 0s..2s\n";
    let (_, plain) = load_src(&src.replace(line, ""));
    let sk = &model.skeletons[0];
    let (with, without) = (
        model.find_animation("lean").unwrap(),
        plain.find_animation("lean").unwrap(),
    );
    let correction = |k: usize| {
        let (a, b) = (
            WorldTransforms::compute(sk, &with.frames[k]),
            WorldTransforms::compute(sk, &without.frames[k]),
        );
        sk.joint_ids()
            .map(|j| a.joint(j).translation - b.joint(j).translation)
            .collect::<Vec<_>>()
    };
    let mut largest = 0.0_f64;
    for k in 1..with.frames.len() {
        let (c0, c1) = (correction(k - 1), correction(k));
        for (j, (a, b)) in c0.iter().zip(&c1).enumerate() {
            let change = a.distance(*b);
            assert!(
                change < 0.01,
                "frame {k}: joint {j}'s correction jumps {change} m"
            );
            largest = largest.max(a.length());
        }
    }
    // And there is a correction: the hips move several centimetres.
    assert!(largest > 0.02, "{largest}");
}

#[test]
fn without_the_balance_the_lean_tips_over_the_feet() {
    let src = std::fs::read_to_string(script_path()).unwrap();
    let line = "  balance over l_sole, r_sole, l_toe_tip, r_toe_tip during 0s..2s\n";
    assert!(src.contains(line));
    let (program, model) = load_src(&src.replace(line, ""));
    assert!(model.find_animation("lean").unwrap().balance.is_empty());
    let worst = per_frame(&program, &model)
        .iter()
        .map(|f| f.0)
        .fold(0.0, f64::max);
    assert!(worst > 0.03, "{worst}");
}

#[test]
fn metrics_report_the_worst_distance_per_animation() {
    let src = std::fs::read_to_string(script_path()).unwrap();
    let (_, model) = load_src(&src);
    let doc = kinema::report::model_json(&model, true);
    let balance = doc["metrics"]["balance"].as_array().unwrap();
    let entry = balance
        .iter()
        .find(|b| b["animation"] == "lean")
        .expect("the animation's balance");
    assert_eq!(entry["frames"], 61);
    assert_eq!(entry["unit"], "m");
    assert_eq!(entry["support"][0], "l_sole");
    assert!(entry["distance_max"].as_f64().unwrap() <= 1e-4);
    assert!(entry["distance_max_without"].as_f64().unwrap() > 0.03);
    let text = kinema::report::eval_text(&model, true);
    assert!(
        text.contains("balance over l_sole, r_sole, l_toe_tip, r_toe_tip 0.000..2.000 s: CoM"),
        "{text}"
    );
    assert!(!kinema::report::eval_text(&model, false).contains("balance over"));
}

#[test]
fn the_formatter_and_the_emitter_write_it_back() {
    let src = "skeleton legs {
  root hips at (0, 0.95, 0) mass 8kg {
    joint l_hip: free at (0.09, -0.05, 0) mass 10kg {
      joint l_knee: hinge(x) at (0, -0.43, 0) limits(0deg..150deg) mass 3kg {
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

animation sway on legs {
  fps 10
  0s: {}
  1s: { hips.position = (0.2, 0.9, 0) }
  pin l_sole during 0s..1s
  pin r_sole during 0s..1s
  balance    over l_sole,r_sole   tolerance 1mm during 0s..1s
}
";
    let formatted = kinema::lang::format_source(src).unwrap();
    assert!(
        formatted.contains("  balance over l_sole, r_sole tolerance 1mm during 0s..1s\n"),
        "{formatted}"
    );
    let (program, model) = lang_common::check_and_eval("t.kin", src);
    let text = script(&program, &EmitOptions::default()).unwrap();
    assert!(
        text.contains("balance over l_sole, r_sole tolerance 0.001 during 0s..1s"),
        "{text}"
    );
    let (_, again) = lang_common::check_and_eval("t.kin", &text);
    let (a, b) = (
        &model.find_animation("sway").unwrap(),
        &again.find_animation("sway").unwrap(),
    );
    assert_eq!(a.frames, b.frames);
    assert_eq!(a.balance, b.balance);
    // The hips keyed 0.2 m to the side: the balance brings them back over the feet.
    assert!(
        a.balance[0].held.distance_max_without > 0.03,
        "{:?}",
        a.balance
    );
    assert!(a.balance[0].held.distance_max <= 1e-3, "{:?}", a.balance);
}

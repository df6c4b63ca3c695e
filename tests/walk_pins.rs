//! `scripts/walk.kin`, the flagship demo, must look right (issue 13): every pin holds over
//! its whole declared range (drift at most 1e-4 m, measured on the sampled frames, where
//! plain interpolation slides), no point of either foot goes below its planted height, the
//! swing foot clears it by 2 cm at mid-swing, and pinning adds no pop. Measured on Kinema's
//! frames in process and on `kinema eval --json --fps 120 --metrics`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod walk_support;

use std::process::Command;

use kinema::fk::WorldTransforms;
use kinema::model::{BakedAnimation, Model};
use kinema::skeleton::PointId;
use walk_support::{Samples, check_walk, walk_path, walk_pins};

fn load(src: &str, fps: Option<f64>) -> Model {
    let backend = kinema::lang::eval::backend::CoreBackend::with_fps(fps);
    let (model, warnings) = kinema::lang::eval_source_with(
        &walk_path().display().to_string(),
        src,
        &kinema::lang::source::FsLoader,
        &backend,
    )
    .expect("walk.kin evaluates");
    assert!(
        warnings.is_empty(),
        "{}",
        kinema::lang::render_diagnostics(&warnings)
    );
    model
}

fn walk_source() -> String {
    std::fs::read_to_string(walk_path()).unwrap()
}

/// Every joint and effector of the model's first animation, sampled.
fn samples(model: &Model) -> Samples {
    let anim = &model.animations[0];
    let s = model.skeleton(anim.skeleton).unwrap();
    let mut out = Samples {
        times: anim.times.clone(),
        ..Samples::default()
    };
    for pose in &anim.frames {
        let w = WorldTransforms::compute(s, pose);
        for (i, j) in s.joints().iter().enumerate() {
            out.points
                .entry(j.name().to_owned())
                .or_default()
                .push(w.position(PointId::Joint(s.joint_ids().nth(i).unwrap())));
        }
        for (k, e) in s.effectors().iter().enumerate() {
            let id = PointId::Effector(s.effector_id(k).unwrap());
            out.points
                .entry(e.name().to_owned())
                .or_default()
                .push(w.position(id));
        }
    }
    out
}

#[test]
fn the_walk_looks_right_at_its_own_rate_and_at_120_fps() {
    for fps in [None, Some(120.0)] {
        let model = load(&walk_source(), fps);
        let pins = walk_pins(&model);
        let report = check_walk(&samples(&model), &pins);
        eprintln!("{fps:?}: {report:#?}");
        // The metric names the range it measured and agrees with the frames.
        for (metric, measured) in model.animations[0]
            .pins
            .iter()
            .map(|p| &p.held)
            .zip(&report.drift)
        {
            assert_eq!(metric.measured.range, measured.1);
            assert_eq!(metric.measured.frames, measured.2, "{metric:?}");
            assert!(metric.drift_max <= walk_support::DRIFT_MAX, "{metric:?}");
            assert!(
                (metric.drift_max - measured.3).abs() <= 1e-6,
                "{metric:?} vs {measured:?}"
            );
        }
    }
}

#[test]
fn plain_interpolation_slides_where_the_pins_hold() {
    let model = load(&walk_source(), Some(120.0));
    for pin in model.animations[0].pins.iter().map(|p| &p.held) {
        assert!(pin.drift_max <= 1e-4, "{pin:?}");
        assert!(pin.drift_max_without > 5e-3, "{pin:?} would hardly slide");
    }
}

/// The acceptance command itself: `kinema eval scripts/walk.kin --json --fps 120 --metrics`.
#[test]
fn eval_json_at_120_fps_shows_a_walk_that_looks_right() {
    let out = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["eval", "--json", "--fps", "120", "--metrics"])
        .arg(walk_path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "warnings: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = Samples::from_eval_json(&doc, "walk");
    assert_eq!(s.times.len(), 121);
    let pins: Vec<walk_support::Pin> = doc["metrics"]["pins"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| walk_support::Pin {
            effector: p["effector"].as_str().unwrap().to_owned(),
            range: [
                p["range"][0].as_f64().unwrap(),
                p["range"][1].as_f64().unwrap(),
            ],
            blend: p["blend"].as_f64().unwrap(),
        })
        .collect();
    assert_eq!(pins.len(), 6);
    let report = check_walk(&s, &pins);
    for (p, measured) in doc["metrics"]["pins"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&report.drift)
    {
        assert_eq!(p["frames"].as_u64().unwrap() as usize, measured.2);
        assert!(p["drift_max"].as_f64().unwrap() <= 1e-4, "{p}");
    }
}

/// Largest per-frame displacement of every joint and effector, in order of the points.
fn max_steps(model: &Model, anim: &BakedAnimation) -> Vec<f64> {
    let s = model.skeleton(anim.skeleton).unwrap();
    let points: Vec<PointId> = s
        .joint_ids()
        .map(PointId::Joint)
        .chain(
            (0..s.effectors().len())
                .filter_map(|k| s.effector_id(k))
                .map(PointId::Effector),
        )
        .collect();
    let mut prev: Option<Vec<glam::DVec3>> = None;
    let mut best = vec![0.0f64; points.len()];
    for pose in &anim.frames {
        let w = WorldTransforms::compute(s, pose);
        let cur: Vec<_> = points.iter().map(|p| w.position(*p)).collect();
        if let Some(prev) = &prev {
            for (i, (a, b)) in prev.iter().zip(&cur).enumerate() {
                best[i] = best[i].max((*a - *b).length());
            }
        }
        prev = Some(cur);
    }
    best
}

/// Pins add no pops: no point of the pinned walk moves farther in one frame than the
/// animation's own largest step. The frame solver converges to the reaching pose nearest the
/// interpolated one (the knee swivel cannot flip, and a blended-out pin returns to the
/// animation); the keys at lift-off (`r_off`, `r_lift`) start each swing slowly, so the
/// ramp out of a pin never has to catch up with a fast foot.
#[test]
fn pins_add_no_pops() {
    let src = walk_source();
    let unpinned_src: String = src
        .lines()
        .filter(|l| !l.trim_start().starts_with("pin "))
        .collect::<Vec<_>>()
        .join("\n");
    for fps in [None, Some(120.0)] {
        let pinned = load(&src, fps);
        let unpinned = load(&unpinned_src, fps);
        assert!(unpinned.animations[0].pins.is_empty());
        let with = max_steps(&pinned, &pinned.animations[0]);
        let without = max_steps(&unpinned, &unpinned.animations[0]);
        let own_motion = without.iter().copied().fold(0.0, f64::max);
        for (i, step) in with.iter().enumerate() {
            assert!(
                *step <= own_motion + 1e-9,
                "point {i} jumps {step} m in one frame; the animation's own largest step is {own_motion} m"
            );
        }
    }
}

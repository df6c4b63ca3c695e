//! `scripts/walk.kin`: both feet pinned while on the ground. The pins hold (drift at most
//! 1e-4 m) where plain interpolation slides more than 1 cm, and pinning adds no pop: no frame
//! step of any joint is larger than the largest frame step of the unpinned animation.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use kinema::fk::WorldTransforms;
use kinema::model::{BakedAnimation, Model};
use kinema::skeleton::PointId;

fn load(src: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/walk.kin");
    let (model, _) =
        kinema::lang::eval_source(&path.display().to_string(), src).expect("walk.kin evaluates");
    model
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

fn walk_source() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/walk.kin")).unwrap()
}

#[test]
fn feet_stay_pinned() {
    let pinned = load(&walk_source());
    let anim = &pinned.animations[0];
    assert_eq!(anim.pins.len(), 2, "walk.kin pins both feet");
    for pin in &anim.pins {
        assert!(
            pin.drift_max <= 1e-4,
            "{} drifts {} m",
            pin.effector,
            pin.drift_max
        );
        assert!(
            pin.drift_max_without > 0.01,
            "{} would slide only {} m",
            pin.effector,
            pin.drift_max_without
        );
    }
}

/// Pins add no pops: no point of the pinned walk moves farther in one frame than the
/// animation's own largest step. The frame solver converges to the reaching pose nearest the
/// interpolated one (the knee swivel cannot flip, and a blended-out pin returns to the
/// animation). Right after a pin blends in, the stance knee must bend from straight to about
/// 0.3 rad; `walk.kin`'s 0.15 s blends spread that over enough frames (worst knee step
/// 0.063 m against the animation's own 0.079 m at 60 fps; with 0.1 s blends it was 0.082 m).
#[test]
fn pins_add_no_pops() {
    let src = walk_source();
    let pinned = load(&src);
    let anim = &pinned.animations[0];
    // The same animation without its pins.
    let unpinned_src: String = src
        .lines()
        .filter(|l| !l.trim_start().starts_with("pin "))
        .collect::<Vec<_>>()
        .join("\n");
    let unpinned = load(&unpinned_src);
    assert!(unpinned.animations[0].pins.is_empty());
    let with = max_steps(&pinned, anim);
    let without = max_steps(&unpinned, &unpinned.animations[0]);
    let own_motion = without.iter().copied().fold(0.0, f64::max);
    for (i, step) in with.iter().enumerate() {
        assert!(
            *step <= own_motion + 1e-9,
            "point {i} jumps {step} m in one frame; the animation's own largest step is {own_motion} m"
        );
    }
}

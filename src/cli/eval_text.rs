//! `kinema eval FILE` without `--json`: the same results as the JSON, for a reader. The
//! model's summary (skeletons, poses with their solves, animations with their pin drift),
//! then where each effector is, world space (metres), in every pose and at the first and last
//! frame of every animation.

use std::fmt::Write as _;

use crate::fk::WorldTransforms;
use crate::model::Model;
use crate::pose::Pose;
use crate::skeleton::{PointId, Skeleton};

fn effectors_at(out: &mut String, skeleton: &Skeleton, pose: &Pose, indent: &str) {
    let world = WorldTransforms::compute(skeleton, pose);
    for e in skeleton.effectors() {
        let Ok(id) = skeleton.find_effector(e.name()) else {
            continue;
        };
        let p = world.position(PointId::Effector(id));
        let _ = writeln!(
            out,
            "{indent}{} at ({:.4}, {:.4}, {:.4}) m",
            e.name(),
            p.x,
            p.y,
            p.z
        );
    }
}

/// The readable text of `kinema eval` (`metrics`: also the pins' drift, as `--metrics` adds
/// to the JSON).
#[must_use]
pub fn eval_text(model: &Model, metrics: bool) -> String {
    let mut out = super::commands::summary(model);
    if !metrics {
        out = out
            .lines()
            .filter(|l| {
                let l = l.trim_start();
                !(l.starts_with("pin ") || l.starts_with("contact "))
            })
            .map(|l| format!("{l}\n"))
            .collect();
    }
    for p in &model.poses {
        let Some(s) = model.skeleton(p.skeleton) else {
            continue;
        };
        if s.effectors().is_empty() {
            continue;
        }
        let _ = writeln!(out, "pose {}:", p.name);
        effectors_at(&mut out, s, &p.pose, "  ");
    }
    for a in &model.animations {
        let Some(s) = model.skeleton(a.skeleton) else {
            continue;
        };
        if s.effectors().is_empty() {
            continue;
        }
        for (label, frame, time) in [
            ("first", a.frames.first(), a.times.first()),
            ("last", a.frames.last(), a.times.last()),
        ] {
            if let (Some(f), Some(t)) = (frame, time) {
                let _ = writeln!(out, "animation {} at {t:.3} s ({label} frame):", a.name);
                effectors_at(&mut out, s, f, "  ");
            }
        }
    }
    out.push_str("(`--json` prints every joint's world position and rotation)\n");
    out
}

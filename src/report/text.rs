//! The text reports of a model. [`summary`]: one line per skeleton, pose (with its solve) and
//! animation (with its pins' drift and its goals' error), what `kinema run` prints.
//! [`eval_text`]: `kinema eval FILE` without `--json`, the same results as the JSON for a
//! reader: the summary, then where each effector is, world space (metres), in every pose and
//! at the first and last frame of every animation.

use std::fmt::Write as _;

use crate::fk::WorldTransforms;
use crate::model::Model;
use crate::plural::count;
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

/// A one-screen summary of a model.
#[must_use]
pub fn summary(model: &Model) -> String {
    let mut out = String::new();
    for s in &model.skeletons {
        let _ = writeln!(
            out,
            "skeleton {}: {}, {}, {} DOF",
            s.name(),
            count(s.len(), "joint"),
            count(s.effectors().len(), "effector"),
            s.q_len()
        );
    }
    for p in &model.poses {
        let skel = model.skeleton(p.skeleton).map_or("?", |s| s.name());
        match &p.solve {
            Some(r) => {
                let _ = writeln!(
                    out,
                    "pose {} on {skel}: solved by {} ({}, {}, error {:.2e} m)",
                    p.name,
                    r.method,
                    if r.converged {
                        "converged"
                    } else {
                        "not converged"
                    },
                    count(r.iterations, "iteration"),
                    r.position_error
                );
                if let Some(b) = &r.balance {
                    let _ = writeln!(out, "  {}", balance_line(b));
                }
            }
            None => {
                let _ = writeln!(out, "pose {} on {skel}", p.name);
            }
        }
    }
    for a in &model.animations {
        let skel = model.skeleton(a.skeleton).map_or("?", |s| s.name());
        let dur = a.times.last().copied().unwrap_or(0.0) - a.times.first().copied().unwrap_or(0.0);
        let _ = writeln!(
            out,
            "animation {} on {skel}: {:.3} s, {} at {} fps",
            a.name,
            dur,
            count(a.frames.len(), "frame"),
            // To the micro-frame: a BVH's `Frame Time 0.0166667` is 59.99999988 fps.
            (a.fps * 1e6).round() / 1e6
        );
        for p in a.pins.iter().map(|p| &p.held) {
            let without = format!("without the pin {:.2e} m", p.drift_max_without);
            metric_line(&mut out, "pin", &p.measured, "drift", p.drift_max, &without);
        }
        for c in &a.contacts {
            let _ = writeln!(out, "  contact {c}");
        }
        for g in a.goals.iter().map(|g| &g.reached) {
            let worst = format!(
                "worst at {:.3} s, {} frames missed",
                g.worst_time, g.frames_missed
            );
            metric_line(&mut out, "ik", &g.measured, "error", g.error_max, &worst);
        }
        for b in a.balance.iter().map(|b| &b.held) {
            let _ = writeln!(out, "  {}", balance_held_line(b));
        }
    }
    out
}

/// One pin's or goal's line of the summary, read from the range it measured (one format for
/// both): `  pin tip 0.300..0.600 s: drift 1.00e-7 m over 31 frames (without the pin ..)`;
/// `what` names the metric and `value` is its worst distance (m).
fn metric_line(
    out: &mut String,
    kind: &str,
    m: &crate::anim::MeasuredRange,
    what: &str,
    value: f64,
    rest: &str,
) {
    let _ = writeln!(
        out,
        "  {kind} {} {:.3}..{:.3} s: {what} {value:.2e} m over {} frames ({rest})",
        m.effector_name, m.range[0], m.range[1], m.frames
    );
}

/// How one `balance over .. during` held, as `kinema run` prints it under its animation:
/// `balance over l_sole, r_sole 0.200..1.800 s: CoM 5.05e-4 m from the support at worst ..`.
#[must_use]
pub fn balance_held_line(b: &crate::anim::BalanceDrift) -> String {
    format!(
        "balance over {} {:.3}..{:.3} s: CoM {:.2e} m from the support at worst (at {:.3} s) over {} frames, {} outside {:.0e} m (without the balance {:.2e} m)",
        b.support.join(", "),
        b.range[0],
        b.range[1],
        b.distance_max,
        b.worst_time,
        b.frames,
        b.frames_outside,
        b.tolerance,
        b.distance_max_without
    )
}

/// `balance: CoM (x, y, z) m, its ground projection 0.00e0 m from the support (met)`.
#[must_use]
pub fn balance_line(b: &crate::model::BalanceSummary) -> String {
    format!(
        "balance: CoM ({:.4}, {:.4}, {:.4}) m, its ground projection {:.2e} m from the support ({})",
        b.com.x,
        b.com.y,
        b.com.z,
        b.distance,
        if b.met { "met" } else { "not met" }
    )
}

/// The readable text of `kinema eval` (`metrics`: also the pins' drift, as `--metrics` adds
/// to the JSON).
#[must_use]
pub fn eval_text(model: &Model, metrics: bool) -> String {
    let mut out = summary(model);
    if !metrics {
        out = out
            .lines()
            .filter(|l| {
                let l = l.trim_start();
                !(l.starts_with("pin ")
                    || l.starts_with("contact ")
                    || l.starts_with("balance: ")
                    || l.starts_with("balance over "))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::{MeasuredRange, PinDrift};
    use crate::model::{BakedAnimation, NamedPose, PinMetric, SkeletonIndex};

    fn model() -> Model {
        let s = crate::rigs::hinge_chain(2, 0.5).unwrap();
        let rest = Pose::rest(&s);
        let tip = s.find_point("tip").unwrap();
        Model {
            poses: vec![NamedPose {
                name: "still".into(),
                skeleton: SkeletonIndex(0),
                pose: rest.clone(),
                solve: None,
            }],
            animations: vec![BakedAnimation {
                name: "hold".into(),
                skeleton: SkeletonIndex(0),
                fps: 2.0,
                times: vec![0.0, 0.5, 1.0],
                frames: vec![rest.clone(), rest.clone(), rest],
                pins: vec![PinMetric {
                    animation: "hold".into(),
                    held: PinDrift {
                        measured: MeasuredRange {
                            track: 0,
                            effector: tip,
                            effector_name: "tip".into(),
                            range: [0.0, 1.0],
                            blend: 0.0,
                            frames: 3,
                        },
                        drift_max: 0.0,
                        drift_max_without: 0.25,
                    },
                }],
                goals: vec![],
                contacts: vec![],
                balance: Vec::new(),
            }],
            skeletons: vec![s],
            masses: vec![],
        }
    }

    #[test]
    fn the_summary_has_a_line_per_skeleton_pose_animation_and_pin() {
        let text = summary(&model());
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 4, "{text}");
        assert!(lines[0].starts_with("skeleton chain2: "), "{text}");
        assert_eq!(lines[1], "pose still on chain2");
        assert_eq!(
            lines[2],
            "animation hold on chain2: 1.000 s, 3 frames at 2 fps"
        );
        assert_eq!(
            lines[3],
            "  pin tip 0.000..1.000 s: drift 0.00e0 m over 3 frames (without the pin 2.50e-1 m)"
        );
    }

    #[test]
    fn eval_text_shows_pins_only_with_metrics_and_every_effector() {
        let m = model();
        let plain = eval_text(&m, false);
        assert!(!plain.contains("pin tip"), "{plain}");
        assert!(eval_text(&m, true).contains("pin tip"));
        // The tip of a straight chain at rest: two 0.5 m links above the root, then 0.5 m.
        assert!(
            plain.contains("pose still:\n  tip at (0.0000, 1.5000, 0.0000) m"),
            "{plain}"
        );
        assert!(
            plain.contains("animation hold at 1.000 s (last frame):"),
            "{plain}"
        );
    }
}

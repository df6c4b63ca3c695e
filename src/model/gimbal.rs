//! Gimbal lock over a whole model: every named pose and every sampled frame of every
//! animation, whatever made it (keys, interpolation between them, IK, a Rhai script), is
//! looked at with the one test of [`crate::pose::gimbal_near_lock`].

use super::Model;
use crate::pose::{GIMBAL_WARNING_TOLERANCE, gimbal_near_lock};

/// Where a gimbal joint came near lock.
#[derive(Debug, Clone, PartialEq)]
pub enum LockSite {
    /// In the named pose (model index and name).
    Pose {
        /// Index in [`Model::poses`].
        index: usize,
        /// The pose's name.
        name: String,
    },
    /// In sampled frames of an animation.
    Animation {
        /// Index in [`Model::animations`].
        index: usize,
        /// The animation's name.
        name: String,
        /// Time of the first frame near lock (s).
        first_time: f64,
        /// Time of the frame nearest lock (s).
        worst_time: f64,
        /// Frames near lock.
        frames: usize,
    },
}

/// A gimbal joint within [`GIMBAL_WARNING_TOLERANCE`] of lock somewhere in a model.
#[derive(Debug, Clone, PartialEq)]
pub struct GimbalFinding {
    /// Where.
    pub site: LockSite,
    /// The joint's name.
    pub joint: String,
    /// Its Euler order's name (`ZXY`, ...).
    pub order: &'static str,
    /// The middle angle where it came nearest lock (rad).
    pub middle: f64,
    /// The smallest distance from lock (rad).
    pub distance: f64,
}

impl Model {
    /// Every gimbal joint near lock: one finding per named pose and joint, and one per
    /// animation and joint (its first and worst frame times), poses first, in model order.
    #[must_use]
    pub fn gimbal_findings(&self) -> Vec<GimbalFinding> {
        let mut out = Vec::new();
        for (index, p) in self.poses.iter().enumerate() {
            let Some(s) = self.skeleton(p.skeleton) else {
                continue;
            };
            for lock in gimbal_near_lock(s, &p.pose, GIMBAL_WARNING_TOLERANCE) {
                out.push(GimbalFinding {
                    site: LockSite::Pose {
                        index,
                        name: p.name.clone(),
                    },
                    joint: s.joint(lock.joint).name().to_owned(),
                    order: order_name(s, lock.joint),
                    middle: lock.middle,
                    distance: lock.distance,
                });
            }
        }
        for (index, a) in self.animations.iter().enumerate() {
            let Some(s) = self.skeleton(a.skeleton) else {
                continue;
            };
            let mut per_joint: Vec<Option<JointLock>> = vec![None; s.len()];
            for (&t, pose) in a.times.iter().zip(&a.frames) {
                for lock in gimbal_near_lock(s, pose, GIMBAL_WARNING_TOLERANCE) {
                    let Some(slot) = per_joint.get_mut(lock.joint.index()) else {
                        continue;
                    };
                    *slot = Some(match *slot {
                        None => (t, t, 1, lock.middle, lock.distance),
                        Some((first, _, n, _, d)) if lock.distance < d => {
                            (first, t, n + 1, lock.middle, lock.distance)
                        }
                        Some((first, worst, n, middle, d)) => (first, worst, n + 1, middle, d),
                    });
                }
            }
            for (joint, slot) in s.joint_ids().zip(&per_joint) {
                if let Some((first_time, worst_time, frames, middle, distance)) = *slot {
                    out.push(GimbalFinding {
                        site: LockSite::Animation {
                            index,
                            name: a.name.clone(),
                            first_time,
                            worst_time,
                            frames,
                        },
                        joint: s.joint(joint).name().to_owned(),
                        order: order_name(s, joint),
                        middle,
                        distance,
                    });
                }
            }
        }
        out
    }
}

/// One joint's lock over an animation: first time, worst time, frames near lock, middle
/// angle and distance at the worst frame.
type JointLock = (f64, f64, usize, f64, f64);

fn order_name(s: &crate::skeleton::Skeleton, joint: crate::skeleton::JointId) -> &'static str {
    match s.joint(joint).kind() {
        crate::skeleton::JointKind::Gimbal { order } => order.name(),
        _ => "",
    }
}

impl GimbalFinding {
    /// One line for a terminal: `gimbal `wrist` (XYZ) comes 1.2deg from gimbal lock at
    /// 0.480 s in animation `wave``.
    #[must_use]
    pub fn message(&self) -> String {
        let deg = |r: f64| format!("{:.1}deg", r.to_degrees());
        let place = match &self.site {
            LockSite::Pose { name, .. } => format!("in pose `{name}`"),
            LockSite::Animation {
                name,
                first_time,
                worst_time,
                frames,
                ..
            } => format!(
                "in animation `{name}` at {worst_time:.3} s ({frames} frames near lock from {first_time:.3} s)"
            ),
        };
        format!(
            "gimbal `{}` ({}) comes {} from gimbal lock {place}: its middle angle is {}",
            self.joint,
            self.order,
            deg(self.distance),
            deg(self.middle)
        )
    }
}

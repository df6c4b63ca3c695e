//! Measures of a cleaned motion: foot skate (how far a foot slides while it should stand)
//! and the largest frame-to-frame step (a pop).

use glam::DVec3;

use super::ContactInterval;
use crate::fk::{WorldTransforms, forward};
use crate::pose::Pose;
use crate::skeleton::Skeleton;

/// Foot skate of one effector over its contact intervals: the horizontal (XZ) distance it
/// travels between consecutive frames of a contact, summed, per second of contact, the
/// measure of Kovar, Schreiner and Gleicher, "Footskate cleanup for motion capture editing"
/// (SCA 2002). A foot that stands still scores 0.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FootSkate {
    /// Horizontal distance travelled inside the contacts (m).
    pub distance: f64,
    /// Total time in contact: the sum of the intervals' durations (s).
    pub contact_time: f64,
    /// Frames inside the contacts.
    pub frames: usize,
}

impl FootSkate {
    /// Metres slid per second of contact (0 without contact time).
    #[must_use]
    pub fn per_second(&self) -> f64 {
        if self.contact_time > 0.0 {
            self.distance / self.contact_time
        } else {
            0.0
        }
    }
}

/// The skate of `path` (world m, one point per frame) over `intervals` (frame indices into
/// `path`; the intervals' times give the contact time).
#[must_use]
pub fn foot_skate(path: &[DVec3], intervals: &[ContactInterval]) -> FootSkate {
    let mut skate = FootSkate::default();
    for c in intervals {
        let last = c.last.min(path.len().saturating_sub(1));
        if c.first > last {
            continue;
        }
        skate.frames += last - c.first + 1;
        skate.contact_time += c.duration();
        for k in c.first..last {
            let d = path[k + 1] - path[k];
            skate.distance += (d.x * d.x + d.z * d.z).sqrt();
        }
    }
    skate
}

/// The largest distance any joint origin or effector moves between two consecutive frames
/// (m): the motion's own largest step, against which a pop is judged.
#[must_use]
pub fn largest_step(skeleton: &Skeleton, frames: &[Pose]) -> f64 {
    let mut world = WorldTransforms::new(skeleton);
    let mut previous: Vec<DVec3> = Vec::new();
    let mut current: Vec<DVec3> = Vec::new();
    let mut largest = 0.0_f64;
    for pose in frames {
        forward(skeleton, pose, &mut world);
        current.clear();
        current.extend(world.joints().iter().map(|a| a.translation));
        current.extend(world.effectors().iter().map(|a| a.translation));
        if previous.len() == current.len() {
            for (a, b) in previous.iter().zip(&current) {
                largest = largest.max(a.distance(*b));
            }
        }
        std::mem::swap(&mut previous, &mut current);
    }
    largest
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skate_counts_horizontal_travel_inside_contacts_only() {
        // 0.01 m per frame along x, 0.5 m up and down (vertical motion is no skate).
        let path: Vec<DVec3> = (0..11)
            .map(|k| DVec3::new(0.01 * k as f64, (k % 2) as f64 * 0.5, 0.0))
            .collect();
        let c = ContactInterval {
            start: 0.0,
            end: 0.5,
            first: 0,
            last: 5,
            position: DVec3::ZERO,
        };
        let s = foot_skate(&path, &[c]);
        assert!((s.distance - 0.05).abs() < 1e-12, "{s:?}");
        assert_eq!(s.frames, 6);
        assert!((s.per_second() - 0.1).abs() < 1e-12);
        assert_eq!(foot_skate(&path, &[]).per_second(), 0.0);
    }
}

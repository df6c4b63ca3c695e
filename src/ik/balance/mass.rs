//! [`MassModel`]: segment masses and the centre of mass.
//!
//! A joint's segment is the body part it moves directly (the upper arm for a shoulder): its
//! centre defaults to the midpoint of the segment, half the mean offset of the joint's
//! children (joints and effectors) in the joint's frame, or the joint's origin for a joint
//! without any. The CoM is `Σ mᵢ cᵢ / Σ mᵢ` over the segments' world centres `cᵢ`.

use glam::DVec3;

use crate::fk::WorldTransforms;
use crate::ik::IkError;
use crate::skeleton::{JointId, Skeleton};

/// One segment's mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentMass {
    /// The joint that moves the segment.
    pub joint: JointId,
    /// Mass (kg, > 0).
    pub mass: f64,
    /// Centre of the segment's mass, in the joint's frame (metres).
    pub com_local: DVec3,
}

/// The masses of a skeleton's segments (only the joints given; others weigh nothing).
#[derive(Debug, Clone, PartialEq)]
pub struct MassModel {
    segments: Vec<SegmentMass>,
    total: f64,
}

impl SegmentMass {
    /// Whether `mass` (kg) and `com_local` (metres, `None`: the midpoint) can be a segment's:
    /// the rule [`MassModel::new`] applies, for callers that check at the call (Rhai).
    ///
    /// # Errors
    /// Why not, as a sentence.
    pub fn check(mass: f64, com_local: Option<DVec3>) -> Result<(), &'static str> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err("a segment mass must be a positive finite number of kg");
        }
        if com_local.is_some_and(|c| !c.is_finite()) {
            return Err("a segment centre must be finite");
        }
        Ok(())
    }
}

impl MassModel {
    /// The model of `segments`: `(joint, mass in kg, centre in the joint's frame or None for
    /// the segment's midpoint)`.
    ///
    /// # Errors
    /// [`IkError::InvalidConfig`] for no segment, a mass that is not a positive finite
    /// number, a non-finite centre, or a joint that is not in `skeleton`.
    pub fn new(
        skeleton: &Skeleton,
        segments: &[(JointId, f64, Option<DVec3>)],
    ) -> Result<Self, IkError> {
        let bad = |why| IkError::InvalidConfig { name: "mass", why };
        if segments.is_empty() {
            return Err(bad("a mass model needs at least one segment"));
        }
        let mut out = Vec::with_capacity(segments.len());
        for &(joint, mass, com) in segments {
            if skeleton.get(joint).is_none() {
                return Err(bad("names a joint that is not in the skeleton"));
            }
            SegmentMass::check(mass, com).map_err(bad)?;
            let com_local = com.unwrap_or_else(|| Self::midpoint(skeleton, joint));
            if !com_local.is_finite() {
                return Err(bad("a segment centre must be finite"));
            }
            out.push(SegmentMass {
                joint,
                mass,
                com_local,
            });
        }
        let total = out.iter().map(|s| s.mass).sum();
        Ok(Self {
            segments: out,
            total,
        })
    }

    /// The midpoint of `joint`'s segment in its frame: half the mean offset of its children
    /// (joints and effectors), or its origin when it has none.
    #[must_use]
    pub fn midpoint(skeleton: &Skeleton, joint: JointId) -> DVec3 {
        let mut sum = DVec3::ZERO;
        let mut count = 0.0;
        for &c in skeleton.children(joint) {
            sum += skeleton.joint(c).offset();
            count += 1.0;
        }
        for e in skeleton.effectors().iter().filter(|e| e.joint() == joint) {
            sum += e.offset();
            count += 1.0;
        }
        if count > 0.0 {
            sum * (0.5 / count)
        } else {
            DVec3::ZERO
        }
    }

    /// The segments.
    #[must_use]
    pub fn segments(&self) -> &[SegmentMass] {
        &self.segments
    }

    /// Total mass (kg).
    #[must_use]
    pub fn total(&self) -> f64 {
        self.total
    }

    /// The centre of mass in world space (metres).
    #[must_use]
    pub fn com(&self, world: &WorldTransforms) -> DVec3 {
        let sum: DVec3 = self
            .segments
            .iter()
            .map(|s| world.joint(s.joint).transform_point3(s.com_local) * s.mass)
            .sum();
        sum / self.total
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::Pose;
    use crate::skeleton::{JointDef, JointKind, SkeletonBuilder};

    #[test]
    fn the_com_weighs_the_segment_midpoints() {
        let mut b = SkeletonBuilder::new("s");
        let root = b.add_root("base", DVec3::ZERO).unwrap();
        let a = b
            .add_joint(
                root,
                JointDef::new("a", JointKind::Hinge { axis: DVec3::Z }, DVec3::ZERO),
            )
            .unwrap();
        let c = b
            .add_joint(
                a,
                JointDef::new("b", JointKind::Hinge { axis: DVec3::Z }, DVec3::X * 2.0),
            )
            .unwrap();
        b.add_effector(c, "tip", DVec3::X).unwrap();
        let s = b.build().unwrap();
        let (a, c) = (s.find("a").unwrap(), s.find("b").unwrap());
        // Segment a: 0..2 on X (centre 1), 3 kg; segment b: 2..3 (centre 2.5), 1 kg.
        let m = MassModel::new(&s, &[(a, 3.0, None), (c, 1.0, None)]).unwrap();
        assert_eq!(MassModel::midpoint(&s, a), DVec3::X);
        let w = WorldTransforms::compute(&s, &Pose::rest(&s));
        let com = m.com(&w);
        assert!((com - DVec3::X * (3.0 * 1.0 + 2.5) / 4.0).length() < 1e-12);
        assert_eq!(m.total(), 4.0);
        assert!(MassModel::new(&s, &[(a, 0.0, None)]).is_err());
        assert!(MassModel::new(&s, &[(a, 1.0, Some(DVec3::NAN))]).is_err());
        assert!(MassModel::new(&s, &[]).is_err());
    }
}

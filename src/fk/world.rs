//! [`WorldTransforms`] and the forward pass.

use glam::{DAffine3, DQuat, DVec3};

use crate::pose::Pose;
use crate::skeleton::{EffectorId, Joint, JointId, JointKind, PointId, Skeleton};

/// World transforms of every joint (and effector) of one skeleton: a caller-owned buffer
/// that [`forward`] fills without allocating.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldTransforms {
    joints: Vec<DAffine3>,
    effectors: Vec<DAffine3>,
}

impl WorldTransforms {
    /// A buffer sized for `skeleton`, filled with identities.
    #[must_use]
    pub fn new(skeleton: &Skeleton) -> Self {
        Self {
            joints: vec![DAffine3::IDENTITY; skeleton.len()],
            effectors: vec![DAffine3::IDENTITY; skeleton.effectors().len()],
        }
    }

    /// World transforms computed for `pose` (allocates; use [`forward`] in loops).
    #[must_use]
    pub fn compute(skeleton: &Skeleton, pose: &Pose) -> Self {
        let mut w = Self::new(skeleton);
        forward(skeleton, pose, &mut w);
        w
    }

    /// All joints' world transforms, indexed by [`JointId::index`].
    #[must_use]
    pub fn joints(&self) -> &[DAffine3] {
        &self.joints
    }

    /// All effectors' world transforms (rotation of their joint, translated to the point).
    #[must_use]
    pub fn effectors(&self) -> &[DAffine3] {
        &self.effectors
    }

    /// World transform of a joint's frame (after its motion).
    #[must_use]
    pub fn joint(&self, id: JointId) -> DAffine3 {
        self.joints
            .get(id.index())
            .copied()
            .unwrap_or(DAffine3::IDENTITY)
    }

    /// World transform of an effector.
    #[must_use]
    pub fn effector(&self, id: EffectorId) -> DAffine3 {
        self.effectors
            .get(id.index())
            .copied()
            .unwrap_or(DAffine3::IDENTITY)
    }

    /// World transform of a joint or effector.
    #[must_use]
    pub fn point(&self, p: PointId) -> DAffine3 {
        match p {
            PointId::Joint(j) => self.joint(j),
            PointId::Effector(e) => self.effector(e),
        }
    }

    /// World position of a joint or effector (metres).
    #[must_use]
    pub fn position(&self, p: PointId) -> DVec3 {
        self.point(p).translation
    }

    /// World orientation of a joint or effector.
    #[must_use]
    pub fn rotation(&self, p: PointId) -> DQuat {
        DQuat::from_mat3(&self.point(p).matrix3).normalize()
    }
}

/// Fills `world` with the world transforms of `pose`: one pass over the joints in
/// depth-first order, `W_j = W_parent(j) · pre_j · M_j(q_j)`, then the effectors.
///
/// `world` must come from [`WorldTransforms::new`] for the same skeleton (it is resized if not).
pub fn forward(skeleton: &Skeleton, pose: &Pose, world: &mut WorldTransforms) {
    if world.joints.len() != skeleton.len() || world.effectors.len() != skeleton.effectors().len() {
        *world = WorldTransforms::new(skeleton);
    }
    for (i, joint) in skeleton.joints().iter().enumerate() {
        let w = joint_world(pose, world, joint);
        world.joints[i] = w;
    }
    for (k, e) in skeleton.effectors().iter().enumerate() {
        let w = world.joints[e.joint().index()];
        world.effectors[k] = DAffine3 {
            matrix3: w.matrix3,
            translation: w.transform_point3(e.offset()),
        };
    }
}

/// `W_j = W_parent(j) · pre_j · M_j(q_j)` for `joint`, from its parent's entry in `world`.
fn joint_world(pose: &Pose, world: &WorldTransforms, joint: &Joint) -> DAffine3 {
    let c = pose.coords_all().get(joint.coord_range()).unwrap_or(&[]);
    let rot = joint
        .rot_slot()
        .and_then(|s| pose.rotations_all().get(s).copied())
        .unwrap_or(DQuat::IDENTITY);
    let pre = joint.pre();
    let parent = joint
        .parent()
        .and_then(|p| world.joints.get(p.index()).copied())
        .unwrap_or(DAffine3::IDENTITY);
    // Fold the parent and the fixed part first: F = W_parent · pre.
    let frame = if joint.pre_is_translation() {
        DAffine3 {
            matrix3: parent.matrix3,
            translation: parent.transform_point3(pre.translation),
        }
    } else {
        parent * pre
    };
    match joint.kind() {
        // Rotational kinds leave the origin in place: only the 3x3 part changes.
        JointKind::Hinge { .. }
        | JointKind::Universal { .. }
        | JointKind::Gimbal { .. }
        | JointKind::Free => {
            let m = joint.kind().motion(c, rot).matrix3;
            DAffine3 {
                matrix3: frame.matrix3 * m,
                translation: frame.translation,
            }
        }
        _ => frame * joint.kind().motion(c, rot),
    }
}

/// Recomputes only `joints` (listed parents first) and the effectors fixed to them, after
/// a change of `pose` that touched no other joint: the joints' parents must be listed or
/// hold their current entry in `world` (from a full [`forward`] of the same pose). For
/// solvers that move one chain of a large skeleton.
///
/// `world` must come from [`WorldTransforms::new`] for the same skeleton (else nothing
/// is done but a full [`forward`]).
pub fn forward_joints(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &mut WorldTransforms,
    joints: &[JointId],
) {
    if world.joints.len() != skeleton.len() || world.effectors.len() != skeleton.effectors().len() {
        forward(skeleton, pose, world);
        return;
    }
    for &id in joints {
        let Some(joint) = skeleton.get(id) else {
            continue;
        };
        let w = joint_world(pose, world, joint);
        world.joints[id.index()] = w;
    }
    for (k, e) in skeleton.effectors().iter().enumerate() {
        if joints.contains(&e.joint()) {
            let w = world.joints[e.joint().index()];
            world.effectors[k] = DAffine3 {
                matrix3: w.matrix3,
                translation: w.transform_point3(e.offset()),
            };
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::skeleton::{JointDef, SkeletonBuilder};

    #[test]
    fn forward_joints_matches_a_full_pass_on_the_listed_chain() {
        let mut b = SkeletonBuilder::new("y");
        let root = b.add_root("root", DVec3::new(0.0, 1.0, 0.0)).unwrap();
        let hinge =
            |n: &str, axis: DVec3, at: DVec3| JointDef::new(n, JointKind::Hinge { axis }, at);
        let a = b
            .add_joint(root, hinge("a", DVec3::X, DVec3::Y * 0.3))
            .unwrap();
        let c = b
            .add_joint(a, hinge("c", DVec3::Z, DVec3::Y * 0.4))
            .unwrap();
        b.add_effector(c, "tip", DVec3::new(0.1, 0.2, 0.0)).unwrap();
        let side = b
            .add_joint(root, hinge("side", DVec3::Y, DVec3::X * 0.2))
            .unwrap();
        b.add_effector(side, "side_tip", DVec3::X * 0.1).unwrap();
        let s = b.build().unwrap();
        let (a, c) = (s.find("a").unwrap(), s.find("c").unwrap());
        let mut pose = Pose::rest(&s);
        let mut world = WorldTransforms::compute(&s, &pose);
        pose.set_coords(&s, a, &[0.7]).unwrap();
        pose.set_coords(&s, c, &[-0.4]).unwrap();
        forward_joints(&s, &pose, &mut world, &[a, c]);
        let full = WorldTransforms::compute(&s, &pose);
        assert_eq!(world, full);
    }
}

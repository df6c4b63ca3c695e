//! [`WorldTransforms`] and the forward pass.

use glam::{DAffine3, DQuat, DVec3};

use crate::pose::Pose;
use crate::skeleton::{EffectorId, JointId, JointKind, PointId, Skeleton};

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
    let coords = pose.coords_all();
    let rots = pose.rotations_all();
    for (i, joint) in skeleton.joints().iter().enumerate() {
        let c = coords.get(joint.coord_range()).unwrap_or(&[]);
        let rot = joint
            .rot_slot()
            .and_then(|s| rots.get(s).copied())
            .unwrap_or(DQuat::IDENTITY);
        let pre = joint.pre();
        let parent = joint
            .parent()
            .map_or(DAffine3::IDENTITY, |p| world.joints[p.index()]);
        // Fold the parent and the fixed part first: F = W_parent · pre.
        let frame = if joint.pre_is_translation() {
            DAffine3 {
                matrix3: parent.matrix3,
                translation: parent.transform_point3(pre.translation),
            }
        } else {
            parent * pre
        };
        world.joints[i] = match joint.kind() {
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
        };
    }
    for (k, e) in skeleton.effectors().iter().enumerate() {
        let w = world.joints[e.joint().index()];
        world.effectors[k] = DAffine3 {
            matrix3: w.matrix3,
            translation: w.transform_point3(e.offset()),
        };
    }
}

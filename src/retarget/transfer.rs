//! The transfer of one frame: world-space rotations relative to each skeleton's rest, with
//! a rest alignment per joint so that a T-pose source drives an A-pose target.
//!
//! # The formula
//! For a target joint `j` driven by source joint `s`, with world rotations `Q` (frame) and
//! `Q0` (rest):
//!
//! `Q_t(j) = (Q_s(s) * Q0_s(s)^-1) * C(j) * Q0_t(j)`
//!
//! `Q_s * Q0_s^-1` is how far the source joint has turned from its rest, in world space;
//! `C(j)` is the rest alignment: the shortest rotation taking the target's rest bone
//! direction (from `j` to its first driven descendant) onto the source's (between the joints
//! driving them), or the parent's alignment for a joint without a driven descendant. With
//! `C`, the target's bones point where the source's do, whatever the rests (Monzani et al.,
//! "Using an intermediate skeleton and inverse kinematics for motion retargeting",
//! Eurographics 2000, align the rests the same way). The local motion is then
//! `M = (Q_t(parent) * R_rest)^-1 * Q_t(j)`, projected onto the joint's degrees of freedom
//! ([`super::project::coords_for_rotation`]) and clamped to its limits; the parent's
//! rotation used is the one the projection really gave, so errors do not add up down a chain.

use glam::{DQuat, DVec3};

use super::JointMap;
use super::project::coords_for_rotation;
use crate::fk::WorldTransforms;
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, PointId, Skeleton};

/// What stays fixed across the frames of one retarget: the two rests and the alignments.
#[derive(Debug, Clone)]
pub struct Transfer {
    /// Source rest world rotations, per source joint.
    source_rest: Vec<DQuat>,
    /// Target rest world rotations, per target joint.
    target_rest: Vec<DQuat>,
    /// `C(j)` per target joint.
    align: Vec<DQuat>,
    /// Root positions are scaled by this (target leg length / source leg length).
    pub scale: f64,
    /// Height of the floor the root's height is scaled from, world y (m).
    pub floor: f64,
}

/// The first descendant of `j` (breadth first) that `map` drives, if any.
fn driven_descendant(target: &Skeleton, map: &JointMap, j: JointId) -> Option<JointId> {
    let mut queue: std::collections::VecDeque<JointId> =
        target.children(j).iter().copied().collect();
    while let Some(c) = queue.pop_front() {
        if map.source_of(c).is_some() {
            return Some(c);
        }
        queue.extend(target.children(c).iter().copied());
    }
    None
}

impl Transfer {
    /// The rests and alignments of `source` -> `target` under `map`; root positions scaled by
    /// `scale` about the point `(0, floor, 0)`, so that the target stands on the same floor.
    #[must_use]
    pub fn new(
        source: &Skeleton,
        target: &Skeleton,
        map: &JointMap,
        scale: f64,
        floor: f64,
    ) -> Self {
        let ws = WorldTransforms::compute(source, &Pose::rest(source));
        let wt = WorldTransforms::compute(target, &Pose::rest(target));
        let rot = |w: &WorldTransforms, j: JointId| w.rotation(PointId::Joint(j));
        let pos = |w: &WorldTransforms, j: JointId| w.position(PointId::Joint(j));
        let source_rest = source.joint_ids().map(|j| rot(&ws, j)).collect();
        let target_rest = target.joint_ids().map(|j| rot(&wt, j)).collect();
        let mut align: Vec<DQuat> = Vec::with_capacity(target.len());
        for j in target.joint_ids() {
            let inherited = target
                .joint(j)
                .parent()
                .map_or(DQuat::IDENTITY, |p| align[p.index()]);
            let own = map
                .source_of(j)
                .zip(driven_descendant(target, map, j))
                .and_then(|(s, c)| {
                    let sc = map.source_of(c)?;
                    let d_t = pos(&wt, c) - pos(&wt, j);
                    let d_s = pos(&ws, sc) - pos(&ws, s);
                    (d_t.length() > 1e-9 && d_s.length() > 1e-9)
                        .then(|| DQuat::from_rotation_arc(d_t.normalize(), d_s.normalize()))
                });
            align.push(own.unwrap_or(inherited));
        }
        Self {
            source_rest,
            target_rest,
            align,
            scale,
            floor,
        }
    }

    /// The target pose for one source frame (`source_world`: the source's world transforms
    /// in that frame), written into `out`.
    pub fn frame(
        &self,
        target: &Skeleton,
        map: &JointMap,
        source_world: &WorldTransforms,
        out: &mut Pose,
    ) {
        let mut world: Vec<DQuat> = Vec::with_capacity(target.len());
        for j in target.joint_ids() {
            let joint = target.joint(j);
            let parent_world = joint.parent().map_or(DQuat::IDENTITY, |p| world[p.index()]);
            let frame_of_parent = parent_world * joint.rest();
            let Some(s) = map.source_of(j) else {
                world.push(frame_of_parent * out.rotation(target, j));
                continue;
            };
            let delta =
                source_world.rotation(PointId::Joint(s)) * self.source_rest[s.index()].inverse();
            let desired = (delta * self.align[j.index()] * self.target_rest[j.index()]).normalize();
            let local = (frame_of_parent.inverse() * desired).normalize();
            if matches!(joint.kind(), JointKind::Root) {
                let ground = DVec3::new(0.0, self.floor, 0.0);
                let p_world =
                    (source_world.position(PointId::Joint(s)) - ground) * self.scale + ground;
                let p_parent: DVec3 = joint.rest().inverse() * (p_world - joint.offset());
                let _ = out.set_coords(target, j, &p_parent.to_array());
            }
            let actual = coords_for_rotation(target, j, local, out);
            world.push(frame_of_parent * actual);
        }
        out.clamp_to_limits(target);
    }
}

//! [`WorldTransforms`] and the forward pass.

use glam::{DAffine3, DMat3, DQuat, DVec3};

use crate::pose::Pose;
use crate::skeleton::fk_step::{FkStep, StepMotion, rotate_about, rotate_principal};
use crate::skeleton::{EffectorId, JointId, PointId, Skeleton};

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
        self.point(PointId::Joint(id))
    }

    /// World transform of an effector.
    #[must_use]
    pub fn effector(&self, id: EffectorId) -> DAffine3 {
        self.point(PointId::Effector(id))
    }

    /// World transform of a joint or effector (the identity for a handle this buffer does
    /// not hold, one of another skeleton).
    #[must_use]
    pub fn point(&self, p: PointId) -> DAffine3 {
        let (frames, index) = match p {
            PointId::Joint(j) => (&self.joints, j.index()),
            PointId::Effector(e) => (&self.effectors, e.index()),
        };
        frames.get(index).copied().unwrap_or(DAffine3::IDENTITY)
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
/// depth-first order, `W_j = W_parent(j) · T(offset_j) · R(rest_j) · M_j(q_j)`, then the
/// effectors.
///
/// The motion is applied to the frame in place: each principal-axis angle rotates two of
/// its columns (12 multiplications instead of a 3x3 product), which is what keeps a 7-DOF
/// arm's pass near the cost of a hand-written loop (`benches/fk.rs`).
///
/// `world` must come from [`WorldTransforms::new`] for the same skeleton (it is resized if not).
pub fn forward(skeleton: &Skeleton, pose: &Pose, world: &mut WorldTransforms) {
    if world.joints.len() != skeleton.len() || world.effectors.len() != skeleton.effectors().len() {
        *world = WorldTransforms::new(skeleton);
    }
    let (coords, rots) = (pose.coords_all(), pose.rotations_all());
    let steps = skeleton.fk_steps();
    let joints = world.joints.as_mut_slice();
    // The frame just computed stays in registers (`m`, `t`): in a chain (most steps of a
    // rig) the next joint's parent is the previous joint, and reading it back from `joints`
    // right after storing it stalls on store-to-load forwarding (28 % of the arm's pass,
    // perf). Whether a step's parent is the one before it is decided at build time
    // ([`FkStep::chained`]).
    let (mut m, mut t) = (DMat3::IDENTITY, DVec3::ZERO);
    for (i, step) in steps.iter().enumerate() {
        if !step.chained {
            (m, t) = parent_frame(step, joints);
        }
        apply_step(step, &mut m, &mut t, coords, rots);
        if let Some(slot) = joints.get_mut(i) {
            *slot = DAffine3 {
                matrix3: m,
                translation: t,
            };
        }
    }
    for (k, e) in skeleton.effectors().iter().enumerate() {
        let w = world.joints[e.joint().index()];
        world.effectors[k] = DAffine3 {
            matrix3: w.matrix3,
            translation: w.transform_point3(e.offset()),
        };
    }
}

/// Fills `world` with the world transforms of `pose`, taking those of `base_world` (the
/// transforms of `base`, from [`forward`]) for every joint whose coordinates and rotation
/// are bit for bit those of `base` and whose parent was taken too: the result is
/// [`forward`]'s, bit for bit (the same steps from the same inputs), at the cost of the
/// joints that moved and those below them.
///
/// Why: the baker needs the world transforms of each solved frame, and the solve moves
/// only the limbs that carry goals; the rest of the body is the interpolated frame, whose
/// transforms the baker has already computed.
///
/// `base` must be a pose of the same skeleton and `base_world` its [`forward`] (any other
/// buffer is not wrong, only slower: a size mismatch falls back to the full pass).
pub fn forward_changed(
    skeleton: &Skeleton,
    pose: &Pose,
    base: &Pose,
    base_world: &WorldTransforms,
    world: &mut WorldTransforms,
) {
    forward_changed_reusing(skeleton, pose, base, base_world, None, world);
}

/// [`forward_changed`] that takes the transforms of the joints in `known` (if any) from its
/// buffer instead of computing them: `known` must hold [`forward`]'s transforms of `pose`
/// for those joints (as a solver's [`forward_joints`] over them leaves it), and then the
/// result is [`forward_changed`]'s, bit for bit (the same steps from the same inputs).
///
/// Why: an IK solve ends with the FK of its limbs already done for the pose it returns; the
/// baker would compute it again.
pub fn forward_changed_reusing(
    skeleton: &Skeleton,
    pose: &Pose,
    base: &Pose,
    base_world: &WorldTransforms,
    known: Option<(&WorldTransforms, &[JointId])>,
    world: &mut WorldTransforms,
) {
    let base = ChangedBase {
        base,
        base_world,
        known,
    };
    changed_pass(skeleton, pose, &base, 0..skeleton.len(), world);
}

/// [`forward_changed_reusing`] for `joints` alone (each after its parent, e.g. the paths
/// from the root to some points) and the effectors: their transforms are
/// [`forward_changed_reusing`]'s bit for bit, those of the other joints are left stale, and
/// `base_world` need hold [`forward`]'s transforms of `base` for `joints` only (as
/// [`forward_joints`] over them leaves it).
///
/// Why: the baker reads a solved frame's transforms at its tracks' effectors only, unless
/// a step after the solve reads more.
pub fn forward_changed_reusing_on(
    skeleton: &Skeleton,
    pose: &Pose,
    base: &Pose,
    base_world: &WorldTransforms,
    known: Option<(&WorldTransforms, &[JointId])>,
    joints: &[JointId],
    world: &mut WorldTransforms,
) {
    let base = ChangedBase {
        base,
        base_world,
        known,
    };
    changed_pass(
        skeleton,
        pose,
        &base,
        joints.iter().map(|id| id.index()),
        world,
    );
}

/// What [`changed_pass`] reuses: the base pose, its transforms, and the known ones.
struct ChangedBase<'a> {
    base: &'a Pose,
    base_world: &'a WorldTransforms,
    known: Option<(&'a WorldTransforms, &'a [JointId])>,
}

/// The pass of [`forward_changed_reusing`] over the joint indices `order` (parents first).
// Long: one pass in order: the fallback to a full pass, the two bit sets (joints known, joints
// moved), then per joint copy the base frame, take the known one or compute it, then the
// effectors; the bit sets tie the steps together.
fn changed_pass(
    skeleton: &Skeleton,
    pose: &Pose,
    reuse: &ChangedBase<'_>,
    order: impl Iterator<Item = usize>,
    world: &mut WorldTransforms,
) {
    let (base, base_world, known) = (reuse.base, reuse.base_world, reuse.known);
    let n = skeleton.len();
    let (coords, rots) = (pose.coords_all(), pose.rotations_all());
    let (base_coords, base_rots) = (base.coords_all(), base.rotations_all());
    if n > MOVED_BITS
        || base_world.joints.len() != n
        || base_world.effectors.len() != skeleton.effectors().len()
        || base_coords.len() != coords.len()
        || base_rots.len() != rots.len()
    {
        forward(skeleton, pose, world);
        return;
    }
    if world.joints.len() != n || world.effectors.len() != skeleton.effectors().len() {
        *world = WorldTransforms::new(skeleton);
    }
    let same_bits = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
    // Bit `i`: joint `i`'s transform of `pose` is in `known_world`.
    let (known_world, known_bits) = match known {
        Some((w, ids)) if w.joints.len() == n => (
            w,
            ids.iter()
                .filter(|id| id.index() < n)
                .fold(0u128, |bits, id| bits | 1 << id.index()),
        ),
        _ => (base_world, 0),
    };
    // Bit `i`: joint `i`'s transform was computed here (it or a joint above it moved).
    let mut moved: u128 = 0;
    let joints = world.joints.as_mut_slice();
    let (steps, all) = (skeleton.fk_steps(), skeleton.joints());
    for i in order {
        let (Some(step), Some(joint)) = (steps.get(i), all.get(i)) else {
            continue;
        };
        let range = joint.coord_range();
        let own_same = same_bits(
            coords.get(range.clone()).unwrap_or(&[]),
            base_coords.get(range).unwrap_or(&[]),
        ) && joint.rot_slot().is_none_or(|r| {
            match (rots.get(r), base_rots.get(r)) {
                (Some(a), Some(b)) => same_bits(&a.to_array(), &b.to_array()),
                _ => false,
            }
        });
        // A root's parent (`NO_PARENT`) is past any bit: the identity in both.
        let parent_same = step.parent as usize >= n || (moved >> step.parent) & 1 == 0;
        let frame = match base_world.joints.get(i) {
            Some(old) if own_same && parent_same => *old,
            _ if (known_bits >> i) & 1 == 1 => {
                moved |= 1 << i;
                known_world.joints[i]
            }
            _ => {
                moved |= 1 << i;
                let (mut m, mut t) = parent_frame(step, joints);
                apply_step(step, &mut m, &mut t, coords, rots);
                DAffine3 {
                    matrix3: m,
                    translation: t,
                }
            }
        };
        if let Some(slot) = joints.get_mut(i) {
            *slot = frame;
        }
    }
    for (k, e) in skeleton.effectors().iter().enumerate() {
        let w = world.joints[e.joint().index()];
        world.effectors[k] = DAffine3 {
            matrix3: w.matrix3,
            translation: w.transform_point3(e.offset()),
        };
    }
}

/// Most joints [`forward_changed`] tracks (one bit each); a larger skeleton takes the full pass.
const MOVED_BITS: usize = 128;

/// Recomputes only `joints` (each after its parent, e.g. one chain root to tip) and the
/// effectors on them; every other transform in `world` must already hold the FK of `pose`.
/// An IK solver that moves one limb per step pays for that limb, not the whole skeleton.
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
    let (coords, rots) = (pose.coords_all(), pose.rotations_all());
    let steps = skeleton.fk_steps();
    for &id in joints {
        let Some(step) = steps.get(id.index()) else {
            continue;
        };
        let (mut m, mut t) = parent_frame(step, &world.joints);
        apply_step(step, &mut m, &mut t, coords, rots);
        world.joints[id.index()] = DAffine3 {
            matrix3: m,
            translation: t,
        };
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

/// The world frame of `step`'s parent read from `joints`; the identity for a root (whose
/// parent index, `NO_PARENT`, is past any slice).
#[inline(always)]
fn parent_frame(step: &FkStep, joints: &[DAffine3]) -> (DMat3, DVec3) {
    joints
        .get(step.parent as usize)
        .map_or((DMat3::IDENTITY, DVec3::ZERO), |w| {
            (w.matrix3, w.translation)
        })
}

/// One joint's world frame from its parent's `(m, t)`, in place.
#[inline(always)]
fn apply_step(step: &FkStep, m: &mut DMat3, t: &mut DVec3, coords: &[f64], rots: &[DQuat]) {
    step.offset.add_to(m, t);
    if let Some(rest) = step.rest {
        *m *= rest;
    }
    let at = step.coord as usize;
    let c = |k: usize| coords.get(at + k).copied().unwrap_or(0.0);
    let rot = || {
        rots.get(step.rot as usize)
            .copied()
            .unwrap_or(DQuat::IDENTITY)
    };
    match step.motion {
        StepMotion::RotX => rotate_about::<0>(m, c(0)),
        StepMotion::RotY => rotate_about::<1>(m, c(0)),
        StepMotion::RotZ => rotate_about::<2>(m, c(0)),
        StepMotion::Principal2(a, b) => {
            rotate_principal(m, a, c(0));
            rotate_principal(m, b, c(1));
        }
        StepMotion::Euler([ai, aj, ak]) => {
            // R = R_k(c) R_j(b) R_i(a): the leftmost factor is applied to the frame first.
            rotate_principal(m, ak, c(2));
            rotate_principal(m, aj, c(1));
            rotate_principal(m, ai, c(0));
        }
        StepMotion::Axis(axis) => *m *= DMat3::from_axis_angle(axis, c(0)),
        StepMotion::Axis2(a1, a2) => {
            *m *= DMat3::from_axis_angle(a1, c(0)) * DMat3::from_axis_angle(a2, c(1));
        }
        StepMotion::Free => *m *= DMat3::from_quat(rot()),
        StepMotion::Root => {
            *t += *m * DVec3::new(c(0), c(1), c(2));
            *m *= DMat3::from_quat(rot());
        }
        StepMotion::Slide { axes, count } => {
            let mut d = DVec3::ZERO;
            for (k, a) in axes.iter().take(usize::from(count)).enumerate() {
                d += *a * c(k);
            }
            *t += *m * d;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::euler::EulerOrder;
    use crate::skeleton::{JointDef, JointKind, SkeletonBuilder};

    /// A skeleton with every joint kind, general and principal axes, rest rotations.
    fn all_kinds() -> Skeleton {
        let v = DVec3::new;
        let tilt = DQuat::from_axis_angle(v(0.3, 1.0, -0.2).normalize(), 0.7);
        let mut kinds = vec![
            JointKind::Hinge { axis: DVec3::X },
            JointKind::Hinge {
                axis: v(0.2, -0.5, 1.0).normalize(),
            },
            JointKind::Universal {
                axis1: DVec3::Z,
                axis2: DVec3::Y,
            },
            JointKind::Universal {
                axis1: v(1.0, 1.0, 0.0).normalize(),
                axis2: v(-1.0, 1.0, 0.0).normalize(),
            },
            JointKind::Free,
            JointKind::translational(&[v(0.0, 1.0, 0.0), v(0.0, 0.0, 1.0)]),
            JointKind::Hinge { axis: DVec3::Z },
            JointKind::Universal {
                axis1: DVec3::X,
                axis2: DVec3::Z,
            },
        ];
        kinds.extend(
            EulerOrder::ALL
                .iter()
                .map(|&order| JointKind::Gimbal { order }),
        );
        let mut b = SkeletonBuilder::new("all");
        let mut parent = b.add_root("root", v(0.1, 0.9, -0.3)).unwrap();
        for (i, kind) in kinds.iter().enumerate() {
            let mut def = JointDef::new(format!("j{i}"), *kind, v(0.05, 0.2, 0.01 * i as f64));
            if i % 2 == 1 {
                def = def.with_rest(tilt);
            }
            parent = b.add_joint(parent, def).unwrap();
        }
        b.build().unwrap()
    }

    /// Coordinates `amp · sin(step · i + phase)` for every `q` index `i`.
    fn wave(skeleton: &Skeleton, amp: f64, step: f64, phase: f64) -> Vec<f64> {
        (0..skeleton.q_len())
            .map(|i| amp * ((i as f64) * step + phase).sin())
            .collect()
    }

    /// The specialised pass of `q` against the textbook product `W_parent · pre · M(q)`,
    /// joint by joint: the largest difference of any entry.
    fn largest_difference(skeleton: &Skeleton, q: &[f64]) -> f64 {
        let pose = Pose::from_q(skeleton, q).unwrap();
        let world = WorldTransforms::compute(skeleton, &pose);
        let mut worst = 0.0f64;
        for id in skeleton.joint_ids() {
            let j = skeleton.joint(id);
            let rot = j
                .rot_slot()
                .map_or(DQuat::IDENTITY, |s| pose.rotations_all()[s]);
            let parent = j.parent().map_or(DAffine3::IDENTITY, |p| world.joint(p));
            let want = parent * j.pre() * j.kind().motion(pose.coords(skeleton, id), rot);
            let got = world.joint(id);
            let d = (got.matrix3 - want.matrix3).to_cols_array().map(f64::abs);
            let dt = (got.translation - want.translation).abs();
            worst = worst.max(d.into_iter().fold(dt.max_element(), f64::max));
        }
        worst
    }

    /// Every joint kind, general and principal axes, rest rotations: the specialised pass
    /// equals the textbook product joint by joint.
    #[test]
    fn specialised_pass_equals_the_matrix_product() {
        let skeleton = all_kinds();
        let q = wave(&skeleton, 0.9, 1.37, 0.4);
        assert!(largest_difference(&skeleton, &q) < 1e-13);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]
        /// The same for any coordinates (angles up to two turns, slides up to 2 m).
        #[test]
        fn specialised_pass_equals_the_matrix_product_anywhere(
            q in proptest::collection::vec(-12.0f64..12.0, 64),
        ) {
            let skeleton = all_kinds();
            let q: Vec<f64> = q.into_iter().cycle().take(skeleton.q_len()).collect();
            let d = largest_difference(&skeleton, &q);
            proptest::prop_assert!(d < 1e-12, "{d}");
        }
    }

    /// A branching rig (each limb starts from a joint other than the step before it, so
    /// the pass reads the parent back instead of keeping it in registers): the same.
    #[test]
    fn branching_rig_equals_the_matrix_product() {
        let v = DVec3::new;
        let mut b = SkeletonBuilder::new("branches");
        let root = b.add_root("root", v(0.0, 1.0, 0.0)).unwrap();
        let spine = JointKind::Gimbal {
            order: EulerOrder::ALL[2],
        };
        let spine = b
            .add_joint(root, JointDef::new("spine", spine, v(0.0, 0.1, 0.0)))
            .unwrap();
        let tilt = DQuat::from_axis_angle(v(1.0, 0.2, 0.0).normalize(), 0.4);
        let limb = [
            JointKind::Free,
            JointKind::Hinge { axis: DVec3::X },
            JointKind::Universal {
                axis1: DVec3::Z,
                axis2: DVec3::X,
            },
        ];
        // Three limbs from the spine; the second and third start off the step before them.
        for side in 0..3 {
            let mut parent = spine;
            for (k, kind) in limb.iter().enumerate() {
                let at = v(0.2 * f64::from(side) - 0.2, -0.3, 0.05 * k as f64);
                let mut def = JointDef::new(format!("l{side}_{k}"), *kind, at);
                if k == 1 {
                    def = def.with_rest(tilt);
                }
                parent = b.add_joint(parent, def).unwrap();
            }
        }
        let skeleton = b.build().unwrap();
        assert!(skeleton.fk_steps().iter().skip(1).any(|s| !s.chained));
        let q: Vec<f64> = (0..skeleton.q_len())
            .map(|i| 0.7 * ((i as f64) * 0.91 + 0.2).sin())
            .collect();
        assert!(largest_difference(&skeleton, &q) < 1e-13);
    }

    /// `forward_changed` from the FK of another pose is `forward` bit for bit: no joint
    /// moved, one limb moved (the rest copied), every joint moved, and the root moved.
    // Long: a table of four poses (no joint, one limb, every joint, the root moved), each
    // checked bit for bit against a full pass three ways: from the base, with the limb's
    // path known, and over the path alone.
    #[test]
    fn forward_changed_equals_a_full_pass_bit_for_bit() {
        let s = all_kinds();
        let q = wave(&s, 0.3, 0.71, 0.2);
        let base = Pose::from_q(&s, &q).unwrap();
        let base_world = WorldTransforms::compute(&s, &base);
        let bits = |w: &WorldTransforms| {
            w.joints()
                .iter()
                .chain(w.effectors())
                .flat_map(|a| a.to_cols_array())
                .map(f64::to_bits)
                .collect::<Vec<_>>()
        };
        let limb = s.joint_ids().nth(s.len() / 2).unwrap();
        let moved = |pick: &dyn Fn(usize) -> bool| {
            let q: Vec<f64> = q
                .iter()
                .enumerate()
                .map(|(i, x)| if pick(i) { x + 0.11 } else { *x })
                .collect();
            Pose::from_q(&s, &q).unwrap()
        };
        let limb_q = s.joint(limb).q_range();
        let poses = [
            base.clone(),
            moved(&|i| limb_q.contains(&i)),
            moved(&|_| true),
            moved(&|i| i < 6),
        ];
        // The limb's path to the root, root first: what a solver's FK of one limb covers.
        let mut path = vec![limb];
        while let Some(p) = path.last().and_then(|&j| s.joint(j).parent()) {
            path.push(p);
        }
        path.reverse();
        for pose in &poses {
            let mut world = WorldTransforms::new(&s);
            forward_changed(&s, pose, &base, &base_world, &mut world);
            let full = bits(&WorldTransforms::compute(&s, pose));
            assert_eq!(bits(&world), full);
            // The path's transforms taken from a buffer that holds nothing else (identities
            // elsewhere): still `forward` bit for bit.
            let mut known = WorldTransforms::new(&s);
            forward_joints(&s, pose, &mut known, &path);
            let mut reused = WorldTransforms::new(&s);
            forward_changed_reusing(
                &s,
                pose,
                &base,
                &base_world,
                Some((&known, &path)),
                &mut reused,
            );
            assert_eq!(bits(&reused), full);
            // The path alone, from a base whose transforms hold the path's alone: the path's
            // transforms are `forward`'s bit for bit (the rest is not computed).
            let mut base_path = WorldTransforms::new(&s);
            forward_joints(&s, &base, &mut base_path, &path);
            let mut on_path = WorldTransforms::new(&s);
            forward_changed_reusing_on(
                &s,
                pose,
                &base,
                &base_path,
                Some((&known, &path)),
                &path,
                &mut on_path,
            );
            let full_world = WorldTransforms::compute(&s, pose);
            for id in &path {
                let (got, want) = (
                    on_path.joints()[id.index()],
                    full_world.joints()[id.index()],
                );
                assert_eq!(
                    got.to_cols_array().map(f64::to_bits),
                    want.to_cols_array().map(f64::to_bits)
                );
            }
        }
    }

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

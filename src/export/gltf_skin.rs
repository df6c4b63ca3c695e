//! glTF skins into Kinema skeletons, and sampled glTF channels into keyed poses (the second
//! half of the glTF reader, see `gltf_read.rs` for what becomes what).

use std::collections::HashSet;

use glam::{DMat4, DQuat, DVec3};
use gltf_json::animation::{Interpolation as GltfInterpolation, Property};

use super::ImportError;
use super::channels::Interpolation;
use super::gltf_read::{ChannelKeys, Reader, Trs, sample};
use super::imported::{ImportedAnimation, unique_name};
use crate::model::SkeletonIndex;
use crate::pose::Pose;
use crate::skeleton::{DraftId, JointDef, JointKind, Skeleton, SkeletonBuilder};

/// Rigid frame (position, rotation) of a world matrix, scale removed.
fn frame_of(m: &DMat4) -> (DVec3, DQuat) {
    let (_, r, t) = m.to_scale_rotation_translation();
    let r = if r.is_finite() && r.length() > 1e-9 {
        r.normalize()
    } else {
        DQuat::IDENTITY
    };
    (t, r)
}

/// Builds one skeleton from a joint set.
pub(super) struct SkeletonReader<'r, 'a> {
    reader: &'r Reader<'a>,
    parent: &'r [Option<usize>],
    rest: &'r [Trs],
    name: String,
    /// Kinema joints in build order: the node each one reads, `None` for a synthetic root.
    joints: Vec<Option<usize>>,
    /// Kinema parent of each joint (index into `joints`).
    kparent: Vec<Option<usize>>,
    /// Effector nodes and their joint.
    effectors: Vec<(usize, usize)>,
}

impl<'r, 'a> SkeletonReader<'r, 'a> {
    pub(super) fn new(
        reader: &'r Reader<'a>,
        parent: &'r [Option<usize>],
        children: &'r [Vec<usize>],
        rest: &'r [Trs],
        name: String,
        set: &[usize],
        notes: &mut Vec<String>,
    ) -> Self {
        let in_set: HashSet<usize> = set.iter().copied().collect();
        let tops = top_joints(parent, set, &in_set);
        let (root, synthetic) = choose_root(parent, &tops, &name, notes);
        let mut s = Self {
            reader,
            parent,
            rest,
            name,
            joints: Vec::new(),
            kparent: Vec::new(),
            effectors: Vec::new(),
        };
        // Depth-first over the node tree from the root, keeping joints (and the root).
        let starts: Vec<usize> = if synthetic {
            tops.clone()
        } else {
            root.into_iter().collect()
        };
        if synthetic {
            s.joints.push(None);
            s.kparent.push(None);
        }
        let mut has_joint_below = vec![false; parent.len()];
        for &j in set {
            for a in ancestors(parent, j) {
                has_joint_below[a] = true;
            }
        }
        let mut stack: Vec<(usize, Option<usize>)> = starts
            .iter()
            .rev()
            .map(|n| (*n, if synthetic { Some(0) } else { None }))
            .collect();
        while let Some((x, kp)) = stack.pop() {
            let is_joint = in_set.contains(&x) || Some(x) == root;
            let here = if is_joint {
                s.joints.push(Some(x));
                s.kparent.push(kp);
                Some(s.joints.len() - 1)
            } else {
                let node = &reader.root.nodes[x];
                if !has_joint_below[x]
                    && node.mesh.is_none()
                    && node.camera.is_none()
                    && node.skin.is_none()
                {
                    if let Some(j) = kp {
                        s.effectors.push((x, j));
                    }
                    continue;
                }
                kp
            };
            for &c in children[x].iter().rev() {
                stack.push((c, here));
            }
        }
        s
    }

    /// World matrices of every node for the given local transforms (parents first).
    fn worlds(&self, locals: &[Trs], order: &[usize]) -> Vec<DMat4> {
        let mut w = vec![DMat4::IDENTITY; locals.len()];
        for &i in order {
            let m = locals[i].matrix();
            w[i] = match self.parent[i] {
                Some(p) => w[p] * m,
                None => m,
            };
        }
        w
    }

    /// Rigid world frame of Kinema joint `k`.
    fn joint_frame(&self, k: usize, worlds: &[DMat4]) -> (DVec3, DQuat) {
        match self.joints[k] {
            Some(node) => frame_of(&worlds[node]),
            None => (DVec3::ZERO, DQuat::IDENTITY),
        }
    }

    /// Local (offset, rotation) of every Kinema joint relative to its Kinema parent.
    fn locals(&self, worlds: &[DMat4]) -> Vec<(DVec3, DQuat)> {
        let frames: Vec<(DVec3, DQuat)> = (0..self.joints.len())
            .map(|k| self.joint_frame(k, worlds))
            .collect();
        (0..self.joints.len())
            .map(|k| match self.kparent[k] {
                None => frames[k],
                Some(p) => {
                    let (pp, pr) = frames[p];
                    let (cp, cr) = frames[k];
                    let inv = pr.inverse();
                    (inv * (cp - pp), (inv * cr).normalize())
                }
            })
            .collect()
    }

    /// Builds the skeleton (joint kinds from what moves, effectors) and its animations as
    /// keyed poses; `None` for an empty joint set. 82 lines: the build order (joints,
    /// effectors, skeleton, then poses that need it) reads best in one place.
    pub(super) fn build(
        self,
        anims: &[(String, Vec<ChannelKeys>)],
        skeleton_index: usize,
        order: &[usize],
        notes: &mut Vec<String>,
    ) -> Result<Option<(Skeleton, Vec<ImportedAnimation>)>, ImportError> {
        if self.joints.is_empty() {
            return Ok(None);
        }
        let rest_worlds = self.worlds(self.rest, order);
        let rest_locals = self.locals(&rest_worlds);
        let relevant = self.relevant_nodes();
        let mut sampled: Vec<Sampled> = Vec::new();
        for (name, channels) in anims {
            if let Some(s) = self.sample(name, channels, &relevant, order)? {
                sampled.push(s);
            }
        }
        let (moves_t, moves_r) = moving_joints(&sampled, &rest_locals);
        let mut used = HashSet::new();
        let mut b = SkeletonBuilder::new(unique_name(
            &self.name,
            &mut HashSet::new(),
            &mut Vec::new(),
        ));
        let mut drafts: Vec<DraftId> = Vec::with_capacity(self.joints.len());
        let mut names: Vec<JointNames> = Vec::with_capacity(self.joints.len());
        for (k, &(offset, rest)) in rest_locals.iter().enumerate() {
            let raw = match self.joints[k] {
                Some(node) => self.node_name(node),
                None => "root".into(),
            };
            let (d, n) = match self.kparent[k] {
                None => {
                    let n = unique_name(&raw, &mut used, notes);
                    let def = JointDef::new(n.clone(), JointKind::Root, offset).with_rest(rest);
                    (b.add_root_def(def)?, (Some(n.clone()), n))
                }
                Some(p) => {
                    let motion = (moves_t[k], moves_r[k]);
                    let bone = (drafts[p], offset, rest);
                    add_imported_joint(&mut b, bone, &raw, motion, &mut used, notes)?
                }
            };
            drafts.push(d);
            names.push(n);
        }
        let rest_world_frames: Vec<(DVec3, DQuat)> = (0..self.joints.len())
            .map(|k| self.joint_frame(k, &rest_worlds))
            .collect();
        for &(node, j) in &self.effectors {
            let n = unique_name(&self.node_name(node), &mut used, notes);
            let (jp, jr) = rest_world_frames[j];
            let (ep, _) = frame_of(&rest_worlds[node]);
            b.add_effector(drafts[j], n, jr.inverse() * (ep - jp))?;
        }
        let skeleton = b.build()?;
        let mut animations = Vec::new();
        let mut used_anim = HashSet::new();
        for anim in sampled {
            let poses = anim
                .frames
                .iter()
                .map(|f| keyed_pose(&skeleton, f, &rest_locals, &names))
                .collect::<Result<Vec<_>, _>>()?;
            let fps = guess_fps(&anim.times);
            animations.push(ImportedAnimation {
                name: unique_name(&anim.name, &mut used_anim, notes),
                skeleton: SkeletonIndex(skeleton_index),
                fps,
                times: anim.times,
                frames: poses,
                interpolation: if anim.step {
                    Interpolation::Step
                } else {
                    Interpolation::Linear
                },
            });
        }
        Ok(Some((skeleton, animations)))
    }

    /// The name of glTF node `node`, or `node<N>` for an unnamed one.
    fn node_name(&self, node: usize) -> String {
        self.reader.root.nodes[node]
            .name
            .clone()
            .unwrap_or_else(|| format!("node{node}"))
    }

    /// The nodes that move this skeleton: its joints, its effectors and their ancestors.
    fn relevant_nodes(&self) -> HashSet<usize> {
        let mut relevant = HashSet::new();
        for x in self
            .joints
            .iter()
            .flatten()
            .chain(self.effectors.iter().map(|e| &e.0))
        {
            let mut cur = Some(*x);
            while let Some(c) = cur {
                if !relevant.insert(c) {
                    break;
                }
                cur = self.parent[c];
            }
        }
        relevant
    }

    /// Samples animation `name` at the union of its key times (within 1e-7 s), as Kinema
    /// joint locals per time; `None` when none of its channels touches this skeleton.
    fn sample(
        &self,
        name: &str,
        channels: &[ChannelKeys],
        relevant: &HashSet<usize>,
        order: &[usize],
    ) -> Result<Option<Sampled>, ImportError> {
        let mine: Vec<&ChannelKeys> = channels
            .iter()
            .filter(|c| relevant.contains(&c.node))
            .collect();
        if mine.is_empty() {
            return Ok(None);
        }
        let mut times: Vec<f64> = mine.iter().flat_map(|c| c.times.iter().copied()).collect();
        times.sort_by(f64::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() < 1e-7);
        let step = mine
            .iter()
            .all(|c| c.interpolation == GltfInterpolation::Step);
        // One frame per distinct key time, each of every joint: bounded by the frame
        // budget before allocating (keys spread over many channels multiply).
        crate::anim::check_joint_frames(times.len() as f64, self.joints.len())?;
        let mut frames = Vec::with_capacity(times.len());
        let mut locals = self.rest.to_vec();
        for &t in &times {
            for c in &mine {
                let v = sample(c, t);
                let l = &mut locals[c.node];
                match c.property {
                    Property::Translation => l.t = DVec3::new(v[0], v[1], v[2]),
                    Property::Scale => l.s = DVec3::new(v[0], v[1], v[2]),
                    Property::Rotation => l.r = DQuat::from_xyzw(v[0], v[1], v[2], v[3]),
                    Property::MorphTargetWeights => {}
                }
            }
            frames.push(self.locals(&self.worlds(&locals, order)));
        }
        Ok(Some(Sampled {
            name: name.to_string(),
            times,
            frames,
            step,
        }))
    }
}

/// One glTF animation sampled for one skeleton.
struct Sampled {
    name: String,
    /// Key times, seconds, strictly increasing.
    times: Vec<f64>,
    /// Per time, the (offset, rotation) of every Kinema joint relative to its parent.
    frames: Vec<Vec<(DVec3, DQuat)>>,
    /// Every channel is STEP.
    step: bool,
}

/// The Kinema names an imported joint became: `(slide, turn)`, where `slide` is the
/// translational joint carrying its offset (the same name as `turn` for one that only
/// moves, `None` for one that only turns) and `turn` the joint carrying its rotation.
type JointNames = (Option<String>, String);

/// Nodes in the skin's set with no ancestor in the set.
fn top_joints(parent: &[Option<usize>], set: &[usize], in_set: &HashSet<usize>) -> Vec<usize> {
    let joint_ancestor = |mut x: usize| {
        let mut steps = 0;
        while let Some(p) = parent[x] {
            if in_set.contains(&p) {
                return Some(p);
            }
            x = p;
            steps += 1;
            if steps > parent.len() {
                break;
            }
        }
        None
    };
    set.iter()
        .copied()
        .filter(|j| joint_ancestor(*j).is_none())
        .collect()
}

/// Node `x` and its ancestors, nearest first (cut at the node count, so a cycle ends).
fn ancestors(parent: &[Option<usize>], x: usize) -> Vec<usize> {
    let mut v = vec![x];
    let mut cur = x;
    while let Some(p) = parent[cur] {
        v.push(p);
        cur = p;
        if v.len() > parent.len() {
            break;
        }
    }
    v
}

/// The root: the single top joint, or the lowest common ancestor of all tops; `(None,
/// true)` when they have none, and a synthetic root at the origin is to carry them.
fn choose_root(
    parent: &[Option<usize>],
    tops: &[usize],
    name: &str,
    notes: &mut Vec<String>,
) -> (Option<usize>, bool) {
    if tops.len() == 1 {
        return (tops.first().copied(), false);
    }
    let Some(first) = tops.first() else {
        return (None, false);
    };
    let common: Vec<usize> = ancestors(parent, *first)
        .into_iter()
        .skip(1)
        .filter(|a| tops.iter().all(|t| ancestors(parent, *t).contains(a)))
        .collect();
    let root = common.first().copied();
    notes.push(format!(
        "skin `{name}` has {} top joints: {} is used as the root",
        tops.len(),
        root.map_or("a new joint `root` at the origin".to_string(), |r| format!(
            "their common parent node {r}"
        ))
    ));
    (root, root.is_none())
}

/// Which Kinema joints move in any sampled frame: `(offset moves, rotation moves)` per
/// joint, the root (joint 0) never flagged (it is a 6-DOF root either way).
fn moving_joints(sampled: &[Sampled], rest_locals: &[(DVec3, DQuat)]) -> (Vec<bool>, Vec<bool>) {
    let k_len = rest_locals.len();
    let mut moves_t = vec![false; k_len];
    let mut moves_r = vec![false; k_len];
    for anim in sampled {
        for f in &anim.frames {
            for k in 1..k_len {
                let (o, r) = f[k];
                let (o0, r0) = rest_locals[k];
                moves_t[k] |= (o - o0).length() > 1e-6 * (1.0 + o0.length());
                moves_r[k] |= r.dot(r0).abs() < 1.0 - 1e-12;
            }
        }
    }
    (moves_t, moves_r)
}

/// Adds the joint(s) of one non-root imported node under `parent`, by what moves in its
/// animations `(offset, rotation)`: both, a translational joint carrying a free one; the
/// offset only, a translational joint; else a free joint. `bone` is `(parent, rest offset
/// (m, parent frame), rest rotation)`.
fn add_imported_joint(
    b: &mut SkeletonBuilder,
    bone: (DraftId, DVec3, DQuat),
    raw: &str,
    (moves_t, moves_r): (bool, bool),
    used: &mut HashSet<String>,
    notes: &mut Vec<String>,
) -> Result<(DraftId, JointNames), ImportError> {
    let (parent, offset, rest) = bone;
    let slide_axes = || JointKind::translational(&[DVec3::X, DVec3::Y, DVec3::Z]);
    if moves_t && moves_r {
        let slide = unique_name(&format!("{raw}_slide"), used, notes);
        let turn = unique_name(raw, used, notes);
        notes.push(format!(
            "`{turn}` moves and turns: imported as translational `{slide}` carrying free `{turn}`"
        ));
        let s = b.add_joint(parent, JointDef::new(slide.clone(), slide_axes(), offset))?;
        let d = b.add_joint(
            s,
            JointDef::new(turn.clone(), JointKind::Free, DVec3::ZERO).with_rest(rest),
        )?;
        Ok((d, (Some(slide), turn)))
    } else if moves_t {
        let n = unique_name(raw, used, notes);
        notes.push(format!(
            "`{n}` moves without turning: imported as a translational joint"
        ));
        let d = b.add_joint(
            parent,
            JointDef::new(n.clone(), slide_axes(), offset).with_rest(rest),
        )?;
        Ok((d, (Some(n.clone()), n)))
    } else {
        let n = unique_name(raw, used, notes);
        let d = b.add_joint(
            parent,
            JointDef::new(n.clone(), JointKind::Free, offset).with_rest(rest),
        )?;
        Ok((d, (None, n)))
    }
}

/// The pose of one sampled frame `f` (joint locals) on the imported skeleton: the root's
/// coordinates and rotation relative to its rest, each slide's offset change and each
/// turn's rotation relative to its rest.
fn keyed_pose(
    skeleton: &Skeleton,
    f: &[(DVec3, DQuat)],
    rest_locals: &[(DVec3, DQuat)],
    names: &[JointNames],
) -> Result<Pose, ImportError> {
    let mut pose = Pose::rest(skeleton);
    for (k, (slide, turn)) in names.iter().enumerate() {
        let (o, r) = f[k];
        let (o0, r0) = rest_locals[k];
        let turn_id = skeleton.find(turn)?;
        if k == 0 {
            let inv = r0.inverse();
            pose.set_coords(skeleton, turn_id, &(inv * (o - o0)).to_array())?;
            pose.set_rotation(skeleton, turn_id, inv * r)?;
            continue;
        }
        match slide {
            Some(s) if s != turn => {
                let sid = skeleton.find(s)?;
                pose.set_coords(skeleton, sid, &(o - o0).to_array())?;
                pose.set_rotation(skeleton, turn_id, r0.inverse() * r)?;
            }
            Some(_) => pose.set_coords(skeleton, turn_id, &(r0.inverse() * (o - o0)).to_array())?,
            None => pose.set_rotation(skeleton, turn_id, r0.inverse() * r)?,
        }
    }
    Ok(pose)
}

/// The frame rate suggested by key spacing: `1 / median(dt)`, rounded to a whole rate when
/// within 0.1 % of one; 30 for a single key.
fn guess_fps(times: &[f64]) -> f64 {
    let mut dts: Vec<f64> = times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .collect();
    if dts.is_empty() {
        return 30.0;
    }
    dts.sort_by(f64::total_cmp);
    let fps = 1.0 / dts[dts.len() / 2];
    let whole = fps.round();
    if whole >= 1.0 && (fps - whole).abs() < 1e-3 * whole {
        whole
    } else {
        fps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fps_guess() {
        let t: Vec<f64> = (0..10).map(|k| f64::from(k as f32 / 24.0)).collect();
        assert_eq!(guess_fps(&t), 24.0);
        assert_eq!(guess_fps(&[0.0]), 30.0);
    }
}

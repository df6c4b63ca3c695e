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
        let tops: Vec<usize> = set
            .iter()
            .copied()
            .filter(|j| joint_ancestor(*j).is_none())
            .collect();
        let ancestors = |x: usize| {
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
        };
        // The root: the single top joint, or the lowest common ancestor of all tops.
        let mut root: Option<usize> = None;
        let mut synthetic = false;
        if tops.len() == 1 {
            root = tops.first().copied();
        } else if let Some(first) = tops.first() {
            let common: Vec<usize> = ancestors(*first)
                .into_iter()
                .skip(1)
                .filter(|a| tops.iter().all(|t| ancestors(*t).contains(a)))
                .collect();
            root = common.first().copied();
            synthetic = root.is_none();
            notes.push(format!(
                "skin `{name}` has {} top joints: {} is used as the root",
                tops.len(),
                root.map_or("a new joint `root` at the origin".to_string(), |r| format!(
                    "their common parent node {r}"
                ))
            ));
        }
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
            for a in ancestors(j) {
                has_joint_below[a] = true;
            }
        }
        let root_node = root;
        let mut stack: Vec<(usize, Option<usize>)> = starts
            .iter()
            .rev()
            .map(|n| (*n, if synthetic { Some(0) } else { None }))
            .collect();
        while let Some((x, kp)) = stack.pop() {
            let is_joint = in_set.contains(&x) || Some(x) == root_node;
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

    #[allow(clippy::type_complexity)]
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
        // Which nodes move this skeleton: joints, effectors and their ancestors.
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
        // Sample every animation that touches this skeleton.
        let mut sampled: Vec<(String, Vec<f64>, Vec<Vec<(DVec3, DQuat)>>, bool)> = Vec::new();
        for (name, channels) in anims {
            let mine: Vec<&ChannelKeys> = channels
                .iter()
                .filter(|c| relevant.contains(&c.node))
                .collect();
            if mine.is_empty() {
                continue;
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
            sampled.push((name.clone(), times, frames, step));
        }
        // Joint kinds: does the offset or the rotation move?
        let k_len = self.joints.len();
        let mut moves_t = vec![false; k_len];
        let mut moves_r = vec![false; k_len];
        for (_, _, frames, _) in &sampled {
            for f in frames {
                for k in 1..k_len {
                    let (o, r) = f[k];
                    let (o0, r0) = rest_locals[k];
                    moves_t[k] |= (o - o0).length() > 1e-6 * (1.0 + o0.length());
                    moves_r[k] |= r.dot(r0).abs() < 1.0 - 1e-12;
                }
            }
        }
        let mut used = HashSet::new();
        let mut b = SkeletonBuilder::new(unique_name(
            &self.name,
            &mut HashSet::new(),
            &mut Vec::new(),
        ));
        let mut drafts: Vec<DraftId> = Vec::with_capacity(k_len);
        let mut names: Vec<(Option<String>, String)> = Vec::with_capacity(k_len);
        for k in 0..k_len {
            let raw = match self.joints[k] {
                Some(node) => self.reader.root.nodes[node]
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("node{node}")),
                None => "root".into(),
            };
            let (offset, rest) = rest_locals[k];
            let Some(p) = self.kparent[k] else {
                let n = unique_name(&raw, &mut used, notes);
                drafts.push(b.add_root_def(
                    JointDef::new(n.clone(), JointKind::Root, offset).with_rest(rest),
                )?);
                names.push((Some(n.clone()), n));
                continue;
            };
            let parent = drafts[p];
            let d = if moves_t[k] && moves_r[k] {
                let slide = unique_name(&format!("{raw}_slide"), &mut used, notes);
                let turn = unique_name(&raw, &mut used, notes);
                notes.push(format!("`{turn}` moves and turns: imported as translational `{slide}` carrying free `{turn}`"));
                let s = b.add_joint(
                    parent,
                    JointDef::new(
                        slide.clone(),
                        JointKind::translational(&[DVec3::X, DVec3::Y, DVec3::Z]),
                        offset,
                    ),
                )?;
                let d = b.add_joint(
                    s,
                    JointDef::new(turn.clone(), JointKind::Free, DVec3::ZERO).with_rest(rest),
                )?;
                names.push((Some(slide), turn));
                d
            } else if moves_t[k] {
                let n = unique_name(&raw, &mut used, notes);
                notes.push(format!(
                    "`{n}` moves without turning: imported as a translational joint"
                ));
                let d = b.add_joint(
                    parent,
                    JointDef::new(
                        n.clone(),
                        JointKind::translational(&[DVec3::X, DVec3::Y, DVec3::Z]),
                        offset,
                    )
                    .with_rest(rest),
                )?;
                names.push((Some(n.clone()), n));
                d
            } else {
                let n = unique_name(&raw, &mut used, notes);
                let d = b.add_joint(
                    parent,
                    JointDef::new(n.clone(), JointKind::Free, offset).with_rest(rest),
                )?;
                names.push((None, n));
                d
            };
            drafts.push(d);
        }
        let rest_world_frames: Vec<(DVec3, DQuat)> = (0..k_len)
            .map(|k| self.joint_frame(k, &rest_worlds))
            .collect();
        for &(node, j) in &self.effectors {
            let raw = self.reader.root.nodes[node]
                .name
                .clone()
                .unwrap_or_else(|| format!("node{node}"));
            let n = unique_name(&raw, &mut used, notes);
            let (jp, jr) = rest_world_frames[j];
            let (ep, _) = frame_of(&rest_worlds[node]);
            b.add_effector(drafts[j], n, jr.inverse() * (ep - jp))?;
        }
        let skeleton = b.build()?;
        let mut animations = Vec::new();
        let mut used_anim = HashSet::new();
        for (name, times, frames, step) in sampled {
            let mut poses = Vec::with_capacity(frames.len());
            for f in &frames {
                let mut pose = Pose::rest(&skeleton);
                for k in 0..k_len {
                    let (o, r) = f[k];
                    let (o0, r0) = rest_locals[k];
                    let (slide, turn) = &names[k];
                    let turn_id = skeleton.find(turn)?;
                    if k == 0 {
                        let inv = r0.inverse();
                        pose.set_coords(&skeleton, turn_id, &(inv * (o - o0)).to_array())?;
                        pose.set_rotation(&skeleton, turn_id, inv * r)?;
                        continue;
                    }
                    match slide {
                        Some(s) if s != turn => {
                            let sid = skeleton.find(s)?;
                            pose.set_coords(&skeleton, sid, &(o - o0).to_array())?;
                            pose.set_rotation(&skeleton, turn_id, r0.inverse() * r)?;
                        }
                        Some(_) => pose.set_coords(
                            &skeleton,
                            turn_id,
                            &(r0.inverse() * (o - o0)).to_array(),
                        )?,
                        None => pose.set_rotation(&skeleton, turn_id, r0.inverse() * r)?,
                    }
                }
                poses.push(pose);
            }
            let fps = guess_fps(&times);
            animations.push(ImportedAnimation {
                name: unique_name(&name, &mut used_anim, notes),
                skeleton: SkeletonIndex(skeleton_index),
                fps,
                times,
                frames: poses,
                interpolation: if step {
                    Interpolation::Step
                } else {
                    Interpolation::Linear
                },
            });
        }
        Ok(Some((skeleton, animations)))
    }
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

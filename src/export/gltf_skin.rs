//! glTF skins into Kinema skeletons, and sampled glTF channels into keyed poses (the second
//! half of the glTF reader, see `gltf_read.rs` for what becomes what).

use std::collections::{HashMap, HashSet};

use glam::{DMat4, DQuat, DVec3};
use gltf_json::animation::{Interpolation as GltfInterpolation, Property};

use super::ImportError;
use super::channels::Interpolation;
use super::gltf_bind::differs;
use super::gltf_read::{ChannelKeys, NodeTree, Reader, Trs, sample};
use super::gltf_read_motion::{
    DENSE_TOLERANCE, JointKeys, Keyed, needs_dense, pieces, sampling_rate, scale_moves, union_times,
};
use super::imported::{ImportedAnimation, UsedNames, unique_name};
use crate::model::SkeletonIndex;
use crate::pose::Pose;
use crate::skeleton::{DraftId, JointDef, JointId, JointKind, Skeleton, SkeletonBuilder};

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
    /// Every node, parents first.
    order: &'r [usize],
    /// Every node's rest local: the bind pose for skinned joints (see `gltf_bind.rs`).
    rest: &'r [Trs],
    /// Every node's own TRS: the state the file shows, and what unanimated channels hold
    /// while an animation plays.
    nodes: &'r [Trs],
    name: String,
    /// Kinema joints in build order: the node each one reads, `None` for a synthetic root.
    joints: Vec<Option<usize>>,
    /// Kinema parent of each joint (index into `joints`).
    kparent: Vec<Option<usize>>,
    /// Effector nodes and their joint.
    effectors: Vec<(usize, usize)>,
    /// Per node, what it is in this skeleton.
    role: Vec<Role>,
}

/// What a glTF node is in the skeleton being read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    /// A Kinema joint.
    Joint,
    /// An effector.
    Effector,
    /// Neither: folded into the offsets below it, or not part of this skeleton.
    Other,
}

impl<'r, 'a> SkeletonReader<'r, 'a> {
    /// The joints and effectors of joint set `set`: the root choice, then the one
    /// depth-first walk over the node tree that sorts each node into a joint, a folded node
    /// or an effector.
    pub(super) fn new(
        reader: &'r Reader<'a>,
        tree: &'r NodeTree,
        (rest, nodes): (&'r [Trs], &'r [Trs]),
        name: String,
        set: &[usize],
        notes: &mut Vec<String>,
    ) -> Self {
        let parent = tree.parent.as_slice();
        let mut in_set = vec![false; tree.len()];
        for &j in set {
            in_set[j] = true;
        }
        let tops = top_joints(tree, set, &in_set);
        let (skin_root, synthetic) = choose_root(parent, &tops, &name, notes);
        // Animated nodes above the root are joints too (the topmost becomes the root), so
        // that their motion composes exactly between keys instead of being folded in.
        let animated = animated_nodes(reader);
        let path = skin_root.map_or_else(Vec::new, |r| animated_path(parent, r, &animated));
        let on_path: HashSet<usize> = path.iter().copied().collect();
        let root = path.last().copied().or(skin_root);
        if let Some(&top) = path.last() {
            notes.push(animated_root_note(reader, top));
        }
        let mut s = Self {
            reader,
            parent,
            order: &tree.order,
            rest,
            nodes,
            name,
            joints: Vec::new(),
            kparent: Vec::new(),
            effectors: Vec::new(),
            role: vec![Role::Other; tree.len()],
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
        let has_joint_below = has_joint_below(parent, set);
        let mut stack: Vec<(usize, Option<usize>)> = starts
            .iter()
            .rev()
            .map(|n| (*n, if synthetic { Some(0) } else { None }))
            .collect();
        while let Some((x, kp)) = stack.pop() {
            let on_path_x = on_path.contains(&x);
            let is_joint = in_set[x] || Some(x) == root || (on_path_x && animated.contains(&x));
            let here = if is_joint {
                s.joints.push(Some(x));
                s.kparent.push(kp);
                s.role[x] = Role::Joint;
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
                        s.role[x] = Role::Effector;
                    }
                    continue;
                }
                kp
            };
            for &c in tree.children(x).iter().rev() {
                // Above the skin's root only the way down to it is followed.
                if !on_path_x || on_path.contains(&c) || Some(c) == skin_root {
                    stack.push((c, here));
                }
            }
        }
        s
    }

    /// World matrices of every node for the given local transforms (parents first).
    fn worlds(&self, locals: &[Trs]) -> Vec<DMat4> {
        let mut w = vec![DMat4::IDENTITY; locals.len()];
        for &i in self.order {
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

    /// Builds the skeleton (joint kinds from what moves, effectors), its animations as
    /// keyed poses, and the pose its nodes hold when that is not its rest (a file posed
    /// away from its bind pose); `None` for an empty joint set. What the script cannot carry
    /// exactly goes to `lossy` (and to `notes`).
    pub(super) fn build(
        self,
        anims: &[(String, Vec<ChannelKeys>)],
        skeleton_index: usize,
        notes: &mut Vec<String>,
        lossy: &mut Vec<String>,
    ) -> Result<Option<BuiltSkeleton>, ImportError> {
        if self.joints.is_empty() {
            return Ok(None);
        }
        let rest_worlds = self.worlds(self.rest);
        let rest_locals = self.locals(&rest_worlds);
        let relevant = self.relevant_nodes();
        let mut sampled: Vec<Sampled> = Vec::new();
        for (name, channels) in anims {
            if let Some(s) = self.sample(name, channels, &relevant)? {
                sampled.push(s);
            }
        }
        let node_state = self.node_state(&relevant);
        self.scale_notes(&relevant, anims, lossy);
        let (skeleton, names) = self.build_skeleton(
            &sampled,
            node_state.as_deref(),
            &rest_worlds,
            &rest_locals,
            notes,
        )?;
        let ids = joint_ids(&skeleton, &names)?;
        let pose = match &node_state {
            Some(f) => Some(keyed_pose(&skeleton, f, &rest_locals, &ids)?),
            None => None,
        };
        let built = Built {
            skeleton,
            names,
            ids,
            rest_locals,
            index: SkeletonIndex(skeleton_index),
        };
        let mut animations = Vec::new();
        let mut used_anim = UsedNames::default();
        for anim in sampled {
            let name = unique_name(&anim.name, &mut used_anim, notes);
            animations.push(built.animation(anim, name, lossy)?);
        }
        lossy.dedup();
        notes.extend(lossy.iter().cloned());
        Ok(Some((built.skeleton, animations, pose)))
    }

    /// The Kinema joint locals the file's node TRS give, when a node of this skeleton holds
    /// other than its rest (its bind pose): the pose the file shows, kept beside the rest.
    fn node_state(&self, relevant: &HashSet<usize>) -> Option<Vec<(DVec3, DQuat)>> {
        relevant
            .iter()
            .any(|&n| differs(&self.nodes[n], &self.rest[n]))
            .then(|| self.locals(&self.worlds(self.nodes)))
    }

    /// The skeleton: the root, each joint as what moves in the samples makes it, the
    /// effectors; and the Kinema names each joint became.
    fn build_skeleton(
        &self,
        sampled: &[Sampled],
        node_state: Option<&[(DVec3, DQuat)]>,
        rest_worlds: &[DMat4],
        rest_locals: &[(DVec3, DQuat)],
        notes: &mut Vec<String>,
    ) -> Result<(Skeleton, Vec<JointNames>), ImportError> {
        let frames = sampled
            .iter()
            .flat_map(|a| a.frames.iter().map(Vec::as_slice))
            .chain(node_state);
        let (moves_t, moves_r) = moving_joints(frames, rest_locals);
        let mut used = UsedNames::default();
        let mut b = SkeletonBuilder::new(unique_name(
            &self.name,
            &mut UsedNames::default(),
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
            .map(|k| self.joint_frame(k, rest_worlds))
            .collect();
        for &(node, j) in &self.effectors {
            let n = unique_name(&self.node_name(node), &mut used, notes);
            let (jp, jr) = rest_world_frames[j];
            let (ep, _) = frame_of(&rest_worlds[node]);
            b.add_effector(drafts[j], n, jr.inverse() * (ep - jp))?;
        }
        Ok((b.build()?, names))
    }

    /// Says which scales the joints cannot carry: a node's rest scale other than 1 (kept in
    /// the offsets below it, so the world joint positions are the file's, but not in the
    /// joints' own frames) and scale channels that change (sampled into offsets).
    fn scale_notes(
        &self,
        relevant: &HashSet<usize>,
        anims: &[(String, Vec<ChannelKeys>)],
        lossy: &mut Vec<String>,
    ) {
        let mut nodes: Vec<usize> = relevant.iter().copied().collect();
        nodes.sort_unstable();
        // The nodes with a scale channel that changes, found once (asked node by node of
        // every channel, 100,000 nodes and 10,000 channels took 10^9 steps).
        let scaled: HashSet<usize> = anims
            .iter()
            .flat_map(|(_, chs)| chs.iter())
            .filter(|c| c.property == Property::Scale && scale_moves(c))
            .map(|c| c.node)
            .collect();
        for n in nodes {
            let s = self.rest[n].s;
            if (s - DVec3::ONE).abs().max_element() > 1e-6 {
                lossy.push(format!(
                    "node `{}` has the scale ({}, {}, {}): Kinema joints carry no scale, so it is kept only in the offsets below it (world joint positions are the file's) and dropped from the joints' own frames",
                    self.node_name(n), s.x, s.y, s.z
                ));
            }
            if scaled.contains(&n) {
                lossy.push(format!(
                    "node `{}` has a scale channel: Kinema joints carry no scale, so its effect on the joints below it is sampled densely into their offsets (within {DENSE_TOLERANCE} m) and dropped from the joints' own frames",
                    self.node_name(n)
                ));
            }
        }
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

    /// Samples animation `name` at the union of its key times (within 1e-7 s), plus the
    /// dense samples of the stretches the language cannot interpolate as the file does
    /// (see `gltf_read_motion.rs`), as Kinema joint locals per time; `None` when none of its
    /// channels touches this skeleton.
    fn sample(
        &self,
        name: &str,
        channels: &[ChannelKeys],
        relevant: &HashSet<usize>,
    ) -> Result<Option<Sampled>, ImportError> {
        let mine: Vec<&ChannelKeys> = channels
            .iter()
            .filter(|c| relevant.contains(&c.node))
            .filter(|c| c.property != Property::Scale || scale_moves(c))
            .collect();
        if mine.is_empty() {
            return Ok(None);
        }
        let keys = union_times(&mine);
        let joint_keys = self.joint_keys(&mine);
        let dense: Vec<&ChannelKeys> = mine
            .iter()
            .copied()
            .filter(|c| needs_dense(c) || self.is_folded(c.node))
            .collect();
        // One frame per distinct key time, each of every joint: bounded by the frame
        // budget before allocating (keys spread over many channels multiply).
        crate::anim::check_joint_frames(keys.len() as f64, self.joints.len())?;
        let mut locals = self.nodes.to_vec();
        let mut eval = |t: f64| {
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
            self.locals(&self.worlds(&locals))
        };
        let mut times = Vec::with_capacity(keys.len());
        let mut added = 0;
        for (i, &t0) in keys.iter().enumerate() {
            times.push(t0);
            let Some(&t1) = keys.get(i + 1) else { break };
            if dense.iter().any(|c| spans(c, t0, t1)) {
                let n = pieces(t0, t1, &self.kparent, &joint_keys, &mut eval);
                times.extend((1..n).map(|k| t0 + (t1 - t0) * k as f64 / n as f64));
                added += n - 1;
                crate::anim::check_joint_frames(times.len() as f64, self.joints.len())?;
            }
        }
        let frames = times.iter().map(|&t| eval(t)).collect();
        let dense_nodes: Vec<String> = {
            let mut v: Vec<String> = dense.iter().map(|c| self.node_name(c.node)).collect();
            v.dedup();
            v
        };
        Ok(Some(Sampled {
            name: name.to_string(),
            fps: sampling_rate(&keys),
            times,
            frames,
            step: mine
                .iter()
                .all(|c| c.interpolation == GltfInterpolation::Step),
            joint_keys,
            dense: (added > 0).then_some((dense_nodes, added)),
        }))
    }

    /// How each Kinema joint's offset and rotation are keyed by `mine`: its node's own
    /// translation and rotation channels; channels of nodes folded between it and its
    /// Kinema parent, and a changing scale of its parent node, make it dense.
    ///
    /// Linear in the nodes and channels: the channels are looked up by node, and whether a
    /// folded node between a node and the joint above it is animated is carried down the
    /// tree once (asked of every channel for every joint, a 100,000-node file with 10,000
    /// channels took 10^9 steps).
    fn joint_keys(&self, mine: &[&ChannelKeys]) -> Vec<JointKeys> {
        let mut on: HashMap<usize, Vec<&ChannelKeys>> = HashMap::new();
        for c in mine {
            on.entry(c.node).or_default().push(c);
        }
        let on = |node: usize| on.get(&node).map_or(&[][..], Vec::as_slice);
        // Per node: some node strictly between it and its nearest joint ancestor (or the
        // top, when none) has a channel.
        let mut folded_above = vec![false; self.parent.len()];
        for &x in self.order {
            if let Some(p) = self.parent[x] {
                folded_above[x] =
                    self.role[p] != Role::Joint && (folded_above[p] || !on(p).is_empty());
            }
        }
        (0..self.joints.len())
            .map(|k| {
                let mut keys = JointKeys::default();
                let Some(n) = self.joints[k] else {
                    return keys;
                };
                for c in on(n) {
                    match c.property {
                        Property::Translation => keys.t = keys.t.and(Keyed::of(c.interpolation)),
                        Property::Rotation => keys.r = keys.r.and(Keyed::of(c.interpolation)),
                        _ => {}
                    }
                }
                if folded_above[n] {
                    keys.t = keys.t.and(Keyed::Dense);
                    keys.r = keys.r.and(Keyed::Dense);
                }
                let stop = self.kparent[k].and_then(|p| self.joints[p]);
                if let Some(a) = stop
                    && on(a).iter().any(|c| c.property == Property::Scale)
                {
                    keys.t = keys.t.and(Keyed::Dense);
                }
                keys
            })
            .collect()
    }

    /// Whether `node` is folded into a joint: neither a joint nor an effector of this
    /// skeleton (an animated one then moves the joints below it as no joint of theirs can).
    fn is_folded(&self, node: usize) -> bool {
        self.role[node] == Role::Other
    }
}

/// Whether channel `c` has keys on both sides of some time inside `(t0, t1)`, so that it
/// changes there.
fn spans(c: &ChannelKeys, t0: f64, t1: f64) -> bool {
    match (c.times.first(), c.times.last()) {
        (Some(&a), Some(&b)) => a < t1 - 1e-9 && b > t0 + 1e-9,
        _ => false,
    }
}

/// A built skeleton and what its animations need to become keyed poses.
struct Built {
    skeleton: Skeleton,
    names: Vec<JointNames>,
    /// The joints of `names`, found once.
    ids: Vec<JointIds>,
    rest_locals: Vec<(DVec3, DQuat)>,
    index: SkeletonIndex,
}

impl Built {
    /// One sampled animation as keyed poses, each Kinema joint with the interpolation of
    /// the channels it was read from.
    fn animation(
        &self,
        anim: Sampled,
        name: String,
        lossy: &mut Vec<String>,
    ) -> Result<ImportedAnimation, ImportError> {
        let frames = anim
            .frames
            .iter()
            .map(|f| keyed_pose(&self.skeleton, f, &self.rest_locals, &self.ids))
            .collect::<Result<Vec<_>, _>>()?;
        let mut modes = vec![Interpolation::Linear; self.skeleton.len()];
        for (((_, turn), &(slide_id, turn_id)), keys) in
            self.names.iter().zip(&self.ids).zip(&anim.joint_keys)
        {
            let mut set = |id: JointId, keyed: Keyed| modes[id.index()] = keyed.interpolation();
            match slide_id {
                Some(s) if s != turn_id => {
                    set(s, keys.t);
                    set(turn_id, keys.r);
                }
                _ => {
                    let both = keys.t.and(keys.r);
                    if matches!(
                        (keys.t, keys.r),
                        (Keyed::Step, Keyed::Linear) | (Keyed::Linear, Keyed::Step)
                    ) {
                        lossy.push(format!(
                            "animation `{name}`: `{turn}` has STEP and LINEAR channels but one interpolation in Kinema: both are interpolated linearly"
                        ));
                    }
                    set(turn_id, both);
                }
            }
        }
        if let Some((nodes, added)) = &anim.dense {
            lossy.push(format!(
                "animation `{name}`: the channels of {} are sampled densely ({added} keys added between the file's keys, within {DENSE_TOLERANCE} m of the file's curves): the language has no CUBICSPLINE tangents, joint scale or folded animated nodes",
                nodes.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
            ));
        }
        Ok(ImportedAnimation {
            name,
            skeleton: self.index,
            fps: anim.fps,
            times: anim.times,
            frames,
            interpolation: if anim.step {
                Interpolation::Step
            } else {
                Interpolation::Linear
            },
            joint_interpolation: modes,
        })
    }
}

/// A skeleton read from a skin, its animations as keyed poses, and the pose its nodes hold
/// when that is not its rest.
pub(super) type BuiltSkeleton = (Skeleton, Vec<ImportedAnimation>, Option<Pose>);

/// One glTF animation sampled for one skeleton.
struct Sampled {
    name: String,
    /// The sampling rate (frames per second) its keys suggest.
    fps: f64,
    /// Key times, seconds, strictly increasing.
    times: Vec<f64>,
    /// Per time, the (offset, rotation) of every Kinema joint relative to its parent.
    frames: Vec<Vec<(DVec3, DQuat)>>,
    /// Every channel is STEP.
    step: bool,
    /// How each Kinema joint (by build index) is keyed.
    joint_keys: Vec<JointKeys>,
    /// The nodes whose channels were sampled densely, and how many samples that added.
    dense: Option<(Vec<String>, usize)>,
}

/// The Kinema names an imported joint became: `(slide, turn)`, where `slide` is the
/// translational joint carrying its offset (the same name as `turn` for one that only
/// moves, `None` for one that only turns) and `turn` the joint carrying its rotation.
type JointNames = (Option<String>, String);

/// The joints of [`JointNames`]: `(slide, turn)`, `slide` the same joint as `turn` for a
/// joint that only moves.
type JointIds = (Option<JointId>, JointId);

/// The joint of each name in `names`, found once for all frames (each frame's pose looked
/// every joint up by name).
fn joint_ids(skeleton: &Skeleton, names: &[JointNames]) -> Result<Vec<JointIds>, ImportError> {
    names
        .iter()
        .map(|(slide, turn)| {
            let slide = slide.as_deref().map(|s| skeleton.find(s)).transpose()?;
            Ok((slide, skeleton.find(turn)?))
        })
        .collect()
}

/// The nodes any animation channel (translation, rotation, scale) targets.
fn animated_nodes(reader: &Reader<'_>) -> HashSet<usize> {
    reader
        .root
        .animations
        .iter()
        .flat_map(|a| a.channels.iter())
        .filter(|c| {
            !matches!(
                c.target.path,
                gltf_json::validation::Checked::Valid(Property::MorphTargetWeights)
            )
        })
        .map(|c| c.target.node.value())
        .collect()
}

/// The ancestors of `root` up to the topmost animated one, nearest first (empty when none
/// above `root` is animated).
fn animated_path(parent: &[Option<usize>], root: usize, animated: &HashSet<usize>) -> Vec<usize> {
    let above: Vec<usize> = ancestors(parent, root).into_iter().skip(1).collect();
    match above.iter().rposition(|a| animated.contains(a)) {
        Some(top) => above[..=top].to_vec(),
        None => Vec::new(),
    }
}

/// Nodes in the skin's set with no ancestor in the set (`in_set`, per node), found by
/// carrying "below a joint" down the tree once (walking up from every joint took a chain's
/// depth per joint: 5 x 10^9 steps for a chain of 100,000).
fn top_joints(tree: &NodeTree, set: &[usize], in_set: &[bool]) -> Vec<usize> {
    let mut below = vec![false; tree.len()];
    for &x in &tree.order {
        if let Some(p) = tree.parent[x] {
            below[x] = in_set[p] || below[p];
        }
    }
    set.iter().copied().filter(|&j| !below[j]).collect()
}

/// The note that animated node `top` above the skin's joints became the root joint.
fn animated_root_note(reader: &Reader<'_>, top: usize) -> String {
    format!(
        "node {} above the skin's joints is animated: imported as the root joint `{}` so that its motion composes exactly",
        top,
        reader.root.nodes[top]
            .name
            .clone()
            .unwrap_or_else(|| format!("node{top}"))
    )
}

/// Per node, whether a joint of `set` lies below it (or is it): each joint's ancestors are
/// flagged up to the first one flagged already, so each node is flagged once.
fn has_joint_below(parent: &[Option<usize>], set: &[usize]) -> Vec<bool> {
    let mut below = vec![false; parent.len()];
    for &j in set {
        let mut cur = Some(j);
        while let Some(a) = cur {
            if below[a] {
                break;
            }
            below[a] = true;
            cur = parent[a];
        }
    }
    below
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
    let Some(&first) = tops.first() else {
        return (None, false);
    };
    let root = common_ancestor(parent, first, &tops[1..]);
    notes.push(format!(
        "skin `{name}` has {} top joints: {} is used as the root",
        tops.len(),
        root.map_or("a new joint `root` at the origin".to_string(), |r| format!(
            "their common parent node {r}"
        ))
    ));
    (root, root.is_none())
}

/// The nearest node above `first` that is an ancestor of every node in `others` (or is
/// one), if any: each node is visited once, however deep the tree (the ancestors of every
/// top were listed and searched for each ancestor of the first, cubic in the depth).
fn common_ancestor(parent: &[Option<usize>], first: usize, others: &[usize]) -> Option<usize> {
    const NONE: usize = usize::MAX;
    const UNSEEN: usize = usize::MAX - 1;
    // The ancestors of `first`, nearest first, and each one's place among them.
    let above: Vec<usize> = ancestors(parent, first).into_iter().skip(1).collect();
    let mut place = vec![UNSEEN; parent.len()];
    for (k, &a) in above.iter().enumerate() {
        place[a] = k;
    }
    // For every node walked from the others: the place of its nearest ancestor (or itself)
    // among `above`, NONE when it has none. The common ancestors are those from the
    // furthest such place up.
    let mut need = 0;
    let mut walked = Vec::new();
    for &t in others {
        let mut cur = Some(t);
        let hit = loop {
            match cur {
                None => break NONE,
                Some(x) if place[x] != UNSEEN => break place[x],
                Some(x) => {
                    walked.push(x);
                    cur = parent[x];
                }
            }
        };
        for x in walked.drain(..) {
            place[x] = hit;
        }
        if hit == NONE {
            return None;
        }
        need = need.max(hit);
    }
    above.get(need).copied()
}

/// Which Kinema joints move in any of `frames` (joint locals: the sampled animations' and
/// the file's node state): `(offset moves, rotation moves)` per joint, the root (joint 0)
/// never flagged (it is a 6-DOF root either way).
fn moving_joints<'f>(
    frames: impl Iterator<Item = &'f [(DVec3, DQuat)]>,
    rest_locals: &[(DVec3, DQuat)],
) -> (Vec<bool>, Vec<bool>) {
    let k_len = rest_locals.len();
    let mut moves_t = vec![false; k_len];
    let mut moves_r = vec![false; k_len];
    for f in frames {
        for k in 1..k_len {
            let (o, r) = f[k];
            let (o0, r0) = rest_locals[k];
            moves_t[k] |= (o - o0).length() > 1e-6 * (1.0 + o0.length());
            moves_r[k] |= r.dot(r0).abs() < 1.0 - 1e-12;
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
    used: &mut UsedNames,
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
    ids: &[JointIds],
) -> Result<Pose, ImportError> {
    let mut pose = Pose::rest(skeleton);
    for (k, &(slide, turn_id)) in ids.iter().enumerate() {
        let (o, r) = f[k];
        let (o0, r0) = rest_locals[k];
        if k == 0 {
            let inv = r0.inverse();
            pose.set_coords(skeleton, turn_id, &(inv * (o - o0)).to_array())?;
            pose.set_rotation(skeleton, turn_id, inv * r)?;
            continue;
        }
        match slide {
            Some(sid) if sid != turn_id => {
                pose.set_coords(skeleton, sid, &(o - o0).to_array())?;
                pose.set_rotation(skeleton, turn_id, r0.inverse() * r)?;
            }
            Some(_) => pose.set_coords(skeleton, turn_id, &(r0.inverse() * (o - o0)).to_array())?,
            None => pose.set_rotation(skeleton, turn_id, r0.inverse() * r)?,
        }
    }
    Ok(pose)
}

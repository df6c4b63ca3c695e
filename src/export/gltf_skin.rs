//! glTF skins into Kinema skeletons, and sampled glTF channels into keyed poses (the second
//! half of the glTF reader, see `gltf_read.rs` for what becomes what).

use std::collections::HashSet;

use glam::{DMat4, DQuat, DVec3};
use gltf_json::animation::{Interpolation as GltfInterpolation, Property};

use super::ImportError;
use super::channels::Interpolation;
use super::gltf_bind::differs;
use super::gltf_read::{ChannelKeys, FileAnimation, Reader, Trs, sample};
use super::gltf_read_motion::{
    DENSE_TOLERANCE, JointKeys, Keyed, needs_dense, pieces, scale_moves, take_rate, union_times,
};
use super::imported::{
    AnimationSource, ImportedAnimation, NamedItem, Renamed, fit_name, point_name, rename_note,
    unique_name,
};
use crate::model::SkeletonIndex;
use crate::pose::Pose;
use crate::skeleton::{DraftId, JointDef, JointKind, Skeleton, SkeletonBuilder, SkeletonError};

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
}

impl<'r, 'a> SkeletonReader<'r, 'a> {
    /// The joints and effectors of joint set `set`: the root choice, then the one
    /// depth-first walk over the node tree that sorts each node into a joint, a folded node
    /// or an effector.
    pub(super) fn new(
        reader: &'r Reader<'a>,
        (parent, children): (&'r [Option<usize>], &'r [Vec<usize>]),
        (rest, nodes): (&'r [Trs], &'r [Trs]),
        name: String,
        set: &[usize],
        notes: &mut Vec<String>,
    ) -> Self {
        let in_set: HashSet<usize> = set.iter().copied().collect();
        let tops = top_joints(parent, set, &in_set);
        let (skin_root, synthetic) = choose_root(parent, &tops, &name, notes);
        // Animated nodes above the root are joints too (the topmost becomes the root), so
        // that their motion composes exactly between keys instead of being folded in.
        let animated = animated_nodes(reader);
        let path = skin_root.map_or_else(Vec::new, |r| animated_path(parent, r, &animated));
        let root = path.last().copied().or(skin_root);
        if let Some(&top) = path.last() {
            notes.push(animated_root_note(reader, top));
        }
        let mut s = Self {
            reader,
            parent,
            rest,
            nodes,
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
        let has_joint_below = has_joint_below(parent, set);
        let mut stack: Vec<(usize, Option<usize>)> = starts
            .iter()
            .rev()
            .map(|n| (*n, if synthetic { Some(0) } else { None }))
            .collect();
        while let Some((x, kp)) = stack.pop() {
            let on_path = path.contains(&x);
            let is_joint =
                in_set.contains(&x) || Some(x) == root || (on_path && animated.contains(&x));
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
                // Above the skin's root only the way down to it is followed.
                if !on_path || path.contains(&c) || Some(c) == skin_root {
                    stack.push((c, here));
                }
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

    /// Builds the skeleton (joint kinds from what moves, effectors), its animations as
    /// keyed poses, and the pose its nodes hold when that is not its rest (a file posed
    /// away from its bind pose); `None` for an empty joint set. What the script cannot carry
    /// exactly goes to `lossy` (and to `notes`), the names changed to `renamed`.
    pub(super) fn build(
        self,
        anims: &[FileAnimation],
        index: SkeletonIndex,
        order: &[usize],
        notes: &mut Vec<String>,
        lossy: &mut Vec<String>,
        renamed: &mut Vec<Renamed>,
    ) -> Result<Option<BuiltSkeleton>, ImportError> {
        if self.joints.is_empty() {
            return Ok(None);
        }
        // This skeleton's sentences of `lossy` (it holds the earlier skeletons' too).
        let lossy_start = lossy.len();
        let rest_worlds = self.worlds(self.rest, order);
        let rest_locals = self.locals(&rest_worlds);
        let relevant = self.relevant_nodes();
        let mut sampled: Vec<Sampled> = Vec::new();
        for anim in anims {
            if let Some(s) = self.sample(anim, &relevant, order, notes)? {
                sampled.push(s);
            }
        }
        let node_state = self.node_state(&relevant, order);
        self.scale_notes(&relevant, anims, lossy);
        let (skeleton, names) = self.build_skeleton(
            &sampled,
            node_state.as_deref(),
            (&rest_worlds, &rest_locals),
            index,
            (notes, renamed),
        )?;
        let pose = match &node_state {
            Some(f) => Some(keyed_pose(&skeleton, f, &rest_locals, &names).map_err(|e| {
                ImportError::gltf("nodes", format!("the pose the nodes hold: {e}"))
            })?),
            None => None,
        };
        let built = Built {
            skeleton,
            names,
            rest_locals,
            index,
        };
        let mut animations = Vec::new();
        let mut used_anim = HashSet::new();
        for anim in sampled {
            let (name, why) = fit_name(&anim.name, &mut used_anim);
            if let Some(why) = why {
                renamed.push(Renamed {
                    skeleton: index,
                    item: NamedItem::Animation,
                    name: name.clone(),
                    file: anim.name.clone(),
                    why,
                    note: Some(notes.len()),
                });
                notes.push(rename_note(
                    "animation ",
                    &name,
                    &anim.name,
                    why,
                    "animation",
                ));
            }
            animations.push(built.animation(anim, name, lossy)?);
        }
        let mut mine = lossy.split_off(lossy_start);
        mine.dedup();
        notes.extend(mine.iter().cloned());
        lossy.extend(mine);
        Ok(Some((built.skeleton, animations, pose)))
    }

    /// The Kinema joint locals the file's node TRS give, when a node of this skeleton holds
    /// other than its rest (its bind pose): the pose the file shows, kept beside the rest.
    fn node_state(
        &self,
        relevant: &HashSet<usize>,
        order: &[usize],
    ) -> Option<Vec<(DVec3, DQuat)>> {
        relevant
            .iter()
            .any(|&n| differs(&self.nodes[n], &self.rest[n]))
            .then(|| self.locals(&self.worlds(self.nodes, order)))
    }

    /// The skeleton: the root, each joint as what moves in the samples makes it, the
    /// effectors; and the Kinema names each joint became.
    fn build_skeleton(
        &self,
        sampled: &[Sampled],
        node_state: Option<&[(DVec3, DQuat)]>,
        (rest_worlds, rest_locals): (&[DMat4], &[(DVec3, DQuat)]),
        index: SkeletonIndex,
        (notes, renamed): (&mut Vec<String>, &mut Vec<Renamed>),
    ) -> Result<(Skeleton, Vec<JointNames>), ImportError> {
        let frames = sampled
            .iter()
            .flat_map(|a| a.frames.iter().map(Vec::as_slice))
            .chain(node_state);
        let (moves_t, moves_r) = moving_joints(frames, rest_locals);
        let mut used = HashSet::new();
        let mut b = SkeletonBuilder::new(unique_name(
            &self.name,
            &mut HashSet::new(),
            &mut Vec::new(),
        ));
        let mut drafts: Vec<DraftId> = Vec::with_capacity(self.joints.len());
        let mut names: Vec<JointNames> = Vec::with_capacity(self.joints.len());
        for (k, &(offset, rest)) in rest_locals.iter().enumerate() {
            // A skeleton error (an offset past f64, say) names the node it was read from.
            let at = |e: SkeletonError| match self.joints[k] {
                Some(node) => super::gltf_read::node_error(node, &e),
                None => ImportError::Skeleton(e),
            };
            let synthetic = self.joints[k].is_none();
            let raw = match self.joints[k] {
                Some(node) => self.node_name(node),
                None => "root".into(),
            };
            let mut namer = Namer {
                used: &mut used,
                notes: &mut *notes,
                renamed: &mut *renamed,
                skeleton: index,
                // The synthetic root has no name in the file.
                from_file: !synthetic,
            };
            let (d, n) = match self.kparent[k] {
                None => {
                    let n = namer.name(&raw);
                    let def = JointDef::new(n.clone(), JointKind::Root, offset).with_rest(rest);
                    (b.add_root_def(def).map_err(at)?, (Some(n.clone()), n))
                }
                Some(p) => {
                    let motion = (moves_t[k], moves_r[k]);
                    let bone = (drafts[p], offset, rest);
                    add_imported_joint(&mut b, bone, &raw, motion, &mut namer).map_err(at)?
                }
            };
            drafts.push(d);
            names.push(n);
        }
        let rest_world_frames: Vec<(DVec3, DQuat)> = (0..self.joints.len())
            .map(|k| self.joint_frame(k, rest_worlds))
            .collect();
        for &(node, j) in &self.effectors {
            let n = point_name(&self.node_name(node), &mut used, notes, renamed, index);
            let (jp, jr) = rest_world_frames[j];
            let (ep, _) = frame_of(&rest_worlds[node]);
            b.add_effector(drafts[j], n, jr.inverse() * (ep - jp))
                .map_err(|e| super::gltf_read::node_error(node, &e))?;
        }
        Ok((b.build()?, names))
    }

    /// Says which scales the joints cannot carry: a node's rest scale other than 1 (kept in
    /// the offsets below it, so the world joint positions are the file's, but not in the
    /// joints' own frames) and scale channels that change (sampled into offsets).
    fn scale_notes(
        &self,
        relevant: &HashSet<usize>,
        anims: &[FileAnimation],
        lossy: &mut Vec<String>,
    ) {
        let mut nodes: Vec<usize> = relevant.iter().copied().collect();
        nodes.sort_unstable();
        for n in nodes {
            let s = self.rest[n].s;
            if (s - DVec3::ONE).abs().max_element() > 1e-6 {
                lossy.push(format!(
                    "node `{}` has the scale ({}, {}, {}): Kinema joints carry no scale, so it is kept only in the offsets below it (world joint positions are the file's) and dropped from the joints' own frames",
                    self.node_name(n), s.x, s.y, s.z
                ));
            }
            let animated = anims.iter().any(|a| {
                a.channels
                    .iter()
                    .any(|c| c.node == n && c.property == Property::Scale && scale_moves(c))
            });
            if animated {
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
        anim: &FileAnimation,
        relevant: &HashSet<usize>,
        order: &[usize],
        notes: &mut Vec<String>,
    ) -> Result<Option<Sampled>, ImportError> {
        let mine: Vec<&ChannelKeys> = anim
            .channels
            .iter()
            .filter(|c| relevant.contains(&c.node))
            .filter(|c| c.property != Property::Scale || scale_moves(c))
            .collect();
        if mine.is_empty() {
            return Ok(None);
        }
        let union = union_times(&mine);
        let keys: Vec<f64> = union.iter().map(|k| k.0).collect();
        let joint_keys = self.joint_keys(&mine);
        let dense: Vec<&ChannelKeys> = mine
            .iter()
            .copied()
            .filter(|c| needs_dense(c) || self.is_folded(c.node))
            .collect();
        // One frame per distinct key time, each of every joint: bounded by the frame
        // budget before allocating (keys spread over many channels multiply).
        crate::anim::check_joint_frames(keys.len() as f64, self.joints.len()).map_err(|e| {
            over_budget(
                anim,
                &e,
                &format!("its channels have {} distinct key times", keys.len()),
            )
        })?;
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
            self.locals(&self.worlds(&locals, order))
        };
        let (times, from, added) =
            self.with_dense_samples(anim, &union, &dense, &joint_keys, &mut eval)?;
        let frames = times.iter().map(|&t| eval(t)).collect();
        let dense_nodes: Vec<String> = {
            let mut v: Vec<String> = dense.iter().map(|c| self.node_name(c.node)).collect();
            v.dedup();
            v
        };
        let fps = rate_of(anim, &keys, notes);
        Ok(Some(Sampled {
            name: anim.name.clone(),
            source: AnimationSource {
                index: anim.index,
                name: anim.file_name.clone(),
                channels: mine.iter().map(|c| c.source).collect(),
                keys: from,
            },
            fps,
            times,
            frames,
            step: mine
                .iter()
                .all(|c| c.interpolation == GltfInterpolation::Step),
            joint_keys,
            dense: (added > 0).then_some((dense_nodes, added)),
        }))
    }

    /// The key times `union` (with the channel and key each comes from) and, between two keys
    /// where a channel of `dense` changes, the samples [`pieces`] asks for (from no key of
    /// the file); and how many samples that added. Bounded by the frame budget as it grows.
    fn with_dense_samples<F>(
        &self,
        anim: &FileAnimation,
        union: &[(f64, (u32, u32))],
        dense: &[&ChannelKeys],
        joint_keys: &[JointKeys],
        eval: &mut F,
    ) -> Result<KeyedTimes, ImportError>
    where
        F: FnMut(f64) -> Vec<(DVec3, DQuat)>,
    {
        let mut times = Vec::with_capacity(union.len());
        let mut from: Vec<Option<(u32, u32)>> = Vec::with_capacity(union.len());
        let mut added = 0;
        for (i, &(t0, key)) in union.iter().enumerate() {
            times.push(t0);
            from.push(Some(key));
            let Some(&(t1, _)) = union.get(i + 1) else {
                break;
            };
            if dense.iter().any(|c| spans(c, t0, t1)) {
                let n = pieces(t0, t1, &self.kparent, joint_keys, eval);
                times.extend((1..n).map(|k| t0 + (t1 - t0) * k as f64 / n as f64));
                from.resize(times.len(), None);
                added += n - 1;
                crate::anim::check_joint_frames(times.len() as f64, self.joints.len()).map_err(
                    |e| {
                        let what = format!(
                            "its keys and the samples between them up to {t1} s number {}",
                            times.len()
                        );
                        over_budget(anim, &e, &what)
                    },
                )?;
            }
        }
        Ok((times, from, added))
    }

    /// How each Kinema joint's offset and rotation are keyed by `mine`: its node's own
    /// translation and rotation channels; channels of nodes folded between it and its
    /// Kinema parent, and a changing scale of its parent node, make it dense.
    fn joint_keys(&self, mine: &[&ChannelKeys]) -> Vec<JointKeys> {
        let on = |node: usize| mine.iter().filter(move |c| c.node == node);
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
                let stop = self.kparent[k].and_then(|p| self.joints[p]);
                let mut cur = self.parent[n];
                while let Some(a) = cur {
                    if Some(a) == stop {
                        if on(a).any(|c| c.property == Property::Scale) {
                            keys.t = keys.t.and(Keyed::Dense);
                        }
                        break;
                    }
                    if on(a).next().is_some() {
                        keys.t = keys.t.and(Keyed::Dense);
                        keys.r = keys.r.and(Keyed::Dense);
                    }
                    cur = self.parent[a];
                }
                keys
            })
            .collect()
    }

    /// Whether `node` is folded into a joint: neither a joint nor an effector of this
    /// skeleton (an animated one then moves the joints below it as no joint of theirs can).
    fn is_folded(&self, node: usize) -> bool {
        !self.joints.contains(&Some(node)) && !self.effectors.iter().any(|e| e.0 == node)
    }
}

/// A take's times, where the file holds each (channel and key; `None` for a sample
/// added between keys), and how many samples were added.
type KeyedTimes = (Vec<f64>, Vec<Option<(u32, u32)>>, usize);

/// The error of animation `anim` when sampling it (`what`) would exceed the frame budget,
/// at `animations[N]`.
fn over_budget(anim: &FileAnimation, e: &crate::anim::FrameBudgetError, what: &str) -> ImportError {
    ImportError::gltf(
        format!("animations[{}]", anim.index),
        format!("{}: {what}: {e}", anim.label()),
    )
}

/// The rate of animation `anim` sampled at key times `keys` ([`take_rate`]), and the note
/// when its extras state a rate the keys do not agree with.
fn rate_of(anim: &FileAnimation, keys: &[f64], notes: &mut Vec<String>) -> f64 {
    let (fps, stated) = take_rate(keys, anim.fps);
    if let (Some(said), false) = (anim.fps, stated) {
        notes.push(format!(
            "{}: its extras state {said} frames per second, but its keys are not on that rate's frame grid: its rate is read from its key times ({fps})",
            anim.label()
        ));
    }
    fps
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
            .enumerate()
            .map(|(k, f)| {
                keyed_pose(&self.skeleton, f, &self.rest_locals, &self.names).map_err(|e| {
                    let at = anim
                        .source
                        .key_path(k)
                        .unwrap_or_else(|| format!("animations[{}]", anim.source.index));
                    ImportError::gltf(
                        at,
                        format!(
                            "{}, the pose at {} s: {e}",
                            anim.source.label(),
                            anim.times.get(k).copied().unwrap_or(f64::NAN)
                        ),
                    )
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut modes = vec![Interpolation::Linear; self.skeleton.len()];
        for ((slide, turn), keys) in self.names.iter().zip(&anim.joint_keys) {
            let mut set = |joint: &str, keyed: Keyed| {
                if let Ok(id) = self.skeleton.find(joint) {
                    modes[id.index()] = keyed.interpolation();
                }
            };
            match slide {
                Some(s) if s != turn => {
                    set(s, keys.t);
                    set(turn, keys.r);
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
                    set(turn, both);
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
            source: Some(anim.source),
        })
    }
}

/// A skeleton read from a skin, its animations as keyed poses, and the pose its nodes hold
/// when that is not its rest.
pub(super) type BuiltSkeleton = (Skeleton, Vec<ImportedAnimation>, Option<Pose>);

/// One glTF animation sampled for one skeleton.
struct Sampled {
    name: String,
    /// Where it and its keys are in the file.
    source: AnimationSource,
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

/// Per node, whether a joint of `set` lies below it (its ancestors' flags).
fn has_joint_below(parent: &[Option<usize>], set: &[usize]) -> Vec<bool> {
    let mut below = vec![false; parent.len()];
    for &j in set {
        for a in ancestors(parent, j) {
            below[a] = true;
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

/// Names the points of one skeleton: valid and unique, each change said in `notes` and,
/// for a name from the file, recorded in `renamed`.
struct Namer<'n> {
    used: &'n mut HashSet<String>,
    notes: &'n mut Vec<String>,
    renamed: &'n mut Vec<Renamed>,
    skeleton: SkeletonIndex,
    /// Whether the names given are the file's (not the synthetic root's `root`).
    from_file: bool,
}

impl Namer<'_> {
    /// The Kinema name of a point the file calls `raw`.
    fn name(&mut self, raw: &str) -> String {
        if self.from_file {
            point_name(raw, self.used, self.notes, self.renamed, self.skeleton)
        } else {
            unique_name(raw, self.used, self.notes)
        }
    }

    /// The name of the translational joint carrying joint `turn` (a Kinema name): a joint
    /// the file does not have, said by the note of the pair, so no rename of a file name.
    fn slide(&mut self, turn: &str) -> String {
        fit_name(&format!("{turn}_slide"), self.used).0
    }
}

/// Adds the joint(s) of one non-root imported node under `parent`, by what moves in its
/// animations `(offset, rotation)`: both, a translational joint carrying a free one; the
/// offset only, a translational joint; else a free joint. `bone` is `(parent, rest offset
/// (m, parent frame), rest rotation)`. The rotating joint is named first, and its slide
/// after it (`NAME_slide`), so that a name the file gives is said renamed only where it is.
fn add_imported_joint(
    b: &mut SkeletonBuilder,
    bone: (DraftId, DVec3, DQuat),
    raw: &str,
    (moves_t, moves_r): (bool, bool),
    namer: &mut Namer<'_>,
) -> Result<(DraftId, JointNames), SkeletonError> {
    let (parent, offset, rest) = bone;
    let slide_axes = || JointKind::translational(&[DVec3::X, DVec3::Y, DVec3::Z]);
    if moves_t && moves_r {
        let turn = namer.name(raw);
        let slide = namer.slide(&turn);
        namer.notes.push(format!(
            "`{turn}` moves and turns: imported as translational `{slide}` carrying free `{turn}`"
        ));
        let s = b.add_joint(parent, JointDef::new(slide.clone(), slide_axes(), offset))?;
        let d = b.add_joint(
            s,
            JointDef::new(turn.clone(), JointKind::Free, DVec3::ZERO).with_rest(rest),
        )?;
        Ok((d, (Some(slide), turn)))
    } else if moves_t {
        let n = namer.name(raw);
        namer.notes.push(format!(
            "`{n}` moves without turning: imported as a translational joint"
        ));
        let d = b.add_joint(
            parent,
            JointDef::new(n.clone(), slide_axes(), offset).with_rest(rest),
        )?;
        Ok((d, (Some(n.clone()), n)))
    } else {
        let n = namer.name(raw);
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

//! glTF skins into Kinema skeletons, and sampled glTF channels into keyed poses (the second
//! half of the glTF reader, see `gltf_read.rs` for what becomes what).

use std::collections::{HashMap, HashSet};
use std::rc::Rc;

use glam::{DMat3, DMat4, DQuat, DVec3};
use gltf_json::animation::{Interpolation as GltfInterpolation, Property};

use super::ImportError;
use super::channels::Interpolation;
use super::gltf_bind::differs;
use super::gltf_read::{ChannelKeys, FileAnimation, NodeTree, Reader, Trs, sample};
use super::gltf_read_motion::{
    DENSE_TOLERANCE, JointKeys, Keyed, needs_dense, pieces, scale_moves, take_rate, union_times,
};
use super::imported::UsedNames;
use super::imported::{
    AnimationSource, ImportedAnimation, NamedItem, Renamed, fit_name, point_name, rename_note,
    unique_name,
};
use crate::model::SkeletonIndex;
use crate::pose::Pose;
use crate::skeleton::{
    DraftId, JointDef, JointId, JointKind, Skeleton, SkeletonBuilder, SkeletonError,
};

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
///
/// Its work is proportional to the skeleton's own nodes (its joints, effectors and their
/// ancestors, [`Self::local`]), not to the file's: a crowd of 500 skins of 200 nodes each
/// made every skin compute world matrices, copies and flags of all 100,000 nodes per
/// frame (14 s).
pub(super) struct SkeletonReader<'r, 'a> {
    reader: &'r Reader<'a>,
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
    /// The nodes that move this skeleton: its joints, its effectors and their ancestors,
    /// parents first. World matrices and sampled locals are kept for these alone, by place
    /// in this list.
    local: Vec<usize>,
    /// The place in [`Self::local`] of each of its nodes.
    place: HashMap<usize, usize>,
    /// The place of each local node's parent.
    local_parent: Vec<Option<usize>>,
    /// What each local node is in this skeleton.
    role: Vec<Role>,
    /// The place of each joint's node (`None` for a synthetic root).
    joint_place: Vec<Option<usize>>,
}

/// What a glTF node is in the skeleton being read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    /// A Kinema joint.
    Joint,
    /// An effector.
    Effector,
    /// Neither: folded into the offsets below it (or above the root).
    Other,
}

impl<'r, 'a> SkeletonReader<'r, 'a> {
    /// The joints and effectors of joint set `set`: the root choice, then the one
    /// depth-first walk over the node tree that sorts each node into a joint, a folded node
    /// or an effector. `animated`: the nodes any channel of the file targets.
    pub(super) fn new(
        reader: &'r Reader<'a>,
        (tree, animated): (&NodeTree, &HashSet<usize>),
        (rest, nodes): (&'r [Trs], &'r [Trs]),
        name: String,
        set: &[usize],
        notes: &mut Vec<String>,
    ) -> Self {
        let parent = tree.parent.as_slice();
        let in_set: HashSet<usize> = set.iter().copied().collect();
        let tops = top_joints(parent, set, &in_set);
        let (skin_root, synthetic) = choose_root(parent, &tops, &name, notes);
        // Animated nodes above the root are joints too (the topmost becomes the root), so
        // that their motion composes exactly between keys instead of being folded in.
        let path = skin_root.map_or_else(Vec::new, |r| animated_path(parent, r, animated));
        let on_path: HashSet<usize> = path.iter().copied().collect();
        let root = path.last().copied().or(skin_root);
        if let Some(&top) = path.last() {
            notes.push(animated_root_note(reader, top));
        }
        let mut joints: Vec<Option<usize>> = Vec::new();
        let mut kparent: Vec<Option<usize>> = Vec::new();
        let mut effectors: Vec<(usize, usize)> = Vec::new();
        // Depth-first over the node tree from the root, keeping joints (and the root).
        let starts: Vec<usize> = if synthetic {
            tops.clone()
        } else {
            root.into_iter().collect()
        };
        if synthetic {
            joints.push(None);
            kparent.push(None);
        }
        let has_joint_below = has_joint_below(parent, set);
        let mut stack: Vec<(usize, Option<usize>)> = starts
            .iter()
            .rev()
            .map(|n| (*n, if synthetic { Some(0) } else { None }))
            .collect();
        while let Some((x, kp)) = stack.pop() {
            let on_path_x = on_path.contains(&x);
            let is_joint =
                in_set.contains(&x) || Some(x) == root || (on_path_x && animated.contains(&x));
            let here = if is_joint {
                joints.push(Some(x));
                kparent.push(kp);
                Some(joints.len() - 1)
            } else {
                let node = &reader.root.nodes[x];
                if !has_joint_below.contains(&x)
                    && node.mesh.is_none()
                    && node.camera.is_none()
                    && node.skin.is_none()
                {
                    if let Some(j) = kp {
                        effectors.push((x, j));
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
        Self::with_local_nodes(
            (reader, parent),
            (rest, nodes),
            name,
            (joints, kparent),
            effectors,
        )
    }

    /// The reader of the joints and effectors found, with its local nodes: the joints,
    /// effectors and their ancestors, parents first, and what each one is.
    fn with_local_nodes(
        (reader, parent): (&'r Reader<'a>, &[Option<usize>]),
        (rest, nodes): (&'r [Trs], &'r [Trs]),
        name: String,
        (joints, kparent): (Vec<Option<usize>>, Vec<Option<usize>>),
        effectors: Vec<(usize, usize)>,
    ) -> Self {
        let points = joints
            .iter()
            .flatten()
            .chain(effectors.iter().map(|e| &e.0));
        let (local, place) = relevant_nodes(parent, points.copied());
        let local_parent = local
            .iter()
            .map(|&n| parent[n].and_then(|p| place.get(&p).copied()))
            .collect();
        let mut role = vec![Role::Other; local.len()];
        let joint_place: Vec<Option<usize>> = joints
            .iter()
            .map(|j| j.and_then(|n| place.get(&n).copied()))
            .collect();
        for &l in joint_place.iter().flatten() {
            role[l] = Role::Joint;
        }
        for (n, _) in &effectors {
            if let Some(&l) = place.get(n) {
                role[l] = Role::Effector;
            }
        }
        Self {
            reader,
            rest,
            nodes,
            name,
            joints,
            kparent,
            effectors,
            local,
            place,
            local_parent,
            role,
            joint_place,
        }
    }

    /// The local nodes' entries of `all` (one per node of the file), by place.
    fn local_trs(&self, all: &[Trs]) -> Vec<Trs> {
        self.local.iter().map(|&n| all[n]).collect()
    }

    /// World matrices of the local nodes (by place) for their local transforms `locals`
    /// (by place).
    fn worlds(&self, locals: &[Trs]) -> Vec<DMat4> {
        let mut w: Vec<DMat4> = Vec::with_capacity(locals.len());
        for (l, trs) in locals.iter().enumerate() {
            let m = trs.matrix();
            let world = match self.local_parent[l] {
                Some(p) => w[p] * m,
                None => m,
            };
            w.push(world);
        }
        w
    }

    /// Rigid world frame of Kinema joint `k`.
    fn joint_frame(&self, k: usize, worlds: &[DMat4]) -> (DVec3, DQuat) {
        match self.joint_place[k] {
            Some(l) => frame_of(&worlds[l]),
            None => (DVec3::ZERO, DQuat::IDENTITY),
        }
    }

    /// Local (offset, rotation) of every Kinema joint relative to its Kinema parent, for
    /// the local nodes' transforms `trs` and their world matrices `worlds` (by place).
    ///
    /// A joint whose node hangs straight from its Kinema parent's node (or, for a top
    /// joint, from no node), under a parent without scale, has its node's own translation
    /// and rotation as its local, exactly as the file holds them. Any other joint (folded
    /// nodes between, a scaled parent) is recovered from the world matrices,
    /// `inverse(parent) * child`: that adds noise (1e-18 where the file holds 0), which
    /// wrote rests such as `quat(1, 0, 6.9e-18, 0)` and offsets of `1.4e-17`.
    fn locals(&self, trs: &[Trs], worlds: &[DMat4]) -> Vec<(DVec3, DQuat)> {
        let frames: Vec<(DVec3, DQuat)> = (0..self.joints.len())
            .map(|k| self.joint_frame(k, worlds))
            .collect();
        (0..self.joints.len())
            .map(|k| {
                if let Some(direct) = self.direct_local(k, trs, worlds) {
                    return direct;
                }
                match self.kparent[k] {
                    None => frames[k],
                    Some(p) => {
                        let (pp, pr) = frames[p];
                        let (cp, cr) = frames[k];
                        let inv = pr.inverse();
                        (inv * (cp - pp), (inv * cr).normalize())
                    }
                }
            })
            .collect()
    }

    /// Joint `k`'s local as its node's own translation and rotation, when its node hangs
    /// straight from its Kinema parent's node (or a top joint's from none) and that node's
    /// world matrix has no scale (within 1e-12): see [`Self::locals`].
    fn direct_local(&self, k: usize, trs: &[Trs], worlds: &[DMat4]) -> Option<(DVec3, DQuat)> {
        let l = self.joint_place[k]?;
        let parent_place = self.kparent[k].and_then(|p| self.joint_place[p]);
        if self.local_parent[l] != parent_place {
            return None;
        }
        if let Some(pl) = parent_place {
            // A rotation: orthonormal (no scale, no shear) and not a mirror.
            let m = DMat3::from_mat4(worlds[pl]);
            let gram = m.transpose() * m - DMat3::IDENTITY;
            let rigid = [gram.x_axis, gram.y_axis, gram.z_axis]
                .iter()
                .all(|c| c.abs().max_element() < 1e-12)
                && m.determinant() > 0.0;
            if !rigid {
                return None;
            }
        }
        let r = trs[l].r;
        (r.is_finite() && r.length() > 1e-9).then(|| (trs[l].t, r.normalize()))
    }

    /// The rest's world matrices (by place) and joint locals; a rest rotation at the
    /// identity but for the noise of the world-to-local step is the identity (see
    /// [`STILL`]).
    fn rest_frames(&self) -> (Vec<DMat4>, Vec<(DVec3, DQuat)>) {
        let rest_trs = self.local_trs(self.rest);
        let rest_worlds = self.worlds(&rest_trs);
        let rest_locals = self
            .locals(&rest_trs, &rest_worlds)
            .into_iter()
            .map(|(o, r)| (o, snap_rotation(r)))
            .collect();
        (rest_worlds, rest_locals)
    }

    /// Builds the skeleton (joint kinds from what moves, effectors), its animations as
    /// keyed poses, and the pose its nodes hold when that is not its rest (a file posed
    /// away from its bind pose); `None` for an empty joint set. What the script cannot carry
    /// exactly goes to `lossy` (and to `notes`), the names changed to `renamed`.
    pub(super) fn build(
        self,
        anims: &[FileAnimation],
        index: SkeletonIndex,
        notes: &mut Vec<String>,
        lossy: &mut Vec<String>,
        renamed: &mut Vec<Renamed>,
    ) -> Result<Option<BuiltSkeleton>, ImportError> {
        if self.joints.is_empty() {
            return Ok(None);
        }
        // This skeleton's sentences of `lossy` (it holds the earlier skeletons' too).
        let lossy_start = lossy.len();
        let (rest_worlds, rest_locals) = self.rest_frames();
        let mut sampled: Vec<Sampled> = Vec::new();
        for anim in anims {
            if let Some(s) = self.sample(anim, notes)? {
                sampled.push(s);
            }
        }
        let node_state = self.node_state();
        self.scale_notes(anims, lossy);
        let (skeleton, names) = self.build_skeleton(
            &sampled,
            node_state.as_deref(),
            (&rest_worlds, &rest_locals),
            index,
            (notes, renamed),
        )?;
        let ids = joint_ids(&skeleton, &names)?;
        let pose = match &node_state {
            Some(f) => Some(keyed_pose(&skeleton, f, &rest_locals, &ids).map_err(|e| {
                ImportError::gltf("nodes", format!("the pose the nodes hold: {e}"))
            })?),
            None => None,
        };
        let built = Built {
            skeleton,
            names,
            ids,
            rest_locals,
            index,
        };
        let mut animations = Vec::new();
        let mut used_anim = UsedNames::default();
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
    fn node_state(&self) -> Option<Vec<(DVec3, DQuat)>> {
        self.local
            .iter()
            .any(|&n| differs(&self.nodes[n], &self.rest[n]))
            .then(|| {
                let trs = self.local_trs(self.nodes);
                self.locals(&trs, &self.worlds(&trs))
            })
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
        let file_names = self
            .joints
            .iter()
            .flatten()
            .chain(self.effectors.iter().map(|e| &e.0));
        let mut used =
            UsedNames::reserving(Rc::new(file_names.map(|&n| self.node_name(n)).collect()));
        let mut b = SkeletonBuilder::new(unique_name(
            &self.name,
            &mut UsedNames::default(),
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
            let (ep, _) = self
                .place
                .get(&node)
                .map_or((DVec3::ZERO, DQuat::IDENTITY), |&l| {
                    frame_of(&rest_worlds[l])
                });
            b.add_effector(drafts[j], n, jr.inverse() * (ep - jp))
                .map_err(|e| super::gltf_read::node_error(node, &e))?;
        }
        Ok((b.build()?, names))
    }

    /// Says which scales the joints cannot carry: a node's rest scale other than 1 (kept in
    /// the offsets below it, so the world joint positions are the file's, but not in the
    /// joints' own frames) and scale channels that change (sampled into offsets).
    fn scale_notes(&self, anims: &[FileAnimation], lossy: &mut Vec<String>) {
        let mut nodes = self.local.clone();
        nodes.sort_unstable();
        for n in nodes {
            let s = self.rest[n].s;
            if (s - DVec3::ONE).abs().max_element() > 1e-6 {
                lossy.push(format!(
                    "node `{}` has the scale ({}, {}, {}): Kinema joints carry no scale, so it is kept only in the offsets below it (world joint positions are the file's) and dropped from the joints' own frames",
                    self.node_name(n), s.x, s.y, s.z
                ));
            }
            // Each node's own channels (asked of every channel for every node, 100,000
            // nodes and 10,000 channels took 10^9 steps).
            let scaled = anims.iter().any(|a| {
                a.of(n)
                    .any(|c| c.property == Property::Scale && scale_moves(c))
            });
            if scaled {
                lossy.push(format!(
                    "node `{}` has a scale channel: Kinema joints carry no scale, so its effect on the joints below it is sampled densely into their offsets (within {DENSE_TOLERANCE} m) and dropped from the joints' own frames",
                    self.node_name(n)
                ));
            }
        }
    }

    /// The name of glTF node `node`, or `node<N>` for an unnamed one.
    fn node_name(&self, node: usize) -> String {
        super::gltf_read::node_name(self.reader.root, node)
    }

    /// The channels of `anim` on this skeleton's nodes that change something (a scale
    /// channel that holds 1 does not), in file order: a later channel of a node's property
    /// overrides an earlier one.
    fn own_channels<'f>(&self, anim: &'f FileAnimation) -> Vec<&'f ChannelKeys> {
        let mut own: Vec<usize> = self
            .local
            .iter()
            .filter_map(|n| anim.by_node.get(n))
            .flatten()
            .copied()
            .collect();
        own.sort_unstable();
        own.iter()
            .filter_map(|&i| anim.channels.get(i))
            .filter(|c| c.property != Property::Scale || scale_moves(c))
            .collect()
    }

    /// Samples animation `anim` at the union of its key times (within 1e-7 s), plus the
    /// dense samples of the stretches the language cannot interpolate as the file does
    /// (see `gltf_read_motion.rs`), as Kinema joint locals per time; `None` when none of its
    /// channels touches this skeleton.
    fn sample(
        &self,
        anim: &FileAnimation,
        notes: &mut Vec<String>,
    ) -> Result<Option<Sampled>, ImportError> {
        let mine = self.own_channels(anim);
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
        let mut locals = self.local_trs(self.nodes);
        let at: Vec<(&ChannelKeys, usize)> = mine
            .iter()
            .filter_map(|&c| Some((c, *self.place.get(&c.node)?)))
            .collect();
        let mut eval = |t: f64| {
            for &(c, l) in &at {
                let v = sample(c, t);
                let l = &mut locals[l];
                match c.property {
                    Property::Translation => l.t = DVec3::new(v[0], v[1], v[2]),
                    Property::Scale => l.s = DVec3::new(v[0], v[1], v[2]),
                    Property::Rotation => l.r = DQuat::from_xyzw(v[0], v[1], v[2], v[3]),
                    Property::MorphTargetWeights => {}
                }
            }
            self.locals(&locals, &self.worlds(&locals))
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
        // Per local node (by place): some node strictly between it and its nearest joint
        // ancestor (or the top, when none) has a channel.
        let mut folded_above = vec![false; self.local.len()];
        for l in 0..self.local.len() {
            if let Some(p) = self.local_parent[l] {
                folded_above[l] = self.role[p] != Role::Joint
                    && (folded_above[p] || !on(self.local[p]).is_empty());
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
                if self.joint_place[k].is_some_and(|l| folded_above[l]) {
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
        self.place
            .get(&node)
            .is_none_or(|&l| self.role[l] == Role::Other)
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
            .enumerate()
            .map(|(k, f)| {
                keyed_pose(&self.skeleton, f, &self.rest_locals, &self.ids).map_err(|e| {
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
        let interpolation = if anim.step {
            Interpolation::Step
        } else {
            Interpolation::Linear
        };
        let modes = self.joint_modes(&anim, &name, interpolation, lossy);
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
            interpolation,
            joint_interpolation: modes,
            source: Some(anim.source),
        })
    }

    /// How each joint of take `anim` (named `name`, interpolated as `interpolation` where
    /// no channel says otherwise) interpolates: as the channels it was read from.
    fn joint_modes(
        &self,
        anim: &Sampled,
        name: &str,
        interpolation: Interpolation,
        lossy: &mut Vec<String>,
    ) -> Vec<Interpolation> {
        // A joint no channel keys holds one value: it interpolates as the animation does
        // (a joint of an all-STEP animation written `interpolate J linear` needed an
        // exception for nothing, and a free joint cannot take `linear` at all).
        let mut modes = vec![interpolation; self.skeleton.len()];
        for (((_, turn), &(slide_id, turn_id)), keys) in
            self.names.iter().zip(&self.ids).zip(&anim.joint_keys)
        {
            let mut set = |id: JointId, keyed: Keyed| {
                if keyed != Keyed::Not {
                    modes[id.index()] = keyed.interpolation();
                }
            };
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
        modes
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

/// The ancestors of `root` up to the topmost animated one, nearest first (empty when none
/// above `root` is animated).
fn animated_path(parent: &[Option<usize>], root: usize, animated: &HashSet<usize>) -> Vec<usize> {
    let above: Vec<usize> = ancestors(parent, root).into_iter().skip(1).collect();
    match above.iter().rposition(|a| animated.contains(a)) {
        Some(top) => above[..=top].to_vec(),
        None => Vec::new(),
    }
}

/// Nodes in the skin's set with no ancestor in the set. Each node above a joint is walked
/// once, whether it has a joint above it remembered (walking up from every joint to the
/// nearest one in the set took a chain's depth per joint when the skin skips nodes).
fn top_joints(parent: &[Option<usize>], set: &[usize], in_set: &HashSet<usize>) -> Vec<usize> {
    let mut below: HashMap<usize, bool> = HashMap::new();
    let mut walked = Vec::new();
    set.iter()
        .copied()
        .filter(|&j| {
            let mut cur = parent[j];
            let has = loop {
                match cur {
                    None => break false,
                    Some(p) if in_set.contains(&p) => break true,
                    Some(p) => match below.get(&p) {
                        Some(&b) => break b,
                        None => {
                            walked.push(p);
                            cur = parent[p];
                        }
                    },
                }
            };
            for x in walked.drain(..) {
                below.insert(x, has);
            }
            !has
        })
        .collect()
}

/// The note that animated node `top` above the skin's joints became the root joint.
fn animated_root_note(reader: &Reader<'_>, top: usize) -> String {
    format!(
        "node {} above the skin's joints is animated: imported as the root joint `{}` so that its motion composes exactly",
        top,
        super::gltf_read::node_name(reader.root, top)
    )
}

/// The nodes with a joint of `set` below them (or that are one): each joint's ancestors
/// are taken up to the first one taken already, so each node is visited once.
fn has_joint_below(parent: &[Option<usize>], set: &[usize]) -> HashSet<usize> {
    let mut below = HashSet::new();
    for &j in set {
        let mut cur = Some(j);
        while let Some(a) = cur {
            if !below.insert(a) {
                break;
            }
            cur = parent[a];
        }
    }
    below
}

/// The nodes of `points` and their ancestors, parents first, and each one's place in
/// that list; each node is visited once.
fn relevant_nodes(
    parent: &[Option<usize>],
    points: impl Iterator<Item = usize>,
) -> (Vec<usize>, HashMap<usize, usize>) {
    let mut local = Vec::new();
    let mut place = HashMap::new();
    let mut path = Vec::new();
    for x in points {
        let mut cur = Some(x);
        while let Some(c) = cur {
            if place.contains_key(&c) {
                break;
            }
            path.push(c);
            cur = parent[c];
        }
        // The top of the path hangs from a node placed already (or is a root).
        for &c in path.iter().rev() {
            place.insert(c, local.len());
            local.push(c);
        }
        path.clear();
    }
    (local, place)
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
    // The ancestors of `first`, nearest first, and each one's place among them.
    let above: Vec<usize> = ancestors(parent, first).into_iter().skip(1).collect();
    let mut place: HashMap<usize, usize> = above.iter().enumerate().map(|(k, &a)| (a, k)).collect();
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
                Some(x) => match place.get(&x) {
                    Some(&k) => break k,
                    None => {
                        walked.push(x);
                        cur = parent[x];
                    }
                },
            }
        };
        for x in walked.drain(..) {
            place.insert(x, hit);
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

/// Names the points of one skeleton: valid and unique, each change said in `notes` and,
/// for a name from the file, recorded in `renamed`.
struct Namer<'n> {
    used: &'n mut UsedNames,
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

/// How far a joint's local may stray from its rest and still be its rest, in radians and
/// in metres per metre of the offset: the noise of recovering a local from world matrices
/// (`inverse(parent) * child`, 1e-18 to 1e-16 on a value the file holds exactly) is far
/// below, anything a file means far above (1e-12 rad moves a point a kilometre away by a
/// nanometre). Without it every joint of an animated chain was keyed in every frame, at
/// its rest plus noise.
const STILL: f64 = 1e-12;

/// `q`, or the identity when `q` turns by less than [`STILL`].
fn snap_rotation(q: DQuat) -> DQuat {
    if 2.0 * q.xyz().length() < STILL {
        DQuat::IDENTITY
    } else {
        q
    }
}

/// `d`, an offset change from the offset `o0`, or zero when it is below [`STILL`] of it.
fn snap_offset(d: DVec3, o0: DVec3) -> DVec3 {
    if d.length() < STILL * (1.0 + o0.length()) {
        DVec3::ZERO
    } else {
        d
    }
}

/// The pose of one sampled frame `f` (joint locals) on the imported skeleton: the root's
/// coordinates and rotation relative to its rest, each slide's offset change and each
/// turn's rotation relative to its rest (each its rest exactly within [`STILL`]).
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
        let inv = r0.inverse();
        let turn = snap_rotation(inv * r);
        let moved = snap_offset(o - o0, o0);
        if k == 0 {
            pose.set_coords(skeleton, turn_id, &(inv * moved).to_array())?;
            pose.set_rotation(skeleton, turn_id, turn)?;
            continue;
        }
        match slide {
            Some(sid) if sid != turn_id => {
                pose.set_coords(skeleton, sid, &moved.to_array())?;
                pose.set_rotation(skeleton, turn_id, turn)?;
            }
            Some(_) => pose.set_coords(skeleton, turn_id, &(inv * moved).to_array())?,
            None => pose.set_rotation(skeleton, turn_id, turn)?,
        }
    }
    Ok(pose)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random forests of `n` nodes (parents before children, some roots), from a seed.
    fn forest(seed: u64, n: usize) -> Vec<Option<usize>> {
        let mut x = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        let mut next = move || {
            x = x
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (x >> 33) as usize
        };
        (0..n)
            .map(|i| (i > 0 && next() % 8 != 0).then(|| next() % i))
            .collect()
    }

    #[test]
    fn tops_and_their_common_ancestor_match_a_search_of_every_ancestor() {
        for seed in 0..200 {
            let n = 2 + (seed as usize * 7) % 60;
            let parent = forest(seed, n);
            let set: Vec<usize> = (0..n)
                .filter(|i| (i * 31 + seed as usize).is_multiple_of(3))
                .collect();
            let in_set: HashSet<usize> = set.iter().copied().collect();
            let tops = top_joints(&parent, &set, &in_set);
            let slow_tops: Vec<usize> = set
                .iter()
                .copied()
                .filter(|&j| {
                    !ancestors(&parent, j)
                        .iter()
                        .skip(1)
                        .any(|a| in_set.contains(a))
                })
                .collect();
            assert_eq!(tops, slow_tops, "seed {seed}");
            let Some((&first, others)) = tops.split_first() else {
                continue;
            };
            let slow = ancestors(&parent, first)
                .into_iter()
                .skip(1)
                .find(|a| tops.iter().all(|t| ancestors(&parent, *t).contains(a)));
            assert_eq!(common_ancestor(&parent, first, others), slow, "seed {seed}");
        }
    }

    #[test]
    fn relevant_nodes_come_parents_first() {
        let parent = forest(7, 50);
        let (local, place) = relevant_nodes(&parent, [49, 30, 12, 49].into_iter());
        for (k, &n) in local.iter().enumerate() {
            assert_eq!(place[&n], k);
            if let Some(p) = parent[n] {
                assert!(place[&p] < k, "{n}'s parent {p} after it");
            }
        }
        let mut all: Vec<usize> = [49, 30, 12]
            .iter()
            .flat_map(|&x| ancestors(&parent, x))
            .collect();
        all.sort_unstable();
        all.dedup();
        let mut got = local.clone();
        got.sort_unstable();
        assert_eq!(got, all);
    }
}

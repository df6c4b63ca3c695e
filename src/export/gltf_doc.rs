//! Building the glTF 2.0 document of a [`Model`] with gltf-json's types (no hand-formatted
//! JSON): per skeleton, one node per joint with its rest TRS (or the chosen pose's), one node
//! per effector under its joint, a skin listing the joints in skeleton order with inverse
//! bind matrices, the generated body mesh skinned to it (one primitive and material per body
//! side), and one animation per exported Kinema animation.
//!
//! Node layout per skeleton: joints first (in skeleton order), then effectors, then the mesh
//! node, then the rig node: a node without a transform whose one child is the root joint.
//! The scene lists each skeleton's rig node and its mesh node; the mesh node sits at the
//! scene root without a transform, as glTF 2.0 §3.7.3 asks of skinned meshes.
//!
//! Why a rig node: Blender makes one armature of the nearest common ancestor of a skin's
//! joints above them, the scene itself for a root joint at the scene root, so two skeletons
//! became one armature (the second one's `hips` renamed `hips.001`) and the armature object
//! took the skin's name (an effector of the skeleton's name renamed `arm.001`). Under its own
//! rig node, named like no joint, effector or other node, each skeleton is its own armature
//! named after that node.

use std::collections::{BTreeMap, HashSet};

use glam::{DMat4, DQuat, DVec3};
use gltf_json as json;
use json::accessor::Type;
use json::buffer::Target;
use json::mesh::{Mode, Primitive, Semantic};
use json::scene::UnitQuaternion;
use json::validation::{Checked, USize64};
use json::{Index, Root};

use super::channels::{AnimationTracks, tracks_from_baked, write_animation};
use super::error::{named_animation, named_pose};
use super::gltf_buffer::{BufferBuilder, to_f32};
use super::mesh::{Side, body_mesh};
use super::sampling::resample_until;
use super::{ExportError, ExportOptions};
use crate::fk::WorldTransforms;
use crate::fk::local_trs;
use crate::model::{Model, SkeletonIndex};
use crate::pose::Pose;
use crate::skeleton::Skeleton;

/// A built glTF document and its binary buffer (buffer 0).
#[derive(Debug)]
pub struct GltfDocument {
    /// The JSON document. Its buffer 0 has the right byte length and no `uri`; the writer
    /// sets the uri for `.gltf` output.
    pub root: Root,
    /// The bytes of buffer 0.
    pub bin: Vec<u8>,
}

fn vec3(v: DVec3, what: impl Fn() -> String) -> Result<[f32; 3], ExportError> {
    Ok([
        to_f32(v.x, &what)?,
        to_f32(v.y, &what)?,
        to_f32(v.z, &what)?,
    ])
}

fn quat(q: DQuat, what: impl Fn() -> String) -> Result<[f32; 4], ExportError> {
    if !q.is_finite() {
        return Err(ExportError::NonFinite { what: what() });
    }
    let q = q.normalize();
    let v = [q.x as f32, q.y as f32, q.z as f32, q.w as f32];
    let len = v.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>().sqrt();
    Ok(v.map(|x| (f64::from(x) / len) as f32))
}

fn node(name: &str) -> json::Node {
    json::Node {
        name: Some(name.to_string()),
        ..Default::default()
    }
}

/// The animations to export, as tracks, per skeleton: the one named in the options, or all
/// of them; resampled at `bake_fps` when given.
fn selected_tracks(
    model: &Model,
    options: &ExportOptions,
) -> Result<Vec<(SkeletonIndex, AnimationTracks)>, ExportError> {
    let chosen: Vec<_> = match &options.animation {
        Some(name) => {
            vec![named_animation(model, name)?]
        }
        None => model.animations.iter().collect(),
    };
    let mut out = Vec::with_capacity(chosen.len());
    for anim in chosen {
        let skeleton = model
            .skeleton(anim.skeleton)
            .ok_or_else(|| ExportError::Inconsistent {
                what: format!("animation `{}` refers to a missing skeleton", anim.name),
            })?;
        if options.cancel.is_cancelled() {
            return Err(ExportError::Cancelled);
        }
        let tracks = match options.bake_fps {
            Some(fps) => tracks_from_baked(
                skeleton,
                &resample_until(anim, fps, skeleton.len(), &options.cancel)?,
            )?,
            None => tracks_from_baked(skeleton, anim)?,
        };
        out.push((anim.skeleton, tracks));
    }
    Ok(out)
}

/// The pose the nodes carry for skeleton `index`: the chosen pose if it belongs to this
/// skeleton, else the rest pose.
fn node_pose(
    model: &Model,
    index: SkeletonIndex,
    skeleton: &Skeleton,
    options: &ExportOptions,
) -> Result<Pose, ExportError> {
    if let Some(name) = &options.pose {
        let p = named_pose(model, name)?;
        if p.skeleton == index {
            if p.pose.coords_all().len() != skeleton.coord_len()
                || p.pose.rotations_all().len() != skeleton.rot_len()
            {
                return Err(ExportError::Inconsistent {
                    what: format!("pose `{name}` does not fit skeleton `{}`", skeleton.name()),
                });
            }
            return Ok(p.pose.clone());
        }
    }
    Ok(Pose::rest(skeleton))
}

/// Builds the document of `model` (all skeletons; the animations and pose chosen by
/// `options`).
///
/// # Errors
/// [`ExportError::EmptyModel`], [`ExportError::UnknownAnimation`],
/// [`ExportError::UnknownPose`], [`ExportError::NonFinite`] for any NaN or infinite value,
/// [`ExportError::TooManyJoints`], [`ExportError::Inconsistent`], [`ExportError::TooLarge`].
pub fn build_gltf(model: &Model, options: &ExportOptions) -> Result<GltfDocument, ExportError> {
    if model.skeletons.is_empty() {
        return Err(ExportError::EmptyModel);
    }
    if let Some(name) = &options.pose {
        named_pose(model, name)?;
    }
    let animations = selected_tracks(model, options)?;
    let mut doc = DocBuilder {
        root: Root {
            asset: json::Asset {
                generator: Some(format!("kinema {}", env!("CARGO_PKG_VERSION"))),
                ..Default::default()
            },
            ..Default::default()
        },
        buffer: BufferBuilder::default(),
        materials: BTreeMap::new(),
    };
    let mut scene_nodes = Vec::new();
    let mut taken = point_names(model);
    for (si, skeleton) in model.skeletons.iter().enumerate() {
        let index = SkeletonIndex(si);
        if skeleton.len() > crate::report::MAX_SKIN_JOINTS {
            return Err(ExportError::TooManyJoints {
                skeleton: skeleton.name().into(),
                count: skeleton.len(),
            });
        }
        let pose = node_pose(model, index, skeleton, options)?;
        let joint_nodes = doc.push_joint_nodes(skeleton, &pose)?;
        let rest = WorldTransforms::compute(skeleton, &Pose::rest(skeleton));
        let skin = doc.push_skin(skeleton, &rest, &joint_nodes)?;
        let body = unique_node_name(skeleton.name(), "_body", &mut taken);
        let body = doc.push_body(skeleton, &rest, skin, &body)?;
        let rig = rig_node_name(skeleton.name(), &mut taken);
        let mut rig = node(&rig);
        rig.children = Some(vec![joint_nodes[0]]);
        scene_nodes.push(doc.root.push(rig));
        scene_nodes.push(body);
        for (_, tracks) in animations.iter().filter(|(s, _)| *s == index) {
            write_animation(
                &mut doc.root,
                &mut doc.buffer,
                skeleton,
                &joint_nodes,
                tracks,
            )?;
        }
    }
    doc.finish(scene_nodes)
}

/// Every joint's and effector's name in `model` (the names its nodes carry).
fn point_names(model: &Model) -> HashSet<String> {
    let mut names = HashSet::new();
    for s in &model.skeletons {
        names.extend(s.joints().iter().map(|j| j.name().to_string()));
        names.extend(s.effectors().iter().map(|e| e.name().to_string()));
    }
    names
}

/// `BASE` + `suffix`, or `BASE` + `suffix_2`, `_3`, ... while a joint, an effector or an
/// earlier node of the file has it (the name is then taken), at most 63 bytes (`base` cut at
/// a character). The mesh node is `SKELETON_body`. Why: readers key objects by name, and a
/// second node of one name is renamed on import (three.js `arm_body_1`, Blender
/// `arm_body.001`), so a joint or effector named like the mesh node lost its name there;
/// Blender also cuts object names at 63 bytes.
fn unique_node_name(base: &str, suffix: &str, taken: &mut HashSet<String>) -> String {
    let named = |suffix: &str| {
        let mut end = base.len().min(63 - suffix.len());
        while !base.is_char_boundary(end) {
            end -= 1;
        }
        format!("{}{suffix}", &base[..end])
    };
    let mut name = named(suffix);
    let mut k = 2;
    while taken.contains(&name) {
        name = named(&format!("{suffix}_{k}"));
        k += 1;
    }
    taken.insert(name.clone());
    name
}

/// The rig node's name (Blender's armature object): the skeleton's own name when no joint,
/// effector or earlier node has it, else `SKELETON_rig`, `SKELETON_rig_2`, ...
fn rig_node_name(skeleton: &str, taken: &mut HashSet<String>) -> String {
    if taken.insert(skeleton.to_string()) {
        return skeleton.to_string();
    }
    unique_node_name(skeleton, "_rig", taken)
}

/// The document under construction: the JSON root, buffer 0, and one material per body side
/// (shared by every skeleton's mesh).
struct DocBuilder {
    root: Root,
    buffer: BufferBuilder,
    materials: BTreeMap<Side, Index<json::Material>>,
}

impl DocBuilder {
    /// Pushes one node per joint (skeleton order, with the pose's local TRS) and one per
    /// effector, and links the children; returns the joint nodes, indexed by joint.
    fn push_joint_nodes(
        &mut self,
        skeleton: &Skeleton,
        pose: &Pose,
    ) -> Result<Vec<Index<json::Node>>, ExportError> {
        let root = &mut self.root;
        let base = root.nodes.len() as u32;
        let joint_nodes: Vec<Index<json::Node>> = (0..skeleton.len() as u32)
            .map(|k| Index::new(base + k))
            .collect();
        for joint in skeleton.joints() {
            let (t, r) = local_trs(joint, pose);
            let what = || format!("skeleton `{}`, joint `{}`", skeleton.name(), joint.name());
            let mut n = node(joint.name());
            n.translation = Some(vec3(t, what)?).filter(|v| *v != [0.0; 3]);
            n.rotation =
                Some(UnitQuaternion(quat(r, what)?)).filter(|q| q.0 != [0.0, 0.0, 0.0, 1.0]);
            root.nodes.push(n);
        }
        for (k, e) in skeleton.effectors().iter().enumerate() {
            let what = || format!("skeleton `{}`, effector `{}`", skeleton.name(), e.name());
            let mut n = node(e.name());
            n.translation = Some(vec3(e.offset(), what)?).filter(|v| *v != [0.0; 3]);
            let node_index = Index::new(base + (skeleton.len() + k) as u32);
            let parent = &mut root.nodes[(base as usize) + e.joint().index()];
            parent
                .children
                .get_or_insert_with(Vec::new)
                .push(node_index);
            root.nodes.push(n);
        }
        for id in skeleton.joint_ids() {
            let kids = skeleton.children(id);
            if !kids.is_empty() {
                let list = root.nodes[base as usize + id.index()]
                    .children
                    .get_or_insert_with(Vec::new);
                // Child joints first, in declaration order, then the effectors pushed above.
                let eff = std::mem::take(list);
                list.extend(kids.iter().map(|c| joint_nodes[c.index()]));
                list.extend(eff);
            }
        }
        Ok(joint_nodes)
    }

    /// Pushes the skin: the joints in skeleton order and the inverse bind matrices of the rest
    /// pose `rest`.
    fn push_skin(
        &mut self,
        skeleton: &Skeleton,
        rest: &WorldTransforms,
        joint_nodes: &[Index<json::Node>],
    ) -> Result<Index<json::Skin>, ExportError> {
        let mut ibm = Vec::with_capacity(skeleton.len());
        for (id, w) in skeleton.joint_ids().zip(rest.joints()) {
            let m = DMat4::from(*w).inverse().to_cols_array();
            let mut col = [0f32; 16];
            for (dst, src) in col.iter_mut().zip(m) {
                *dst = to_f32(src, || {
                    format!(
                        "inverse bind matrix of joint `{}`",
                        skeleton.joint(id).name()
                    )
                })?;
            }
            // The last row is exactly (0, 0, 0, 1) for an affine transform.
            col[3] = 0.0;
            col[7] = 0.0;
            col[11] = 0.0;
            col[15] = 1.0;
            ibm.push(col);
        }
        let ibm = self
            .buffer
            .f32_accessor(&mut self.root, &ibm, Type::Mat4, None, false);
        Ok(self.root.push(json::Skin {
            extensions: None,
            extras: Default::default(),
            inverse_bind_matrices: Some(ibm),
            joints: joint_nodes.to_vec(),
            name: Some(skeleton.name().to_string()),
            skeleton: Some(joint_nodes[0]),
        }))
    }

    /// Pushes the generated body mesh of `skeleton` (one primitive per body side) and the
    /// node that binds it to `skin`; returns that node.
    fn push_body(
        &mut self,
        skeleton: &Skeleton,
        rest: &WorldTransforms,
        skin: Index<json::Skin>,
        name: &str,
    ) -> Result<Index<json::Node>, ExportError> {
        let body = body_mesh(skeleton, rest);
        let what = || format!("the body mesh of skeleton `{}`", skeleton.name());
        let positions = body
            .positions
            .iter()
            .map(|p| vec3(*p, what))
            .collect::<Result<Vec<_>, _>>()?;
        let normals = body
            .normals
            .iter()
            .map(|n| {
                let v = vec3(*n, what)?;
                let len = v.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>().sqrt();
                Ok(v.map(|x| (f64::from(x) / len) as f32))
            })
            .collect::<Result<Vec<_>, ExportError>>()?;
        let joints: Vec<[u16; 4]> = body.influences.iter().map(|i| i.joints).collect();
        let weights: Vec<[f32; 4]> = body.influences.iter().map(|i| i.weights).collect();
        let (root, buffer) = (&mut self.root, &mut self.buffer);
        let vertex = Some(Target::ArrayBuffer);
        let mut attributes = BTreeMap::new();
        let pos = buffer.f32_accessor(root, &positions, Type::Vec3, vertex, true);
        attributes.insert(Checked::Valid(Semantic::Positions), pos);
        let nrm = buffer.f32_accessor(root, &normals, Type::Vec3, vertex, false);
        attributes.insert(Checked::Valid(Semantic::Normals), nrm);
        let jnt = buffer.joints_accessor(root, &joints);
        attributes.insert(Checked::Valid(Semantic::Joints(0)), jnt);
        let wgt = buffer.f32_accessor(root, &weights, Type::Vec4, vertex, false);
        attributes.insert(Checked::Valid(Semantic::Weights(0)), wgt);
        let mut primitives = Vec::new();
        for (side, tris) in &body.triangles {
            let material = self.material(*side);
            let indices = self.buffer.index_accessor(&mut self.root, tris);
            primitives.push(Primitive {
                attributes: attributes.clone(),
                extensions: None,
                extras: Default::default(),
                indices: Some(indices),
                material: Some(material),
                mode: Checked::Valid(Mode::Triangles),
                targets: None,
            });
        }
        let mesh = self.root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(name.to_string()),
            primitives,
            weights: None,
        });
        let mut mesh_node = node(name);
        mesh_node.mesh = Some(mesh);
        mesh_node.skin = Some(skin);
        Ok(self.root.push(mesh_node))
    }

    /// The material of body side `side`, pushed the first time a side is asked for.
    fn material(&mut self, side: Side) -> Index<json::Material> {
        if let Some(m) = self.materials.get(&side) {
            return *m;
        }
        let m = self.root.push(json::Material {
            name: Some(side.material_name().into()),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor(side.color()),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(0.8),
                ..Default::default()
            },
            ..Default::default()
        });
        self.materials.insert(side, m);
        m
    }

    /// Pushes the scene (`scene_nodes` at its root) and buffer 0, whose length must fit the
    /// u32 byte offsets of a GLB.
    fn finish(mut self, scene_nodes: Vec<Index<json::Node>>) -> Result<GltfDocument, ExportError> {
        let scene = self.root.push(json::Scene {
            extensions: None,
            extras: Default::default(),
            name: Some("kinema".into()),
            nodes: scene_nodes,
        });
        self.root.scene = Some(scene);
        let bin = self.buffer.bin;
        if u32::try_from(bin.len()).is_err() {
            return Err(ExportError::TooLarge { bytes: bin.len() });
        }
        self.root.push(json::Buffer {
            byte_length: USize64::from(bin.len()),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
        Ok(GltfDocument {
            root: self.root,
            bin,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_names_avoid_every_taken_name_and_fit_63_bytes() {
        let mut taken: HashSet<String> = ["arm_body".to_string(), "arm_body_2".to_string()].into();
        assert_eq!(unique_node_name("arm", "_body", &mut taken), "arm_body_3");
        assert_eq!(unique_node_name("arm", "_body", &mut taken), "arm_body_4");
        assert_eq!(unique_node_name("leg", "_body", &mut taken), "leg_body");
        let long = "é".repeat(31); // 62 bytes
        let name = unique_node_name(&long, "_body", &mut taken);
        assert!(name.len() <= 63 && name.ends_with("_body"), "{name}");
        let again = unique_node_name(&long, "_body", &mut taken);
        assert!(again.len() <= 63 && again.ends_with("_body_2"), "{again}");
        assert_eq!(rig_node_name("arm", &mut taken), "arm");
        assert_eq!(rig_node_name("arm", &mut taken), "arm_rig");
    }

    /// Each skeleton hangs under its own rig node, which is at the scene root with its mesh
    /// node, named like no joint or effector; the skin keeps the skeleton's name.
    #[test]
    fn every_skeleton_has_its_own_rig_node() {
        let src = "skeleton a {\n  root hips at (0, 1, 0) {\n    joint j: hinge(x) at (0, 1, 0) {\n      effector a at (0, 1, 0)\n    }\n  }\n}\n\
                   skeleton b {\n  root hips at (1, 1, 0)\n}\n";
        let (model, _) = crate::lang::eval_source("two.kin", src).unwrap();
        let doc = build_gltf(&model, &ExportOptions::default()).unwrap();
        let nodes = &doc.root.nodes;
        let scene = &doc.root.scenes[0].nodes;
        let names: Vec<_> = scene
            .iter()
            .map(|n| nodes[n.value()].name.clone().unwrap())
            .collect();
        assert_eq!(names, ["a_rig", "a_body", "b", "b_body"]);
        for (k, skin) in doc.root.skins.iter().enumerate() {
            let rig = &nodes[scene[2 * k].value()];
            assert_eq!(rig.children.as_deref(), Some(&[skin.joints[0]][..]));
            assert!(rig.translation.is_none() && rig.rotation.is_none());
            assert_eq!(skin.name.as_deref(), Some(model.skeletons[k].name()));
        }
    }
}

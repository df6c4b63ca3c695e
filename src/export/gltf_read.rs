//! The glTF 2.0 reader: `.gltf` (with `.bin` files or `data:` URIs, as Blender and three.js
//! write them) and `.glb`, into a Kinema skeleton per skin and keyed poses per animation.
//!
//! # What becomes what
//! - Each skin becomes a skeleton. A joint's Kinema parent is its nearest ancestor among the
//!   skin's joints; non-joint nodes in between (Blender's armature node, a three.js group)
//!   are folded into the offsets. When the skin's joints have several top joints, their
//!   lowest common ancestor node (or, failing one, a new `root` at the origin) becomes the
//!   root. Without skins, each scene root node's subtree is a skeleton.
//! - Non-joint nodes below a joint without a mesh, camera or joint below them become
//!   effectors of their nearest joint (this reads back our own effector nodes).
//! - Joint types are a guess that [`Imported::notes`] states: the root is Kinema's root; a
//!   joint whose rotation is animated is free; one whose offset is animated is translational;
//!   one with both is a translational `NAME_slide` carrying a free `NAME`.
//! - Animations are sampled at the union of their channels' key times (exact at keys for
//!   LINEAR, STEP and CUBICSPLINE), world transforms are computed with the full node tree
//!   (scales included), and each key's pose is read back from the world transforms, so the
//!   world joint positions match the file's at every key. Their rate is the one their
//!   `extras` state (`{"kinema": {"fps": 30}}`) when the keys agree, else inferred from the
//!   keys (`gltf_read_motion.rs`).
//! - Names are made valid and unique (`imported.rs`), each change said in a note and
//!   recorded in [`Imported::renamed`], each note kept with the skeleton it is about
//!   ([`Imported::note_skeletons`]).
//!
//! # Errors
//! Structural problems are [`ImportError`]s naming the JSON path (`nodes[4].children[1]`,
//! `accessors[2]`), a key also its accessor and index
//! (`animations[2].samplers[0].input (accessor 7), key 12`); JSON syntax errors name line and
//! column, GLB errors the byte offset. Each imported take keeps where its keys are in the
//! file ([`crate::export::AnimationSource`]), so that a later refusal (a take too long for
//! the frame budget) can name the key.
//! Nothing in a file can make the reader panic or allocate beyond the file's own data.

use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::rc::Rc;

use glam::{DMat4, DQuat, DVec3};
use gltf_json as json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::animation::{Interpolation as GltfInterpolation, Property};
use json::validation::Checked;

use super::ImportError;
use super::error::FilePosition;
use super::glb::{from_glb, is_glb};
use super::gltf_bind::{SkinBinds, bind_rest};
use super::gltf_read_motion::stated_fps;
use super::gltf_skin::SkeletonReader;
use super::imported::{
    AnimationSource, ChannelSource, Imported, NamedItem, RenameReason, Renamed, UsedNames,
    mark_notes, unique_name,
};
use crate::model::{NamedPose, SkeletonIndex};
use crate::pose::Pose;

/// Reads a `.gltf` or `.glb` file (told apart by the GLB magic); external buffers are
/// resolved relative to the file's folder.
///
/// # Errors
/// [`ImportError::Io`] and the errors of [`read_gltf_slice`].
pub fn read_gltf(path: &Path) -> Result<Imported, ImportError> {
    let bytes = crate::files::read_bytes(path, crate::files::MAX_DATA_BYTES).map_err(|source| {
        ImportError::Io {
            path: path.to_path_buf(),
            source,
        }
    })?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
    read_gltf_bytes(&bytes, path.parent(), stem.as_deref().unwrap_or(FILE_POSE))
}

/// The name of the pose a file's nodes hold off their bind pose when the file has no name
/// to give it (see [`read_gltf_bytes`]).
const FILE_POSE: &str = "file_pose";

/// Reads glTF JSON or GLB bytes; `base` is the folder external `.bin` URIs are relative to
/// (`None`: only embedded data and the GLB chunk are available).
///
/// # Errors
/// [`ImportError::Malformed`] with a JSON path, line and column, or byte offset;
/// [`ImportError::Unsupported`] (sparse accessors, external files without a base folder);
/// [`ImportError::Skeleton`].
pub fn read_gltf_slice(bytes: &[u8], base: Option<&Path>) -> Result<Imported, ImportError> {
    read_gltf_bytes(bytes, base, FILE_POSE)
}

/// [`read_gltf_slice`], naming the pose the file's nodes hold (when a skin's nodes are not
/// at its bind pose) for the file: `pose_name`, made a valid and unused Kinema name.
fn read_gltf_bytes(
    bytes: &[u8],
    base: Option<&Path>,
    pose_name: &str,
) -> Result<Imported, ImportError> {
    let (json_bytes, glb_bin) = if is_glb(bytes) {
        from_glb(bytes)?
    } else {
        (bytes, None)
    };
    let root = json::Root::from_slice(json_bytes).map_err(|e| ImportError::Malformed {
        format: "glTF",
        at: FilePosition::LineColumn {
            line: e.line(),
            column: e.column(),
        },
        message: e.to_string(),
    })?;
    let buffers = load_buffers(&root, glb_bin, base)?;
    Reader {
        root: &root,
        buffers,
        pose_name,
    }
    .read()
}

fn err(path: impl Into<String>, message: impl Into<String>) -> ImportError {
    ImportError::gltf(path, message)
}

/// A skeleton error of the joint or effector read from node `node`, at `nodes[N]`.
/// A name as the file gives it (a node's, a skin's, an animation's), `None` when it has
/// none or an empty one (`"name": ""`, which messages showed as ``` `` ``` and the importer
/// named `joint`): an empty name is no name, and the item is named by its index.
fn named(name: &Option<String>) -> Option<String> {
    name.clone().filter(|n| !n.is_empty())
}

/// The name of node `node` as the file gives it ([`named`]).
pub(super) fn node_file_name(root: &json::Root, node: usize) -> Option<String> {
    root.nodes.get(node).and_then(|n| named(&n.name))
}

/// The name of node `node`: the file's ([`node_file_name`]), or `node<N>`.
pub(super) fn node_name(root: &json::Root, node: usize) -> String {
    node_file_name(root, node).unwrap_or_else(|| format!("node{node}"))
}

pub(super) fn node_error(node: usize, e: &crate::skeleton::SkeletonError) -> ImportError {
    err(format!("nodes[{node}]"), e.to_string())
}

fn unsupported(path: impl Into<String>, message: impl Into<String>) -> ImportError {
    ImportError::Unsupported {
        format: "glTF",
        at: FilePosition::JsonPath(path.into()),
        message: message.into(),
    }
}

fn load_buffers(
    root: &json::Root,
    glb_bin: Option<&[u8]>,
    base: Option<&Path>,
) -> Result<Vec<Vec<u8>>, ImportError> {
    let mut out = Vec::with_capacity(root.buffers.len());
    for (i, b) in root.buffers.iter().enumerate() {
        let path = format!("buffers[{i}]");
        let data = match &b.uri {
            None => match (i, glb_bin) {
                (0, Some(bin)) => bin.to_vec(),
                _ => {
                    return Err(err(
                        path,
                        "a buffer without `uri` that is not the GLB binary chunk",
                    ));
                }
            },
            Some(uri) if uri.starts_with("data:") => {
                let (_, payload) = uri.split_once(";base64,").ok_or_else(|| {
                    unsupported(format!("{path}.uri"), "a data URI without base64")
                })?;
                decode_base64(payload)
                    .ok_or_else(|| err(format!("{path}.uri"), "invalid base64 data"))?
            }
            Some(uri) => {
                let Some(dir) = base else {
                    return Err(unsupported(
                        format!("{path}.uri"),
                        "an external buffer file without a base folder",
                    ));
                };
                let rel = percent_decode(uri);
                if rel.contains("://") {
                    return Err(unsupported(
                        format!("{path}.uri"),
                        format!("the remote buffer `{uri}`"),
                    ));
                }
                external_buffer(dir, &rel, b.byte_length.0, &path, uri)?
            }
        };
        if (data.len() as u64) < b.byte_length.0 {
            return Err(err(
                format!("{path}.byteLength"),
                format!(
                    "the buffer has {} bytes, fewer than its byteLength {}",
                    data.len(),
                    b.byte_length.0
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// The first `byte_length` bytes of the buffer file `rel` beside the glTF file (in `dir`)
/// or below it: a regular file, at least `byte_length` long. Nothing outside `dir` is opened,
/// and no error names another file's size.
fn external_buffer(
    dir: &Path,
    rel: &str,
    byte_length: u64,
    json_path: &str,
    uri: &str,
) -> Result<Vec<u8>, ImportError> {
    use std::io::Read as _;
    let at = format!("{json_path}.uri");
    if byte_length > crate::files::MAX_DATA_BYTES {
        return Err(err(
            format!("{json_path}.byteLength"),
            format!(
                "a buffer of {byte_length} bytes, more than the {} MiB read",
                crate::files::MAX_DATA_BYTES >> 20
            ),
        ));
    }
    let folder = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let scope = crate::files::ReadScope::new([folder.to_path_buf()]);
    let file = folder.join(rel);
    let (handle, _, len) = match scope.open(&file) {
        Ok(opened) => opened,
        Err(e) if crate::files::OutsideScope::is(&e) => {
            return Err(err(
                at,
                format!(
                    "the buffer `{uri}` is outside the glTF file's folder; a buffer URI may \
                     only name a file beside the .gltf or below it"
                ),
            ));
        }
        Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => {
            return Err(err(at, format!("the buffer `{uri}` is {e}")));
        }
        Err(source) => return Err(ImportError::Io { path: file, source }),
    };
    if len < byte_length {
        return Err(err(
            format!("{json_path}.byteLength"),
            format!("the buffer file `{uri}` is shorter than its byteLength {byte_length}"),
        ));
    }
    // At most `MAX_DATA_BYTES`, so it fits in memory's address range.
    let mut data = Vec::with_capacity(usize::try_from(byte_length).unwrap_or(0));
    handle
        .take(byte_length)
        .read_to_end(&mut data)
        .map_err(|source| ImportError::Io {
            path: file.clone(),
            source,
        })?;
    if (data.len() as u64) < byte_length {
        return Err(err(
            format!("{json_path}.byteLength"),
            format!("the buffer file `{uri}` is shorter than its byteLength {byte_length}"),
        ));
    }
    Ok(data)
}

/// Standard base64 (RFC 4648 §4), padding optional, whitespace rejected.
fn decode_base64(s: &str) -> Option<Vec<u8>> {
    let val = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let s = s.trim_end_matches('=').as_bytes();
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    for chunk in s.chunks(4) {
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            acc |= val(c)? << (18 - 6 * k);
        }
        let bytes = acc.to_be_bytes();
        match chunk.len() {
            4 => out.extend_from_slice(&bytes[1..4]),
            3 => out.extend_from_slice(&bytes[1..3]),
            2 => out.push(bytes[1]),
            _ => return None,
        }
    }
    Some(out)
}

pub(super) fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%'
            && let Some(h) = s
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
        {
            out.push(h);
            i += 3;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// One glTF animation, read and checked: its channels' keys, and the frame rate its
/// `extras` state (`{"kinema": {"fps": 30}}`, as Kinema writes it), when they state one
/// Kinema accepts.
pub(super) struct FileAnimation {
    /// Its index in the file's `animations`.
    pub(super) index: usize,
    /// Its name in the file, if it has one.
    pub(super) file_name: Option<String>,
    /// Its name: the file's, or `animation<N>`.
    pub(super) name: String,
    pub(super) fps: Option<f64>,
    /// Its channels, in file order.
    pub(super) channels: Vec<ChannelKeys>,
    /// The channels of each node (indices into `channels`): a skeleton finds its own
    /// channels by its nodes, not by asking every channel of the file (a crowd of 500 skins
    /// asked each one 500 times).
    pub(super) by_node: HashMap<usize, Vec<usize>>,
}

impl FileAnimation {
    /// Animation `index` of the file, named `name` (`file_name` in the file), with its
    /// channels; its frame rate is not known yet.
    fn new(
        index: usize,
        file_name: Option<String>,
        name: String,
        channels: Vec<ChannelKeys>,
    ) -> Self {
        let mut by_node: HashMap<usize, Vec<usize>> = HashMap::new();
        for (i, c) in channels.iter().enumerate() {
            by_node.entry(c.node).or_default().push(i);
        }
        Self {
            index,
            file_name,
            name,
            fps: None,
            channels,
            by_node,
        }
    }

    /// The channels of `node`, in file order.
    pub(super) fn of(&self, node: usize) -> impl Iterator<Item = &ChannelKeys> {
        self.by_node
            .get(&node)
            .into_iter()
            .flatten()
            .filter_map(|&i| self.channels.get(i))
    }

    /// `animations[2] `walk``, as messages name it.
    pub(super) fn label(&self) -> String {
        AnimationSource {
            index: self.index,
            name: self.file_name.clone(),
            ..AnimationSource::default()
        }
        .label()
    }
}

/// A node's local transform as translation, rotation, scale.
#[derive(Debug, Clone, Copy)]
pub(super) struct Trs {
    pub(super) t: DVec3,
    pub(super) r: DQuat,
    pub(super) s: DVec3,
}

impl Trs {
    pub(super) fn matrix(&self) -> DMat4 {
        DMat4::from_scale_rotation_translation(self.s, self.r, self.t)
    }
}

/// One channel's keys, read and checked. Channels whose samplers name the same accessor
/// share its decoded numbers.
pub(super) struct ChannelKeys {
    /// Where it is in the file: its channel and sampler in the animation, and its input
    /// accessor.
    pub(super) source: ChannelSource,
    pub(super) node: usize,
    pub(super) property: Property,
    pub(super) interpolation: GltfInterpolation,
    pub(super) times: Rc<[f64]>,
    /// Values, `width` numbers each (three per key for CUBICSPLINE).
    pub(super) values: Rc<[f64]>,
    pub(super) width: usize,
}

/// A file's node tree: each node's parent, its children (in index order) and an order of
/// all nodes with parents first. The children lie in one list (a node's are a slice of
/// it), not a vector per node: 100,000 nodes made 200,000 small allocations.
pub(super) struct NodeTree {
    pub(super) parent: Vec<Option<usize>>,
    /// Every node, parents before children (depth-first from each root, children in
    /// index order).
    pub(super) order: Vec<usize>,
    /// Node `i`'s children are `child_list[child_start[i]..child_start[i + 1]]`.
    child_start: Vec<usize>,
    child_list: Vec<usize>,
}

impl NodeTree {
    /// The tree of `parent` (acyclic or not; a cycle's nodes are left out of `order`).
    fn new(parent: Vec<Option<usize>>) -> Self {
        let n = parent.len();
        let mut child_start = vec![0usize; n + 1];
        for p in parent.iter().flatten() {
            child_start[p + 1] += 1;
        }
        for i in 0..n {
            child_start[i + 1] += child_start[i];
        }
        let mut fill = child_start.clone();
        let mut child_list = vec![0usize; child_start[n]];
        for (c, p) in parent.iter().enumerate() {
            if let Some(p) = *p {
                child_list[fill[p]] = c;
                fill[p] += 1;
            }
        }
        let mut tree = Self {
            parent,
            order: Vec::with_capacity(n),
            child_start,
            child_list,
        };
        let mut stack = Vec::new();
        for start in (0..n).filter(|i| tree.parent[*i].is_none()) {
            stack.push(start);
            while let Some(x) = stack.pop() {
                tree.order.push(x);
                stack.extend(tree.children(x).iter().rev());
            }
        }
        tree
    }

    /// The children of node `x`, in index order.
    pub(super) fn children(&self, x: usize) -> &[usize] {
        &self.child_list[self.child_start[x]..self.child_start[x + 1]]
    }
}

pub(super) struct Reader<'a> {
    pub(super) root: &'a json::Root,
    buffers: Vec<Vec<u8>>,
    /// The name for the pose the nodes hold off the bind pose (the file's name).
    pose_name: &'a str,
}

impl Reader<'_> {
    /// Reads accessor `index` as floats, `expect` components per element. Each bound (type,
    /// view, buffer, stride, offset, count) is checked with its own JSON path before a byte
    /// is read.
    fn accessor(
        &self,
        index: usize,
        path: &str,
        expect: &[Type],
    ) -> Result<(Vec<f64>, usize), ImportError> {
        let p = format!("accessors[{index}]");
        let a = self
            .root
            .accessors
            .get(index)
            .ok_or_else(|| err(path, format!("accessor {index} does not exist")))?;
        let Checked::Valid(ty) = a.type_ else {
            return Err(err(format!("{p}.type"), "invalid type"));
        };
        let Checked::Valid(GenericComponentType(ct)) = a.component_type else {
            return Err(err(format!("{p}.componentType"), "invalid component type"));
        };
        if !expect.contains(&ty) {
            return Err(err(
                format!("{p}.type"),
                format!("expected {expect:?} for {path}, found {ty:?}"),
            ));
        }
        if a.sparse.is_some() {
            return Err(unsupported(format!("{p}.sparse"), "a sparse accessor"));
        }
        let comps = ty.multiplicity();
        let count =
            usize::try_from(a.count.0).map_err(|_| err(format!("{p}.count"), "count too large"))?;
        let Some(view_index) = a.buffer_view else {
            // No buffer view: all zeros (glTF 2.0 §3.6.2.3); bounded by the same size limit.
            if count > 1 << 16 {
                return Err(err(
                    format!("{p}.count"),
                    "count too large for an accessor without data",
                ));
            }
            return Ok((vec![0.0; count * comps], comps));
        };
        let vp = format!("bufferViews[{}]", view_index.value());
        let (view, view_bytes) = self.view_bytes(view_index.value(), &p, &vp)?;
        let size = ct.size();
        let elem = comps * size;
        let stride = view.byte_stride.map_or(elem, |s| s.0);
        if stride < elem {
            return Err(err(
                format!("{vp}.byteStride"),
                format!("stride {stride} is smaller than the element size {elem}"),
            ));
        }
        let a_off = a.byte_offset.map_or(0, |o| o.0) as usize;
        if !a_off.is_multiple_of(size) {
            return Err(err(
                format!("{p}.byteOffset"),
                "the offset is not a multiple of the component size",
            ));
        }
        let layout = Layout {
            ct,
            normalized: a.normalized,
            offset: a_off,
            stride,
            count,
            comps,
        };
        Ok((
            elements(view_bytes, view_index.value(), &layout, &p, path)?,
            comps,
        ))
    }

    /// A sampler's input (accessor `index`, JSON path `ip`): its key times, at least one,
    /// strictly increasing, from 0 on. An error names the accessor and the key:
    /// `animations[2].samplers[0].input (accessor 7), key 12`.
    fn key_times(&self, index: usize, ip: &str) -> Result<Vec<f64>, ImportError> {
        let (times, _) = self.accessor(index, ip, &[Type::Scalar])?;
        let at = |k: usize| format!("{ip} (accessor {index}), key {k}");
        if times.is_empty() {
            return Err(err(
                format!("{ip} (accessor {index})"),
                "an animation input without keys",
            ));
        }
        if let Some(k) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(err(
                at(k + 1),
                format!(
                    "key times are not strictly increasing: key {} at {} s is not after key {k} at {} s",
                    k + 1,
                    times[k + 1],
                    times[k]
                ),
            ));
        }
        if times[0] < 0.0 {
            return Err(err(at(0), format!("a negative key time ({} s)", times[0])));
        }
        Ok(times)
    }

    /// Buffer view `index` (JSON path `vp`, named by accessor `p`) and its bytes, checked to
    /// lie inside its buffer.
    fn view_bytes(
        &self,
        index: usize,
        p: &str,
        vp: &str,
    ) -> Result<(&json::buffer::View, &[u8]), ImportError> {
        let view = self
            .root
            .buffer_views
            .get(index)
            .ok_or_else(|| err(format!("{p}.bufferView"), "the buffer view does not exist"))?;
        let data = self
            .buffers
            .get(view.buffer.value())
            .ok_or_else(|| err(format!("{vp}.buffer"), "the buffer does not exist"))?;
        let v_off = view.byte_offset.map_or(0, |o| o.0);
        let v_len = view.byte_length.0;
        let v_end = v_off
            .checked_add(v_len)
            .filter(|e| *e <= data.len() as u64)
            .ok_or_else(|| {
                err(
                    format!("{vp}.byteLength"),
                    "the view runs past the end of its buffer",
                )
            })?;
        Ok((view, &data[v_off as usize..v_end as usize]))
    }

    fn node_trs(&self, i: usize) -> Result<Trs, ImportError> {
        let n = &self.root.nodes[i];
        // The path is made only for an error: formatting it for each of 100,000 nodes was
        // a tenth of the tree's reading.
        let finite = |v: &[f32], what: &str| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(err(format!("nodes[{i}].{what}"), "not a finite number"))
            }
        };
        if let Some(m) = n.matrix {
            finite(&m, "matrix")?;
            let m = DMat4::from_cols_array(&m.map(f64::from));
            let (s, r, t) = m.to_scale_rotation_translation();
            if !(s.is_finite() && r.is_finite() && s.abs().min_element() > 1e-12) {
                return Err(err(
                    format!("nodes[{i}].matrix"),
                    "the matrix is not an invertible TRS transform",
                ));
            }
            return Ok(Trs {
                t,
                r: r.normalize(),
                s,
            });
        }
        let t = n.translation.unwrap_or([0.0; 3]);
        finite(&t, "translation")?;
        let r = n.rotation.map_or([0.0, 0.0, 0.0, 1.0], |q| q.0);
        finite(&r, "rotation")?;
        let s = n.scale.unwrap_or([1.0; 3]);
        finite(&s, "scale")?;
        let q = DQuat::from_xyzw(r[0].into(), r[1].into(), r[2].into(), r[3].into());
        if q.length() < 1e-6 {
            return Err(err(format!("nodes[{i}].rotation"), "a zero quaternion"));
        }
        Ok(Trs {
            t: DVec3::from_array(t.map(f64::from)),
            r: q.normalize(),
            s: DVec3::from_array(s.map(f64::from)),
        })
    }

    /// The node tree, with children indices checked and cycles rejected.
    fn hierarchy(&self) -> Result<NodeTree, ImportError> {
        let n = self.root.nodes.len();
        let mut parent: Vec<Option<usize>> = vec![None; n];
        for (i, node) in self.root.nodes.iter().enumerate() {
            for (k, c) in node.children.iter().flatten().enumerate() {
                let c = c.value();
                let path = || format!("nodes[{i}].children[{k}]");
                if c >= n {
                    return Err(err(path(), format!("node {c} does not exist ({n} nodes)")));
                }
                if c == i {
                    return Err(err(path(), format!("node {i} is its own child (a cycle)")));
                }
                if let Some(p) = parent[c] {
                    return Err(err(
                        path(),
                        format!(
                            "node {c} already has the parent {p}: a node has at most one parent"
                        ),
                    ));
                }
                parent[c] = Some(i);
            }
        }
        // With at most one parent each, a cycle is a loop of parents never reaching a root:
        // its nodes are the ones the walk from the roots leaves out.
        let tree = NodeTree::new(parent);
        if tree.order.len() < n {
            let mut placed = vec![false; n];
            for &x in &tree.order {
                placed[x] = true;
            }
            if let Some(i) = placed.iter().position(|p| !p) {
                return Err(err(
                    format!("nodes[{i}]"),
                    format!("node {i} is part of a cycle in the node tree"),
                ));
            }
        }
        Ok(tree)
    }

    fn read(&self) -> Result<Imported, ImportError> {
        let tree = self.hierarchy()?;
        let n = self.root.nodes.len();
        let nodes: Vec<Trs> = (0..n).map(|i| self.node_trs(i)).collect::<Result<_, _>>()?;
        let mut notes = Vec::new();
        let sets = self.joint_sets(&tree, &mut notes)?;
        let rest = self.bind_rest(&nodes, &tree, &sets, &mut notes);
        let anims = self.read_channels(&mut notes)?;
        // The nodes any channel (translation, rotation, scale) targets.
        let animated: HashSet<usize> = anims
            .iter()
            .flat_map(|a| a.by_node.keys().copied())
            .collect();
        let mut imported = Imported::default();
        for (name, joints, file_name) in sets {
            let start = notes.len();
            let index = SkeletonIndex(imported.skeletons.len());
            let sk = SkeletonReader::new(
                self,
                (&tree, &animated),
                (&rest, &nodes),
                name,
                &joints,
                &mut notes,
            );
            if let Some((skeleton, animations, pose)) = sk.build(
                &anims,
                index,
                &mut notes,
                &mut imported.lossy,
                &mut imported.renamed,
            )? {
                if let Some(file) = file_name.filter(|f| f != skeleton.name()) {
                    imported.renamed.push(Renamed {
                        skeleton: index,
                        item: NamedItem::Skeleton,
                        name: skeleton.name().to_owned(),
                        file,
                        why: RenameReason::Rules,
                        note: None,
                    });
                }
                imported.skeletons.push(skeleton);
                imported.animations.extend(animations);
                if let Some(pose) = pose {
                    imported
                        .poses
                        .push(self.file_pose(&imported, index.0, pose, &mut notes));
                }
                mark_notes(&mut imported.note_skeletons, start..notes.len(), index);
            }
        }
        imported.notes = notes;
        Ok(imported)
    }

    /// The joint sets the skeletons are read from, each with its name and the name the file
    /// gives it (none for `skin<N>`): one per skin (its joints, checked to exist), or, in a
    /// file without skins, one per root node's subtree.
    fn joint_sets(
        &self,
        tree: &NodeTree,
        notes: &mut Vec<String>,
    ) -> Result<Vec<JointSet>, ImportError> {
        let n = self.root.nodes.len();
        let mut sets: Vec<JointSet> = Vec::new();
        for (s, skin) in self.root.skins.iter().enumerate() {
            let mut joints = Vec::with_capacity(skin.joints.len());
            for (k, j) in skin.joints.iter().enumerate() {
                if j.value() >= n {
                    return Err(err(
                        format!("skins[{s}].joints[{k}]"),
                        format!("node {} does not exist", j.value()),
                    ));
                }
                joints.push(j.value());
            }
            if joints.is_empty() {
                return Err(err(format!("skins[{s}].joints"), "a skin without joints"));
            }
            sets.push((
                named(&skin.name).unwrap_or_else(|| format!("skin{s}")),
                joints,
                named(&skin.name),
            ));
        }
        if sets.is_empty() {
            for r in (0..n).filter(|i| tree.parent[*i].is_none()) {
                let mut sub = Vec::new();
                let mut stack = vec![r];
                while let Some(x) = stack.pop() {
                    sub.push(x);
                    stack.extend(tree.children(x).iter().rev());
                }
                let file_name = node_file_name(self.root, r);
                let name = node_name(self.root, r);
                sets.push((name, sub, file_name));
            }
            if !sets.is_empty() {
                notes.push(
                    "the file has no skin: each root node's tree is read as a skeleton".into(),
                );
            }
        }
        Ok(sets)
    }

    /// The pose skeleton `index` of `imported` holds in the file's node TRS, named for the
    /// file (unused by the skeletons, animations and poses so far), and the note saying so.
    fn file_pose(
        &self,
        imported: &Imported,
        index: usize,
        pose: Pose,
        notes: &mut Vec<String>,
    ) -> NamedPose {
        let mut used: UsedNames = imported
            .skeletons
            .iter()
            .map(|s| s.name().to_owned())
            .chain(imported.animations.iter().map(|a| a.name.clone()))
            .chain(imported.poses.iter().map(|p| p.name.clone()))
            .collect();
        let name = unique_name(self.pose_name, &mut used, &mut Vec::new());
        let skeleton = imported.skeletons[index].name();
        notes.push(format!(
            "skeleton `{skeleton}` rests at its skin's bind pose (inverse bind matrices); the file's nodes hold another pose, kept as pose `{name}`"
        ));
        NamedPose {
            name,
            skeleton: SkeletonIndex(index),
            pose,
            solve: None,
        }
    }

    /// The rest local of every node: the skins' bind pose from their inverse bind matrices
    /// where they have them (see `gltf_bind.rs`), else the node TRS `nodes`. `sets` are the
    /// skins' names and joints, in skin order (the root subtrees of a file without skins,
    /// which have no matrices). A matrix accessor that cannot be read is noted, and its
    /// skin keeps its node TRS, as for matrices that are not a bind.
    fn bind_rest(
        &self,
        nodes: &[Trs],
        tree: &NodeTree,
        sets: &[JointSet],
        notes: &mut Vec<String>,
    ) -> Vec<Trs> {
        let skins: Vec<SkinBinds<'_>> = self
            .root
            .skins
            .iter()
            .zip(sets)
            .enumerate()
            .map(|(s, (skin, (name, joints, _)))| {
                let matrices = skin.inverse_bind_matrices.and_then(|a| {
                    let path = format!("skins[{s}].inverseBindMatrices");
                    match self.accessor(a.value(), &path, &[Type::Mat4]) {
                        Ok((values, _)) => Some((values, format!("accessors[{}]", a.value()))),
                        Err(e) => {
                            notes.push(format!(
                                "skin `{name}`: its inverse bind matrices cannot be read ({e}): its joints rest at their node TRS instead of the bind pose"
                            ));
                            None
                        }
                    }
                });
                SkinBinds {
                    name: name.clone(),
                    joints,
                    matrices,
                }
            })
            .collect();
        bind_rest(nodes, &tree.parent, &tree.order, &skins, notes)
    }

    /// Every animation's channels, read and checked: one check after another of a channel
    /// and its sampler (target node and path, sampler, interpolation, input key times, output
    /// values per key), each with its own JSON path; and the frame rate its extras state
    /// ([`stated_fps`], ignored with a note in `notes` when it is not a rate). An accessor
    /// is decoded once however many samplers name it (Blender writes one time accessor for
    /// all the channels of an action): each channel is still charged its keys (see
    /// [`KEYS_PER_JOINT_FRAME`]).
    fn read_channels(&self, notes: &mut Vec<String>) -> Result<Vec<FileAnimation>, ImportError> {
        let mut out = Vec::new();
        let mut keys = KeyBudget::default();
        let mut decoded = DecodedAccessors::default();
        for (a, anim) in self.root.animations.iter().enumerate() {
            let mut list = Vec::new();
            for (c, ch) in anim.channels.iter().enumerate() {
                if let Some(read) =
                    self.read_channel((a, anim), (c, ch), &mut keys, &mut decoded)?
                {
                    list.push(read);
                }
            }
            let name = named(&anim.name).unwrap_or_else(|| format!("animation{a}"));
            let mut file = FileAnimation::new(a, named(&anim.name), name, list);
            file.fps = stated_fps(&anim.extras, a, &file.label(), notes);
            out.push(file);
        }
        Ok(out)
    }

    /// Channel `c` of animation `a`, read and checked (see [`Self::read_channels`]), its
    /// keys charged to `keys`; `None` for a morph target weights channel (not read).
    fn read_channel(
        &self,
        (a, anim): (usize, &json::Animation),
        (c, ch): (usize, &json::animation::Channel),
        keys: &mut KeyBudget,
        decoded: &mut DecodedAccessors,
    ) -> Result<Option<ChannelKeys>, ImportError> {
        let p = format!("animations[{a}].channels[{c}]");
        let node = ch.target.node.value();
        if node >= self.root.nodes.len() {
            return Err(err(
                format!("{p}.target.node"),
                format!("node {node} does not exist"),
            ));
        }
        let Checked::Valid(property) = ch.target.path else {
            return Err(err(format!("{p}.target.path"), "invalid target path"));
        };
        if property == Property::MorphTargetWeights {
            return Ok(None);
        }
        let sp = format!("animations[{a}].samplers[{}]", ch.sampler.value());
        let sampler = anim.samplers.get(ch.sampler.value()).ok_or_else(|| {
            err(
                format!("{p}.sampler"),
                format!(
                    "sampler {} does not exist (the animation has {})",
                    ch.sampler.value(),
                    anim.samplers.len()
                ),
            )
        })?;
        let Checked::Valid(interpolation) = sampler.interpolation else {
            return Err(err(format!("{sp}.interpolation"), "invalid interpolation"));
        };
        let input = sampler.input.value();
        if let Some(acc) = self.root.accessors.get(input) {
            keys.charge(acc.count.0, &p)?;
        }
        let times = decoded.times(self, input, &sp)?;
        let output = sampler.output.value();
        let (values, width) = decoded.values(self, output, property == Property::Rotation, &sp)?;
        let cubic = interpolation == GltfInterpolation::CubicSpline;
        let per_key = if cubic { 3 } else { 1 };
        if values.len() != times.len() * per_key * width {
            let cubic = if cubic {
                ": CUBICSPLINE takes three per key"
            } else {
                ""
            };
            return Err(err(
                format!("{sp}.output (accessor {output})"),
                format!(
                    "{} values for {} keys (input accessor {input}){cubic}",
                    values.len() / width.max(1),
                    times.len(),
                ),
            ));
        }
        Ok(Some(ChannelKeys {
            source: ChannelSource {
                channel: c,
                sampler: ch.sampler.value(),
                input,
            },
            node,
            property,
            interpolation,
            times,
            values,
            width,
        }))
    }
}

/// The accessors decoded so far for the channels, each once however many samplers name
/// it: key times by accessor, values by accessor and element type (a VEC4 rotation or a
/// VEC3), with how many numbers make one element.
#[derive(Default)]
struct DecodedAccessors {
    times: HashMap<usize, Rc<[f64]>>,
    values: HashMap<(usize, bool), Values>,
}

/// An accessor's numbers and how many make one element.
type Values = (Rc<[f64]>, usize);

impl DecodedAccessors {
    /// The key times of accessor `input`, the input of sampler `sp` (JSON path).
    fn times(
        &mut self,
        reader: &Reader<'_>,
        input: usize,
        sp: &str,
    ) -> Result<Rc<[f64]>, ImportError> {
        if let Some(t) = self.times.get(&input) {
            return Ok(Rc::clone(t));
        }
        let t: Rc<[f64]> = reader.key_times(input, &format!("{sp}.input"))?.into();
        self.times.insert(input, Rc::clone(&t));
        Ok(t)
    }

    /// The values of accessor `output`, the output of sampler `sp` of a rotation channel
    /// (`rotation`) or a translation or scale channel, and their width.
    fn values(
        &mut self,
        reader: &Reader<'_>,
        output: usize,
        rotation: bool,
        sp: &str,
    ) -> Result<Values, ImportError> {
        if let Some((v, w)) = self.values.get(&(output, rotation)) {
            return Ok((Rc::clone(v), *w));
        }
        let ty = if rotation { Type::Vec4 } else { Type::Vec3 };
        let (v, w) = reader.accessor(output, &format!("{sp}.output"), &[ty])?;
        let v: Rc<[f64]> = v.into();
        self.values.insert((output, rotation), (Rc::clone(&v), w));
        Ok((v, w))
    }
}

/// Keys (one per channel per key time) the file's channels may hold together: three per
/// joint-frame of the frame budget (a joint's translation, rotation and scale). Channels
/// may share one accessor, so a 2.8 MB GLB whose 20,000 channels all name one 100,000-key
/// sampler decoded 2 x 10^9 keys (5.8 GB in 20 s) before any budget was asked; each
/// channel is charged before its keys are read.
const KEYS_PER_JOINT_FRAME: u64 = 3;

/// A joint set the skeletons are read from: its name, its joints (node indices), and the
/// name the file gives it, if any.
type JointSet = (String, Vec<usize>, Option<String>);

/// The keys charged so far against [`KEYS_PER_JOINT_FRAME`] x the frame budget.
#[derive(Default)]
struct KeyBudget {
    charged: u64,
}

impl KeyBudget {
    /// Charges `keys` keys of the channel at JSON path `path`.
    fn charge(&mut self, keys: u64, path: &str) -> Result<(), ImportError> {
        let limit = crate::anim::max_joint_frames().saturating_mul(KEYS_PER_JOINT_FRAME);
        self.charged = self.charged.saturating_add(keys);
        if self.charged <= limit {
            return Ok(());
        }
        Err(err(
            path,
            format!(
                "the channels hold {} keys so far, over the {limit} keys a file's channels may \
                 hold together ({KEYS_PER_JOINT_FRAME} per joint-frame of the budget of {}; \
                 raise it with --max-frames)",
                self.charged,
                crate::anim::max_joint_frames()
            ),
        ))
    }
}

/// Where an accessor's elements lie in its view's bytes.
struct Layout {
    ct: ComponentType,
    normalized: bool,
    /// Bytes from the view's start to the first element.
    offset: usize,
    /// Bytes from one element to the next.
    stride: usize,
    count: usize,
    /// Components per element.
    comps: usize,
}

/// The accessor `p`'s elements, `comps` numbers each, every one finite, once they are
/// checked to fit in the bytes of buffer view `view`; `path` is what reads them
/// (`animations[0].samplers[1].output`), named in the errors.
fn elements(
    view_bytes: &[u8],
    view: usize,
    l: &Layout,
    p: &str,
    path: &str,
) -> Result<Vec<f64>, ImportError> {
    let size = l.ct.size();
    let elem = l.comps * size;
    if l.count > 0 {
        let needed = (l.count - 1)
            .checked_mul(l.stride)
            .and_then(|x| x.checked_add(l.offset))
            .and_then(|x| x.checked_add(elem));
        if needed.is_none_or(|n| n > view_bytes.len()) {
            return Err(err(
                format!("{p}.count"),
                format!(
                    "{} elements do not fit in buffer view {view} ({} bytes), read as {path}",
                    l.count,
                    view_bytes.len()
                ),
            ));
        }
    }
    let mut out = Vec::with_capacity(l.count * l.comps);
    for e in 0..l.count {
        let start = l.offset + e * l.stride;
        for c in 0..l.comps {
            let o = start + c * size;
            let x = component(l.ct, l.normalized, &view_bytes[o..o + size]);
            if !x.is_finite() {
                return Err(err(
                    p,
                    format!("element {e} is not a finite number (read as {path})"),
                ));
            }
            out.push(x);
        }
    }
    Ok(out)
}

/// One accessor component from its little-endian bytes `b` (`ct.size()` of them), as a
/// float; normalized integers mapped to [0, 1] or [-1, 1] (glTF 2.0 §3.6.2.4).
fn component(ct: ComponentType, normalized: bool, b: &[u8]) -> f64 {
    match ct {
        ComponentType::F32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        ComponentType::U8 if normalized => f64::from(b[0]) / 255.0,
        ComponentType::I8 if normalized => (f64::from(b[0] as i8) / 127.0).max(-1.0),
        ComponentType::U16 if normalized => f64::from(u16::from_le_bytes([b[0], b[1]])) / 65535.0,
        ComponentType::I16 if normalized => {
            (f64::from(i16::from_le_bytes([b[0], b[1]])) / 32767.0).max(-1.0)
        }
        ComponentType::U8 => f64::from(b[0]),
        ComponentType::I8 => f64::from(b[0] as i8),
        ComponentType::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
        ComponentType::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
        ComponentType::U32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
    }
}

/// Samples one channel at time `t` (seconds): exact at keys, held outside the key range.
/// The first `ch.width` numbers are the value (a quaternion `x, y, z, w` for rotations);
/// an array, not a vector, since it is asked for every channel at every sampled time.
pub(super) fn sample(ch: &ChannelKeys, t: f64) -> [f64; 4] {
    let w = ch.width.min(4);
    let n = ch.times.len();
    let cubic = ch.interpolation == GltfInterpolation::CubicSpline;
    let value = |k: usize| -> &[f64] {
        let base = if cubic {
            (3 * k + 1) * ch.width
        } else {
            k * ch.width
        };
        &ch.values[base..base + w]
    };
    let mut out = [0.0; 4];
    if t <= ch.times[0] {
        out[..w].copy_from_slice(value(0));
    } else if t >= ch.times[n - 1] {
        out[..w].copy_from_slice(value(n - 1));
    } else {
        let k = ch.times.partition_point(|&x| x <= t) - 1;
        let (t0, t1) = (ch.times[k], ch.times[k + 1]);
        let dt = t1 - t0;
        let u = (t - t0) / dt;
        let (a, b) = (value(k), value(k + 1));
        match ch.interpolation {
            GltfInterpolation::Step => out[..w].copy_from_slice(a),
            GltfInterpolation::Linear if w == 4 => {
                let qa = DQuat::from_xyzw(a[0], a[1], a[2], a[3]).normalize();
                let mut qb = DQuat::from_xyzw(b[0], b[1], b[2], b[3]).normalize();
                if qa.dot(qb) < 0.0 {
                    qb = -qb;
                }
                let q = qa.slerp(qb, u);
                out = [q.x, q.y, q.z, q.w];
            }
            GltfInterpolation::Linear => {
                for i in 0..w {
                    out[i] = a[i] + (b[i] - a[i]) * u;
                }
            }
            GltfInterpolation::CubicSpline => {
                let cw = ch.width;
                let out_tangent = &ch.values[(3 * k + 2) * cw..(3 * k + 2) * cw + w];
                let in_tangent = &ch.values[(3 * (k + 1)) * cw..(3 * (k + 1)) * cw + w];
                let (u2, u3) = (u * u, u * u * u);
                let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
                let h10 = u3 - 2.0 * u2 + u;
                let h01 = -2.0 * u3 + 3.0 * u2;
                let h11 = u3 - u2;
                for i in 0..w {
                    out[i] = h00 * a[i]
                        + h10 * dt * out_tangent[i]
                        + h01 * b[i]
                        + h11 * dt * in_tangent[i];
                }
            }
        }
    }
    if w == 4 {
        let len = out.iter().map(|x| x * x).sum::<f64>().sqrt();
        if len > 1e-12 {
            out.iter_mut().for_each(|x| *x /= len);
        } else {
            out = [0.0, 0.0, 0.0, 1.0];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes() {
        assert_eq!(decode_base64("TWFu").unwrap(), b"Man");
        assert_eq!(decode_base64("TWE=").unwrap(), b"Ma");
        assert_eq!(decode_base64("TQ==").unwrap(), b"M");
        assert!(decode_base64("T").is_none());
        assert!(decode_base64("T$==").is_none());
    }

    #[test]
    fn each_skins_lossy_sentences_are_noted_once() {
        // Two characters under scaled armature nodes, a skin each: the second skin's
        // skeleton noted the first one's sentences again (a crowd of 300 such characters
        // wrote 99,300 notes, quadratic).
        let doc = serde_json::json!({
            "asset": {"version": "2.0"},
            "nodes": [
                {"name": "ArmA", "scale": [2.0, 2.0, 2.0], "children": [1]},
                {"name": "a0", "children": [2]}, {"name": "a1", "translation": [0, 1, 0]},
                {"name": "ArmB", "scale": [3.0, 3.0, 3.0], "children": [4]},
                {"name": "b0", "children": [5]}, {"name": "b1", "translation": [0, 1, 0]}
            ],
            "skins": [{"joints": [1, 2]}, {"joints": [4, 5]}]
        });
        let imported = read_gltf_slice(&serde_json::to_vec(&doc).unwrap(), None).unwrap();
        assert_eq!(imported.skeletons.len(), 2);
        assert_eq!(imported.lossy.len(), 2, "{:?}", imported.lossy);
        for l in &imported.lossy {
            let times = imported.notes.iter().filter(|n| *n == l).count();
            assert_eq!(times, 1, "{l}: {:?}", imported.notes);
        }
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("my%20walk.bin"), "my walk.bin");
        assert_eq!(percent_decode("bad%zz"), "bad%zz");
    }
}

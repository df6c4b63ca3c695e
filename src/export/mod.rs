//! File formats: glTF 2.0 (`.gltf` + `.bin`, `.glb`) and BVH export of a
//! [`Model`], and import of glTF and BVH files into a core-level
//! [`Imported`] result (a skeleton and keyed poses, convertible to a `Model`).
//!
//! Everything follows CONVENTIONS.md ("Files"): metres, +Y up, +Z forward, f32 only in the
//! files, no NaN ever written, every write atomic ([`write_atomic`]), and malformed input an
//! [`ImportError`] with its file position, never a panic.
//!
//! | file | idea |
//! | --- | --- |
//! | `gltf_doc.rs` | the glTF document: nodes, skin, mesh node, scene |
//! | `gltf_buffer.rs` | the binary buffer and its typed accessors (f32 checks, min/max) |
//! | `mesh.rs` | the generated body mesh (tapered capsules, normals, sides) |
//! | `skinning.rs` | smooth skin weights (≤ 4 influences, normalised) |
//! | `channels.rs` | animation tracks and glTF animation channels |
//! | `sampling.rs` | pose interpolation, resampling (`--bake`); a joint's local TRS is `fk::local_trs` |
//! | `glb.rs` | the GLB container |
//! | `bvh_write.rs` / `bvh_read.rs` | BVH writer and reader (reader: joints from channels) |
//! | `bvh_read_syntax.rs` / `bvh_read_motion.rs` | BVH reader: tokens and HIERARCHY; MOTION |
//! | `gltf_read.rs` | glTF reader: container, buffers, accessors, node tree, channels |
//! | `gltf_skin.rs` | glTF skins into skeletons, sampled channels into keyed poses |
//! | `gltf_read_motion.rs` | glTF reader: kept key times, per-joint interpolation, dense sampling |
//! | `imported.rs` | the importers' result and its conversion to a `Model` |
//! | `atomic.rs` | atomic file writes (exclusive random temporaries, permissions kept) |
//! | `gltf_publish.rs` | publishing a `.gltf` and its uniquely named `.bin` as a consistent pair |
//! | `written.rs` | one export as `run -o` and `:export` do it, and what it wrote |
//! | `error.rs` | [`ExportError`], [`ImportError`] |

mod atomic;
mod bvh_read;
mod bvh_read_motion;
mod bvh_read_syntax;
mod bvh_write;
mod channels;
mod error;
mod glb;
mod gltf_bind;
mod gltf_buffer;
mod gltf_doc;
mod gltf_publish;
mod gltf_read;
mod gltf_read_motion;
mod gltf_skin;
mod imported;
mod mesh;
mod sampling;
mod skinning;
mod staged;
mod written;

use std::path::Path;

pub use crate::anim::{MAX_FPS, MIN_FPS, fps_fits};
pub use crate::fk::local_trs;
pub use atomic::{STALE_AFTER, write_atomic};
pub use bvh_read::{BvhPositions, BvhReadOptions, read_bvh, read_bvh_str};
pub use bvh_write::{BvhWriteOptions, MAX_INDENT as MAX_BVH_INDENT, bvh_string};
pub use channels::{AnimationTracks, Interpolation, Track, TrackValues, tracks_from_baked};
pub use error::{ExportError, FilePosition, ImportError};
pub use glb::{from_glb, is_glb, to_glb};
pub use gltf_doc::{GltfDocument, build_gltf};
pub use gltf_publish::{bin_path, buffer_files, write_gltf_pair};
pub use gltf_read::{read_gltf, read_gltf_slice};
pub(crate) use imported::point_positions;
pub use imported::{
    AnimationSource, ChannelSource, Imported, ImportedAnimation, NamedItem, RenameReason, Renamed,
    TakeOverBudget, reduce_keys,
};
pub use mesh::{BodyMesh, Side, body_mesh};
pub use sampling::{frame_times, interpolate_pose, resample, resample_until, sample_at};
pub use skinning::{Influences, bone_influences};
pub use staged::Staged;
#[cfg(test)]
pub(crate) use staged::block_renames_onto;
pub use written::{FLAG_ANIM, FLAG_BAKE, FLAG_POSE, Written, export_model, stage_export};

use crate::model::Model;

/// A file format, chosen by the file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `.gltf`: JSON with the binary data in a `.bin` file beside it.
    Gltf,
    /// `.glb`: binary glTF, one file.
    Glb,
    /// `.bvh`: Biovision hierarchy (one skeleton, one take).
    Bvh,
}

impl Format {
    /// The format of `path` by its extension (case-insensitive), if known.
    #[must_use]
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "gltf" => Some(Format::Gltf),
            "glb" => Some(Format::Glb),
            "bvh" => Some(Format::Bvh),
            _ => None,
        }
    }
}

/// What to export and how. `Default` exports every animation as baked, in metres.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExportOptions {
    /// Export only this animation (`--anim A`); `None`: all of them (glTF) or the first (BVH).
    pub animation: Option<String>,
    /// Pose the nodes (glTF) or the single frame (BVH, when no animation is exported) take
    /// (`--pose P`); `None`: the rest pose.
    pub pose: Option<String>,
    /// Resample every exported animation at this rate, frames per second (`--bake FPS`);
    /// `None`: write the animation's own frames.
    pub bake_fps: Option<f64>,
    /// BVH specifics.
    pub bvh: BvhWriteOptions,
    /// When a long export gives up (the REPL's Ctrl-C): checked while frames are sampled
    /// and written; nothing is written then. Never by default.
    pub cancel: crate::ik::Cancel,
}

/// Percent-encodes a file name for a glTF `uri` (RFC 3986 unreserved characters kept).
fn uri_encode(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for b in name.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~') {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// The `.gltf` JSON and `.bin` bytes of `model`; the buffer's `uri` is `bin_name`.
///
/// # Errors
/// As [`build_gltf`].
pub fn gltf_bytes(
    model: &Model,
    options: &ExportOptions,
    bin_name: &str,
) -> Result<(Vec<u8>, Vec<u8>), ExportError> {
    let mut doc = build_gltf(model, options)?;
    if let Some(buffer) = doc.root.buffers.first_mut() {
        buffer.uri = Some(uri_encode(bin_name));
    }
    let json = doc.root.to_vec_pretty()?;
    Ok((json, doc.bin))
}

/// The `.glb` bytes of `model`.
///
/// # Errors
/// As [`build_gltf`].
pub fn glb_bytes(model: &Model, options: &ExportOptions) -> Result<Vec<u8>, ExportError> {
    let doc = build_gltf(model, options)?;
    let json = doc.root.to_vec()?;
    Ok(to_glb(&json, &doc.bin))
}

/// Writes `model` to `path` in the format its extension names (`.gltf` also writes a
/// `.bin` beside it, under a new name each time: see [`write_gltf_pair`]). Everything is built and checked in memory first, then written
/// atomically: on any error no file is created or changed.
///
/// # Errors
/// [`ExportError::UnknownFormat`] for another extension, [`ExportError::Io`], and the
/// errors of [`build_gltf`] and [`bvh_string`].
pub fn write_model(model: &Model, path: &Path, options: &ExportOptions) -> Result<(), ExportError> {
    write_model_files(model, path, options).map(|_| ())
}

/// [`write_model`], returning the files it wrote: `path`, and for a `.gltf` then its `.bin`
/// (whose name is new each time).
///
/// # Errors
/// As [`write_model`].
pub fn write_model_files(
    model: &Model,
    path: &Path,
    options: &ExportOptions,
) -> Result<Vec<std::path::PathBuf>, ExportError> {
    let staged = stage_model(model, path, options)?;
    let paths = staged.files().iter().map(|(p, _)| p.clone()).collect();
    staged.publish()?;
    Ok(paths)
}

/// The first half of [`write_model_files`]: `model` built, checked and written to temporaries
/// beside `path`, published by [`Staged::publish`].
///
/// # Errors
/// As [`write_model`]; no file is then left.
pub fn stage_model(
    model: &Model,
    path: &Path,
    options: &ExportOptions,
) -> Result<Staged, ExportError> {
    let format = Format::from_path(path).ok_or_else(|| ExportError::UnknownFormat {
        path: path.to_path_buf(),
        extension: path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default(),
    })?;
    match format {
        Format::Gltf => {
            let pair = gltf_publish::stage_gltf_pair(path, |bin_name| {
                gltf_bytes(model, options, bin_name)
            })?;
            Ok(Staged::pair(path, pair))
        }
        Format::Glb => Staged::one(path, &glb_bytes(model, options)?),
        Format::Bvh => Staged::one(path, bvh_string(model, options)?.as_bytes()),
    }
}

/// Reads a `.gltf`, `.glb` or `.bvh` file (by extension) into an [`Imported`] result.
///
/// # Errors
/// [`ImportError::UnknownFormat`], [`ImportError::Io`], and the errors of [`read_gltf`] and
/// [`read_bvh`].
pub fn read_file(path: &Path, bvh: &BvhReadOptions) -> Result<Imported, ImportError> {
    match Format::from_path(path) {
        Some(Format::Gltf | Format::Glb) => read_gltf(path),
        Some(Format::Bvh) => read_bvh(path, bvh),
        None => Err(ImportError::UnknownFormat {
            path: path.to_path_buf(),
            extension: path
                .extension()
                .map(|e| e.to_string_lossy().into_owned())
                .unwrap_or_default(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension() {
        assert_eq!(Format::from_path(Path::new("a/b.GLB")), Some(Format::Glb));
        assert_eq!(Format::from_path(Path::new("x.gltf")), Some(Format::Gltf));
        assert_eq!(Format::from_path(Path::new("x.bvh")), Some(Format::Bvh));
        assert_eq!(Format::from_path(Path::new("x.fbx")), None);
        assert_eq!(Format::from_path(Path::new("x")), None);
    }

    #[test]
    fn unknown_extension_is_an_error_and_writes_nothing() {
        let model = Model::default();
        let err = write_model(
            &model,
            Path::new("/nonexistent/x.obj"),
            &ExportOptions::default(),
        );
        assert!(matches!(err, Err(ExportError::UnknownFormat { .. })));
    }

    #[test]
    fn uri_encoding() {
        assert_eq!(uri_encode("my walk.bin"), "my%20walk.bin");
    }
}

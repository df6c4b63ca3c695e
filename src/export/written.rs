//! One export as the command line (`kinema run -o FILE`) and the REPL (`:export FILE`) both do
//! it: the same flags, the same atomic write ([`super::write_model`]), and the same account of what
//! was written.

use std::fmt;
use std::path::{Path, PathBuf};

use super::{ExportError, ExportOptions, Format, Staged, stage_model};
use crate::model::Model;
use crate::plural::count;

/// The flag that exports one animation: `--anim NAME`.
pub const FLAG_ANIM: &str = "anim";
/// The flag that poses the exported nodes (or the single BVH frame): `--pose NAME`.
pub const FLAG_POSE: &str = "pose";
/// The flag that resamples the exported animations: `--bake FPS`.
pub const FLAG_BAKE: &str = "bake";

/// What an export wrote: the files with their sizes and what they hold.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    /// The format (from the extension).
    pub format: Format,
    /// Every file written, with its size in bytes (a `.gltf` then its `.bin`).
    pub files: Vec<(PathBuf, u64)>,
    /// The skeletons exported.
    pub skeletons: Vec<String>,
    /// The animations exported, with their frame counts before any `--bake`.
    pub animations: Vec<(String, usize)>,
    /// The pose the nodes are in (`None`: rest).
    pub pose: Option<String>,
    /// The `--bake` rate, frames per second.
    pub bake_fps: Option<f64>,
}

/// Writes `model` to `path` (format by extension, atomically: on an error no file is created
/// or changed) and says what was written.
///
/// # Errors
/// As [`super::write_model`]: an unknown extension, an unknown animation or pose, a bad rate, I/O.
pub fn export_model(
    model: &Model,
    path: &Path,
    options: &ExportOptions,
) -> Result<Written, ExportError> {
    let (written, staged) = stage_export(model, path, options)?;
    staged.publish()?;
    Ok(written)
}

/// [`export_model`] up to its files' publication: what will have been written, and the
/// files staged beside `path` ([`Staged::publish`] makes them the destinations).
///
/// # Errors
/// As [`export_model`]; no file is then left.
pub fn stage_export(
    model: &Model,
    path: &Path,
    options: &ExportOptions,
) -> Result<(Written, Staged), ExportError> {
    let staged = stage_model(model, path, options)?;
    let format = Format::from_path(path).unwrap_or(Format::Glb);
    let files = staged.files().to_vec();
    let chosen: Vec<_> = match &options.animation {
        Some(name) => model
            .animations
            .iter()
            .filter(|a| &a.name == name)
            .collect(),
        None if format == Format::Bvh => model.animations.iter().take(1).collect(),
        None => model.animations.iter().collect(),
    };
    let skeletons = if format == Format::Bvh {
        model.skeletons.iter().take(1).collect::<Vec<_>>()
    } else {
        model.skeletons.iter().collect()
    };
    let written = Written {
        format,
        files,
        skeletons: skeletons.iter().map(|s| s.name().to_string()).collect(),
        animations: chosen
            .iter()
            .map(|a| (a.name.clone(), a.frames.len()))
            .collect(),
        pose: options.pose.clone(),
        bake_fps: options.bake_fps,
    };
    Ok((written, staged))
}

impl fmt::Display for Written {
    /// `wrote arm.glb (glTF binary, 20480 bytes): skeleton `arm`, 1 animation (`take`: 31
    /// frames), nodes at rest`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.format {
            Format::Glb => "glTF binary",
            Format::Gltf => "glTF JSON",
            Format::Bvh => "BVH",
        };
        let files: Vec<String> = self
            .files
            .iter()
            .map(|(p, n)| format!("{} ({})", p.display(), count(*n as usize, "byte")))
            .collect();
        write!(f, "wrote {} as {kind}: ", files.join(" and "))?;
        let names = |v: &[String]| {
            v.iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let noun = if self.skeletons.len() == 1 {
            "skeleton"
        } else {
            "skeletons"
        };
        write!(f, "{noun} {}", names(&self.skeletons))?;
        let anims: Vec<String> = self
            .animations
            .iter()
            .map(|(n, frames)| format!("`{n}` ({})", count(*frames, "frame")))
            .collect();
        if anims.is_empty() {
            write!(f, ", no animation")?;
        } else {
            let noun = if anims.len() == 1 {
                "animation"
            } else {
                "animations"
            };
            write!(f, ", {noun} {}", anims.join(", "))?;
        }
        if let Some(fps) = self.bake_fps {
            write!(f, ", resampled at {fps} fps")?;
        }
        match &self.pose {
            Some(p) => write!(f, ", in pose `{p}`"),
            None => write!(f, ", at rest"),
        }
    }
}

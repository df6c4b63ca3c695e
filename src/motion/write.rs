//! [`write_motion`]: baked frames on a skeleton written as the output's extension asks:
//! `.glb`, `.gltf`, `.bvh` through the exporters, `.kin` through the writer `kinema import`
//! uses ([`crate::import::imported_text`]), checked before it is written. Nothing is written
//! on an error, and a file is replaced atomically.

use std::path::Path;

use super::MotionError;
use crate::anim::Baked;
use crate::export::{Imported, ImportedAnimation};
use crate::files::Inputs;
use crate::model::{BakedAnimation, Model, PinMetric, SkeletonIndex};
use crate::skeleton::Skeleton;

/// What kind of file an output path asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputKind {
    /// A `.kin` script.
    Kin,
    /// `.glb`, `.gltf` or `.bvh`, through the exporters.
    Export,
}

/// The kind of `path` by its extension.
///
/// # Errors
/// [`MotionError::Usage`] naming the accepted extensions.
pub fn output_kind(path: &Path) -> Result<OutputKind, MotionError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("kin") => Ok(OutputKind::Kin),
        Some("glb" | "gltf" | "bvh") => Ok(OutputKind::Export),
        _ => Err(MotionError::Usage(format!(
            "the output `{}` must be a `.glb`, `.gltf`, `.bvh` or `.kin` file",
            path.display()
        ))),
    }
}

/// The checked `.kin` text of `imported` (read from `source`, to be written as `output`).
///
/// # Errors
/// [`MotionError::Input`]: nothing a script can carry; [`MotionError::Script`] (a bug of the
/// writer): the script made does not check.
pub fn kin_text(imported: &Imported, source: &Path, output: &Path) -> Result<String, MotionError> {
    use crate::import::ImportFailure;
    crate::import::checked_text(imported, source, output).map_err(|failure| match failure {
        ImportFailure::Internal(d) => MotionError::Script(d),
        ImportFailure::Emit(e) => MotionError::Input(e.to_string()),
        ImportFailure::Input(e) => MotionError::Input(e.to_string()),
    })
}

/// Where and how a job's motion goes.
#[derive(Debug, Clone, Copy)]
pub struct MotionOut<'a> {
    /// The file to write.
    pub path: &'a Path,
    /// Its format ([`output_kind`] of `path`).
    pub kind: OutputKind,
    /// The input's path (named in a `.kin` output's header).
    pub source: &'a Path,
    /// Every file the job read: `path` must not be one of them.
    pub inputs: &'a Inputs,
}

/// Writes `baked` on `skeleton`, as the animation `name`, as `out` says.
///
/// # Errors
/// [`MotionError`]: the output is one of the inputs or cannot be written, or (a bug) the
/// script made does not check.
pub fn write_motion(
    out: &MotionOut<'_>,
    skeleton: &Skeleton,
    name: &str,
    baked: &Baked,
) -> Result<(), MotionError> {
    let (output, source) = (out.path, out.source);
    let cannot =
        |e: String| MotionError::Usage(format!("cannot write `{}`: {e}", output.display()));
    out.inputs
        .check_writable(output)
        .map_err(|e| cannot(e.to_string()))?;
    match out.kind {
        OutputKind::Kin => {
            let imported = Imported {
                skeletons: vec![skeleton.clone()],
                animations: vec![ImportedAnimation {
                    name: name.to_owned(),
                    skeleton: SkeletonIndex(0),
                    fps: baked.fps,
                    times: baked.times.clone(),
                    frames: baked.frames.clone(),
                    interpolation: crate::export::Interpolation::Linear,
                    joint_interpolation: Vec::new(),
                    source: None,
                }],
                ..Imported::default()
            };
            let text = kin_text(&imported, source, output)?;
            crate::export::write_atomic(output, text.as_bytes()).map_err(|e| cannot(e.to_string()))
        }
        OutputKind::Export => {
            let model = Model {
                skeletons: vec![skeleton.clone()],
                poses: Vec::new(),
                masses: Vec::new(),
                animations: vec![BakedAnimation {
                    name: name.to_owned(),
                    skeleton: SkeletonIndex(0),
                    fps: baked.fps,
                    times: baked.times.clone(),
                    frames: baked.frames.clone(),
                    pins: pin_metrics(name, baked),
                    goals: Vec::new(),
                    contacts: Vec::new(),
                    balance: Vec::new(),
                }],
            };
            crate::export::write_model(&model, output, &crate::export::ExportOptions::default())
                .map_err(|e| cannot(e.to_string()))
        }
    }
}

/// The bake's pin metrics as the model carries them.
fn pin_metrics(name: &str, baked: &Baked) -> Vec<PinMetric> {
    baked
        .metrics
        .pins
        .iter()
        .map(|p| PinMetric::of(name, p))
        .collect()
}

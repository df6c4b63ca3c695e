//! A motion to work on, for `kinema cleanup` and `kinema retarget`: one skeleton and one of
//! its animations, from a `.bvh`, `.glb` or `.gltf` file (the importers) or a `.kin` script
//! (the language), and the kind of file to write back.

use std::path::Path;
use std::process::ExitCode;

use super::import::import_diagnostic;
use super::script::{ReadArgs, load_model};
use super::{EXIT_SCRIPT_ERROR, EXIT_USAGE};
use crate::export::{BvhReadOptions, ImportError, read_file};
use crate::files::Inputs;
use crate::model::{BakedAnimation, Model};
use crate::skeleton::Skeleton;

/// How an input motion is read.
#[derive(Debug, Clone, clap::Args)]
pub struct MotionInArgs {
    /// BVH input: metres per file unit (0.01 for centimetres).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// BVH input: the file comes from a Z-up tool; it is turned to +Y up.
    #[arg(long)]
    pub z_up: bool,
    /// Folders a `.kin` input may read besides its own.
    #[command(flatten)]
    pub read: ReadArgs,
}

/// A loaded motion: its skeleton and animation (frames at the animation's rate).
#[derive(Debug)]
pub struct MotionIn {
    /// The animated skeleton.
    pub skeleton: Skeleton,
    /// The animation, one pose per frame.
    pub animation: BakedAnimation,
    /// Every file read (the output must not be one of them).
    pub inputs: Inputs,
}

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
/// A message naming the accepted extensions.
pub fn output_kind(path: &Path) -> Result<OutputKind, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("kin") => Ok(OutputKind::Kin),
        Some("glb" | "gltf" | "bvh") => Ok(OutputKind::Export),
        _ => Err(format!(
            "the output `{}` must be a `.glb`, `.gltf`, `.bvh` or `.kin` file",
            path.display()
        )),
    }
}

/// Loads the animation `anim` (default: the first) of the motion file `path` and its
/// skeleton, printing diagnostics; `command` names the command in messages.
///
/// # Errors
/// The exit code, after printing why: 2 for a file that cannot be read, 1 for a file that
/// holds no usable animation.
pub fn load_motion(
    path: &Path,
    command: &str,
    anim: Option<&str>,
    args: &MotionInArgs,
) -> Result<MotionIn, ExitCode> {
    if !(args.scale.is_finite() && args.scale > 0.0) {
        eprintln!(
            "error: --scale takes a positive number of metres per file unit, got {}",
            args.scale
        );
        return Err(ExitCode::from(EXIT_USAGE));
    }
    let is_kin = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("kin") || e.eq_ignore_ascii_case("rhai"));
    let (model, inputs) = if is_kin {
        let loader = args.read.loader();
        let model = load_model(path, command, None, &[], &loader).map_err(|e| e.exit_code())?;
        let inputs = Inputs::new();
        inputs.record_path(path);
        (model, inputs)
    } else {
        let bvh = BvhReadOptions {
            scale: args.scale,
            z_up: args.z_up,
            ..BvhReadOptions::default()
        };
        let imported = read_file(path, &bvh).map_err(|e| {
            eprint!("{}", import_diagnostic(path, &e));
            let usage = matches!(
                e,
                ImportError::Io { .. } | ImportError::UnknownFormat { .. }
            );
            ExitCode::from(if usage { EXIT_USAGE } else { EXIT_SCRIPT_ERROR })
        })?;
        let inputs = Inputs::new();
        inputs.record_path(path);
        for buffer in crate::export::buffer_files(path) {
            inputs.record_path(&buffer);
        }
        (imported.to_model(), inputs)
    };
    pick(model, path, anim).map(|(skeleton, animation)| MotionIn {
        skeleton,
        animation,
        inputs,
    })
}

fn pick(
    mut model: Model,
    path: &Path,
    anim: Option<&str>,
) -> Result<(Skeleton, BakedAnimation), ExitCode> {
    let index = match anim {
        Some(name) => model.animations.iter().position(|a| a.name == name),
        None => (!model.animations.is_empty()).then_some(0),
    };
    let Some(index) = index else {
        let names: Vec<&str> = model.animations.iter().map(|a| a.name.as_str()).collect();
        match anim {
            Some(name) => eprintln!(
                "error: `{}` has no animation `{name}` (it has: {})",
                path.display(),
                if names.is_empty() {
                    "none".to_owned()
                } else {
                    names.join(", ")
                }
            ),
            None => eprintln!(
                "error: `{}` holds no animation to work on\n  help: give a file with motion (a BVH take, a glTF with an animation, a script with an `animation`)",
                path.display()
            ),
        }
        return Err(ExitCode::from(EXIT_SCRIPT_ERROR));
    };
    let animation = model.animations.swap_remove(index);
    let Some(skeleton) = model.skeleton(animation.skeleton).cloned() else {
        eprintln!(
            "error: `{}`: the animation's skeleton is missing",
            path.display()
        );
        return Err(ExitCode::from(EXIT_SCRIPT_ERROR));
    };
    if animation.frames.is_empty() {
        eprintln!(
            "error: `{}`: animation `{}` has no frames",
            path.display(),
            animation.name
        );
        return Err(ExitCode::from(EXIT_SCRIPT_ERROR));
    }
    Ok((skeleton, animation))
}

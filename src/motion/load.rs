//! [`load_motion`]: a motion to work on, one skeleton and one of its animations, from a
//! `.bvh`, `.glb` or `.gltf` file (the importers) or a `.kin` / `.rhai` script (the language,
//! the Rhai sandbox), with every file read recorded so that no output replaces an input.

use std::path::{Path, PathBuf};

use super::MotionError;
use crate::export::{BvhReadOptions, read_file};
use crate::files::{FileKind, Inputs};
use crate::lang::{self, Diagnostic};
use crate::model::{BakedAnimation, Model};
use crate::script::ScriptLoader;
use crate::skeleton::Skeleton;

/// How an input motion is read.
#[derive(Debug, Clone)]
pub struct MotionReadOptions {
    /// BVH input: metres per file unit (0.01 for centimetres).
    pub scale: f64,
    /// BVH input: the file comes from a Z-up tool; it is turned to +Y up.
    pub z_up: bool,
    /// Folders a script input may read besides its own.
    pub allowed: Vec<std::path::PathBuf>,
}

impl Default for MotionReadOptions {
    fn default() -> Self {
        Self {
            scale: 1.0,
            z_up: false,
            allowed: Vec::new(),
        }
    }
}

impl MotionReadOptions {
    /// The script loader these options allow.
    #[must_use]
    pub fn loader(&self) -> ScriptLoader {
        ScriptLoader::with_allowed(self.allowed.clone())
    }
}

/// What every motion job starts from and ends with: the input, the animation in it, how it
/// is read, and where the result goes.
#[derive(Debug, Clone)]
pub struct MotionJob {
    /// The motion: `.bvh`, `.glb`, `.gltf`, or a `.kin` / `.rhai` script.
    pub file: PathBuf,
    /// Where the result goes: `.glb`, `.gltf`, `.bvh` or `.kin`.
    pub output: PathBuf,
    /// The animation to work on (default: the first).
    pub anim: Option<String>,
    /// How the input is read.
    pub read: MotionReadOptions,
}

impl MotionJob {
    /// The input motion ([`load_motion`]); `command` names the command in messages.
    ///
    /// # Errors
    /// As [`load_motion`].
    pub fn load(&self, command: &str) -> Result<MotionIn, MotionError> {
        load_motion(&self.file, command, self.anim.as_deref(), &self.read)
    }
}

/// A loaded motion: its skeleton and animation (frames at the animation's rate).
#[derive(Debug)]
pub struct MotionIn {
    /// The animated skeleton.
    pub skeleton: Skeleton,
    /// The animation, one pose per frame.
    pub animation: BakedAnimation,
    /// Every file read (an output must not be one of them).
    pub inputs: Inputs,
    /// A script input's warnings, for the caller to show.
    pub warnings: Vec<Diagnostic>,
    /// Other notes for the caller to show (a generator's gimbal findings).
    pub notes: Vec<String>,
}

/// Whether `path` names a script (`.kin`, `.rhai`) rather than a motion file.
fn is_script(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("kin") || e.eq_ignore_ascii_case("rhai"))
}

/// Fails with a usage error unless `path` is a regular file (the scripts' own check).
pub(super) fn readable(path: &Path) -> Result<(), MotionError> {
    crate::script::check_regular_file(path).map_err(|e| MotionError::Usage(e.to_string()))
}

/// A script's model: a `.kin` through the language, a `.rhai` through the sandbox; files
/// read go into `loader`'s inputs; warnings and notes are returned with it.
pub(super) fn load_script(
    path: &Path,
    command: &str,
    loader: &ScriptLoader,
) -> Result<(Model, Vec<Diagnostic>, Vec<String>), MotionError> {
    readable(path)?;
    loader.inputs().record_path(path);
    let kind = crate::files::accept(path, command, &[FileKind::Script, FileKind::Generator])
        .map_err(MotionError::Usage)?;
    if kind == FileKind::Script {
        return lang::load_file_with(path, None, loader)
            .map(|(model, warnings)| (model, warnings, Vec::new()))
            .map_err(|d| MotionError::Script(d.items));
    }
    let scope =
        crate::files::ReadScope::for_script(path, lang::source::Loader::allowed_folders(loader));
    let out = crate::script::Runner::with_stderr_echo()
        .run_file_in(
            path,
            &crate::script::ScriptArgs::default(),
            &scope,
            Some(loader.inputs()),
        )
        .map_err(|e| MotionError::Generator(e.render_plain(lang::RENDER_WIDTH)))?;
    // The checker never sees a Rhai script's poses: look at every one.
    let notes = out
        .model
        .gimbal_findings()
        .iter()
        .map(|f| format!("warning[kinema::gimbal_lock]: {}", f.message()))
        .collect();
    Ok((out.model, Vec::new(), notes))
}

/// Loads the animation `anim` (default: the first) of the motion file `path` and its
/// skeleton; `command` names the command in messages.
///
/// # Errors
/// [`MotionError`]: a file that cannot be read or imported, a script with errors, a file
/// that holds no usable animation.
pub fn load_motion(
    path: &Path,
    command: &str,
    anim: Option<&str>,
    options: &MotionReadOptions,
) -> Result<MotionIn, MotionError> {
    if !(options.scale.is_finite() && options.scale > 0.0) {
        return Err(MotionError::Usage(format!(
            "--scale takes a positive number of metres per file unit, got {}",
            options.scale
        )));
    }
    let inputs = Inputs::new();
    let (model, warnings, notes) = if is_script(path) {
        let loader = options.loader();
        let loaded = load_script(path, command, &loader)?;
        inputs.record_path(path);
        loaded
    } else {
        let bvh = BvhReadOptions {
            scale: options.scale,
            z_up: options.z_up,
            ..BvhReadOptions::default()
        };
        let imported = read_file(path, &bvh).map_err(|error| MotionError::Import {
            path: path.to_owned(),
            error,
        })?;
        inputs.record_path(path);
        for buffer in crate::export::buffer_files(path) {
            inputs.record_path(&buffer);
        }
        let model = imported
            .to_model()
            .map_err(|e| MotionError::Input(format!("`{}`: {e}", path.display())))?;
        (model, Vec::new(), Vec::new())
    };
    let (skeleton, animation) = pick(model, path, anim)?;
    Ok(MotionIn {
        skeleton,
        animation,
        inputs,
        warnings,
        notes,
    })
}

/// The animation `anim` (default: the first) of `model` and its skeleton.
fn pick(
    mut model: Model,
    path: &Path,
    anim: Option<&str>,
) -> Result<(Skeleton, BakedAnimation), MotionError> {
    let index = match anim {
        Some(name) => model.animations.iter().position(|a| a.name == name),
        None => (!model.animations.is_empty()).then_some(0),
    };
    let Some(index) = index else {
        let names: Vec<&str> = model.animations.iter().map(|a| a.name.as_str()).collect();
        return Err(MotionError::Input(match anim {
            Some(name) => format!(
                "`{}` has no animation `{name}` (it has: {})",
                path.display(),
                if names.is_empty() {
                    "none".to_owned()
                } else {
                    names.join(", ")
                }
            ),
            None => format!(
                "`{}` holds no animation to work on\n  help: give a file with motion (a BVH take, a glTF with an animation, a script with an `animation`)",
                path.display()
            ),
        }));
    };
    let animation = model.animations.swap_remove(index);
    let Some(skeleton) = model.skeleton(animation.skeleton).cloned() else {
        return Err(MotionError::Input(format!(
            "`{}`: the animation's skeleton is missing",
            path.display()
        )));
    };
    if animation.frames.is_empty() {
        return Err(MotionError::Input(format!(
            "`{}`: animation `{}` has no frames",
            path.display(),
            animation.name
        )));
    }
    Ok((skeleton, animation))
}

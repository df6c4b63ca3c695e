//! [`read_motion_file`]: a motion file (`.bvh`, `.glb`, `.gltf`) read for the language's
//! `animation A on S = retarget "FILE" (..)`, confined like an import: the file (and a
//! `.gltf`'s buffer files) inside the main script's [`ReadScope`], a regular file under the
//! size cap, every file read recorded so that no output of the run replaces it.

use std::path::Path;

use crate::export::{BvhReadOptions, Format, Imported, read_bvh_str, read_gltf_slice};
use crate::files::{ALLOW_PATH_HELP, Inputs, MAX_DATA_BYTES, OutsideScope, ReadScope};
use crate::lang::source::{GenerateError, MotionFile, MotionRead, ReadMotion};

/// The file's extensions that hold motion, for messages.
const MOTION_FILES: &str = "`.bvh`, `.glb` or `.gltf`";

/// Reads the motion file `path` inside `scope` and picks its animation `read.anim` (default:
/// the first); files read go into `inputs`.
///
/// # Errors
/// A file outside the scope, missing, unreadable or too large, of another format, that does
/// not import, or that holds no such animation (with the names it has).
pub fn read_motion_file(
    path: &Path,
    read: &MotionRead,
    scope: &ReadScope,
    inputs: &Inputs,
) -> ReadMotion {
    let imported = read_imported(path, read, scope, inputs)?;
    pick_animation(&imported, read, path)
}

/// A script error: `message`, and `help` when there is a fix to suggest.
fn fail(message: String, help: Option<&str>) -> GenerateError {
    GenerateError {
        message,
        help: help.map(str::to_owned),
    }
}

/// The motion file `path` read inside `scope` (recorded in `inputs`, a `.gltf`'s buffer
/// files too) and imported by the reader of its format.
fn read_imported(
    path: &Path,
    read: &MotionRead,
    scope: &ReadScope,
    inputs: &Inputs,
) -> Result<Imported, GenerateError> {
    let Some(format) = Format::from_path(path) else {
        return Err(fail(
            format!("`{}` is not a motion file", path.display()),
            Some(&format!("retarget reads {MOTION_FILES} files")),
        ));
    };
    let outside = |e: &std::io::Error| {
        fail(
            format!("cannot read `{}`: {e}", path.display()),
            Some(if OutsideScope::is(e) {
                ALLOW_PATH_HELP
            } else {
                "the path is relative to the script's folder"
            }),
        )
    };
    let (bytes, id) = scope.read(path, MAX_DATA_BYTES).map_err(|e| outside(&e))?;
    inputs.record(id, path);
    match format {
        Format::Bvh => {
            let text = crate::files::utf8(bytes).map_err(|e| outside(&e))?;
            let options = BvhReadOptions {
                scale: read.scale,
                z_up: read.z_up,
                ..BvhReadOptions::default()
            };
            read_bvh_str(&text, &options)
        }
        Format::Gltf | Format::Glb => {
            for buffer in crate::export::buffer_files(path) {
                if let Err(e) = scope.resolve(&buffer) {
                    return Err(fail(
                        format!("cannot read `{}`: {e}", buffer.display()),
                        OutsideScope::is(&e).then_some(ALLOW_PATH_HELP),
                    ));
                }
                inputs.record_path(&buffer);
            }
            read_gltf_slice(&bytes, path.parent())
        }
    }
    .map_err(|e| {
        fail(
            format!("cannot import `{}`: {e}", path.display()),
            Some(&format!("retarget reads {MOTION_FILES} files")),
        )
    })
}

/// The animation `read.anim` (default: the first) of the `imported` file `path`, with its
/// skeleton; an error names the animations the file has.
fn pick_animation(imported: &Imported, read: &MotionRead, path: &Path) -> ReadMotion {
    let takes = &imported.animations;
    let index = match &read.anim {
        Some(name) => takes.iter().position(|a| a.name == *name),
        None => (!takes.is_empty()).then_some(0),
    };
    let Some(index) = index else {
        let names: Vec<&str> = takes.iter().map(|a| a.name.as_str()).collect();
        let has = if names.is_empty() {
            "none".to_owned()
        } else {
            names.join(", ")
        };
        return Err(match &read.anim {
            Some(name) => fail(
                format!(
                    "`{}` has no animation `{name}` (it has: {has})",
                    path.display()
                ),
                None,
            ),
            None => fail(
                format!("`{}` holds no animation", path.display()),
                Some("retarget moves motion: give a BVH take or a glTF with an animation"),
            ),
        });
    };
    // Only the take asked for is baked (at its rate, within the frame budget).
    let take = &takes[index];
    let skeleton = imported.skeletons.get(take.skeleton.0).cloned();
    let anim = match &skeleton {
        // The budget's message says how to raise it.
        Some(s) => take
            .to_baked(s)
            .map_err(|e| fail(format!("`{}`: {e}", path.display()), None))?,
        None => {
            return Err(fail(
                format!(
                    "`{}`: animation `{}` has no skeleton",
                    path.display(),
                    take.name
                ),
                None,
            ));
        }
    };
    match skeleton {
        Some(skeleton) if !anim.frames.is_empty() => Ok(MotionFile {
            skeleton,
            name: anim.name,
            fps: anim.fps,
            times: anim.times,
            frames: anim.frames,
        }),
        _ => Err(fail(
            format!(
                "`{}`: animation `{}` has no frames",
                path.display(),
                anim.name
            ),
            None,
        )),
    }
}

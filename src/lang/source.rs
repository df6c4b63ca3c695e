//! Where source files come from: the file system, or memory (tests, the REPL, fuzzing).

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

use crate::files::ReadScope;
use crate::lang::check::value::Dim;
use crate::skeleton::Skeleton;

/// One argument of `skeleton NAME = generate "FILE" (name: value)`, in SI units (lengths
/// in metres, angles in radians, times in seconds).
#[derive(Clone, Debug, PartialEq)]
pub struct GenArg {
    /// The argument's name (a variable in the script).
    pub name: String,
    /// Its value.
    pub value: f64,
    /// Its dimension (`Scalar` for a bare number).
    pub dim: Dim,
}

/// Why a generator produced no skeleton.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GenerateError {
    /// What went wrong, with the script's file, line and column when known.
    pub message: String,
    /// How to fix it.
    pub help: Option<String>,
}

/// What [`Loader::generate`] hands back: the generated skeleton, or why there is none.
/// Named so that the loaders (files, memory, the editor's buffers, the preview's
/// recorder, Rhai) state the one signature on one line.
pub type Generated = Result<GeneratedSkeleton, GenerateError>;

/// A generator's skeleton and the segment masses its script gave the joints.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratedSkeleton {
    /// The skeleton.
    pub skeleton: Skeleton,
    /// `(joint, mass in kg, centre in the joint's frame or None for the segment's
    /// midpoint)`, as [`crate::ik::balance::MassModel::new`] takes them (empty: no masses).
    pub masses: Vec<(crate::skeleton::JointId, f64, Option<glam::DVec3>)>,
}

/// How [`Loader::read_motion`] reads a motion file: the reading rows of
/// [`crate::retarget::RETARGET_OPTIONS`].
#[derive(Clone, Debug, PartialEq)]
pub struct MotionRead {
    /// The animation to read (default: the first).
    pub anim: Option<String>,
    /// BVH: metres per file unit.
    pub scale: f64,
    /// BVH: the file is Z-up (turned to +Y up).
    pub z_up: bool,
}

/// A motion file's skeleton and one of its animations, sampled (what `retarget` moves).
#[derive(Clone, Debug, PartialEq)]
pub struct MotionFile {
    /// The file's skeleton.
    pub skeleton: Skeleton,
    /// The animation's name.
    pub name: String,
    /// Its sampling rate (frames per second).
    pub fps: f64,
    /// Frame times (s), increasing.
    pub times: Vec<f64>,
    /// One pose of `skeleton` per frame.
    pub frames: Vec<crate::pose::Pose>,
}

/// What [`Loader::read_motion`] hands back (named, as [`Generated`], so that each loader
/// states the signature on one line).
pub type ReadMotion = Result<MotionFile, GenerateError>;

/// Reads `.kin` files for `import`, runs generator scripts for `generate`, and reads
/// motion files for `retarget`.
///
/// The language layer sits below the Rhai layer, so running a generator is the loader's
/// job: [`FsLoader`] and [`MemLoader`] refuse, `crate::script::ScriptLoader` runs Rhai.
///
/// Reads from disk go through the [`ReadScope`] of the main script: its folder and below,
/// and [`allowed_folders`](Self::allowed_folders).
pub trait Loader: Sync {
    /// The text of the file at `path`, read inside `scope`.
    ///
    /// # Errors
    /// The I/O error when it cannot be read; `PermissionDenied` wrapping
    /// [`crate::files::OutsideScope`] when it lies outside `scope`.
    fn load(&self, path: &Path, scope: &ReadScope) -> std::io::Result<String>;

    /// Runs the generator script at `path` (inside `scope`, as are its modules) with
    /// `args` and returns its skeleton.
    ///
    /// # Errors
    /// The script's error; by default, that this loader runs no generators.
    fn generate(&self, path: &Path, args: &[GenArg], scope: &ReadScope) -> Generated {
        let _ = (path, args, scope);
        Err(GenerateError {
            message: "this loader does not run generator scripts".to_owned(),
            help: Some(
                "`kinema check`, `run`, `eval` and the REPL run Rhai generators; in Rust, \
                 pass the Rhai module's `ScriptLoader`"
                    .to_owned(),
            ),
        })
    }

    /// Reads the motion file at `path` (`.bvh`, `.glb`, `.gltf`, inside `scope`) for
    /// `animation A on S = retarget "FILE"`.
    ///
    /// # Errors
    /// Why it cannot be read; by default, that this loader reads no motion files (the
    /// importers sit above the language: `crate::script::ScriptLoader` reads them).
    fn read_motion(&self, path: &Path, read: &MotionRead, scope: &ReadScope) -> ReadMotion {
        let _ = (path, read, scope);
        let help = "`kinema check`, `run`, `eval` and the REPL read them (the importers sit \
                    above the language); in Rust, pass `crate::script::ScriptLoader`";
        Err(GenerateError {
            message: "this loader does not read motion files".to_owned(),
            help: Some(help.to_owned()),
        })
    }

    /// Folders besides the main script's own that scripts may read (`--allow-path`,
    /// `KINEMA_PATH`).
    fn allowed_folders(&self) -> &[PathBuf] {
        &[]
    }
}

/// Reads files from disk, inside the main script's folder.
#[derive(Clone, Copy, Debug, Default)]
pub struct FsLoader;

impl Loader for FsLoader {
    fn load(&self, path: &Path, scope: &ReadScope) -> std::io::Result<String> {
        scope.read_source(path).map(|(text, _)| text)
    }
}

/// Files held in memory, keyed by normalised path.
#[derive(Clone, Debug, Default)]
pub struct MemLoader {
    files: HashMap<PathBuf, String>,
}

impl MemLoader {
    /// An empty set of files.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds (or replaces) a file.
    pub fn insert(&mut self, path: impl AsRef<Path>, text: impl Into<String>) {
        self.files.insert(normalize(path.as_ref()), text.into());
    }
}

impl Loader for MemLoader {
    /// In-memory files are whatever the caller put there: `scope` does not apply.
    fn load(&self, path: &Path, _scope: &ReadScope) -> std::io::Result<String> {
        self.files
            .get(&normalize(path))
            .cloned()
            .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"))
    }
}

/// Removes `.` and resolves `..` lexically, so that one file has one key.
#[must_use]
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// The path of `import "rel"` written in `from`.
#[must_use]
pub fn resolve(from: &Path, rel: &str) -> PathBuf {
    let base = from.parent().unwrap_or(Path::new(""));
    normalize(&base.join(rel))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_relative_imports() {
        assert_eq!(
            resolve(Path::new("a/b/main.kin"), "../lib.kin"),
            PathBuf::from("a/lib.kin")
        );
        assert_eq!(
            resolve(Path::new("main.kin"), "./x.kin"),
            PathBuf::from("x.kin")
        );
    }
}

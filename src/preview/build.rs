//! One rebuild of a `.kin` script: check, evaluate, export the `.glb` in memory, and the
//! list of files the script read (itself, its imports, the generators it ran), which is
//! what the watcher watches next.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::export::{ExportOptions, glb_bytes};
use crate::files::ReadScope;
use crate::lang::source::{GenArg, Generated, Loader, MotionRead, ReadMotion};
use crate::lang::{self, Diagnostic};
use crate::model::Model;
use crate::script::ScriptLoader;

/// A [`ScriptLoader`] that remembers every path it was asked for, read or not (an import
/// that does not exist yet is watched too, so creating it triggers a rebuild).
#[derive(Debug, Default)]
struct RecordingLoader {
    inner: ScriptLoader,
    paths: Mutex<Vec<PathBuf>>,
}

impl RecordingLoader {
    fn record(&self, path: &Path) {
        if let Ok(mut paths) = self.paths.lock()
            && !paths.iter().any(|p| p == path)
        {
            paths.push(path.to_path_buf());
        }
    }
}

impl Loader for RecordingLoader {
    fn load(&self, path: &Path, scope: &ReadScope) -> std::io::Result<String> {
        self.record(path);
        self.inner.load(path, scope)
    }

    fn allowed_folders(&self) -> &[PathBuf] {
        self.inner.allowed_folders()
    }

    fn read_motion(&self, path: &Path, read: &MotionRead, scope: &ReadScope) -> ReadMotion {
        self.record(path);
        self.inner.read_motion(path, read, scope)
    }

    fn generate(&self, path: &Path, args: &[GenArg], scope: &ReadScope) -> Generated {
        self.record(path);
        self.inner.generate(path, args, scope)
    }
}

/// What one rebuild produced.
#[derive(Debug)]
pub struct Build {
    /// The evaluated model, `None` when the script has errors.
    pub model: Option<Model>,
    /// The `.glb` bytes of the model exported with `options` (`None` with the model, or when
    /// the export failed: then `export_error` says why).
    pub glb: Option<Vec<u8>>,
    /// Why the export failed, when the model evaluated but could not be exported.
    pub export_error: Option<String>,
    /// Errors and warnings of the check and the evaluation.
    pub diagnostics: Vec<Diagnostic>,
    /// Every file the script read or tried to read, the script first.
    pub deps: Vec<PathBuf>,
    /// Wall time of check + evaluate + export.
    pub elapsed: Duration,
    /// The loader, which knows what was read (so an output never overwrites an input).
    loader: ScriptLoader,
}

impl Build {
    /// True when the model was built and exported.
    #[must_use]
    pub fn is_ok(&self) -> bool {
        self.glb.is_some()
    }

    /// Refuses `target` when it is one of the files this build read (the same file under
    /// any name).
    ///
    /// # Errors
    /// `PermissionDenied` naming the input.
    pub fn check_writable(&self, target: &Path) -> std::io::Result<()> {
        self.loader.inputs().check_writable(target)
    }
}

/// Checks, evaluates and exports the `.kin` script at `path` with `options` (the export
/// options `run -o x.glb` uses; the default exports every animation); `fps` overrides the
/// animations' sampling rate; scripts may read beside themselves and in `allowed` (as
/// `--allow-path`).
#[must_use]
pub fn build(path: &Path, fps: Option<f64>, options: &ExportOptions, allowed: &[PathBuf]) -> Build {
    let start = Instant::now();
    let loader = RecordingLoader {
        inner: ScriptLoader::with_allowed(allowed.to_vec()),
        paths: Mutex::default(),
    };
    loader.record(path);
    let (model, diagnostics) = match lang::load_file_with(path, fps, &loader) {
        Ok((model, warnings)) => (Some(model), warnings),
        Err(diags) => (None, diags.items),
    };
    let (glb, export_error) = match &model {
        Some(m) => match glb_bytes(m, options) {
            Ok(bytes) => (Some(bytes), None),
            Err(e) => (None, Some(e.to_string())),
        },
        None => (None, None),
    };
    let deps = loader.paths.into_inner().unwrap_or_default();
    Build {
        loader: loader.inner,
        model,
        glb,
        export_error,
        diagnostics,
        deps,
        elapsed: start.elapsed(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scripts() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scripts")
    }

    #[test]
    fn walk_builds_the_same_glb_as_the_exporter_and_records_its_import() {
        let path = scripts().join("walk.kin");
        let b = build(&path, None, &ExportOptions::default(), &[]);
        assert!(b.is_ok(), "{:?}", b.diagnostics);
        let (model, _) = lang::load_file(&path).unwrap();
        let expected = glb_bytes(&model, &ExportOptions::default()).unwrap();
        assert_eq!(b.glb.as_deref(), Some(expected.as_slice()));
        assert_eq!(b.deps[0], path);
        assert!(
            b.deps.iter().any(|p| p.ends_with("humanoid.kin")),
            "{:?}",
            b.deps
        );
    }

    #[test]
    fn a_broken_script_has_errors_and_no_glb() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.kin");
        std::fs::write(&path, "pose p on nowhere {\n}\n").unwrap();
        let b = build(&path, None, &ExportOptions::default(), &[]);
        assert!(!b.is_ok());
        assert!(b.model.is_none());
        assert!(b.diagnostics.iter().any(|d| !d.is_warning()));
    }
}

//! [`ScriptLoader`]: the language's file loader with Rhai generators, so that a `.kin`
//! file can say `skeleton bugs = generate "centipede.rhai" (legs: 12)`, and with the
//! importers, so that it can say `animation a on s = retarget "walk.bvh"`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::SystemTime;

use crate::files::{ALLOW_PATH_HELP, Inputs, OutsideScope, ReadScope};
use crate::lang::check::value::Dim;
use crate::lang::source::{
    GenArg, GenerateError, Generated, GeneratedSkeleton, Loader, MotionRead, ReadMotion,
};

use super::{ScriptArg, ScriptArgs, ScriptError};

/// Reads `.kin` files from disk and runs `generate` scripts in the Rhai sandbox (default
/// [`Limits`](super::Limits); printed lines go to stderr).
///
/// A loader remembers what it generated: the same script (unchanged on disk: same length
/// and modification time) with the same arguments is run once. The REPL keeps one loader
/// per session, so a line typed after `generate` does not run the generator again.
///
/// Reads stay inside the main script's [`ReadScope`] widened by
/// [`with_allowed`](Self::with_allowed); every file read is remembered in
/// [`inputs`](Self::inputs), so that no output of the run replaces one.
#[derive(Debug, Default)]
pub struct ScriptLoader {
    generated: Mutex<HashMap<GenKey, GeneratedSkeleton>>,
    allowed: Vec<PathBuf>,
    inputs: Inputs,
}

impl ScriptLoader {
    /// A loader that also reads from `folders` (`--allow-path`, `KINEMA_PATH`: see
    /// [`crate::files::allowed_folders`]).
    #[must_use]
    pub fn with_allowed(folders: Vec<PathBuf>) -> Self {
        Self {
            allowed: folders,
            ..Self::default()
        }
    }

    /// The files read so far: imports, generators and their modules.
    #[must_use]
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }
}

/// A generator run: the script, its state on disk, and the arguments (bits of the values).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct GenKey {
    path: PathBuf,
    modified: Option<SystemTime>,
    len: u64,
    args: Vec<(String, u64, Dim)>,
}

impl Loader for ScriptLoader {
    fn load(&self, path: &Path, scope: &ReadScope) -> std::io::Result<String> {
        let (text, id) = scope.read_source(path)?;
        self.inputs.record(id, path);
        Ok(text)
    }

    fn allowed_folders(&self) -> &[PathBuf] {
        &self.allowed
    }

    fn read_motion(&self, path: &Path, read: &MotionRead, scope: &ReadScope) -> ReadMotion {
        super::motion_file::read_motion_file(path, read, scope, &self.inputs)
    }

    fn generate(&self, path: &Path, args: &[GenArg], scope: &ReadScope) -> Generated {
        // Refused before anything is opened; other errors come from the run below.
        if let Err(e) = scope.resolve(path)
            && OutsideScope::is(&e)
        {
            return Err(GenerateError {
                message: format!("cannot read `{}`: {e}", path.display()),
                help: Some(ALLOW_PATH_HELP.to_owned()),
            });
        }
        let meta = std::fs::metadata(path).ok();
        let key = GenKey {
            path: path.to_path_buf(),
            modified: meta.as_ref().and_then(|m| m.modified().ok()),
            len: meta.as_ref().map_or(0, std::fs::Metadata::len),
            args: args
                .iter()
                .map(|a| (a.name.clone(), a.value.to_bits(), a.dim))
                .collect(),
        };
        if let Some(s) = self
            .generated
            .lock()
            .ok()
            .and_then(|c| c.get(&key).cloned())
        {
            return Ok(s);
        }
        let script_args: ScriptArgs = args
            .iter()
            .map(|a| (a.name.clone(), script_arg(a)))
            .collect();
        let out = super::Runner::with_stderr_echo()
            .run_file_in(path, &script_args, scope, Some(&self.inputs))
            .map_err(|e| generate_error(path, &e))?;
        let skeleton = super::pick_generated(out, &path.display().to_string())
            .map_err(|e| generate_error(path, &e))?;
        if let Ok(mut cache) = self.generated.lock() {
            cache.insert(key, skeleton.clone());
        }
        Ok(skeleton)
    }
}

/// A `.kin` number as a Rhai value: a bare whole number is an `int` (`legs: 12`), anything
/// else a `float` in SI units (`spacing: 20cm` is `0.2`, `bend: 30deg` is `0.5236`).
fn script_arg(a: &GenArg) -> ScriptArg {
    const EXACT: f64 = 9_007_199_254_740_992.0; // 2^53: every integer below is exact.
    if a.dim == Dim::Scalar && a.value.fract() == 0.0 && a.value.abs() < EXACT {
        // Whole and below 2^53, so the conversion is exact.
        #[allow(clippy::cast_possible_truncation)]
        ScriptArg::Int(a.value as i64)
    } else {
        ScriptArg::Float(a.value)
    }
}

/// The script's diagnostic in one line: `[code] file:line:col: message`.
fn generate_error(path: &Path, e: &ScriptError) -> GenerateError {
    let file = e
        .source_name()
        .map_or_else(|| path.display().to_string(), str::to_owned);
    let place = e.location().map_or_else(
        || file.clone(),
        |l| format!("{file}:{}:{}", l.line, l.column),
    );
    GenerateError {
        message: format!("[{}] {place}: {}", e.code_str(), e.message()),
        help: e.help_text().map(str::to_owned),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arg(value: f64, dim: Dim) -> ScriptArg {
        script_arg(&GenArg {
            name: "x".into(),
            value,
            dim,
        })
    }

    #[test]
    fn a_changed_script_is_run_again() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("gen.rhai");
        let write = |joints: usize| {
            let mut src =
                String::from("let b = skeleton(\"g\");\nlet p = b.root(\"r\", vec3(0, 1, 0));\n");
            for i in 0..joints {
                src.push_str(&format!(
                    "p = b.joint(\"j{i}\", p, hinge(\"x\"), vec3(0, 0.1, 0));\n"
                ));
            }
            src.push_str("b.build()\n");
            std::fs::write(&path, src).unwrap();
        };
        let loader = ScriptLoader::default();
        let scope = ReadScope::for_script(&path, &[]);
        write(2);
        assert_eq!(
            loader.generate(&path, &[], &scope).unwrap().skeleton.len(),
            3
        );
        assert_eq!(
            loader.generate(&path, &[], &scope).unwrap().skeleton.len(),
            3
        );
        write(5); // a different length, so a different key even within one mtime tick
        assert_eq!(
            loader.generate(&path, &[], &scope).unwrap().skeleton.len(),
            6
        );
    }

    #[test]
    fn whole_bare_numbers_are_ints() {
        assert_eq!(arg(12.0, Dim::Scalar), ScriptArg::Int(12));
        assert_eq!(arg(-3.0, Dim::Scalar), ScriptArg::Int(-3));
        assert_eq!(arg(0.5, Dim::Scalar), ScriptArg::Float(0.5));
        assert_eq!(arg(2.0, Dim::Length), ScriptArg::Float(2.0));
        assert_eq!(arg(1e300, Dim::Scalar), ScriptArg::Float(1e300));
    }
}

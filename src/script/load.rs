//! A script file of either kind to a [`Model`]: a `.kin` script through the language, a
//! `.rhai` generator through a [`Runner`] with its `--arg name=value` inputs. What `kinema
//! check`, `eval`, `run`, `cleanup` and `retarget` load; the diagnostics come back to the
//! caller, which prints them in its `--message-format`.

use std::path::Path;

use thiserror::Error;

use super::{Runner, ScriptError, ScriptLoader, parse_arg};
use crate::files::{FileKind, ReadScope};
use crate::lang::{self, Diagnostic, Diagnostics};
use crate::model::{GimbalFinding, Model};

/// A loaded script: its model and what was found on the way.
#[derive(Debug)]
pub struct Loaded {
    /// The evaluated model.
    pub model: Model,
    /// A `.kin` script's warnings (gimbal lock among them).
    pub warnings: Vec<Diagnostic>,
    /// A generator's poses near gimbal lock (the checker never sees a Rhai script's poses,
    /// so every one is looked at here); empty for a `.kin` script.
    pub gimbal: Vec<GimbalFinding>,
}

/// Why a script file gave no model.
#[derive(Debug, Error)]
pub enum LoadError {
    /// The path is missing or is not a regular file.
    #[error("cannot read `{}`: {why}", path.display())]
    Unreadable {
        /// The path given.
        path: std::path::PathBuf,
        /// `no such file` or `not a regular file`.
        why: &'static str,
    },
    /// A kind of file the command does not take ([`crate::files::accept`]'s message).
    #[error("{0}")]
    Kind(String),
    /// A generator argument that does not parse.
    #[error("{0}")]
    Arg(ScriptError),
    /// Errors in a `.kin` script.
    #[error("the script has errors")]
    Script(Diagnostics),
    /// A generator that fails.
    #[error("{0}")]
    Generator(ScriptError),
}

impl LoadError {
    /// Whether the command was used wrongly (a path, a kind or an argument), rather than the
    /// script being wrong: the CLI's exit code 2 rather than 1.
    #[must_use]
    pub fn is_usage(&self) -> bool {
        matches!(self, Self::Unreadable { .. } | Self::Kind(_) | Self::Arg(_))
    }
}

/// Checks that `path` is a regular file before it is read.
///
/// # Errors
/// [`LoadError::Unreadable`].
pub fn check_regular_file(path: &Path) -> Result<(), LoadError> {
    if path.is_file() {
        return Ok(());
    }
    let why = if path.exists() {
        "not a regular file"
    } else {
        "no such file"
    };
    Err(LoadError::Unreadable {
        path: path.to_path_buf(),
        why,
    })
}

/// Checks and evaluates the script at `path` (a `.kin` script or a `.rhai` generator, the
/// kinds `command` takes); `fps` overrides a `.kin` script's sampling rate, `args` are a
/// generator's inputs, `runner` runs it. Every file read is recorded in `loader`'s inputs,
/// the script included.
///
/// # Errors
/// [`LoadError`]; never a panic, whatever the file holds.
pub fn load_file(
    path: &Path,
    command: &str,
    fps: Option<f64>,
    args: &[(String, String)],
    loader: &ScriptLoader,
    runner: &Runner,
) -> Result<Loaded, LoadError> {
    check_regular_file(path)?;
    loader.inputs().record_path(path);
    let kind = crate::files::accept(path, command, &[FileKind::Script, FileKind::Generator])
        .map_err(LoadError::Kind)?;
    match kind {
        FileKind::Script => return from_lang(lang::load_file_with(path, fps, loader)),
        FileKind::Generator => {}
        // `accept` let only scripts and generators through.
        FileKind::Gltf | FileKind::Bvh | FileKind::Svg => {
            return Err(LoadError::Kind(format!("`{command}` takes a script")));
        }
    }
    let script_args = args
        .iter()
        .map(|(k, v)| parse_arg(&format!("{k}={v}")))
        .collect::<Result<Vec<_>, _>>()
        .map_err(LoadError::Arg)?;
    let scope = ReadScope::for_script(path, lang::source::Loader::allowed_folders(loader));
    let out = runner
        .run_file_in(path, &script_args, &scope, Some(loader.inputs()))
        .map_err(LoadError::Generator)?;
    // What a `.kin` script's checker refuses, a generator's model may not hold either:
    // `check` passed a skeleton at 1e308 m that `run -o out.glb` could not write.
    if let Some(why) = crate::report::first_unfit_model(&out.model) {
        let e = ScriptError::new(
            super::ScriptErrorKind::Output,
            format!(
                "the model `{}` makes cannot be printed or written: {why}",
                path.display()
            ),
        )
        .with_help(
            "lengths are in metres; a length this large is a slip of the exponent or the unit",
        );
        return Err(LoadError::Generator(e));
    }
    Ok(Loaded {
        gimbal: out.model.gimbal_findings(),
        model: out.model,
        warnings: Vec::new(),
    })
}

/// The language's result as a [`Loaded`] or [`LoadError::Script`].
///
/// # Errors
/// [`LoadError::Script`] with the diagnostics.
pub fn from_lang(
    result: Result<(Model, Vec<Diagnostic>), Diagnostics>,
) -> Result<Loaded, LoadError> {
    let (model, warnings) = result.map_err(LoadError::Script)?;
    Ok(Loaded {
        model,
        warnings,
        gimbal: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("kinema-load-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn load(path: &Path, args: &[(String, String)]) -> Result<Loaded, LoadError> {
        load_file(
            path,
            "eval",
            None,
            args,
            &ScriptLoader::default(),
            &Runner::default(),
        )
    }

    #[test]
    fn a_missing_path_or_a_folder_is_a_usage_error() {
        let e = load(Path::new("/no/such/file.kin"), &[]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "cannot read `/no/such/file.kin`: no such file"
        );
        assert!(e.is_usage());
        let e = load(&dir(), &[]).unwrap_err();
        assert!(e.to_string().ends_with("not a regular file"), "{e}");
    }

    #[test]
    fn each_kind_loads_and_its_errors_keep_their_kind() {
        let d = dir();
        let kin = d.join("arm.kin");
        std::fs::write(
            &kin,
            "skeleton arm {\n  root base at (0, 0, 0) {\n    joint elbow: hinge(x) at (0, 0.3, 0)\n  }\n}\n",
        )
        .unwrap();
        let loaded = load(&kin, &[]).unwrap();
        assert_eq!(loaded.model.skeletons.len(), 1);
        let bad = d.join("bad.kin");
        std::fs::write(&bad, "skeleton {\n").unwrap();
        let e = load(&bad, &[]).unwrap_err();
        assert!(matches!(e, LoadError::Script(_)) && !e.is_usage());
        let rhai = d.join("gen.rhai");
        std::fs::write(
            &rhai,
            "let b = skeleton(\"s\"); b.root(\"r\", vec3(0, 0, 0)); b.build();",
        )
        .unwrap();
        assert_eq!(load(&rhai, &[]).unwrap().model.skeletons.len(), 1);
        let e = load(&rhai, &[("1bad".into(), "1".into())]).unwrap_err();
        assert!(matches!(e, LoadError::Arg(_)) && e.is_usage(), "{e}");
        let bvh = d.join("take.bvh");
        std::fs::write(&bvh, "HIERARCHY\n").unwrap();
        let e = load(&bvh, &[]).unwrap_err();
        assert!(matches!(e, LoadError::Kind(_)) && e.is_usage(), "{e}");
    }
}

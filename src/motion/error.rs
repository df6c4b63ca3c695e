//! [`MotionError`]: why a motion job stopped, as a value the caller renders (the CLI maps
//! [`MotionError::is_usage`] to exit 2 and the rest to exit 1).

use std::path::PathBuf;

use crate::export::ImportError;
use crate::lang::Diagnostic;

/// Why a motion job (load, clean, retarget, write) stopped.
#[derive(Debug)]
pub enum MotionError {
    /// A file that cannot be read or written, or a request that makes no sense (a bad
    /// output extension, a bad scale): the user's invocation is wrong.
    Usage(String),
    /// A `.kin` input (or rig) with errors: its diagnostics, with spans.
    Script(Vec<Diagnostic>),
    /// A `.rhai` input that failed, rendered (its report has the position).
    Generator(String),
    /// A `.bvh`, `.glb` or `.gltf` input that cannot be imported.
    Import {
        /// The file.
        path: PathBuf,
        /// Why (it knows its position in the file).
        error: ImportError,
    },
    /// An input that reads but cannot be worked on: no animation, no feet, a bad map file.
    /// The sentence may carry a `help:` line.
    Input(String),
}

impl MotionError {
    /// Whether the invocation is at fault (exit 2) rather than an input's content (exit 1).
    #[must_use]
    pub fn is_usage(&self) -> bool {
        match self {
            Self::Usage(_) => true,
            Self::Import { error, .. } => matches!(
                error,
                ImportError::Io { .. } | ImportError::UnknownFormat { .. }
            ),
            Self::Script(_) | Self::Generator(_) | Self::Input(_) => false,
        }
    }
}

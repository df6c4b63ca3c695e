//! The error enums of the exporters ([`ExportError`]) and the importers ([`ImportError`]).
//!
//! Import errors carry the position in the file: line and column (1-based) for text formats
//! (BVH, glTF JSON), the JSON path (`nodes[3].children[0]`, the notation of gltf-json's
//! validation) for structural problems of a glTF document, and the byte offset for the GLB
//! container.

use std::path::PathBuf;

use thiserror::Error;

use crate::skeleton::SkeletonError;

/// Why an export was refused. Nothing is written when an export fails (see
/// [`write_atomic`](super::write_atomic)).
#[derive(Debug, Error)]
pub enum ExportError {
    /// The output's extension names no format this crate writes.
    #[error("{}", unknown_format(path, extension))]
    UnknownFormat {
        /// The output path.
        path: PathBuf,
        /// Its extension (empty when there is none).
        extension: String,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A number to be written is NaN or infinite (or overflows f32).
    #[error("{what} is not a finite number; nothing was written")]
    NonFinite {
        /// What the number is, e.g. `frame 12 of animation walk, joint knee_l, rotation`.
        what: String,
    },
    /// The model has nothing to export.
    #[error("the model has no skeleton to export")]
    EmptyModel,
    /// An animation named in the options does not exist.
    #[error("no animation named `{name}`; the model has: {}", list(.available))]
    UnknownAnimation {
        /// The requested name.
        name: String,
        /// The animations the model has.
        available: Vec<String>,
    },
    /// A pose named in the options does not exist.
    #[error("no pose named `{name}`; the model has: {}", list(.available))]
    UnknownPose {
        /// The requested name.
        name: String,
        /// The poses the model has.
        available: Vec<String>,
    },
    /// An animation or pose refers to a skeleton the model does not have, or a pose does not
    /// fit its skeleton.
    #[error("{what}")]
    Inconsistent {
        /// What does not fit.
        what: String,
    },
    /// The export's [`Cancel`](crate::ik::Cancel) fired (Ctrl-C): nothing was written.
    #[error("the export was cancelled; nothing was written")]
    Cancelled,
    /// A sampling rate that is not a positive finite number.
    #[error("the frame rate {fps} is not a positive number")]
    InvalidFps {
        /// The rate given.
        fps: f64,
    },
    /// More joints than the glTF skin's joint index type can address (65 535).
    #[error("skeleton `{skeleton}` has {count} joints; glTF skinning supports at most 65535")]
    TooManyJoints {
        /// The skeleton.
        skeleton: String,
        /// Its joint count.
        count: usize,
    },
    /// The buffer would exceed the 4 GiB that glTF byte offsets address.
    #[error("the binary data ({bytes} bytes) exceeds the 4 GiB glTF limit")]
    TooLarge {
        /// Its size.
        bytes: usize,
    },
    /// Resampling would exceed the frame budget.
    #[error(transparent)]
    FrameBudget(#[from] crate::anim::FrameBudgetError),
    /// The JSON serializer failed.
    #[error("could not serialize the glTF document: {0}")]
    Json(#[from] serde_json::Error),
}

impl ExportError {
    /// Whether the model being written is at fault (a number past what the file holds, a
    /// skeleton too large for a skin, more frames than the budget, nothing to write), so
    /// that the command exits as for an error in the script or its input (1); otherwise the
    /// request or the system is (an unknown name or format, a bad rate, a file that cannot
    /// be written, a cancel), and it exits as a usage or I/O error (2). The one rule of
    /// `kinema run` and `kinema batch`.
    #[must_use]
    pub const fn blames_input(&self) -> bool {
        match self {
            Self::NonFinite { .. }
            | Self::EmptyModel
            | Self::Inconsistent { .. }
            | Self::TooManyJoints { .. }
            | Self::TooLarge { .. }
            | Self::FrameBudget(_) => true,
            Self::UnknownFormat { .. }
            | Self::Io { .. }
            | Self::UnknownAnimation { .. }
            | Self::UnknownPose { .. }
            | Self::Cancelled
            | Self::InvalidFps { .. }
            | Self::Json(_) => false,
        }
    }
}

fn list(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Where in an input file a problem is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FilePosition {
    /// Line and column, both 1-based (BVH, glTF JSON syntax).
    LineColumn {
        /// Line, from 1.
        line: usize,
        /// Column in characters, from 1.
        column: usize,
    },
    /// A JSON path into a glTF document, e.g. `accessors[2].count`.
    JsonPath(String),
    /// A byte offset in a binary container (GLB).
    ByteOffset(usize),
    /// The end of the file (it stopped early).
    EndOfFile,
}

impl std::fmt::Display for FilePosition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::LineColumn { line, column } => write!(f, "{line}:{column}"),
            Self::JsonPath(p) => write!(f, "{p}"),
            Self::ByteOffset(o) => write!(f, "byte {o}"),
            Self::EndOfFile => f.write_str("end of file"),
        }
    }
}

/// The message of both `UnknownFormat` variants: the formats are the same both ways.
fn unknown_format(path: &std::path::Path, extension: &str) -> String {
    format!(
        "cannot tell the format of `{}`: the extension `{extension}` is not one of .gltf, .glb or .bvh",
        path.display()
    )
}

/// Why an input file could not be imported. Never a panic: every malformed input ends here.
#[derive(Debug, Error)]
pub enum ImportError {
    /// Reading a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    // The same variant as `ExportError::UnknownFormat`, kept in both enums (reading and
    // writing report through different error types), with its words in one place.
    /// The extension names no format this crate reads.
    #[error("{}", unknown_format(path, extension))]
    UnknownFormat {
        /// The input path.
        path: PathBuf,
        /// Its extension.
        extension: String,
    },
    /// The file is malformed at `at`.
    #[error("{format} {at}: {message}")]
    Malformed {
        /// `"BVH"`, `"glTF"` or `"GLB"`.
        format: &'static str,
        /// Where.
        at: FilePosition,
        /// What is wrong, as a sentence fragment.
        message: String,
    },
    /// The file is well formed but uses something the importer does not support.
    #[error("{format} {at}: {message} is not supported")]
    Unsupported {
        /// `"BVH"`, `"glTF"` or `"GLB"`.
        format: &'static str,
        /// Where.
        at: FilePosition,
        /// What.
        message: String,
    },
    /// Sampling the file's animations would exceed the frame budget.
    #[error("{0}")]
    FrameBudget(#[from] crate::anim::FrameBudgetError),
    /// The skeleton read from the file is not a valid Kinema skeleton.
    #[error("the skeleton read from the file is invalid: {0}")]
    Skeleton(#[from] SkeletonError),
}

impl ImportError {
    /// A BVH syntax error at `line:column`.
    #[must_use]
    pub fn bvh(line: usize, column: usize, message: impl Into<String>) -> Self {
        Self::Malformed {
            format: "BVH",
            at: FilePosition::LineColumn { line, column },
            message: message.into(),
        }
    }

    /// A glTF structural error at a JSON path.
    #[must_use]
    pub fn gltf(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Malformed {
            format: "glTF",
            at: FilePosition::JsonPath(path.into()),
            message: message.into(),
        }
    }

    /// Where the problem is, if the error has a position.
    #[must_use]
    pub fn position(&self) -> Option<&FilePosition> {
        match self {
            Self::Malformed { at, .. } | Self::Unsupported { at, .. } => Some(at),
            _ => None,
        }
    }
}

/// The animation `name` of `model`, or [`ExportError::UnknownAnimation`] listing them.
pub(crate) fn named_animation<'m>(
    model: &'m crate::model::Model,
    name: &str,
) -> Result<&'m crate::model::BakedAnimation, ExportError> {
    model
        .find_animation(name)
        .ok_or_else(|| ExportError::UnknownAnimation {
            name: name.to_owned(),
            available: model.animations.iter().map(|a| a.name.clone()).collect(),
        })
}

/// The pose `name` of `model`, or [`ExportError::UnknownPose`] listing them.
pub(crate) fn named_pose<'m>(
    model: &'m crate::model::Model,
    name: &str,
) -> Result<&'m crate::model::NamedPose, ExportError> {
    model
        .find_pose(name)
        .ok_or_else(|| ExportError::UnknownPose {
            name: name.to_owned(),
            available: model.poses.iter().map(|p| p.name.clone()).collect(),
        })
}

//! Reading input files with a size bound, so that a path such as `/dev/zero` (or a huge file
//! named by a hostile script's `import`) is an I/O error, not a hang or an out-of-memory.

use std::io::Read as _;
use std::path::Path;

/// Largest script (`.kin`, `.rhai`, REPL file) read: far above any real script.
pub const MAX_SOURCE_BYTES: u64 = 32 << 20;

/// Largest binary input (`.glb`, `.bin`, `.bvh`) read.
pub const MAX_DATA_BYTES: u64 = 1 << 30;

/// The bytes of `path`, at most `limit` of them.
///
/// # Errors
/// The I/O error, or `InvalidData` when the file holds more than `limit` bytes.
pub fn read_bytes(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("the file is larger than {} MiB", limit >> 20),
        ));
    }
    Ok(bytes)
}

/// The UTF-8 text of `path`, at most [`MAX_SOURCE_BYTES`] long.
///
/// # Errors
/// The I/O error, `InvalidData` for a larger file or one that is not UTF-8.
pub fn read_source(path: &Path) -> std::io::Result<String> {
    String::from_utf8(read_bytes(path, MAX_SOURCE_BYTES)?).map_err(|_| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "the file is not UTF-8 text",
        )
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn endless_devices_end_at_the_bound() {
        let zero = Path::new("/dev/zero");
        if zero.exists() {
            let e = read_bytes(zero, 1 << 16).unwrap_err();
            assert_eq!(e.kind(), std::io::ErrorKind::InvalidData);
        }
    }

    #[test]
    fn small_files_read_whole() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.kin");
        std::fs::write(&p, "let a = 1\n").unwrap();
        assert_eq!(read_source(&p).unwrap(), "let a = 1\n");
        std::fs::write(&p, [0xff, 0xfe]).unwrap();
        assert!(read_source(&p).is_err());
    }
}

/// What a file is to Kinema, by its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A Kinema script (`.kin`): checked, evaluated, formatted, rendered.
    Script,
    /// A Rhai generator (`.rhai`): run to make a model (`--arg` feeds it).
    Generator,
    /// A glTF scene (`.glb`, `.gltf`): written by `run`, read by `import`.
    Gltf,
    /// A BVH motion (`.bvh`): written by `run`, read by `import`.
    Bvh,
    /// An SVG drawing (`.svg`): written by `render`.
    Svg,
}

/// One row of [`FILE_TYPES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FileType {
    /// The extension, without the dot.
    pub ext: &'static str,
    /// What it is.
    pub kind: FileKind,
    /// What it is, for messages: "a Kinema script".
    pub what: &'static str,
}

/// The one table of the file types the CLI and the REPL know: every command asks it what a
/// path is, and accepts or refuses that kind with the same words.
pub const FILE_TYPES: [FileType; 6] = [
    FileType {
        ext: "kin",
        kind: FileKind::Script,
        what: "a Kinema script",
    },
    FileType {
        ext: "rhai",
        kind: FileKind::Generator,
        what: "a Rhai generator",
    },
    FileType {
        ext: "glb",
        kind: FileKind::Gltf,
        what: "a binary glTF file",
    },
    FileType {
        ext: "gltf",
        kind: FileKind::Gltf,
        what: "a glTF file",
    },
    FileType {
        ext: "bvh",
        kind: FileKind::Bvh,
        what: "a BVH motion file",
    },
    FileType {
        ext: "svg",
        kind: FileKind::Svg,
        what: "an SVG drawing",
    },
];

/// The row of `path`'s extension, if Kinema knows it.
#[must_use]
pub fn file_type(path: &Path) -> Option<&'static FileType> {
    let ext = path.extension()?.to_str()?;
    FILE_TYPES.iter().find(|t| t.ext.eq_ignore_ascii_case(ext))
}

/// `path`'s kind when `command` takes one of `accepted`.
///
/// # Errors
/// A message naming what the file is and what `command` takes.
pub fn accept(path: &Path, command: &str, accepted: &[FileKind]) -> Result<FileKind, String> {
    let takes: Vec<String> = FILE_TYPES
        .iter()
        .filter(|t| accepted.contains(&t.kind))
        .map(|t| format!("`.{}` ({})", t.ext, t.what))
        .collect();
    let takes = takes.join(" or ");
    match file_type(path) {
        Some(t) if accepted.contains(&t.kind) => Ok(t.kind),
        Some(t) => Err(format!(
            "`{}` is {}; `{command}` takes {takes}",
            path.display(),
            t.what
        )),
        None => Err(format!(
            "`{}`: unknown file type; `{command}` takes {takes}",
            path.display()
        )),
    }
}

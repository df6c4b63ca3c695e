//! Reading input files safely: every reader opens files through [`open_regular`], so that a
//! FIFO, a device or a folder is refused at once (no hang, no endless read) and a size bound
//! holds; scripts read through a [`ReadScope`], the folders they may read from; and every run
//! remembers its [`Inputs`], so that no writer replaces a file the same run read.
//!
//! | file | holds |
//! | --- | --- |
//! | `files.rs` | [`open_regular`], [`read_bytes`], [`read_source`], size caps |
//! | `files/scope.rs` | [`ReadScope`]: the folders a script may read, `--allow-path`, `KINEMA_PATH` |
//! | `files/inputs.rs` | [`Inputs`]: the files a run read, by identity, checked by writers |

use std::io::Read as _;
use std::path::Path;

mod inputs;
mod scope;

pub use inputs::{FileId, Inputs};
pub use scope::{ALLOW_PATH_HELP, KINEMA_PATH, OutsideScope, ReadScope, allowed_folders};

/// Largest script (`.kin`, `.rhai`, REPL file) read: far above any real script.
pub const MAX_SOURCE_BYTES: u64 = 32 << 20;

/// Largest binary input (`.glb`, `.bin`, `.bvh`) read.
pub const MAX_DATA_BYTES: u64 = 1 << 30;

/// Opens `path` for reading if it is a regular file (symbolic links followed), and returns
/// it with its identity and length in bytes.
///
/// The file is opened without blocking (`O_NONBLOCK` on Unix) and checked on the open
/// handle, so a FIFO or a device is refused at once, whatever was at the path when it was
/// looked at before.
///
/// # Errors
/// The I/O error; `InvalidInput` ("not a regular file") for a FIFO, device, socket or folder.
pub fn open_regular(path: &Path) -> std::io::Result<(std::fs::File, FileId, u64)> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt as _;
        options.custom_flags(libc::O_NONBLOCK);
    }
    #[cfg(not(unix))]
    {
        // No non-blocking open: look before opening.
        if !std::fs::metadata(path)?.is_file() {
            return Err(not_regular());
        }
    }
    let file = options.open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(not_regular());
    }
    Ok((file, FileId::of(&meta, path), meta.len()))
}

fn not_regular() -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        "not a regular file (a folder, device, FIFO or socket)",
    )
}

/// The error of a file larger than `limit` bytes (its size is not named).
fn too_large(limit: u64) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidData,
        format!("the file is larger than {} MiB", limit >> 20),
    )
}

/// The bytes of the regular file `path`, at most `limit` of them, with its identity.
///
/// # Errors
/// As [`open_regular`]; `InvalidData` when the file holds more than `limit` bytes.
pub fn read_bytes_id(path: &Path, limit: u64) -> std::io::Result<(Vec<u8>, FileId)> {
    let (file, id, len) = open_regular(path)?;
    if len > limit {
        return Err(too_large(limit));
    }
    // `len` fits (it is at most `limit`); a file that grows meanwhile still stops at the cap.
    let mut bytes = Vec::with_capacity(usize::try_from(len).unwrap_or(0));
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(limit));
    }
    Ok((bytes, id))
}

/// The bytes of the regular file `path`, at most `limit` of them.
///
/// # Errors
/// As [`read_bytes_id`].
pub fn read_bytes(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    read_bytes_id(path, limit).map(|(b, _)| b)
}

/// Bytes as UTF-8 text; the error names no byte of the file, only where the first one that
/// is not UTF-8 is (offset and line). A byte-order mark is kept: the parsers skip it, so
/// spans stay offsets into the file as it is.
///
/// # Errors
/// `InvalidData` when the bytes are not UTF-8.
pub fn utf8(bytes: Vec<u8>) -> std::io::Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        let what = if bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]) {
            " (it starts with a UTF-16 byte-order mark)"
        } else {
            ""
        };
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("the file is not UTF-8 text{what}: byte {at} (line {line}) is not UTF-8"),
        )
    })
}

/// The UTF-8 text of the regular file `path`, at most [`MAX_SOURCE_BYTES`] long.
///
/// # Errors
/// As [`read_bytes`]; `InvalidData` for a larger file or one that is not UTF-8.
pub fn read_source(path: &Path) -> std::io::Result<String> {
    utf8(read_bytes(path, MAX_SOURCE_BYTES)?)
}

/// The path that means standard input on the command line: `-`.
pub const STDIN: &str = "-";

/// Reads a script from standard input, at most [`MAX_SOURCE_BYTES`], as UTF-8.
///
/// # Errors
/// An I/O error, more than the limit, or text that is not UTF-8.
pub fn read_stdin_source() -> std::io::Result<String> {
    use std::io::Read as _;
    let mut bytes = Vec::new();
    std::io::stdin()
        .lock()
        .take(MAX_SOURCE_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_SOURCE_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "standard input is larger than {} MiB",
                MAX_SOURCE_BYTES >> 20
            ),
        ));
    }
    String::from_utf8(bytes)
        .map_err(|_| std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_are_refused_at_once() {
        let zero = Path::new("/dev/zero");
        if zero.exists() {
            let e = read_bytes(zero, 1 << 16).unwrap_err();
            assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput, "{e}");
            assert!(e.to_string().contains("not a regular file"), "{e}");
        }
    }

    #[test]
    fn folders_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_source(dir.path()).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_fails_at_once_and_through_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe.kin");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        assert!(made.is_ok_and(|s| s.success()), "mkfifo failed");
        let link = dir.path().join("link.kin");
        std::os::unix::fs::symlink(&fifo, &link).unwrap();
        for p in [&fifo, &link] {
            let start = std::time::Instant::now();
            let e = read_source(p).unwrap_err();
            assert!(e.to_string().contains("not a regular file"), "{e}");
            assert!(start.elapsed() < std::time::Duration::from_secs(30));
        }
    }

    #[test]
    fn small_files_read_whole_and_large_ones_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.kin");
        std::fs::write(&p, "let a = 1\n").unwrap();
        assert_eq!(read_source(&p).unwrap(), "let a = 1\n");
        let e = read_bytes(&p, 4).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidData);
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
    let takes = kinds_text(accepted);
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

/// The extensions of `kinds` with what they are: "`.kin` (a Kinema script)".
fn kinds_text(kinds: &[FileKind]) -> String {
    let names: Vec<String> = FILE_TYPES
        .iter()
        .filter(|t| kinds.contains(&t.kind))
        .map(|t| format!("`.{}` ({})", t.ext, t.what))
        .collect();
    names.join(" or ")
}

/// Refuses to write `kind` to `path` when the path's extension names another kind:
/// `kinema render -o walk.kin` replaced a script with SVG, and `:save take.glb` wrote a
/// script into a `.glb` that every glTF reader then refused. A path whose extension Kinema
/// does not know is written as named.
///
/// # Errors
/// A message naming what the path is and what `command` writes.
pub fn output_kind(path: &Path, command: &str, kind: FileKind) -> Result<(), String> {
    match file_type(path) {
        Some(t) if t.kind != kind => Err(format!(
            "`{}` names {}; `{command}` writes {}",
            path.display(),
            t.what,
            kinds_text(&[kind])
        )),
        _ => Ok(()),
    }
}

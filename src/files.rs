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
            format!("standard input is larger than {MAX_SOURCE_BYTES} bytes"),
        ));
    }
    String::from_utf8(bytes)
        .map_err(|_| std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text"))
}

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

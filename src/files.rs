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

/// The UTF-8 text of `path`, at most [`MAX_SOURCE_BYTES`] long. A byte-order mark is
/// kept: the parsers skip it, so spans stay offsets into the file as it is.
///
/// # Errors
/// The I/O error, `InvalidData` for a larger file or one that is not UTF-8 (the message
/// says where the first byte that is not UTF-8 is).
pub fn read_source(path: &Path) -> std::io::Result<String> {
    String::from_utf8(read_bytes(path, MAX_SOURCE_BYTES)?).map_err(|e| {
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

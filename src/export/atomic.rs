//! Atomic file writes: every output is written to a temporary file in the destination's
//! folder, flushed to disk, then renamed over the destination. A failure before the renames
//! removes the temporaries and leaves any existing file untouched; a reader never sees a
//! half-written file (rename within one folder is atomic on POSIX and on NTFS).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::ExportError;

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The temporary sibling of `path`: `.NAME.kinema-tmp-PID-N` in the same folder, so the final
/// rename never crosses a file system.
fn temp_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.kinema-tmp-{}-{n}", std::process::id()))
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ExportError + '_ {
    move |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` atomically.
///
/// # Errors
/// [`ExportError::Io`] naming the file; the destination is then unchanged.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    write_atomic_all(&[(path, bytes)])
}

/// Writes several files (a `.gltf` and its `.bin`) so that each is replaced atomically: all
/// temporaries are written and flushed first, then renamed in the order given (put the file
/// that references the others last). If any temporary cannot be written, none of the
/// destinations is touched.
///
/// # Errors
/// [`ExportError::Io`] naming the file that failed.
pub fn write_atomic_all(files: &[(&Path, &[u8])]) -> Result<(), ExportError> {
    let mut temps: Vec<PathBuf> = Vec::with_capacity(files.len());
    let cleanup = |temps: &[PathBuf]| {
        for t in temps {
            let _ = fs::remove_file(t);
        }
    };
    for (path, bytes) in files {
        let tmp = temp_sibling(path);
        let result = (|| {
            let mut f = fs::File::create(&tmp)?;
            f.write_all(bytes)?;
            f.sync_all()
        })();
        temps.push(tmp);
        if let Err(e) = result {
            cleanup(&temps);
            return Err(io_err(path)(e));
        }
    }
    for (i, ((path, _), tmp)) in files.iter().zip(&temps).enumerate() {
        if let Err(e) = fs::rename(tmp, path) {
            cleanup(&temps[i..]);
            return Err(io_err(path)(e));
        }
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn replaces_and_leaves_no_temporaries() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        fs::write(&p, b"old").unwrap();
        write_atomic(&p, b"new").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"new");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn failure_leaves_existing_files() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("a.bin");
        fs::write(&good, b"keep").unwrap();
        let bad = dir.path().join("missing_folder").join("a.gltf");
        let err = write_atomic_all(&[(&good, b"x"), (&bad, b"y")]).unwrap_err();
        assert!(matches!(err, ExportError::Io { .. }));
        assert_eq!(fs::read(&good).unwrap(), b"keep");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}

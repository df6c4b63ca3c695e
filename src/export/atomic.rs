//! Atomic file writes: every output is written to a temporary file in the destination's
//! folder, flushed to disk, then renamed over the destination. A failure before the rename
//! removes the temporary and leaves any existing file untouched; a reader never sees a
//! half-written file (rename within one folder is atomic on POSIX and on NTFS).
//!
//! Temporaries are created exclusively (`O_EXCL`) under random names
//! (`.NAME.<random>.kinema-tmp`, the `tempfile` crate), so a symbolic link planted in the
//! folder is never written through. A replaced file keeps its permissions; a new one gets
//! the usual `0666` less the umask. Temporaries of ours left by a crash (older than
//! [`STALE_AFTER`]) are removed by the next write to the same destination.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use super::ExportError;

/// Suffix of our temporaries.
const TEMP_SUFFIX: &str = ".kinema-tmp";

/// Age after which a temporary of ours is a crash's leftover, not a concurrent writer's.
pub const STALE_AFTER: Duration = Duration::from_secs(3600);

pub(super) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ExportError + '_ {
    move |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The folder a destination lives in (`.` for a bare file name).
pub(super) fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

fn name_of(path: &Path) -> String {
    path.file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned())
}

/// A new, empty file created exclusively in `dir` as `PREFIX<random>SUFFIX`, with the
/// permissions of `like` when it exists (else `0666` less the umask).
///
/// # Errors
/// The I/O error.
pub(super) fn exclusive_file(
    dir: &Path,
    prefix: &str,
    suffix: &str,
    like: &Path,
) -> std::io::Result<tempfile::NamedTempFile> {
    let existing = fs::metadata(like).ok().map(|m| m.permissions());
    let mut builder = tempfile::Builder::new();
    builder.prefix(prefix).suffix(suffix).rand_bytes(10);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(fs::Permissions::from_mode(0o666));
    }
    let file = builder.tempfile_in(dir)?;
    if let Some(p) = existing {
        // Exactly the old mode (the umask applied at creation would narrow it).
        file.as_file().set_permissions(p)?;
    }
    Ok(file)
}

/// Flushes a folder's entries (new names, renames) to disk, where the system allows it.
pub(super) fn sync_folder(dir: &Path) {
    #[cfg(unix)]
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    #[cfg(not(unix))]
    let _ = dir;
}

/// Writes `bytes` to `path` atomically.
///
/// # Errors
/// [`ExportError::Io`] naming the file; the destination is then unchanged.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    stage_file(path, bytes)?.publish()
}

/// A file's bytes written to its temporary beside `path`, not yet flushed nor published:
/// the first half of [`write_atomic`]. Dropping it removes the temporary.
#[derive(Debug)]
pub(super) struct StagedFile {
    tmp: tempfile::NamedTempFile,
    path: PathBuf,
}

/// Refuses a destination that exists and is not a regular file (through links): the
/// rename that publishes a write replaces the name, so `-o /dev/null` run as root replaced
/// the device node with a regular file holding the output (and `/dev/full` said it wrote).
///
/// # Errors
/// [`std::io::ErrorKind::InvalidInput`] saying what the destination is.
fn replaceable(path: &Path) -> std::io::Result<()> {
    let Ok(meta) = fs::metadata(path) else {
        return Ok(()); // Nothing there (or a dangling link): the rename makes the file.
    };
    if meta.is_file() {
        return Ok(());
    }
    let what = if meta.is_dir() {
        "a folder"
    } else {
        "a device, FIFO or socket"
    };
    Err(std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!("it is {what}, not a regular file; Kinema writes only regular files"),
    ))
}

/// Writes `bytes` to a new temporary beside `path` (the destination is not touched).
///
/// # Errors
/// [`ExportError::Io`] naming the file; no temporary is then left.
pub(super) fn stage_file(path: &Path, bytes: &[u8]) -> Result<StagedFile, ExportError> {
    replaceable(path).map_err(io_err(path))?;
    let mut tmp = exclusive_file(
        folder_of(path),
        &format!(".{}.", name_of(path)),
        TEMP_SUFFIX,
        path,
    )
    .map_err(io_err(path))?;
    tmp.write_all(bytes).map_err(io_err(path))?;
    Ok(StagedFile {
        tmp,
        path: path.to_path_buf(),
    })
}

impl StagedFile {
    /// The second half of [`write_atomic`]: flushes the temporary to disk, renames it over
    /// the destination and flushes the folder, so the name never points at data a power
    /// cut could lose.
    ///
    /// # Errors
    /// [`ExportError::Io`] naming the file; the destination is then unchanged and the
    /// temporary removed.
    pub(super) fn publish(self) -> Result<(), ExportError> {
        let Self { tmp, path } = self;
        tmp.as_file().sync_all().map_err(io_err(&path))?;
        tmp.persist(&path).map_err(|e| io_err(&path)(e.error))?;
        let dir = folder_of(&path);
        sync_folder(dir);
        remove_stale_temporaries(dir, &name_of(&path));
        Ok(())
    }
}

/// Whether `file_name` is one of our temporaries for the destination `name`: the current
/// form `.NAME.<random>.kinema-tmp` or the older `.NAME.kinema-tmp-PID-N`.
fn is_our_temporary(file_name: &str, name: &str) -> bool {
    let Some(rest) = file_name
        .strip_prefix('.')
        .and_then(|r| r.strip_prefix(name))
    else {
        return false;
    };
    rest.strip_prefix('.')
        .and_then(|r| r.strip_suffix(TEMP_SUFFIX))
        .is_some_and(|random| !random.is_empty() && !random.contains('.'))
        || rest
            .strip_prefix(".kinema-tmp-")
            .is_some_and(|n| n.bytes().all(|b| b.is_ascii_digit() || b == b'-'))
}

/// Removes our temporaries for `name` in `dir` older than [`STALE_AFTER`] (a link is removed,
/// never followed). Younger ones may belong to a writer still at work.
fn remove_stale_temporaries(dir: &Path, name: &str) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let now = SystemTime::now();
    let stale: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .filter(|e| {
            e.file_name()
                .to_str()
                .is_some_and(|f| is_our_temporary(f, name))
        })
        .filter(|e| {
            fs::symlink_metadata(e.path())
                .and_then(|m| m.modified())
                .is_ok_and(|t| now.duration_since(t).is_ok_and(|age| age > STALE_AFTER))
        })
        .map(|e| e.path())
        .collect();
    for p in stale {
        let _ = fs::remove_file(p);
    }
}

#[cfg(test)]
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
        let err = write_atomic(&bad, b"y").unwrap_err();
        assert!(matches!(err, ExportError::Io { .. }));
        assert_eq!(fs::read(&good).unwrap(), b"keep");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn recognises_only_our_temporaries() {
        assert!(is_our_temporary(".out.glb.kinema-tmp-123-0", "out.glb"));
        assert!(is_our_temporary(
            ".out.glb.Ab3dE9xYz0.kinema-tmp",
            "out.glb"
        ));
        assert!(!is_our_temporary(".out.glb", "out.glb"));
        assert!(!is_our_temporary("out.glb", "out.glb"));
        assert!(!is_our_temporary(".out.glb.x.y.kinema-tmp", "out.glb"));
        assert!(!is_our_temporary(".other.glb.kinema-tmp-1-0", "out.glb"));
    }

    #[cfg(unix)]
    #[test]
    fn permissions_are_kept_and_new_files_follow_the_umask() {
        use std::os::unix::fs::PermissionsExt as _;
        let mode = |p: &Path| fs::metadata(p).unwrap().permissions().mode() & 0o777;
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.kin");
        fs::write(&p, b"old").unwrap();
        fs::set_permissions(&p, fs::Permissions::from_mode(0o640)).unwrap();
        write_atomic(&p, b"new").unwrap();
        assert_eq!(mode(&p), 0o640);
        let fresh = dir.path().join("b.kin");
        fs::write(&fresh, b"plain").unwrap();
        let plain = mode(&fresh);
        fs::remove_file(&fresh).unwrap();
        write_atomic(&fresh, b"new").unwrap();
        assert_eq!(mode(&fresh), plain);
    }

    #[cfg(unix)]
    #[test]
    fn a_planted_link_is_never_written_through_and_stale_temporaries_go() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim.txt");
        fs::write(&victim, b"precious").unwrap();
        let out = dir.path().join("out.glb");
        for n in 0..64 {
            let planted = dir
                .path()
                .join(format!(".out.glb.kinema-tmp-{}-{n}", std::process::id()));
            std::os::unix::fs::symlink(&victim, planted).unwrap();
        }
        let stale = dir.path().join(".out.glb.AAAAAAAAAA.kinema-tmp");
        fs::write(&stale, b"left by a crash").unwrap();
        let old = SystemTime::now() - STALE_AFTER - Duration::from_secs(60);
        fs::File::options()
            .write(true)
            .open(&stale)
            .unwrap()
            .set_modified(old)
            .unwrap();
        write_atomic(&out, b"model").unwrap();
        assert_eq!(fs::read(&victim).unwrap(), b"precious");
        assert_eq!(fs::read(&out).unwrap(), b"model");
        assert!(!stale.exists(), "a stale temporary was left");
        // The planted links are young: they might be a concurrent writer's; still links.
        let links = fs::read_dir(dir.path())
            .unwrap()
            .filter_map(Result::ok)
            .filter(|e| e.file_type().is_ok_and(|t| t.is_symlink()))
            .count();
        assert_eq!(links, 64);
    }
}

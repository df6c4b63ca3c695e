//! Publishing a `.gltf` and its `.bin` so that no crash and no concurrent writer ever leaves
//! a `.gltf` that names a missing or foreign `.bin`.
//!
//! The scheme: the `.bin` gets a new, unique name every time (`STEM.<random>.bin`, created
//! exclusively), is written and flushed, then the `.gltf` that names it replaces the old one
//! atomically, and only then is the old `.bin` (the one the replaced `.gltf` named, if it is
//! one of ours) removed. A `.bin` is therefore never changed after a `.gltf` names it: a
//! crash before the `.gltf` rename leaves the old pair whole (plus an unnamed `.bin`, removed
//! once stale), a crash after it leaves the new pair whole (plus the old `.bin`, removed
//! once stale). Two writers racing on one target each remove only the `.bin` named before
//! their own rename, never the one the final `.gltf` names.

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use super::ExportError;
use super::atomic::{
    STALE_AFTER, StagedFile, exclusive_file, folder_of, io_err, stage_file, sync_folder,
};

/// Writes the pair: `build(bin_name)` returns the `.gltf` JSON (naming `bin_name`) and the
/// binary data. Returns the `.bin` path.
///
/// # Errors
/// The error of `build`, or [`ExportError::Io`]; the old pair is then unchanged and no new
/// file is left.
pub fn write_gltf_pair(
    gltf: &Path,
    build: impl FnOnce(&str) -> Result<(Vec<u8>, Vec<u8>), ExportError>,
) -> Result<PathBuf, ExportError> {
    let staged = stage_gltf_pair(gltf, build)?;
    let bin = staged.bin_path().to_path_buf();
    staged.publish()?;
    Ok(bin)
}

/// A `.gltf` and its new `.bin` written to files of their own beside the destination, not
/// yet flushed nor published: the first half of [`write_gltf_pair`]. Dropping it removes
/// both.
#[derive(Debug)]
pub(super) struct StagedPair {
    bin: tempfile::NamedTempFile,
    gltf: StagedFile,
    /// The destination `.gltf`.
    path: PathBuf,
    /// The `.bin` the destination named when the pair was staged, if one of ours.
    old_bin: Option<PathBuf>,
    sizes: (u64, u64),
}

/// Builds the pair (`build` as in [`write_gltf_pair`]) and writes both files under names of
/// their own: the `.bin` under its final, unique name, the `.gltf` as a temporary.
///
/// # Errors
/// The error of `build`, or [`ExportError::Io`]; no new file is then left.
pub(super) fn stage_gltf_pair(
    gltf: &Path,
    build: impl FnOnce(&str) -> Result<(Vec<u8>, Vec<u8>), ExportError>,
) -> Result<StagedPair, ExportError> {
    let dir = folder_of(gltf);
    let stem = stem_of(gltf);
    let old_bin = our_bin_named_by(gltf, &stem);
    let mut bin = exclusive_file(dir, &format!("{stem}."), ".bin", gltf).map_err(io_err(gltf))?;
    let bin_path = bin.path().to_path_buf();
    let bin_name = bin_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (json, data) = build(&bin_name)?;
    bin.write_all(&data).map_err(io_err(&bin_path))?;
    let staged = stage_file(gltf, &json)?;
    Ok(StagedPair {
        bin,
        gltf: staged,
        path: gltf.to_path_buf(),
        old_bin,
        sizes: (json.len() as u64, data.len() as u64),
    })
}

impl StagedPair {
    /// Where the `.bin` is (its final name).
    pub(super) fn bin_path(&self) -> &Path {
        self.bin.path()
    }

    /// The sizes of the `.gltf` and of the `.bin`, in bytes.
    pub(super) fn sizes(&self) -> (u64, u64) {
        self.sizes
    }

    /// The second half of [`write_gltf_pair`]: the `.bin` flushed and kept, then the
    /// `.gltf` that names it published, then the old `.bin` removed (the order the module
    /// docs give).
    ///
    /// # Errors
    /// [`ExportError::Io`]; the old pair is then unchanged and no new file is left.
    pub(super) fn publish(self) -> Result<(), ExportError> {
        let Self {
            bin,
            gltf: staged,
            path: gltf,
            old_bin,
            ..
        } = self;
        let dir = folder_of(&gltf);
        let bin_path = bin.path().to_path_buf();
        bin.as_file().sync_all().map_err(io_err(&bin_path))?;
        // Kept from here on; removed by hand if the `.gltf` cannot be published.
        let (_, bin_path) = bin.keep().map_err(|e| io_err(&bin_path)(e.error))?;
        sync_folder(dir);
        if let Err(e) = staged.publish() {
            let _ = fs::remove_file(&bin_path);
            return Err(e);
        }
        if let Some(old) = old_bin
            && old != bin_path
        {
            let _ = fs::remove_file(old);
        }
        remove_stale_bins(dir, &stem_of(&gltf), &gltf);
        Ok(())
    }
}

fn stem_of(gltf: &Path) -> String {
    gltf.file_stem()
        .map_or_else(|| "model".into(), |s| s.to_string_lossy().into_owned())
}

/// Whether `name` is a `.bin` name we give for `stem`: `STEM.bin` (older versions) or
/// `STEM.<random>.bin`.
fn is_our_bin(name: &str, stem: &str) -> bool {
    name.strip_prefix(stem)
        .and_then(|r| r.strip_suffix(".bin"))
        .is_some_and(|mid| {
            mid.is_empty()
                || mid
                    .strip_prefix('.')
                    .is_some_and(|r| !r.is_empty() && r.bytes().all(|b| b.is_ascii_alphanumeric()))
        })
}

/// The `.bin` beside `gltf` that the current `gltf` names as its first buffer, if it is
/// one of ours and a regular file (a link is never followed into another folder).
fn our_bin_named_by(gltf: &Path, stem: &str) -> Option<PathBuf> {
    let uri = bin_uri(gltf)?;
    let name = super::gltf_read::percent_decode(&uri);
    if name.contains(['/', '\\']) || !is_our_bin(&name, stem) {
        return None;
    }
    let path = folder_of(gltf).join(name);
    fs::symlink_metadata(&path)
        .is_ok_and(|m| m.is_file())
        .then_some(path)
}

/// The `uri` of the first buffer of the `.gltf` at `gltf`.
fn bin_uri(gltf: &Path) -> Option<String> {
    let bytes = crate::files::read_bytes(gltf, crate::files::MAX_SOURCE_BYTES).ok()?;
    let v: serde_json::Value = serde_json::from_slice(&bytes).ok()?;
    v.get("buffers")?
        .get(0)?
        .get("uri")?
        .as_str()
        .map(str::to_owned)
}

/// The `.bin` file that the `.gltf` at `gltf` names, beside it.
#[must_use]
pub fn bin_path(gltf: &Path) -> Option<PathBuf> {
    let uri = bin_uri(gltf)?;
    let name = super::gltf_read::percent_decode(&uri);
    (!name.contains(['/', '\\'])).then(|| folder_of(gltf).join(name))
}

/// Every external buffer file the `.gltf` at `gltf` names (resolved beside it; `data:`
/// URIs left out), for a caller that must not write over them.
#[must_use]
pub fn buffer_files(gltf: &Path) -> Vec<PathBuf> {
    let Ok(bytes) = crate::files::read_bytes(gltf, crate::files::MAX_SOURCE_BYTES) else {
        return Vec::new();
    };
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(&bytes) else {
        return Vec::new();
    };
    let Some(buffers) = v.get("buffers").and_then(serde_json::Value::as_array) else {
        return Vec::new();
    };
    buffers
        .iter()
        .filter_map(|b| b.get("uri")?.as_str())
        .filter(|u| !u.starts_with("data:"))
        .map(|u| folder_of(gltf).join(super::gltf_read::percent_decode(u)))
        .collect()
}

/// Removes our `.bin` files for `stem` that the current `.gltf` does not name and that are
/// older than [`STALE_AFTER`] (left by a crash or a lost race).
fn remove_stale_bins(dir: &Path, stem: &str, gltf: &Path) {
    let keep = bin_path(gltf);
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let now = SystemTime::now();
    for e in entries.filter_map(Result::ok) {
        let path = e.path();
        let ours = e.file_name().to_str().is_some_and(|n| is_our_bin(n, stem));
        if !ours || keep.as_ref() == Some(&path) {
            continue;
        }
        let stale = fs::symlink_metadata(&path)
            .and_then(|m| m.modified())
            .is_ok_and(|t| now.duration_since(t).is_ok_and(|age| age > STALE_AFTER));
        if stale {
            let _ = fs::remove_file(path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_of_our_bins() {
        assert!(is_our_bin("walk.bin", "walk"));
        assert!(is_our_bin("walk.Xy12ab34Cd.bin", "walk"));
        assert!(!is_our_bin("walk.a.b.bin", "walk"));
        assert!(!is_our_bin("textures.bin", "walk"));
        assert!(!is_our_bin("walk.gltf", "walk"));
    }

    fn fake(name: &str) -> Result<(Vec<u8>, Vec<u8>), ExportError> {
        let json = format!("{{\"buffers\":[{{\"uri\":\"{name}\",\"byteLength\":3}}]}}");
        Ok((json.into_bytes(), b"abc".to_vec()))
    }

    #[test]
    fn the_old_bin_goes_and_a_foreign_one_stays() {
        let dir = tempfile::tempdir().unwrap();
        let gltf = dir.path().join("m.gltf");
        let first = write_gltf_pair(&gltf, fake).unwrap();
        let second = write_gltf_pair(&gltf, fake).unwrap();
        assert_ne!(first, second);
        assert!(!first.exists() && second.exists());
        assert_eq!(bin_path(&gltf), Some(second));
        // A `.gltf` of another tool naming a shared file: that file is not ours to remove.
        let shared = dir.path().join("shared.bin");
        fs::write(&shared, b"abc").unwrap();
        fs::write(
            &gltf,
            br#"{"buffers":[{"uri":"shared.bin","byteLength":3}]}"#,
        )
        .unwrap();
        write_gltf_pair(&gltf, fake).unwrap();
        assert!(shared.exists());
    }

    #[test]
    fn a_failed_build_leaves_the_old_pair_and_no_new_file() {
        let dir = tempfile::tempdir().unwrap();
        let gltf = dir.path().join("m.gltf");
        let bin = write_gltf_pair(&gltf, fake).unwrap();
        let failed = write_gltf_pair(&gltf, |_| {
            Err(ExportError::Io {
                path: gltf.clone(),
                source: std::io::Error::other("simulated"),
            })
        });
        assert!(failed.is_err());
        assert_eq!(bin_path(&gltf), Some(bin.clone()));
        assert!(bin.exists());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 2);
    }
}

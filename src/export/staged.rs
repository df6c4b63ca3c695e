//! An export built and written beside its destination but not yet published, so that the
//! slow half of an atomic write (flushing to disk, which waits on the device, not the CPU)
//! can run on another thread while the next export is computed: `kinema batch` hands each
//! job's [`Staged`] to a publishing thread (`batch/execute.rs`).
//!
//! Until [`Staged::publish`] runs, no destination is touched: a reader sees the old file or
//! none, and dropping a `Staged` (or a crash) leaves at most temporaries that the next write
//! removes once stale ([`super::STALE_AFTER`]).

use std::path::{Path, PathBuf};

use super::ExportError;
use super::atomic::StagedFile;
use super::gltf_publish::StagedPair;

/// An export written to temporaries, waiting to be published.
#[derive(Debug)]
pub struct Staged {
    files: Vec<(PathBuf, u64)>,
    what: What,
}

#[derive(Debug)]
enum What {
    One(StagedFile),
    Pair(StagedPair),
}

impl Staged {
    /// One file's bytes staged for `path`.
    pub(crate) fn one(path: &Path, bytes: &[u8]) -> Result<Self, ExportError> {
        let file = super::atomic::stage_file(path, bytes)?;
        Ok(Self {
            files: vec![(path.to_path_buf(), bytes.len() as u64)],
            what: What::One(file),
        })
    }

    pub(super) fn pair(gltf: &Path, pair: StagedPair) -> Self {
        let (json, data) = pair.sizes();
        Self {
            files: vec![
                (gltf.to_path_buf(), json),
                (pair.bin_path().to_path_buf(), data),
            ],
            what: What::Pair(pair),
        }
    }

    /// The files that publishing makes, with their sizes in bytes (a `.gltf` then its `.bin`).
    #[must_use]
    pub fn files(&self) -> &[(PathBuf, u64)] {
        &self.files
    }

    /// Flushes the temporaries to disk and renames them over their destinations
    /// ([`super::write_atomic`], [`super::write_gltf_pair`]).
    ///
    /// # Errors
    /// [`ExportError::Io`]; the destinations are then unchanged and no new file is left.
    pub fn publish(self) -> Result<(), ExportError> {
        match self.what {
            What::One(file) => file.publish(),
            What::Pair(pair) => pair.publish(),
        }
    }
}

/// Makes `path` a directory with a file inside, which no file can be renamed onto: the
/// tests' way to make a publication to `path` fail.
#[cfg(test)]
pub(crate) fn block_renames_onto(path: &Path) {
    std::fs::create_dir(path).unwrap();
    std::fs::write(path.join("inside"), b"x").unwrap();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn nothing_is_replaced_before_publishing_and_a_dropped_stage_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("a.glb");
        std::fs::write(&out, b"old").unwrap();
        let staged = Staged::one(&out, b"new").unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"old");
        assert_eq!(staged.files(), [(out.clone(), 3)]);
        drop(staged);
        assert_eq!(names(dir.path()), ["a.glb"]);
        assert_eq!(std::fs::read(&out).unwrap(), b"old");
        Staged::one(&out, b"new").unwrap().publish().unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"new");
        assert_eq!(names(dir.path()), ["a.glb"]);
    }

    #[test]
    fn a_staged_pair_publishes_the_bin_it_names() {
        let dir = tempfile::tempdir().unwrap();
        let gltf = dir.path().join("m.gltf");
        let pair = super::super::gltf_publish::stage_gltf_pair(&gltf, |bin| {
            let json = format!("{{\"buffers\":[{{\"uri\":\"{bin}\",\"byteLength\":3}}]}}");
            Ok((json.into_bytes(), b"abc".to_vec()))
        })
        .unwrap();
        let staged = Staged::pair(&gltf, pair);
        let bin = staged.files()[1].0.clone();
        assert!(!gltf.exists());
        staged.publish().unwrap();
        assert_eq!(super::super::bin_path(&gltf), Some(bin.clone()));
        assert_eq!(std::fs::read(bin).unwrap(), b"abc");
        assert_eq!(names(dir.path()).len(), 2);
    }

    #[test]
    fn a_publication_that_cannot_rename_fails_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("taken");
        // Staged while the name is free (staging refuses a folder up front), then taken.
        let staged = Staged::one(&out, b"new").unwrap();
        block_renames_onto(&out);
        let err = staged.publish().unwrap_err();
        assert!(matches!(err, ExportError::Io { .. }), "{err}");
        assert_eq!(names(dir.path()), ["taken"]);
    }
}

//! [`Inputs`]: the files one run (a command, a REPL session) has read, by identity (device
//! and inode on Unix), so that writing over one of them (`render r.kin -o r.kin`) is refused
//! whatever path, link or spelling names it.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// A file's identity: its device and inode on Unix, its canonical path elsewhere.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct FileId {
    #[cfg(unix)]
    dev_ino: (u64, u64),
    #[cfg(not(unix))]
    canonical: PathBuf,
}

impl FileId {
    /// The identity of the file `meta` describes (opened at `path`).
    #[must_use]
    pub fn of(meta: &std::fs::Metadata, path: &Path) -> Self {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt as _;
            let _ = path;
            Self {
                dev_ino: (meta.dev(), meta.ino()),
            }
        }
        #[cfg(not(unix))]
        {
            let _ = meta;
            Self {
                canonical: path.canonicalize().unwrap_or_else(|_| path.to_path_buf()),
            }
        }
    }

    /// The identity of the file at `path` (links followed), if it exists.
    #[must_use]
    pub fn of_path(path: &Path) -> Option<Self> {
        std::fs::metadata(path).ok().map(|m| Self::of(&m, path))
    }
}

/// The files a run read: its scripts, imports, generators, modules and data files.
#[derive(Debug, Default)]
pub struct Inputs {
    files: Mutex<Vec<(FileId, PathBuf)>>,
}

impl Inputs {
    /// No files yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Remembers that `path` (identity `id`) was read.
    pub fn record(&self, id: FileId, path: &Path) {
        if let Ok(mut files) = self.files.lock()
            && !files.iter().any(|(f, _)| *f == id)
        {
            files.push((id, path.to_path_buf()));
        }
    }

    /// Remembers the file at `path`, if it exists.
    pub fn record_path(&self, path: &Path) {
        if let Some(id) = FileId::of_path(path) {
            self.record(id, path);
        }
    }

    /// The path under which the run read the file that `target` names, if it did.
    #[must_use]
    pub fn read_as(&self, target: &Path) -> Option<PathBuf> {
        let id = FileId::of_path(target)?;
        let files = self.files.lock().ok()?;
        files.iter().find(|(f, _)| *f == id).map(|(_, p)| p.clone())
    }

    /// Refuses to write `target` when this run read it.
    ///
    /// # Errors
    /// `AlreadyExists`, naming the input it would replace.
    pub fn check_writable(&self, target: &Path) -> std::io::Result<()> {
        match self.read_as(target) {
            Some(input) => Err(std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                format!(
                    "it is `{}`, an input of this run; write the output to another file",
                    input.display()
                ),
            )),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_input_is_known_by_any_name() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.kin");
        std::fs::write(&a, "x").unwrap();
        let inputs = Inputs::new();
        inputs.record_path(&a);
        assert!(inputs.check_writable(&dir.path().join("./a.kin")).is_err());
        #[cfg(unix)]
        {
            let link = dir.path().join("b.kin");
            std::os::unix::fs::symlink(&a, &link).unwrap();
            assert!(inputs.check_writable(&link).is_err());
        }
        assert!(inputs.check_writable(&dir.path().join("c.kin")).is_ok());
    }
}

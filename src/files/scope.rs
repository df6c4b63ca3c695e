//! [`ReadScope`]: the folders a script may read from, like a browser's same-origin rule.
//!
//! A script may read (import, generate from, import as a Rhai module) files in its own
//! folder and below, and in the folders named by `--allow-path DIR` or the `KINEMA_PATH`
//! variable (colon-separated, `;` on Windows). A path may be relative or absolute and may
//! use `..`, but what it names, with every symbolic link resolved, must lie inside one of
//! those folders; anything else is refused before the file is opened, so nothing of it
//! (not even whether it exists) reaches a diagnostic. Only regular files are read
//! ([`super::open_regular`]), up to the size caps.

use std::path::{Component, Path, PathBuf};

use super::{FileId, MAX_SOURCE_BYTES, open_regular};

/// The environment variable that names more readable folders.
pub const KINEMA_PATH: &str = "KINEMA_PATH";

/// The hint of a refused read.
pub const ALLOW_PATH_HELP: &str = "a script may read files in its own folder and below; \
     name other folders with `--allow-path DIR` or the `KINEMA_PATH` variable";

/// The error inside an `std::io::Error` (kind `PermissionDenied`) of a refused read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("outside the folders this script may read")]
pub struct OutsideScope;

impl OutsideScope {
    /// Whether `e` is a refusal by a [`ReadScope`].
    #[must_use]
    pub fn is(e: &std::io::Error) -> bool {
        e.get_ref().is_some_and(|inner| inner.is::<Self>())
    }

    fn error() -> std::io::Error {
        std::io::Error::new(std::io::ErrorKind::PermissionDenied, Self)
    }
}

/// The folders named on the command line (`--allow-path`) followed by those of
/// `KINEMA_PATH`, empty entries skipped.
#[must_use]
pub fn allowed_folders(cli: &[PathBuf]) -> Vec<PathBuf> {
    let mut out = cli.to_vec();
    if let Some(v) = std::env::var_os(KINEMA_PATH) {
        out.extend(std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()));
    }
    out
}

/// Folders a script may read from, held canonical (links resolved).
///
/// # Invariants
/// Every root is an absolute, canonical folder path.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReadScope {
    roots: Vec<PathBuf>,
}

impl ReadScope {
    /// The scope of these folders; a folder that cannot be resolved is left out.
    #[must_use]
    pub fn new(folders: impl IntoIterator<Item = PathBuf>) -> Self {
        let mut roots: Vec<PathBuf> = Vec::new();
        for f in folders {
            if let Ok(c) = f.canonicalize()
                && c.is_dir()
                && !roots.contains(&c)
            {
                roots.push(c);
            }
        }
        Self { roots }
    }

    /// The scope of the script at `script`: its folder, then `allowed`.
    #[must_use]
    pub fn for_script(script: &Path, allowed: &[PathBuf]) -> Self {
        let folder = match script.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        Self::new(std::iter::once(folder).chain(allowed.iter().cloned()))
    }

    /// The canonical folders, the script's own first.
    #[must_use]
    pub fn roots(&self) -> &[PathBuf] {
        &self.roots
    }

    fn contains(&self, canonical: &Path) -> bool {
        self.roots.iter().any(|r| canonical.starts_with(r))
    }

    /// The canonical path of `path` if it lies inside the scope.
    ///
    /// # Errors
    /// `PermissionDenied` wrapping [`OutsideScope`] when it lies outside (also for a path
    /// that does not exist, when the folder it would be in is outside); `NotFound` for a
    /// missing file inside.
    pub fn resolve(&self, path: &Path) -> std::io::Result<PathBuf> {
        match path.canonicalize() {
            Ok(c) if self.contains(&c) => Ok(c),
            Ok(_) => Err(OutsideScope::error()),
            Err(e) => {
                // Where would it be? The nearest folder that exists, resolved, then the rest.
                if self.contains(&nearest_canonical(path)) {
                    Err(e)
                } else {
                    Err(OutsideScope::error())
                }
            }
        }
    }

    /// The bytes of the regular file `path` inside the scope (at most `limit`), with its
    /// identity.
    ///
    /// # Errors
    /// As [`resolve`](Self::resolve) and [`super::read_bytes_id`].
    pub fn read(&self, path: &Path, limit: u64) -> std::io::Result<(Vec<u8>, FileId)> {
        let canonical = self.resolve(path)?;
        super::read_bytes_id(&canonical, limit)
    }

    /// The UTF-8 text of the script `path` inside the scope, with its identity.
    ///
    /// # Errors
    /// As [`read`](Self::read); `InvalidData` for text that is not UTF-8.
    pub fn read_source(&self, path: &Path) -> std::io::Result<(String, FileId)> {
        let (bytes, id) = self.read(path, MAX_SOURCE_BYTES)?;
        Ok((super::utf8(bytes)?, id))
    }

    /// Opens the regular file `path` inside the scope.
    ///
    /// # Errors
    /// As [`resolve`](Self::resolve) and [`open_regular`].
    pub fn open(&self, path: &Path) -> std::io::Result<(std::fs::File, FileId, u64)> {
        open_regular(&self.resolve(path)?)
    }
}

/// The canonical form of the longest existing ancestor of `path`, followed by the rest of
/// it, resolved lexically.
fn nearest_canonical(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut rest: Vec<Component<'_>> = Vec::new();
    let mut head: &Path = &absolute;
    loop {
        if let Ok(c) = head.canonicalize() {
            let mut out = c;
            for comp in rest.iter().rev() {
                match comp {
                    Component::ParentDir => {
                        out.pop();
                    }
                    Component::CurDir => {}
                    other => out.push(other.as_os_str()),
                }
            }
            return out;
        }
        let Some(parent) = head.parent() else {
            return absolute;
        };
        if let Some(last) = head.components().next_back() {
            rest.push(last);
        }
        head = parent;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (tempfile::TempDir, PathBuf, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let proj = dir.path().join("proj");
        let secret = dir.path().join("secret");
        std::fs::create_dir_all(proj.join("sub")).unwrap();
        std::fs::create_dir_all(&secret).unwrap();
        std::fs::write(proj.join("sub/a.kin"), "let a = 1\n").unwrap();
        std::fs::write(secret.join("key.txt"), "TOPSECRET\n").unwrap();
        (dir, proj, secret)
    }

    #[test]
    fn inside_is_read_outside_is_refused() {
        let (_d, proj, secret) = setup();
        let scope = ReadScope::for_script(&proj.join("main.kin"), &[]);
        assert!(scope.read_source(&proj.join("sub/../sub/a.kin")).is_ok());
        for p in [
            secret.join("key.txt"),
            proj.join("../secret/key.txt"),
            proj.join("../secret/missing.txt"),
            PathBuf::from("/etc/passwd"),
        ] {
            let e = scope.read_source(&p).unwrap_err();
            assert!(OutsideScope::is(&e), "{}: {e}", p.display());
        }
        let e = scope
            .read_source(&proj.join("sub/missing.kin"))
            .unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::NotFound);
        let allowed = ReadScope::for_script(&proj.join("main.kin"), std::slice::from_ref(&secret));
        assert!(allowed.read_source(&proj.join("../secret/key.txt")).is_ok());
    }

    #[cfg(unix)]
    #[test]
    fn a_link_out_of_the_scope_is_refused() {
        let (_d, proj, secret) = setup();
        std::os::unix::fs::symlink(secret.join("key.txt"), proj.join("key.kin")).unwrap();
        std::os::unix::fs::symlink(&secret, proj.join("out")).unwrap();
        let scope = ReadScope::for_script(&proj.join("main.kin"), &[]);
        for p in [
            proj.join("key.kin"),
            proj.join("out/key.txt"),
            proj.join("out/nope"),
        ] {
            let e = scope.read_source(&p).unwrap_err();
            assert!(OutsideScope::is(&e), "{}: {e}", p.display());
        }
    }
}

//! Debounced watching of the files a script read. `notify` reports every write; an editor's
//! save is often several (truncate, write, rename), so [`Watcher::wait`] returns once the
//! files have been quiet for [`QUIET`], or [`MAX_WAIT`] after the first change at the latest.
//!
//! The watcher watches the folders that hold the script's files (not recursively: a script
//! reads only what lies beside it and below, and each file read is listed), and a change
//! counts when it touches one of those files or any `.kin` or `.rhai` file there (a Rhai
//! generator's own modules are read by Rhai, not through the script's loader).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

use notify::{EventKind, RecommendedWatcher, RecursiveMode, Watcher as _};

/// How long the files must stay unchanged before a rebuild starts.
pub const QUIET: Duration = Duration::from_millis(30);
/// The longest a rebuild waits after the first change, even if writes go on.
pub const MAX_WAIT: Duration = Duration::from_millis(250);

/// Watches a script's files; see the module docs.
pub struct Watcher {
    inner: RecommendedWatcher,
    events: Receiver<notify::Result<notify::Event>>,
    dirs: BTreeSet<PathBuf>,
    files: BTreeSet<PathBuf>,
    ignored: BTreeSet<PathBuf>,
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// The folder holding `p`, resolved through symbolic links when it exists (notify reports
/// paths under the folder it was given, so both sides use the same spelling).
fn folder_of(p: &Path) -> Option<PathBuf> {
    let dir = absolute(p).parent()?.to_path_buf();
    Some(dir.canonicalize().unwrap_or(dir))
}

fn in_folder(p: &Path) -> Option<PathBuf> {
    Some(folder_of(p)?.join(p.file_name()?))
}

impl Watcher {
    /// A watcher that reports nothing until [`Watcher::watch`] names the files; changes to
    /// `ignored` (the output file of `run --watch`) never count.
    ///
    /// # Errors
    /// The platform's watcher could not be created (inotify limits, say).
    pub fn new(ignored: &[PathBuf]) -> notify::Result<Self> {
        let (tx, events) = channel();
        let inner = notify::recommended_watcher(move |e| {
            let _ = tx.send(e);
        })?;
        Ok(Self {
            inner,
            events,
            dirs: BTreeSet::new(),
            files: BTreeSet::new(),
            ignored: ignored.iter().filter_map(|p| in_folder(p)).collect(),
        })
    }

    /// Watches `files` (the deps of the last build) from now on, in place of the previous set.
    ///
    /// # Errors
    /// A folder could not be watched.
    pub fn watch(&mut self, files: &[PathBuf]) -> notify::Result<()> {
        self.files = files.iter().filter_map(|p| in_folder(p)).collect();
        let dirs: BTreeSet<PathBuf> = files.iter().filter_map(|p| folder_of(p)).collect();
        for gone in self.dirs.difference(&dirs) {
            let _ = self.inner.unwatch(gone);
        }
        for new in dirs.difference(&self.dirs) {
            if new.is_dir() {
                self.inner.watch(new, RecursiveMode::NonRecursive)?;
            }
        }
        self.dirs = dirs;
        Ok(())
    }

    /// True when `event` changes a file this watcher cares about.
    fn counts(&self, event: &notify::Event) -> bool {
        if matches!(event.kind, EventKind::Access(_) | EventKind::Other) {
            return false;
        }
        event.paths.iter().any(|p| {
            let hidden = p
                .file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with('.'));
            let script = p.extension().is_some_and(|e| e == "kin" || e == "rhai");
            !hidden && !self.ignored.contains(p) && (self.files.contains(p) || script)
        })
    }

    /// Blocks until a change that counts, then until the files are quiet (see the module
    /// docs). Returns `false` when the watcher stopped (its channel closed).
    pub fn wait(&self) -> bool {
        loop {
            match self.events.recv() {
                Ok(Ok(e)) if self.counts(&e) => break,
                Ok(_) => {}
                Err(_) => return false,
            }
        }
        let first = Instant::now();
        loop {
            let left = MAX_WAIT.saturating_sub(first.elapsed());
            if left.is_zero() {
                return true;
            }
            match self.events.recv_timeout(QUIET.min(left)) {
                Ok(_) => {}
                Err(RecvTimeoutError::Timeout) => return true,
                Err(RecvTimeoutError::Disconnected) => return false,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_to_a_watched_file_wakes_it_and_the_ignored_output_does_not() {
        let dir = tempfile::tempdir().unwrap();
        let script = dir.path().join("a.kin");
        let out = dir.path().join("a.glb");
        std::fs::write(&script, "x").unwrap();
        let mut w = Watcher::new(std::slice::from_ref(&out)).unwrap();
        w.watch(std::slice::from_ref(&script)).unwrap();
        std::fs::write(&out, "glb").unwrap();
        std::fs::write(dir.path().join(".a.glb.tmp"), "glb").unwrap();
        std::fs::write(dir.path().join("notes.txt"), "n").unwrap();
        let (tx, rx) = channel();
        std::thread::scope(|s| {
            s.spawn(move || {
                let _ = tx.send(w.wait());
            });
            // Nothing that counts was written yet.
            assert!(rx.recv_timeout(Duration::from_millis(300)).is_err());
            std::fs::write(&script, "y").unwrap();
            assert_eq!(rx.recv_timeout(Duration::from_secs(5)), Ok(true));
        });
    }
}

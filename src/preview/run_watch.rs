//! `kinema run FILE -o OUT --watch`: build, write OUT atomically, then rebuild on every
//! change of the script's files. A broken script keeps the last OUT; each rebuild reports one
//! [`RebuildLine`].

use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use super::build::build;
use super::watch::Watcher;
use crate::export::{ExportOptions, write_model};
use crate::lang::Diagnostic;

/// What one rebuild did, for the caller to print.
#[derive(Debug)]
pub enum RebuildLine<'a> {
    /// OUT was rewritten.
    Wrote {
        /// Wall-clock time of the rebuild's end, `HH:MM:SS.mmm` UTC.
        clock: String,
        /// The output file.
        out: &'a Path,
        /// Check + evaluate + export + write.
        elapsed: Duration,
        /// The script's warnings.
        warnings: &'a [Diagnostic],
    },
    /// The script is broken (or the export failed): OUT is unchanged.
    Kept {
        /// Wall-clock time, as above.
        clock: String,
        /// The output file.
        out: &'a Path,
        /// The script's diagnostics (empty when `error` says why).
        diagnostics: &'a [Diagnostic],
        /// An export or write error, when the script itself was fine.
        error: Option<String>,
    },
}

/// `HH:MM:SS.mmm` (UTC) of `t`.
#[must_use]
pub fn clock(t: SystemTime) -> String {
    let ms = t.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis());
    let day_ms = ms % 86_400_000;
    format!(
        "{:02}:{:02}:{:02}.{:03}",
        day_ms / 3_600_000,
        day_ms / 60_000 % 60,
        day_ms / 1000 % 60,
        day_ms % 1000
    )
}

/// One build of `script` written to `out`; watches the files it read, then reports it (so a
/// change made right after the report is seen).
fn once(
    script: &Path,
    out: &Path,
    fps: Option<f64>,
    options: &ExportOptions,
    allowed: &[PathBuf],
    watcher: &mut Watcher,
    report: &mut dyn FnMut(RebuildLine<'_>),
) -> notify::Result<()> {
    let b = build(script, fps, options, allowed);
    watcher.watch(&b.deps)?;
    let write = match &b.model {
        Some(model) if b.export_error.is_none() => Some(
            b.check_writable(out)
                .map_err(|e| e.to_string())
                .and_then(|()| write_model(model, out, options).map_err(|e| e.to_string())),
        ),
        _ => None,
    };
    let clock = clock(SystemTime::now());
    match write {
        Some(Ok(())) => report(RebuildLine::Wrote {
            clock,
            out,
            elapsed: b.elapsed,
            warnings: &b.diagnostics,
        }),
        Some(Err(e)) => report(RebuildLine::Kept {
            clock,
            out,
            diagnostics: &b.diagnostics,
            error: Some(e),
        }),
        None => report(RebuildLine::Kept {
            clock,
            out,
            diagnostics: &b.diagnostics,
            error: b.export_error.clone(),
        }),
    }
    Ok(())
}

/// Builds `script` into `out` (format by extension, as `run -o`), then again on every
/// change, until the watcher stops. The writes are atomic (`export::write_atomic`); scripts
/// may read beside themselves and in `allowed`, and OUT is never one of the files read.
///
/// # Errors
/// The file watcher could not be set up.
pub fn run_watch(
    script: &Path,
    out: &Path,
    fps: Option<f64>,
    options: &ExportOptions,
    allowed: &[PathBuf],
    report: &mut dyn FnMut(RebuildLine<'_>),
) -> notify::Result<()> {
    let mut ignored = vec![out.to_path_buf()];
    if crate::export::Format::from_path(out) == Some(crate::export::Format::Gltf) {
        ignored.extend(crate::export::bin_path(out));
    }
    let mut watcher = Watcher::new(&ignored)?;
    once(script, out, fps, options, allowed, &mut watcher, report)?;
    while watcher.wait() {
        once(script, out, fps, options, allowed, &mut watcher, report)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clock_is_utc_time_of_day() {
        let t = UNIX_EPOCH + Duration::from_millis(86_400_000 * 3 + 3_723_045);
        assert_eq!(clock(t), "01:02:03.045");
    }
}

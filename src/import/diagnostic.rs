//! The diagnostic of a file that cannot be imported, in the shape of the language's rendered
//! diagnostics: the error, then where it is as `file:line:column` with the line shown and a
//! caret under the column (text formats), `file: at PATH` (glTF structure) or `file: byte N`
//! (GLB). What `kinema import`, `cleanup` and `retarget` print for a bad motion file.

use std::fmt::Write as _;
use std::path::Path;

use crate::export::{FilePosition, ImportError};

/// The most characters of a source line shown under a diagnostic.
const MAX_LINE_SHOWN: usize = 200;

/// The diagnostic of a failed import of `file`, the offending line read back from the file
/// when the position is a line (not for `.glb`, which is binary).
#[must_use]
pub fn import_diagnostic(file: &Path, e: &ImportError) -> String {
    let binary = file
        .extension()
        .is_some_and(|x| x.eq_ignore_ascii_case("glb"));
    let line = match e.position() {
        Some(FilePosition::LineColumn { line, .. }) if !binary => source_line(file, *line),
        _ => None,
    };
    diagnostic_text(&file.display().to_string(), e, line.as_deref())
}

/// [`import_diagnostic`] with the offending line given (`None`: not shown).
#[must_use]
pub fn diagnostic_text(name: &str, e: &ImportError, line_text: Option<&str>) -> String {
    let mut out = format!("error[kinema::import]: cannot import `{name}`: {e}\n");
    match e.position() {
        Some(FilePosition::LineColumn { line, column }) => {
            let _ = writeln!(out, "  --> {name}:{line}:{column}");
            if let Some(text) = line_text {
                let gutter = line.to_string().len();
                let caret = " ".repeat(column.saturating_sub(1).min(text.chars().count()));
                let _ = writeln!(out, "{:gutter$} |", "");
                let _ = writeln!(out, "{line} | {text}");
                let _ = writeln!(out, "{:gutter$} | {caret}^", "");
            }
        }
        Some(FilePosition::JsonPath(p)) => {
            let _ = writeln!(out, "  --> {name}: at {p}");
        }
        Some(FilePosition::ByteOffset(b)) => {
            let _ = writeln!(out, "  --> {name}: byte {b}");
        }
        Some(FilePosition::EndOfFile) => {
            let _ = writeln!(out, "  --> {name}: end of file");
        }
        None => {}
    }
    out
}

/// The diagnostic of an import whose file was read but holds nothing a script can carry
/// (no skeleton, a take too long for the frame budget, ...): the same `kinema::import` code
/// as [`diagnostic_text`], with the position in the file when the error has one (the glTF
/// key that takes a take past the frame budget), else without, since the fault is the
/// file's whole content.
#[must_use]
pub fn emit_diagnostic(name: &str, e: &super::ImportEmitError) -> String {
    let mut out = format!("error[kinema::import]: cannot import `{name}`: {e}\n");
    if let Some(at) = e.position() {
        let _ = writeln!(out, "  --> {name}: at {at}");
    }
    out
}

/// Line `line` (1-based) of a text file, tabs as spaces, at most [`MAX_LINE_SHOWN`]
/// characters.
fn source_line(file: &Path, line: usize) -> Option<String> {
    let bytes = crate::files::read_bytes(file, crate::files::MAX_DATA_BYTES).ok()?;
    let text = String::from_utf8_lossy(&bytes);
    let l = text.lines().nth(line.checked_sub(1)?)?;
    Some(l.replace('\t', " ").chars().take(MAX_LINE_SHOWN).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_column_error_shows_the_line_with_a_caret() {
        let e = ImportError::bvh(12, 5, "expected a number");
        let text = diagnostic_text("take.bvh", &e, Some("  OFFSET x 0 0"));
        let expected = format!(
            "error[kinema::import]: cannot import `take.bvh`: {e}\n  --> take.bvh:12:5\n   |\n12 |   OFFSET x 0 0\n   |     ^\n"
        );
        assert_eq!(text, expected);
    }

    #[test]
    fn a_caret_past_the_line_stops_at_its_end() {
        let e = ImportError::bvh(1, 99, "unexpected end of line");
        let text = diagnostic_text("a.bvh", &e, Some("ROOT"));
        assert!(text.ends_with("  |     ^\n"), "{text}");
    }

    #[test]
    fn other_positions_name_the_path_or_nothing() {
        let e = ImportError::gltf("accessors[2].count", "is 0");
        let text = diagnostic_text("a.gltf", &e, None);
        assert!(
            text.ends_with("  --> a.gltf: at accessors[2].count\n"),
            "{text}"
        );
        let io = ImportError::Io {
            path: "missing.bvh".into(),
            source: std::io::Error::other("gone"),
        };
        assert_eq!(diagnostic_text("missing.bvh", &io, None).lines().count(), 1);
    }
}

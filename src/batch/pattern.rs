//! Output patterns: `out/{stem}.glb` names each input's output. Placeholders come from one
//! table ([`PLACEHOLDERS`]); `{{` and `}}` are literal braces.

use std::path::{Path, PathBuf};

/// Every placeholder of an output pattern, with what it stands for.
pub const PLACEHOLDERS: &[(&str, &str)] = &[
    (
        "stem",
        "the input's file name without its extension (`walk` for `clips/walk.kin`)",
    ),
    ("name", "the input's file name (`walk.kin`)"),
    ("ext", "the input's extension without the dot (`kin`)"),
    (
        "dir",
        "the input's folder relative to the jobs file (`clips`; `.` beside it)",
    ),
    ("job", "the job's index in the jobs file (0-based)"),
];

/// A problem with a pattern.
#[derive(Debug, Clone, PartialEq)]
pub struct PatternError {
    /// What is wrong.
    pub message: String,
    /// The label on the pattern.
    pub label: String,
    /// How to fix it.
    pub help: String,
}

#[derive(Debug, Clone, PartialEq)]
enum Piece<'a> {
    Text(&'a str),
    Brace(char),
    Field(&'a str),
}

fn pieces(pattern: &str) -> Result<Vec<Piece<'_>>, PatternError> {
    let mut out = Vec::new();
    let mut rest = pattern;
    while let Some(i) = rest.find(['{', '}']) {
        out.push(Piece::Text(&rest[..i]));
        let tail = &rest[i..];
        if tail.starts_with("{{") || tail.starts_with("}}") {
            out.push(Piece::Brace(if tail.starts_with('{') { '{' } else { '}' }));
            rest = &tail[2..];
        } else if let Some(body) = tail.strip_prefix('{') {
            let Some(end) = body.find('}') else {
                return Err(error(
                    "an unclosed `{` in the output pattern",
                    "add `}` (or write `{{` for a brace)",
                ));
            };
            out.push(Piece::Field(&body[..end]));
            rest = &body[end + 1..];
        } else {
            return Err(error(
                "a `}` without its `{` in the output pattern",
                "write `}}` for a brace",
            ));
        }
    }
    out.push(Piece::Text(rest));
    Ok(out)
}

fn error(message: &str, help: &str) -> PatternError {
    PatternError {
        message: message.into(),
        label: "in this pattern".into(),
        help: help.into(),
    }
}

/// Checks a pattern: its braces and placeholders, and that it names a file.
///
/// # Errors
/// What is wrong, with a help line.
pub fn check(pattern: &str) -> Result<(), PatternError> {
    let names: Vec<&str> = PLACEHOLDERS.iter().map(|(n, _)| *n).collect();
    for piece in pieces(pattern)? {
        if let Piece::Field(f) = piece
            && !names.contains(&f)
        {
            let hint = crate::lang::suggest::did_you_mean(f, names.iter().copied())
                .unwrap_or_else(|| format!("the placeholders are {{{}}}", names.join("}, {")));
            return Err(PatternError {
                message: format!("unknown placeholder `{{{f}}}` in the output pattern"),
                label: "unknown placeholder".into(),
                help: hint,
            });
        }
    }
    if pattern.is_empty() || pattern.ends_with('/') {
        return Err(error(
            "the output pattern names no file",
            "end it with a file name, e.g. `out/{stem}.glb`",
        ));
    }
    if !pattern.contains('{') {
        return Err(error(
            "the output pattern has no placeholder: every input would write the same file",
            "use `{stem}` (or `{name}`, `{dir}`), e.g. `out/{stem}.glb`",
        ));
    }
    Ok(())
}

/// The output of `input` (relative to the jobs file's folder) for job `job`, relative to
/// the same folder. The pattern must have passed [`check`].
#[must_use]
pub fn expand(pattern: &str, input_rel: &Path, job: usize) -> PathBuf {
    let stem = input_rel
        .file_stem()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    let name = input_rel
        .file_name()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    let ext = input_rel
        .extension()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    let dir = match input_rel.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_string_lossy(),
        _ => ".".into(),
    };
    let mut out = String::new();
    for piece in pieces(pattern).unwrap_or_default() {
        match piece {
            Piece::Text(t) => out.push_str(t),
            Piece::Brace(c) => out.push(c),
            Piece::Field("stem") => out.push_str(&stem),
            Piece::Field("name") => out.push_str(&name),
            Piece::Field("ext") => out.push_str(&ext),
            Piece::Field("dir") => out.push_str(&dir),
            Piece::Field("job") => out.push_str(&job.to_string()),
            Piece::Field(_) => {}
        }
    }
    PathBuf::from(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placeholders_expand() {
        let p = Path::new("clips/walk.kin");
        assert_eq!(
            expand("out/{stem}.glb", p, 0),
            PathBuf::from("out/walk.glb")
        );
        assert_eq!(
            expand("{dir}/{name}.{job}.bvh", p, 3),
            PathBuf::from("clips/walk.kin.3.bvh")
        );
        assert_eq!(
            expand("o/{{{ext}}}_{stem}.glb", Path::new("a.rhai"), 0),
            PathBuf::from("o/{rhai}_a.glb")
        );
        assert_eq!(
            expand("{dir}/{stem}.glb", Path::new("a.kin"), 0),
            PathBuf::from("./a.glb")
        );
    }

    #[test]
    fn bad_patterns_say_why() {
        assert!(check("out/{stem}.glb").is_ok());
        let e = check("out/{stme}.glb").unwrap_err();
        assert!(e.help.contains("did you mean `stem`"), "{e:?}");
        assert!(check("out/{stem.glb").is_err());
        assert!(check("out/stem}.glb").is_err());
        assert!(
            check("out/all.glb")
                .unwrap_err()
                .message
                .contains("same file")
        );
        assert!(check("out/{stem}/").is_err());
    }
}

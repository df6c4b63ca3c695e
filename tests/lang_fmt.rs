//! Formatter round trips: on every script in `scripts/` and `tests/`, formatting keeps
//! the AST (spans aside), keeps every comment, and is idempotent.

use std::path::{Path, PathBuf};

use kinema::lang::{format_source, parse_source};

fn kin_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            kin_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "kin") {
            out.push(p);
        }
    }
}

/// The AST's Debug text with every `@start..end` span removed.
fn shape(src: &str) -> Option<String> {
    let ast = parse_source("x.kin", src).ok()?;
    let dbg = format!("{ast:?}");
    let mut out = String::with_capacity(dbg.len());
    let mut chars = dbg.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '@' {
            while chars
                .peek()
                .is_some_and(|c| c.is_ascii_digit() || *c == '.')
            {
                chars.next();
            }
            continue;
        }
        out.push(c);
    }
    Some(out)
}

#[test]
fn round_trip_on_every_script() -> Result<(), Box<dyn std::error::Error>> {
    let mut files = Vec::new();
    kin_files(Path::new("scripts"), &mut files);
    kin_files(Path::new("tests"), &mut files);
    files.sort();
    let mut checked = 0;
    for f in &files {
        // `tests/ui/not_utf8.kin` is not UTF-8 on purpose.
        let Ok(src) = std::fs::read_to_string(f) else {
            continue;
        };
        let Some(before) = shape(&src) else { continue }; // broken on purpose
        let once = format_source(&src).map_err(|e| format!("{}: {e}", f.display()))?;
        let after = shape(&once)
            .ok_or_else(|| format!("{}: formatted text does not parse:\n{once}", f.display()))?;
        assert_eq!(
            before,
            after,
            "{}: formatting changed the AST:\n{once}",
            f.display()
        );
        let twice = format_source(&once).map_err(|e| format!("{}: {e}", f.display()))?;
        assert_eq!(once, twice, "{}: formatting is not idempotent", f.display());
        let comments = |s: &str| {
            kinema::lang::syntax::comments::scan(s)
                .into_iter()
                .map(|c| c.text)
                .collect::<Vec<_>>()
        };
        assert_eq!(
            comments(&src),
            comments(&once),
            "{}: comments lost or reordered",
            f.display()
        );
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} scripts parsed");
    Ok(())
}

#[test]
fn canonical_layout() -> Result<(), Box<dyn std::error::Error>> {
    let src = "let a=1   // one\nlet b = -(a+2)*3\nskeleton s { root r at (0,1,0) { joint j : hinge( x ) limits( -1deg .. 2deg ) } }\n";
    let out = format_source(src)?;
    let want = "let a = 1 // one\nlet b = -(a + 2) * 3\n\nskeleton s {\n  root r at (0, 1, 0) {\n    joint j: hinge(x) limits(-1deg..2deg)\n  }\n}\n";
    assert_eq!(out, want);
    Ok(())
}

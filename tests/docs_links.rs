//! Every relative link in README.md and docs/ resolves: the file exists, and a `#anchor`
//! names a heading of it (GitHub's anchors: lower case, spaces to `-`, punctuation dropped).
//! Nothing points outside the repository.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The markdown files the project ships: README.md and docs/*.md.
fn documents() -> Vec<PathBuf> {
    let mut out = vec![root().join("README.md")];
    for e in std::fs::read_dir(root().join("docs")).unwrap().flatten() {
        if e.path().extension().is_some_and(|x| x == "md") {
            out.push(e.path());
        }
    }
    out.sort();
    out
}

/// Text outside fenced code blocks (links inside code are not links).
fn prose(text: &str) -> String {
    let mut out = String::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// Every `[text](target)` link's target.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("](") {
        let after = &rest[i + 2..];
        if let Some(end) = after.find(')') {
            out.push(after[..end].trim().to_string());
        }
        rest = after;
    }
    out
}

/// GitHub's anchor of a heading.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(file: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(file).unwrap_or_default();
    prose(&text)
        .lines()
        .filter_map(|l| l.strip_prefix('#'))
        .map(|l| anchor(l.trim_start_matches('#')))
        .collect()
}

#[test]
fn every_relative_link_resolves() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).unwrap();
        assert!(
            !text.contains("../shared") && !text.contains("design folder"),
            "{} points outside the repository",
            doc.display()
        );
        for link in links(&prose(&text)) {
            if link.contains("://") || link.starts_with("mailto:") {
                continue;
            }
            checked += 1;
            let (path, fragment) = match link.split_once('#') {
                Some((p, f)) => (p, Some(f)),
                None => (link.as_str(), None),
            };
            let target = if path.is_empty() {
                doc.clone()
            } else {
                doc.parent().unwrap().join(path)
            };
            if !target.exists() {
                broken.push(format!("{}: `{link}`: no such file", doc.display()));
                continue;
            }
            if let Some(f) = fragment
                && !anchors(&target).iter().any(|a| a == f)
            {
                broken.push(format!("{}: `{link}`: no heading `#{f}`", doc.display()));
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
    assert!(checked >= 10, "only {checked} links checked");
}

#[test]
fn the_docs_the_readme_promises_exist() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    for doc in [
        "docs/language.md",
        "docs/conventions.md",
        "docs/ik-cases.md",
    ] {
        assert!(root().join(doc).is_file(), "{doc}");
        assert!(readme.contains(&format!("]({doc}")), "README links {doc}");
    }
    assert!(readme.contains("cargo install --path ."));
    assert!(readme.contains("## First five minutes"));
}

#[test]
fn anchors_follow_github() {
    assert_eq!(anchor(" First five minutes"), "first-five-minutes");
    assert_eq!(anchor("Files: glTF 2.0 and BVH"), "files-gltf-20-and-bvh");
    assert_eq!(anchor("`import`"), "import");
}

//! The module paths a Rust file really names: every `crate::`, `super::` and `self::` path,
//! grouped (`use crate::{lang::ast, ik}`) or not, in `use` items or inline in expressions,
//! resolved against the file's own module (and the inline `mod NAME { .. }` blocks around
//! it) into absolute paths from the crate root. Comments, strings and character literals
//! are blanked first, so a path in a doc comment or a message is not a dependency.
//!
//! A token scanner, not a parser: it needs only identifiers, `::`, braces, commas, `*` and
//! `as`. That is enough for what a layering check needs, and small enough to test whole.

/// One path the file names, resolved from the crate root.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NamedPath {
    /// 1-based line of the path's first segment.
    pub line: usize,
    /// Absolute segments from the crate root (`["lang", "ast", "File"]`), or, for a path
    /// into another crate (`miette::Diagnostic`), that crate's name first with
    /// `external` set.
    pub segments: Vec<String>,
    /// True for a path that starts at another crate.
    pub external: bool,
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    PathSep,
    Open,
    Close,
    Comma,
    Star,
    Other(char),
}

/// Replaces comments, string literals and character literals by spaces (newlines kept, so
/// that line numbers stay right).
#[must_use]
pub fn blank_non_code(src: &str) -> String {
    let b: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let blank = |c: char| if c == '\n' { '\n' } else { ' ' };
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0usize;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
        } else if c == 'r' && (next == Some('"') || (next == Some('#') && raw_string_at(&b, i))) {
            // Raw string r"..", r#".."#: ends at a quote followed by as many hashes.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            j += 1; // the opening quote
            for _ in i..j {
                out.push(' ');
            }
            i = j;
            while i < b.len() {
                if b[i] == '"' && (1..=hashes).all(|h| b.get(i + h) == Some(&'#')) {
                    for _ in 0..=hashes {
                        out.push(' ');
                    }
                    i += hashes + 1;
                    break;
                }
                out.push(blank(b[i]));
                i += 1;
            }
        } else if c == '"' {
            out.push(' ');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c == '\'' && char_literal_len(&b, i).is_some() {
            let n = char_literal_len(&b, i).unwrap_or(1);
            for _ in 0..n {
                out.push(' ');
            }
            i += n;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn raw_string_at(b: &[char], i: usize) -> bool {
    let mut j = i + 1;
    while b.get(j) == Some(&'#') {
        j += 1;
    }
    b.get(j) == Some(&'"') && (i == 0 || !is_ident_char(b[i - 1]))
}

/// The length of a character literal starting at `i` (`'a'`, `'\n'`, `'\u{1F600}'`), or
/// `None` for a lifetime (`'a`).
fn char_literal_len(b: &[char], i: usize) -> Option<usize> {
    if b.get(i + 1) == Some(&'\\') {
        let mut j = i + 2;
        while j < b.len() && j < i + 12 {
            if b[j] == '\'' {
                return Some(j - i + 1);
            }
            j += 1;
        }
        None
    } else if b.get(i + 2) == Some(&'\'') {
        Some(3)
    } else {
        None
    }
}

fn is_ident_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

fn tokens(code: &str) -> Vec<(usize, Tok)> {
    let mut out = Vec::new();
    let mut line = 1;
    let chars: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c == ':' && chars.get(i + 1) == Some(&':') {
            out.push((line, Tok::PathSep));
            i += 2;
        } else if is_ident_char(c) || c == '$' {
            let start = i;
            i += 1;
            while i < chars.len() && is_ident_char(chars[i]) {
                i += 1;
            }
            let mut word: String = chars[start..i].iter().collect();
            if word == "r" && chars.get(i) == Some(&'#') {
                // A raw identifier r#name.
                i += 1;
                let s = i;
                while i < chars.len() && is_ident_char(chars[i]) {
                    i += 1;
                }
                word = chars[s..i].iter().collect();
            }
            out.push((line, Tok::Ident(word.trim_start_matches('$').to_owned())));
        } else {
            out.push((
                line,
                match c {
                    '{' => Tok::Open,
                    '}' => Tok::Close,
                    ',' => Tok::Comma,
                    '*' => Tok::Star,
                    o => Tok::Other(o),
                },
            ));
            i += 1;
        }
    }
    out
}

/// Paths of one use tree starting at `toks[*i]` (after a `::`): `a::b`, `{x, y::z}`, `*`,
/// `name as alias`; each is appended to `prefix`.
fn use_tree(
    toks: &[(usize, Tok)],
    i: &mut usize,
    prefix: &[String],
    out: &mut Vec<(usize, Vec<String>)>,
) {
    let mut path = prefix.to_vec();
    let mut line = toks.get(*i).map_or(0, |t| t.0);
    loop {
        match toks.get(*i).map(|t| &t.1) {
            Some(Tok::Ident(w)) if w != "as" => {
                path.push(w.clone());
                line = toks[*i].0;
                *i += 1;
                if matches!(toks.get(*i).map(|t| &t.1), Some(Tok::PathSep)) {
                    *i += 1;
                    continue;
                }
                out.push((line, path));
                return;
            }
            Some(Tok::Open) => {
                *i += 1;
                loop {
                    match toks.get(*i).map(|t| &t.1) {
                        Some(Tok::Close) => {
                            *i += 1;
                            break;
                        }
                        Some(Tok::Comma) => *i += 1,
                        None => return,
                        _ => {
                            let before = *i;
                            use_tree(toks, i, &path, out);
                            // Skip `as alias` and anything the tree did not take.
                            while let Some(t) = toks.get(*i) {
                                if matches!(t.1, Tok::Comma | Tok::Close) {
                                    break;
                                }
                                *i += 1;
                            }
                            if *i == before {
                                *i += 1;
                            }
                        }
                    }
                }
                return;
            }
            Some(Tok::Star) => {
                *i += 1;
                out.push((line, path));
                return;
            }
            _ => {
                out.push((line, path));
                return;
            }
        }
    }
}

/// Every path `file_text` names, resolved against `module` (the file's module path from the
/// crate root, e.g. `["ik", "problem"]` for `src/ik/problem.rs`). Paths into other crates
/// are reported for the crates in `crates` (with `external`).
#[must_use]
pub fn named_paths(file_text: &str, module: &[String], crates: &[&str]) -> Vec<NamedPath> {
    let code = blank_non_code(file_text);
    let toks = tokens(&code);
    let mut out = Vec::new();
    // Inline modules around the cursor: (name, brace depth at which it opened).
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    while i < toks.len() {
        let (line, tok) = (&toks[i].0, &toks[i].1);
        match tok {
            Tok::Open => {
                depth += 1;
                i += 1;
                continue;
            }
            Tok::Close => {
                depth = depth.saturating_sub(1);
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
                i += 1;
                continue;
            }
            _ => {}
        }
        let Tok::Ident(word) = tok else {
            i += 1;
            continue;
        };
        let after_sep = i > 0 && matches!(toks[i - 1].1, Tok::PathSep);
        let leading_sep = after_sep && (i < 2 || !matches!(toks[i - 2].1, Tok::Ident(_)));
        if word == "mod"
            && let (Some((_, Tok::Ident(name))), Some((_, Tok::Open))) =
                (toks.get(i + 1), toks.get(i + 2))
        {
            inline.push((name.clone(), depth));
            i += 2;
            continue;
        }
        if after_sep && !leading_sep {
            i += 1;
            continue;
        }
        let here: Vec<String> = module
            .iter()
            .cloned()
            .chain(inline.iter().map(|(n, _)| n.clone()))
            .collect();
        let after_use = i > 0 && matches!(&toks[i - 1].1, Tok::Ident(w) if w == "use");
        if after_use
            && crates.contains(&word.as_str())
            && !matches!(toks.get(i + 1).map(|t| &t.1), Some(Tok::PathSep))
        {
            // `use miette;` names the crate itself.
            out.push(NamedPath {
                line: *line,
                segments: vec![word.clone()],
                external: true,
            });
            i += 1;
            continue;
        }
        let starts_path = matches!(toks.get(i + 1).map(|t| &t.1), Some(Tok::PathSep));
        let is_root = matches!(word.as_str(), "crate" | "super" | "self");
        if is_root
            && matches!(toks.get(i + 1).map(|t| &t.1), Some(Tok::Ident(w)) if w == "as")
            && word == "crate"
        {
            // `use crate as k;` would let `k::lang` walk around every check.
            out.push(NamedPath {
                line: *line,
                segments: vec!["<crate alias>".to_owned()],
                external: false,
            });
            i += 1;
            continue;
        }
        if !starts_path {
            i += 1;
            continue;
        }
        let external = !is_root && (leading_sep || crates.contains(&word.as_str()));
        if !is_root && !external {
            i += 1;
            continue;
        }
        // Resolve the leading `crate`/`super`/`self` segments.
        let mut base: Vec<String> = if external {
            vec![word.clone()]
        } else {
            Vec::new()
        };
        let mut j = i;
        if !external {
            base = here.clone();
            loop {
                match toks.get(j).map(|t| &t.1) {
                    Some(Tok::Ident(w)) if w == "crate" => base.clear(),
                    Some(Tok::Ident(w)) if w == "super" => {
                        base.pop();
                    }
                    Some(Tok::Ident(w)) if w == "self" => {}
                    _ => break,
                }
                if !matches!(toks.get(j + 1).map(|t| &t.1), Some(Tok::PathSep)) {
                    break;
                }
                j += 2;
            }
        } else {
            j += 2;
        }
        let mut trees = Vec::new();
        use_tree(&toks, &mut j, &base, &mut trees);
        for (line, segments) in trees {
            out.push(NamedPath {
                line,
                segments,
                external,
            });
        }
        i = j.max(i + 1);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(src: &str, module: &[&str]) -> Vec<String> {
        let m: Vec<String> = module.iter().map(|s| (*s).to_owned()).collect();
        named_paths(src, &m, &["miette"])
            .into_iter()
            .map(|p| p.segments.join("::"))
            .collect()
    }

    #[test]
    fn groups_supers_and_inline_paths_resolve() {
        let src = "use crate::{lang::ast::File, ik};\nfn f() { super::super::repl::go(); }\n\
                   mod tests { use super::*; }\n// crate::lang::hidden\nlet s = \"crate::lang::x\";\n\
                   let d = miette::Report::msg(\"\");";
        assert_eq!(
            names(src, &["ik", "problem"]),
            [
                "lang::ast::File",
                "ik",
                "repl::go",
                "ik::problem",
                "miette::Report::msg"
            ]
        );
    }
}

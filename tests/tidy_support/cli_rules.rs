//! What a file of `src/cli/` may hold: clap argument types and the functions that map the
//! arguments to a library call, its messages and an exit code. Three rules, each one a
//! sign of logic that belongs in the library:
//!
//! 1. no path into the kinematics layers ([`KINEMATICS_LAYERS`], and glam): the command line
//!    computes nothing about skeletons, poses, rotations, IK or animation itself;
//! 2. no function longer than [`MAX_FN_LINES`] lines, from `fn` to its closing brace;
//! 3. no trait `impl`, and an inherent `impl` only for a type the same file declares: a
//!    command never gives a library type new behaviour.
//!
//! Comments and strings are blanked first ([`super::paths::blank_non_code`]), so a `fn` or a
//! path in a doc comment or a message is not code.

use super::paths::{blank_non_code, named_paths};

/// Layers the CLI must not name: the computation below the model.
pub const KINEMATICS_LAYERS: &[&str] = &[
    "math", "skeleton", "pose", "fk", "ik", "anim", "rigs", "retarget",
];

/// Crates of the same computation (vectors and quaternions).
pub const KINEMATICS_CRATES: &[&str] = &["glam"];

/// Paths into [`KINEMATICS_LAYERS`] that are settings, tables or one entry point, not
/// computation: the global `--max-frames` flag sets the frame budget where sampling checks
/// it; `ik-bench` parses its methods from the solvers' table and hands the file to the case
/// runner; `cleanup` reads its contact flags from the detector's one parameter table.
pub const ALLOWED_PATHS: &[&str] = &[
    "anim::set_max_joint_frames",
    "ik::Method",
    "ik::cases",
    "anim::CONTACT_PARAMS",
    "anim::ContactParams",
];

/// The longest function a command may have: the checks of its arguments, one library call
/// and a message per failure fit; a loop over data does not.
pub const MAX_FN_LINES: usize = 50;

/// Every rule broken in one file of module `module`, as `file:line: message`.
#[must_use]
pub fn cli_problems(file_name: &str, text: &str, module: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    for p in named_paths(text, module, KINEMATICS_CRATES) {
        let first = p.segments.first().map_or("", String::as_str);
        let joined = p.segments.join("::");
        let kinematics = if p.external {
            KINEMATICS_CRATES.contains(&first)
        } else {
            KINEMATICS_LAYERS.contains(&first)
        };
        if kinematics && !ALLOWED_PATHS.iter().any(|a| joined.starts_with(a)) {
            out.push(format!(
                "{file_name}:{}: the CLI computes with `{joined}`: move the logic into the library",
                p.line
            ));
        }
    }
    let code = blank_non_code(text);
    for (line, name, len) in functions(&code) {
        if len > MAX_FN_LINES {
            out.push(format!(
                "{file_name}:{line}: `fn {name}` is {len} lines (at most {MAX_FN_LINES} in the CLI)"
            ));
        }
    }
    for (line, problem) in impl_problems(&code) {
        out.push(format!("{file_name}:{line}: {problem}"));
    }
    out
}

/// The words of `code` with the byte offset of each: identifiers and single punctuation.
fn words(code: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in code.char_indices() {
        let ident = c.is_alphanumeric() || c == '_';
        match (ident, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((s, &code[s..i]));
                start = None;
            }
            _ => {}
        }
        if !ident && !c.is_whitespace() {
            out.push((i, &code[i..i + c.len_utf8()]));
        }
    }
    if let Some(s) = start {
        out.push((s, &code[s..]));
    }
    out
}

fn line_of(code: &str, offset: usize) -> usize {
    code[..offset].matches('\n').count() + 1
}

/// The index in `w` of the brace that closes the one at `open`.
fn closing(w: &[(usize, &str)], open: usize) -> Option<usize> {
    let mut depth = 0usize;
    for (k, (_, t)) in w.iter().enumerate().skip(open) {
        match *t {
            "{" => depth += 1,
            "}" => {
                depth -= 1;
                if depth == 0 {
                    return Some(k);
                }
            }
            _ => {}
        }
    }
    None
}

/// Every function with a body: its line, name and length in lines (`fn` to `}`). A `fn`
/// not followed by a name (a pointer type `fn(f64) -> f64`) and a declaration ending in `;`
/// (a trait's) have no body to measure.
#[must_use]
pub fn functions(code: &str) -> Vec<(usize, String, usize)> {
    let w = words(code);
    let mut out = Vec::new();
    for k in 0..w.len() {
        if w[k].1 != "fn" {
            continue;
        }
        let Some(&(_, name)) = w.get(k + 1) else {
            continue;
        };
        if !name.starts_with(|c: char| c.is_alphabetic() || c == '_') {
            continue;
        }
        let Some(open) = (k..w.len()).find(|&j| matches!(w[j].1, "{" | ";")) else {
            continue;
        };
        if w[open].1 == ";" {
            continue;
        }
        if let Some(close) = closing(&w, open) {
            let first = line_of(code, w[k].0);
            let last = line_of(code, w[close].0);
            out.push((first, name.to_string(), last - first + 1));
        }
    }
    out
}

/// Trait impls, and inherent impls of a type the file does not declare. An `impl` block
/// stands where an item starts (after `}`, `;`, `{`, an attribute's `]` or at the top);
/// `impl Trait` after `->`, `:` or `(` is a type.
fn impl_problems(code: &str) -> Vec<(usize, String)> {
    let w = words(code);
    let declared: Vec<&str> = w
        .windows(2)
        .filter(|p| matches!(p[0].1, "struct" | "enum"))
        .map(|p| p[1].1)
        .collect();
    let mut out = Vec::new();
    for k in 0..w.len() {
        let at_item = k == 0 || matches!(w[k - 1].1, "}" | ";" | "{" | "]" | "unsafe");
        if w[k].1 != "impl" || !at_item {
            continue;
        }
        let Some(open) = (k..w.len()).find(|&j| w[j].1 == "{") else {
            continue;
        };
        let line = line_of(code, w[k].0);
        let mut header = &w[k + 1..open];
        if header.first().is_some_and(|(_, t)| *t == "<") {
            let mut depth = 0i32;
            let end = header.iter().position(|(_, t)| {
                depth += match *t {
                    "<" => 1,
                    ">" => -1,
                    _ => 0,
                };
                depth == 0
            });
            header = &header[end.map_or(header.len(), |e| e + 1)..];
        }
        if header.iter().any(|(_, t)| *t == "for") {
            out.push((
                line,
                "a trait impl in the CLI: behaviour belongs in the library".to_string(),
            ));
            continue;
        }
        let ty = header
            .iter()
            .map(|(_, t)| *t)
            .take_while(|t| !matches!(*t, "<" | "where"))
            .filter(|t| t.starts_with(|c: char| c.is_alphabetic() || c == '_'))
            .last();
        if let Some(ty) = ty.filter(|t| !declared.contains(t)) {
            out.push((
                line,
                format!("`impl {ty}` adds behaviour to a type declared elsewhere"),
            ));
        }
    }
    out
}

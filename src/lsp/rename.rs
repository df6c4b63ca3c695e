//! Rename, with `prepareRename`: every occurrence of a symbol in the index (across the
//! files of the program) gets the new name. Refused: files, generated joints (their names
//! are written in a Rhai script), a new name that is not a name (a keyword, too long, not
//! an identifier) or that is taken in the symbol's namespace.

use std::collections::HashMap;

use lsp_server::ErrorCode;
use lsp_types::{PrepareRenameResponse, TextEdit, Url, WorkspaceEdit};

use crate::lang::index::{Occurrence, Symbol, SymbolKind};
use crate::lang::syntax::keywords::KEYWORDS;
use crate::lsp::analysis::Analysis;
use crate::lsp::navigate::location;
use crate::lsp::position::Encoding;

type Refusal = (ErrorCode, String);

fn refuse(msg: String) -> Refusal {
    (ErrorCode::RequestFailed, msg)
}

/// The symbol at `offset` when it can be renamed.
fn renamable(a: &Analysis, offset: usize) -> Result<(&Occurrence, &Symbol), Refusal> {
    let o = a
        .index
        .at(0, offset)
        .ok_or_else(|| refuse("there is no name here to rename".to_owned()))?;
    let s = &a.index.symbols[o.symbol];
    if s.kind == SymbolKind::File {
        return Err(refuse("a file name is not renamed here".to_owned()));
    }
    if s.def.is_none() {
        return Err(refuse(format!(
            "`{}` is made by a generator script: rename it there",
            s.name
        )));
    }
    // Every occurrence must spell the name (a generated skeleton's joints do not).
    for r in a.index.references(o.symbol) {
        let text = a.program.files.get(r.file).map(|f| f.inner());
        if text.and_then(|t| t.get(r.span.start..r.span.end)) != Some(s.name.as_str()) {
            return Err(refuse(format!(
                "`{}` is not written out everywhere",
                s.name
            )));
        }
    }
    Ok((o, s))
}

/// `prepareRename`: the name's range and text.
///
/// # Errors
/// `RequestFailed` when the name cannot be renamed.
pub fn prepare(
    a: &Analysis,
    offset: usize,
    enc: Encoding,
) -> Result<PrepareRenameResponse, Refusal> {
    let (o, s) = renamable(a, offset)?;
    Ok(PrepareRenameResponse::RangeWithPlaceholder {
        range: a.doc.lines.range(&a.doc.text, o.span, enc),
        placeholder: s.name.clone(),
    })
}

/// Why `name` cannot be a name, if it cannot.
fn bad_name(name: &str) -> Option<String> {
    let mut chars = name.chars();
    let starts = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    if !starts || !chars.all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Some(format!(
            "`{name}` is not a name: letters, digits and `_`, not starting with a digit"
        ));
    }
    if KEYWORDS.contains(&name) || name == "pi" {
        return Some(format!("`{name}` is a keyword"));
    }
    if name.len() > crate::lang::check::MAX_NAME_BYTES {
        return Some(format!(
            "`{name}` is longer than {} bytes",
            crate::lang::check::MAX_NAME_BYTES
        ));
    }
    None
}

/// True when `name` is taken in the namespace of `s`.
fn taken(a: &Analysis, s: &Symbol, name: &str) -> bool {
    let p = &a.program;
    match (s.kind, s.target) {
        (SymbolKind::Joint | SymbolKind::Effector, Some((sk, _))) => {
            p.skeletons.get(sk).is_some_and(|k| k.find(name).is_some())
        }
        (SymbolKind::Skeleton, _) => p.skeletons.iter().any(|k| k.name == name),
        // Poses and solves share a namespace.
        (SymbolKind::Pose | SymbolKind::Solve, _) => p.poses.iter().any(|d| d.name == name),
        (SymbolKind::Animation, _) => p.animations.iter().any(|d| d.name == name),
        (SymbolKind::Constant, _) => a.index.named(SymbolKind::Constant, name).next().is_some(),
        _ => false,
    }
}

/// The edits that rename the symbol at `offset` to `new_name`, in every file.
///
/// # Errors
/// `RequestFailed` when the symbol cannot be renamed or the name is refused.
pub fn rename(
    a: &Analysis,
    offset: usize,
    new_name: &str,
    enc: Encoding,
) -> Result<WorkspaceEdit, Refusal> {
    let (o, s) = renamable(a, offset)?;
    if let Some(why) = bad_name(new_name) {
        return Err(refuse(why));
    }
    if new_name != s.name && taken(a, s, new_name) {
        return Err(refuse(format!(
            "`{new_name}` is already declared where this {} is named",
            s.kind.word()
        )));
    }
    let mut changes: HashMap<Url, Vec<TextEdit>> = HashMap::new();
    for r in a.index.references(o.symbol) {
        if let Some(loc) = location(a, r.file, r.span, enc) {
            changes
                .entry(loc.uri)
                .or_default()
                .push(TextEdit::new(loc.range, new_name.to_owned()));
        }
    }
    Ok(WorkspaceEdit {
        changes: Some(changes),
        ..WorkspaceEdit::default()
    })
}

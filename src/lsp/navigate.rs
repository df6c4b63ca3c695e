//! Go to definition and find references, from the program's index of names: joints and
//! effectors (in the skeleton in scope), skeletons, poses, solves, animations, constants,
//! and the files of `import` and `generate`.

use std::path::Path;

use lsp_types::{Location, Position, Range};

use crate::lang::ast::Span;
use crate::lang::index::Symbol;
use crate::lsp::analysis::Analysis;
use crate::lsp::diagnostics::url_of;
use crate::lsp::position::Encoding;

/// The location of `span` in program file `file`.
#[must_use]
pub fn location(a: &Analysis, file: usize, span: Span, enc: Encoding) -> Option<Location> {
    let f = a.program.files.get(file)?;
    let uri = if file == 0 {
        a.doc.uri.clone()
    } else {
        url_of(Path::new(f.name()))?
    };
    let lines = a.lines.get(file)?;
    Some(Location::new(uri, lines.range(f.inner(), span, enc)))
}

/// Where `s` is defined.
#[must_use]
pub fn definition_of(a: &Analysis, s: &Symbol, enc: Encoding) -> Option<Location> {
    match s.def {
        Some(o) => location(a, o.file, o.span, enc),
        // A generator script: its first line.
        None => {
            let path = s.path.as_ref()?;
            let uri = url_of(&std::fs::canonicalize(path).unwrap_or_else(|_| path.clone()))?;
            Some(Location::new(
                uri,
                Range::new(Position::new(0, 0), Position::new(0, 0)),
            ))
        }
    }
}

/// The definition of the name at `offset` of the document.
#[must_use]
pub fn definition(a: &Analysis, offset: usize, enc: Encoding) -> Option<Location> {
    let o = a.index.at(0, offset)?;
    definition_of(a, &a.index.symbols[o.symbol], enc)
}

/// Every place the name at `offset` is written (its definition when asked).
#[must_use]
pub fn references(a: &Analysis, offset: usize, with_def: bool, enc: Encoding) -> Vec<Location> {
    let Some(o) = a.index.at(0, offset) else {
        return Vec::new();
    };
    a.index
        .references(o.symbol)
        .filter(|r| with_def || !r.is_def)
        .filter_map(|r| location(a, r.file, r.span, enc))
        .collect()
}

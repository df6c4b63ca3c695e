//! The names of a checked program: each definition (skeletons, joints, poses, solves,
//! animations, constants, imported and generator files) and every place that names it,
//! for an editor's go-to-definition, references, rename, hover and highlighting.
//!
//! Built from the syntax trees of the program's files and the checker's
//! [`Program`] (which resolved each skeleton's joints, generated ones included), never by
//! scanning text: a name is a reference where the grammar puts a name. Files that do not
//! parse contribute the items that recovery keeps ([`crate::lang::syntax::recover`]).

mod walk;

use std::path::PathBuf;

use crate::lang::ast::{Item, Span, Unit};
use crate::lang::check::program::{Origin, Program};

/// What a name stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SymbolKind {
    /// A `skeleton` (written or generated).
    Skeleton,
    /// A joint of a skeleton (the root included).
    Joint,
    /// An `effector` of a skeleton.
    Effector,
    /// A `pose`.
    Pose,
    /// A `solve` (a pose computed by IK).
    Solve,
    /// An `animation`.
    Animation,
    /// A `let` constant.
    Constant,
    /// A file named by `import` or `generate`.
    File,
}

impl SymbolKind {
    /// The word the language uses for it.
    #[must_use]
    pub const fn word(self) -> &'static str {
        match self {
            SymbolKind::Skeleton => "skeleton",
            SymbolKind::Joint => "joint",
            SymbolKind::Effector => "effector",
            SymbolKind::Pose => "pose",
            SymbolKind::Solve => "solve",
            SymbolKind::Animation => "animation",
            SymbolKind::Constant => "constant",
            SymbolKind::File => "file",
        }
    }
}

/// One definition.
#[derive(Clone, Debug, PartialEq)]
pub struct Symbol {
    /// What it is.
    pub kind: SymbolKind,
    /// Its name (for a file: the path as first written).
    pub name: String,
    /// Where it is defined (the name's span); `None` for a file outside the program
    /// (a generator script) or one that could not be read.
    pub def: Option<Origin>,
    /// For joints and effectors: `(skeleton, joint)` indices into [`Program::skeletons`];
    /// for skeletons, poses and animations: `(index, 0)` into the program's list.
    pub target: Option<(usize, usize)>,
    /// For files: the resolved path.
    pub path: Option<PathBuf>,
}

/// A place where a symbol's name is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Occurrence {
    /// Index into [`Index::symbols`].
    pub symbol: usize,
    /// Index into [`Program::files`].
    pub file: usize,
    /// The name's span (for a file: the string literal, quotes included).
    pub span: Span,
    /// True at the definition.
    pub is_def: bool,
}

/// A number literal with its unit, for hover.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NumberLit {
    /// Index into [`Program::files`].
    pub file: usize,
    /// Where it is written.
    pub span: Span,
    /// The number as written.
    pub value: f64,
    /// Its unit suffix.
    pub unit: Option<Unit>,
    /// The `fps` of the animation it stands in, for `f` (frames).
    pub fps: Option<f64>,
}

/// A joint type as written (`hinge(x)`), for inlay hints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct JointTypeAt {
    /// Index into [`Program::files`].
    pub file: usize,
    /// The type's span.
    pub span: Span,
    /// `(skeleton, joint)` indices into [`Program::skeletons`].
    pub joint: (usize, usize),
}

/// Every definition and reference of a program.
#[derive(Clone, Debug, Default)]
pub struct Index {
    /// The definitions.
    pub symbols: Vec<Symbol>,
    /// Every occurrence, definitions included, sorted by file then offset.
    pub occurrences: Vec<Occurrence>,
    /// Number literals with a unit or in a time or angle position, sorted like
    /// occurrences.
    pub numbers: Vec<NumberLit>,
    /// Joint types as written.
    pub joint_types: Vec<JointTypeAt>,
    /// Each file's top-level items, as parsed (or recovered), by file index.
    pub items: Vec<Vec<Item>>,
}

impl Index {
    /// Indexes `program` (its files are parsed again: the checker keeps no trees).
    #[must_use]
    pub fn build(program: &Program) -> Index {
        walk::build(program)
    }

    /// The occurrence whose span holds byte `offset` of `file` (its end included, so that
    /// a cursor just after a name finds it).
    #[must_use]
    pub fn at(&self, file: usize, offset: usize) -> Option<&Occurrence> {
        let from = self
            .occurrences
            .partition_point(|o| (o.file, o.span.end) < (file, offset));
        self.occurrences[from..]
            .iter()
            .take_while(|o| o.file == file && o.span.start <= offset)
            .find(|o| o.span.start <= offset && offset <= o.span.end)
    }

    /// The number literal at `offset` of `file`.
    #[must_use]
    pub fn number_at(&self, file: usize, offset: usize) -> Option<&NumberLit> {
        self.numbers
            .iter()
            .find(|n| n.file == file && n.span.start <= offset && offset <= n.span.end)
    }

    /// Every occurrence of `symbol`, the definition included, in file and source order.
    pub fn references(&self, symbol: usize) -> impl Iterator<Item = &Occurrence> {
        self.occurrences.iter().filter(move |o| o.symbol == symbol)
    }

    /// The occurrences in `file`, in source order.
    pub fn in_file(&self, file: usize) -> impl Iterator<Item = &Occurrence> {
        let from = self.occurrences.partition_point(|o| o.file < file);
        self.occurrences[from..]
            .iter()
            .take_while(move |o| o.file == file)
    }

    /// Symbols of `kind` named `name`.
    pub fn named<'a>(
        &'a self,
        kind: SymbolKind,
        name: &'a str,
    ) -> impl Iterator<Item = (usize, &'a Symbol)> + 'a {
        self.symbols
            .iter()
            .enumerate()
            .filter(move |(_, s)| s.kind == kind && s.name == name)
    }
}

#[cfg(test)]
mod tests;

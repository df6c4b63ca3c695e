//! The Kinema abstract syntax tree.
//!
//! Every node carries a byte-offset [`Span`] into the source it came from. The tree is
//! produced by [`crate::lang::syntax::pest`] (the pest parse tree never leaves that module) and
//! consumed by the checker, the formatter and the evaluator. Values are not evaluated here:
//! a number keeps its unit, a rotation keeps the form it was written in.
//!
//! # Invariants
//! - Expression trees are at most [`crate::lang::syntax::limits::MAX_EXPR_DEPTH`] deep and joint
//!   trees at most [`crate::lang::syntax::limits::MAX_BRACE_DEPTH`] deep (the parser enforces it).

pub use crate::lang::syntax::span::{Ident, Span};

/// One parsed `.kin` file.
#[derive(Clone, Debug, PartialEq)]
pub struct File {
    /// Top-level items in source order.
    pub items: Vec<Item>,
    /// The whole file.
    pub span: Span,
}

/// A top-level item.
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    /// `import "other.kin"`.
    Import(Import),
    /// `let NAME = EXPR`.
    Let(Let),
    /// `skeleton NAME { root ... }`.
    Skeleton(Box<Skeleton>),
    /// `skeleton NAME = generate "FILE.rhai" (name: value, ...)`.
    Generate(Generate),
    /// `pose NAME on SKELETON [from rest|from POSE] { ... }`.
    Pose(Pose),
    /// `solve NAME from POSE [on SKELETON] [using M(..)] { ik ... }`.
    Solve(Solve),
    /// `animation NAME on SKELETON { ... }`.
    Animation(Animation),
}

impl Item {
    /// The span of the whole item.
    #[must_use]
    pub fn span(&self) -> Span {
        match self {
            Item::Import(i) => i.span,
            Item::Let(i) => i.span,
            Item::Skeleton(i) => i.span,
            Item::Generate(i) => i.span,
            Item::Pose(i) => i.span,
            Item::Solve(i) => i.span,
            Item::Animation(i) => i.span,
        }
    }
}

/// `import "path"`: the path is relative to the importing file.
#[derive(Clone, Debug, PartialEq)]
pub struct Import {
    /// The path as written (without quotes).
    pub path: String,
    /// Span of the string literal.
    pub path_span: Span,
    /// Span of the item.
    pub span: Span,
}

/// `skeleton NAME = generate "FILE.rhai" (name: value, ...)`: a skeleton built by a
/// generator script, run while checking (its joints are needed to check what follows).
#[derive(Clone, Debug, PartialEq)]
pub struct Generate {
    /// The skeleton's name.
    pub name: Ident,
    /// The script's path as written, relative to this file.
    pub path: String,
    /// Span of the string literal.
    pub path_span: Span,
    /// Named arguments, passed to the script as variables.
    pub args: Vec<(Ident, Expr)>,
    /// Whether parentheses were written.
    pub has_parens: bool,
    /// Span of the item.
    pub span: Span,
}

/// `let NAME = EXPR`: a named constant, visible in the rest of the file and in importers.
#[derive(Clone, Debug, PartialEq)]
pub struct Let {
    /// The constant's name.
    pub name: Ident,
    /// Its value.
    pub value: Expr,
    /// Span of the item.
    pub span: Span,
}

mod expr;
mod items;

pub use expr::{AXIS_NAMES, Axis, BinOp, Expr, ExprKind, RotOrder, Unit};
pub use items::*;

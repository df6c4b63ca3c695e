//! The outline (document symbols: skeletons with their joint trees, poses, solves,
//! animations, constants, imports) and folding ranges (items and joint bodies), from the
//! document's syntax tree.

use lsp_types::{DocumentSymbol, FoldingRange, FoldingRangeKind, SymbolKind};

use crate::lang::ast::{Ident, Item, Joint, JointKind, Span};
use crate::lsp::analysis::Analysis;
use crate::lsp::position::Encoding;

/// Joint trees deeper than this are cut in the outline (a generated chain can be
/// 120,000 deep; no editor shows that as a tree).
const MAX_OUTLINE_DEPTH: usize = 64;

#[allow(deprecated)] // `DocumentSymbol::deprecated` must be written out.
fn symbol(
    a: &Analysis,
    name: &str,
    detail: Option<String>,
    kind: SymbolKind,
    span: Span,
    name_span: Span,
    enc: Encoding,
) -> DocumentSymbol {
    let text = &a.doc.text;
    DocumentSymbol {
        name: if name.is_empty() {
            "?".to_owned()
        } else {
            name.to_owned()
        },
        detail,
        kind,
        tags: None,
        deprecated: None,
        range: a.doc.lines.range(text, span, enc),
        selection_range: a.doc.lines.range(text, name_span, enc),
        children: None,
    }
}

fn joint_symbol(a: &Analysis, j: &Joint, depth: usize, enc: Encoding) -> DocumentSymbol {
    let (detail, kind) = match &j.kind {
        JointKind::Root => ("root".to_owned(), SymbolKind::CLASS),
        JointKind::Joint(t) => (t.kind.keyword().to_owned(), SymbolKind::FIELD),
        JointKind::Effector => ("effector".to_owned(), SymbolKind::CONSTANT),
    };
    let mut s = symbol(
        a,
        &j.name.name,
        Some(detail),
        kind,
        j.span,
        j.name.span,
        enc,
    );
    if depth < MAX_OUTLINE_DEPTH && !j.children.is_empty() {
        s.children = Some(
            j.children
                .iter()
                .map(|c| joint_symbol(a, c, depth + 1, enc))
                .collect(),
        );
    }
    s
}

/// An item's name and where the name is written.
fn named(id: &Ident) -> (&str, Span) {
    (&id.name, id.span)
}

/// What the outline shows of an item: its name (and where it is written), the detail line
/// and the symbol kind. One row per kind of item, so the outline reads as a table.
fn item_entry(it: &Item) -> ((&str, Span), String, SymbolKind) {
    use SymbolKind as K;
    match it {
        Item::Import(i) => ((&i.path, i.path_span), "import".into(), K::FILE),
        Item::Let(l) => (named(&l.name), "let".into(), K::CONSTANT),
        Item::Skeleton(s) => (named(&s.name), "skeleton".into(), K::STRUCT),
        Item::Generate(g) => {
            let detail = format!("skeleton = generate \"{}\"", g.path);
            (named(&g.name), detail, K::STRUCT)
        }
        Item::Pose(p) => (
            named(&p.name),
            format!("pose on {}", p.skeleton.name),
            K::VARIABLE,
        ),
        Item::Solve(s) => (
            named(&s.name),
            format!("solve from {}", s.from.name),
            K::FUNCTION,
        ),
        Item::Animation(an) => {
            let detail = match &an.source {
                Some(r) => format!(
                    "animation on {} = retarget \"{}\"",
                    an.skeleton.name, r.path
                ),
                None => format!("animation on {}", an.skeleton.name),
            };
            (named(&an.name), detail, K::EVENT)
        }
    }
}

/// The document's outline.
#[must_use]
pub fn symbols(a: &Analysis, enc: Encoding) -> Vec<DocumentSymbol> {
    let Some(items) = a.index.items.first() else {
        return Vec::new();
    };
    items
        .iter()
        .map(|it| {
            let ((name, name_span), detail, kind) = item_entry(it);
            let mut sym = symbol(a, name, Some(detail), kind, it.span(), name_span, enc);
            if let Item::Skeleton(s) = it {
                sym.children = Some(vec![joint_symbol(a, &s.root, 0, enc)]);
            }
            sym
        })
        .collect()
}

/// Folding ranges: each item and each joint with a body, over more than one line.
#[must_use]
pub fn folding(a: &Analysis, enc: Encoding) -> Vec<FoldingRange> {
    let mut spans: Vec<Span> = Vec::new();
    for it in a.index.items.first().into_iter().flatten() {
        spans.push(it.span());
        match it {
            Item::Skeleton(s) => {
                let mut stack = vec![&s.root];
                while let Some(j) = stack.pop() {
                    if j.has_body {
                        spans.push(j.span);
                    }
                    stack.extend(j.children.iter());
                }
            }
            Item::Animation(an) => {
                for st in &an.stmts {
                    if let crate::lang::ast::AnimStmt::Key(k) = st
                        && let crate::lang::ast::KeyValue::Partial(b) = &k.value
                    {
                        spans.push(b.span);
                    }
                }
            }
            _ => {}
        }
    }
    let text = &a.doc.text;
    let mut out: Vec<FoldingRange> = spans
        .into_iter()
        .filter_map(|s| {
            // An item's span runs on to the next item: fold what it writes.
            let written = text.get(s.start..s.end).map_or(0, |t| t.trim_end().len());
            let s = Span::new(s.start, s.start + written);
            let r = a.doc.lines.range(text, s, enc);
            (r.end.line > r.start.line).then_some(FoldingRange {
                start_line: r.start.line,
                start_character: None,
                end_line: r.end.line,
                end_character: None,
                kind: Some(FoldingRangeKind::Region),
                collapsed_text: None,
            })
        })
        .collect();
    out.sort_by_key(|f| (f.start_line, f.end_line));
    out
}

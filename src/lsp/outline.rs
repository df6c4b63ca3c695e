//! The outline (document symbols: skeletons with their joint trees, poses, solves,
//! animations, constants, imports) and folding ranges (items and joint bodies), from the
//! document's syntax tree.

use lsp_types::{DocumentSymbol, FoldingRange, FoldingRangeKind, SymbolKind};

use crate::lang::ast::{Item, Joint, JointKind, Span};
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

/// The document's outline.
#[must_use]
pub fn symbols(a: &Analysis, enc: Encoding) -> Vec<DocumentSymbol> {
    let Some(items) = a.index.items.first() else {
        return Vec::new();
    };
    items
        .iter()
        .map(|it| match it {
            Item::Import(i) => symbol(
                a,
                &i.path,
                Some("import".into()),
                SymbolKind::FILE,
                i.span,
                i.path_span,
                enc,
            ),
            Item::Let(l) => symbol(
                a,
                &l.name.name,
                Some("let".into()),
                SymbolKind::CONSTANT,
                l.span,
                l.name.span,
                enc,
            ),
            Item::Skeleton(s) => {
                let mut sym = symbol(
                    a,
                    &s.name.name,
                    Some("skeleton".into()),
                    SymbolKind::STRUCT,
                    s.span,
                    s.name.span,
                    enc,
                );
                sym.children = Some(vec![joint_symbol(a, &s.root, 0, enc)]);
                sym
            }
            Item::Generate(g) => symbol(
                a,
                &g.name.name,
                Some(format!("skeleton = generate \"{}\"", g.path)),
                SymbolKind::STRUCT,
                g.span,
                g.name.span,
                enc,
            ),
            Item::Pose(p) => symbol(
                a,
                &p.name.name,
                Some(format!("pose on {}", p.skeleton.name)),
                SymbolKind::VARIABLE,
                p.span,
                p.name.span,
                enc,
            ),
            Item::Solve(s) => symbol(
                a,
                &s.name.name,
                Some(format!("solve from {}", s.from.name)),
                SymbolKind::FUNCTION,
                s.span,
                s.name.span,
                enc,
            ),
            Item::Animation(an) => symbol(
                a,
                &an.name.name,
                Some(format!("animation on {}", an.skeleton.name)),
                SymbolKind::EVENT,
                an.span,
                an.name.span,
                enc,
            ),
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

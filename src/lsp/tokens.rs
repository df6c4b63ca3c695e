//! Semantic tokens (what each name is: skeleton, joint, effector, pose, solve,
//! animation, constant, file; and numbers), from the index, and inlay hints (a joint's
//! DOF and its first index in `q`, after its type).

use lsp_types::{
    InlayHint, InlayHintKind, InlayHintLabel, Range, SemanticToken, SemanticTokenModifier,
    SemanticTokenType, SemanticTokens,
};

use crate::lang::ast::Span;
use crate::lang::index::SymbolKind;
use crate::lsp::analysis::Analysis;
use crate::lsp::hover::q_starts;
use crate::lsp::position::Encoding;

/// The token types, in the legend's order.
pub const TYPES: [SemanticTokenType; 9] = [
    SemanticTokenType::CLASS,
    SemanticTokenType::PROPERTY,
    SemanticTokenType::ENUM_MEMBER,
    SemanticTokenType::VARIABLE,
    SemanticTokenType::FUNCTION,
    SemanticTokenType::EVENT,
    SemanticTokenType::PARAMETER,
    SemanticTokenType::STRING,
    SemanticTokenType::NUMBER,
];

/// The modifiers, in the legend's order (bit 0: the definition).
pub const MODIFIERS: [SemanticTokenModifier; 1] = [SemanticTokenModifier::DECLARATION];

const NUMBER: u32 = 8;

/// The legend index of a symbol kind.
#[must_use]
pub fn type_of(kind: SymbolKind) -> u32 {
    match kind {
        SymbolKind::Skeleton => 0,
        SymbolKind::Joint => 1,
        SymbolKind::Effector => 2,
        SymbolKind::Pose => 3,
        SymbolKind::Solve => 4,
        SymbolKind::Animation => 5,
        SymbolKind::Constant => 6,
        SymbolKind::File => 7,
    }
}

/// Every name and number of the document, encoded as the protocol's relative tokens.
#[must_use]
pub fn semantic(a: &Analysis, enc: Encoding) -> SemanticTokens {
    let mut raw: Vec<(Span, u32, u32)> = a
        .index
        .in_file(0)
        .map(|o| {
            let kind = a.index.symbols[o.symbol].kind;
            (o.span, type_of(kind), u32::from(o.is_def))
        })
        .collect();
    raw.extend(
        a.index
            .numbers
            .iter()
            .filter(|n| n.file == 0)
            .map(|n| (n.span, NUMBER, 0)),
    );
    raw.sort_by_key(|t| (t.0.start, t.0.end));
    raw.dedup_by_key(|t| t.0.start);
    let text = &a.doc.text;
    let mut data = Vec::with_capacity(raw.len());
    let (mut line, mut col) = (0, 0);
    for (span, ty, mods) in raw {
        let r = a.doc.lines.range(text, span, enc);
        if r.end.line != r.start.line || r.end.character <= r.start.character {
            continue; // Tokens are one line each.
        }
        let delta_line = r.start.line - line;
        let delta_start = if delta_line == 0 {
            r.start.character - col
        } else {
            r.start.character
        };
        data.push(SemanticToken {
            delta_line,
            delta_start,
            length: r.end.character - r.start.character,
            token_type: ty,
            token_modifiers_bitset: mods,
        });
        (line, col) = (r.start.line, r.start.character);
    }
    SemanticTokens {
        result_id: None,
        data,
    }
}

/// Inlay hints in `range`: `1 DOF, q[7]` after each joint's type.
#[must_use]
pub fn inlay_hints(a: &Analysis, range: Range, enc: Encoding) -> Vec<InlayHint> {
    let text = &a.doc.text;
    let span = a.doc.lines.span(text, range, enc);
    let mut starts: Vec<Option<Vec<usize>>> = vec![None; a.program.skeletons.len()];
    let mut out = Vec::new();
    for t in &a.index.joint_types {
        if t.file != 0 || t.span.end < span.start || t.span.end > span.end {
            continue;
        }
        let (s, j) = t.joint;
        let Some(skeleton) = a.program.skeletons.get(s) else {
            continue;
        };
        let q = starts[s].get_or_insert_with(|| q_starts(skeleton))[j];
        let dof = skeleton.joints[j].kind.dof();
        let label = if dof == 1 {
            format!("1 DOF, q[{q}]")
        } else {
            format!("{dof} DOF, q[{q}..{}]", q + dof)
        };
        out.push(InlayHint {
            position: a.doc.lines.position(text, t.span.end, enc),
            label: InlayHintLabel::String(label),
            kind: Some(InlayHintKind::TYPE),
            text_edits: None,
            tooltip: None,
            padding_left: Some(true),
            padding_right: Some(false),
            data: None,
        });
    }
    out
}

//! Requests, by method: parameters decoded, the document's analysis fetched, positions
//! converted, the feature's module asked, the answer encoded.

use std::sync::Arc;

use lsp_server::ErrorCode;
use lsp_types::{
    CodeActionParams, CompletionParams, DocumentFormattingParams, DocumentSymbolParams,
    FoldingRangeParams, GotoDefinitionParams, Hover, HoverContents, HoverParams, InlayHintParams,
    MarkupContent, MarkupKind, ReferenceParams, RenameParams, SemanticTokensParams,
    TextDocumentIdentifier, TextDocumentPositionParams, Url,
};
use serde::de::DeserializeOwned;
use serde_json::Value;

use crate::lsp::analysis::Analysis;
use crate::lsp::worker::{Answer, Worker};
use crate::lsp::{actions, format, outline, tokens};

fn parse<P: DeserializeOwned>(params: Value) -> Result<P, (ErrorCode, String)> {
    serde_json::from_value(params).map_err(|e| (ErrorCode::InvalidParams, e.to_string()))
}

fn ok(v: impl serde::Serialize) -> Answer {
    serde_json::to_value(v).map_err(|e| (ErrorCode::InternalError, e.to_string()))
}

/// The analysis of `uri` (an error when the document is not open).
fn analysis(w: &mut Worker, uri: &Url) -> Result<Arc<Analysis>, (ErrorCode, String)> {
    w.analysis(uri).ok_or_else(|| {
        (
            ErrorCode::InvalidParams,
            format!("{uri} is not open (send textDocument/didOpen first)"),
        )
    })
}

/// The analysis and the byte offset of a position.
fn at(
    w: &mut Worker,
    p: &TextDocumentPositionParams,
) -> Result<(Arc<Analysis>, usize), (ErrorCode, String)> {
    let a = analysis(w, &p.text_document.uri)?;
    let offset = a.doc.lines.offset(&a.doc.text, p.position, w.enc);
    Ok((a, offset))
}

/// Answers a request about a whole document: its parameters `P` decoded, then the
/// analysis of the document they name (every such request names it as `textDocument`), then
/// `answer` asked. Decoding `P` first keeps its error for parameters that are off.
fn whole<P: DeserializeOwned>(
    w: &mut Worker,
    params: Value,
    answer: impl FnOnce(&Analysis, P) -> Answer,
) -> Answer {
    let doc = params.get("textDocument").cloned().unwrap_or_default();
    let p: P = parse(params)?;
    let doc: TextDocumentIdentifier = parse(doc)?;
    answer(&*analysis(w, &doc.uri)?, p)
}

/// Answers `method`.
///
/// # Errors
/// `MethodNotFound` for a method the server does not know, `InvalidParams` for bad
/// parameters or a document that is not open.
// One arm per method (decode, ask the feature, encode): a flat table of methods.
pub fn dispatch(w: &mut Worker, method: &str, params: Value) -> Answer {
    use lsp_types::request::{
        CodeActionRequest, Completion, DocumentSymbolRequest, FoldingRangeRequest, Formatting,
        GotoDefinition, HoverRequest, InlayHintRequest, PrepareRenameRequest, References, Rename,
        Request as _, SemanticTokensFullRequest,
    };
    let enc = w.enc;
    match method {
        HoverRequest::METHOD => {
            let p: HoverParams = parse(params)?;
            let (a, offset) = at(w, &p.text_document_position_params)?;
            let h = crate::lsp::hover::hover(&a, offset).map(|(text, span)| Hover {
                contents: HoverContents::Markup(MarkupContent {
                    kind: MarkupKind::Markdown,
                    value: text,
                }),
                range: Some(a.doc.lines.range(&a.doc.text, span, enc)),
            });
            ok(h)
        }
        GotoDefinition::METHOD => {
            let p: GotoDefinitionParams = parse(params)?;
            let (a, offset) = at(w, &p.text_document_position_params)?;
            ok(crate::lsp::navigate::definition(&a, offset, enc))
        }
        References::METHOD => {
            let p: ReferenceParams = parse(params)?;
            let (a, offset) = at(w, &p.text_document_position)?;
            let with_def = p.context.include_declaration;
            ok(crate::lsp::navigate::references(&a, offset, with_def, enc))
        }
        PrepareRenameRequest::METHOD => {
            let p: TextDocumentPositionParams = parse(params)?;
            let (a, offset) = at(w, &p)?;
            crate::lsp::rename::prepare(&a, offset, enc).and_then(ok)
        }
        Rename::METHOD => {
            let p: RenameParams = parse(params)?;
            let (a, offset) = at(w, &p.text_document_position)?;
            crate::lsp::rename::rename(&a, offset, &p.new_name, enc).and_then(ok)
        }
        Completion::METHOD => {
            let p: CompletionParams = parse(params)?;
            let (a, offset) = at(w, &p.text_document_position)?;
            let doc = a.doc.clone();
            let items = crate::lsp::completion::complete(&a, &doc.text, offset, |s, e| {
                doc.lines
                    .range(&doc.text, crate::lang::ast::Span::new(s, e), enc)
            });
            ok(items)
        }
        DocumentSymbolRequest::METHOD => whole(w, params, |a, _: DocumentSymbolParams| {
            ok(outline::symbols(a, enc))
        }),
        FoldingRangeRequest::METHOD => whole(w, params, |a, _: FoldingRangeParams| {
            ok(outline::folding(a, enc))
        }),
        SemanticTokensFullRequest::METHOD => whole(w, params, |a, _: SemanticTokensParams| {
            ok(tokens::semantic(a, enc))
        }),
        InlayHintRequest::METHOD => whole(w, params, |a, p: InlayHintParams| {
            ok(tokens::inlay_hints(a, p.range, enc))
        }),
        Formatting::METHOD => whole(w, params, |a, _: DocumentFormattingParams| {
            ok(format::format(a, enc))
        }),
        CodeActionRequest::METHOD => whole(w, params, |a, p: CodeActionParams| {
            ok(actions::quick_fixes(a, p.range, enc))
        }),
        // Tests of the panic guard: answered only when KINEMA_LSP_DEBUG is set.
        "kinema/debugPanic" if std::env::var_os("KINEMA_LSP_DEBUG").is_some() => {
            panic!("kinema/debugPanic asked for a panic")
        }
        _ => Err((
            ErrorCode::MethodNotFound,
            format!("unknown method {method}"),
        )),
    }
}

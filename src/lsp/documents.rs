//! The open documents, as the editor holds them: text and version, kept up to date by
//! incremental changes (`TextDocumentSyncKind::INCREMENTAL`).

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use lsp_types::{TextDocumentContentChangeEvent, Url};

use crate::lsp::position::{Encoding, LineIndex};

/// One open document, immutable: a change makes a new one, so that the worker can hold a
/// snapshot while the protocol thread applies the next edit.
#[derive(Clone, Debug)]
pub struct Document {
    /// Its URI as the client sent it.
    pub uri: Url,
    /// The file it stands for (checked as that path, so imports resolve beside it).
    pub path: PathBuf,
    /// The editor's version.
    pub version: i32,
    /// The text.
    pub text: Arc<str>,
    /// Its line starts.
    pub lines: Arc<LineIndex>,
}

impl Document {
    /// A document opened with `text`.
    #[must_use]
    pub fn new(uri: Url, version: i32, text: String) -> Self {
        let path = path_of(&uri);
        let lines = Arc::new(LineIndex::new(&text));
        Self {
            uri,
            path,
            version,
            text: Arc::from(text),
            lines,
        }
    }

    /// This document after `changes` (applied in order, each against the text the one
    /// before left), at `version`.
    #[must_use]
    pub fn changed(
        &self,
        version: i32,
        changes: Vec<TextDocumentContentChangeEvent>,
        enc: Encoding,
    ) -> Self {
        let mut text = self.text.to_string();
        let mut lines = LineIndex::clone(&self.lines);
        for c in changes {
            match c.range {
                Some(range) => {
                    let span = lines.span(&text, range, enc);
                    text.replace_range(span.start..span.end, &c.text);
                }
                None => text = c.text,
            }
            lines = LineIndex::new(&text);
        }
        Self {
            uri: self.uri.clone(),
            path: self.path.clone(),
            version,
            text: Arc::from(text),
            lines: Arc::new(lines),
        }
    }
}

/// The path a URI names: a `file:` URI's path, otherwise the URI itself as a name (an
/// unsaved buffer), so that its imports resolve nowhere rather than somewhere odd.
#[must_use]
pub fn path_of(uri: &Url) -> PathBuf {
    uri.to_file_path()
        .map(|p| crate::lang::source::normalize(&p))
        .unwrap_or_else(|()| PathBuf::from(uri.as_str()))
}

/// The open documents by URI.
#[derive(Clone, Debug, Default)]
pub struct Documents {
    docs: HashMap<Url, Arc<Document>>,
}

impl Documents {
    /// Opens (or replaces) a document.
    pub fn open(&mut self, doc: Document) {
        self.docs.insert(doc.uri.clone(), Arc::new(doc));
    }

    /// Closes a document.
    pub fn close(&mut self, uri: &Url) {
        self.docs.remove(uri);
    }

    /// The document at `uri`.
    #[must_use]
    pub fn get(&self, uri: &Url) -> Option<Arc<Document>> {
        self.docs.get(uri).cloned()
    }

    /// Every open document.
    pub fn all(&self) -> impl Iterator<Item = &Arc<Document>> {
        self.docs.values()
    }

    /// The open document for `path`.
    #[must_use]
    pub fn by_path(&self, path: &std::path::Path) -> Option<Arc<Document>> {
        self.docs.values().find(|d| d.path == path).cloned()
    }
}

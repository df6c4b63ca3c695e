//! One document's analysis: the checked program (open documents read as the editor holds
//! them, everything else from disk), its diagnostics and its index of names; the
//! evaluated model (solves, baked animations) only when a hover asks for it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use crate::files::{OutsideScope, ReadScope};
use crate::lang::check::program::Program;
use crate::lang::index::Index;
use crate::lang::report::Diagnostics;
use crate::lang::source::{GenArg, Generated, Loader, MotionRead, ReadMotion};
use crate::lsp::documents::Document;
use crate::lsp::position::LineIndex;
use crate::model::Model;
use crate::script::ScriptLoader;

/// What the checker found in one document at one version.
pub struct Analysis {
    /// The document analysed.
    pub doc: Arc<Document>,
    /// The checked program; file 0 is the document.
    pub program: Program,
    /// Every diagnostic, of the document and of what it imports.
    pub diags: Diagnostics,
    /// Names, definitions and references.
    pub index: Index,
    /// Line starts of each program file (file 0: the document's).
    pub lines: Vec<Arc<LineIndex>>,
    model: OnceLock<Option<Model>>,
}

impl Analysis {
    /// Checks `doc`; `open` holds every open document's text by path.
    #[must_use]
    pub fn new(doc: Arc<Document>, open: &HashMap<PathBuf, Arc<str>>, base: &ScriptLoader) -> Self {
        let loader = Overlay { base, open };
        let (program, diags) = crate::lang::check::check_program(&doc.path, &doc.text, &loader);
        let index = Index::build(&program);
        let lines = program
            .files
            .iter()
            .enumerate()
            .map(|(i, f)| {
                if i == 0 {
                    doc.lines.clone()
                } else {
                    Arc::new(LineIndex::new(f.inner()))
                }
            })
            .collect();
        Self {
            doc,
            program,
            diags,
            index,
            lines,
            model: OnceLock::new(),
        }
    }

    /// The evaluated model (solves run, animations baked), when the program has no
    /// errors and evaluates; computed on the first call.
    pub fn model(&self) -> Option<&Model> {
        self.model
            .get_or_init(|| {
                if self.diags.has_errors() {
                    return None;
                }
                let backend = crate::lang::eval::backend::CoreBackend::default();
                crate::lang::eval::evaluate(&self.program, &backend).ok()
            })
            .as_ref()
    }

    /// True when the program reads the file at `path`.
    #[must_use]
    pub fn reads(&self, path: &Path) -> bool {
        self.program
            .files
            .iter()
            .skip(1)
            .any(|f| Path::new(f.name()) == path)
    }

    /// The index of the program file at `path`.
    #[must_use]
    pub fn file_of(&self, path: &Path) -> Option<usize> {
        self.program
            .files
            .iter()
            .position(|f| Path::new(f.name()) == path)
    }
}

/// Files as the editor holds them when open, else as the script loader reads them.
struct Overlay<'a> {
    base: &'a ScriptLoader,
    open: &'a HashMap<PathBuf, Arc<str>>,
}

impl Loader for Overlay<'_> {
    fn load(&self, path: &Path, scope: &ReadScope) -> std::io::Result<String> {
        if let Some(text) = self.open.get(path) {
            // The scope holds for open files too: an editor buffer is no way around it.
            if let Err(e) = scope.resolve(path)
                && OutsideScope::is(&e)
            {
                return Err(e);
            }
            return Ok(text.to_string());
        }
        self.base.load(path, scope)
    }

    fn read_motion(&self, path: &Path, read: &MotionRead, scope: &ReadScope) -> ReadMotion {
        self.base.read_motion(path, read, scope)
    }

    fn generate(&self, path: &Path, args: &[GenArg], scope: &ReadScope) -> Generated {
        self.base.generate(path, args, scope)
    }

    fn allowed_folders(&self) -> &[PathBuf] {
        self.base.allowed_folders()
    }
}

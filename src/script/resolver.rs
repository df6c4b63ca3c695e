//! Module imports confined to the script's [`ReadScope`].
//!
//! `import "legs" as legs;` loads `legs.rhai` next to the importing script. A path is
//! relative to the importing file (or absolute) and must resolve, symbolic links followed,
//! inside the scope: the folder of the script that started the run and below, plus the
//! folders allowed with `--allow-path` / `KINEMA_PATH`. Anything else, and every import of a
//! script run from a string, is refused with a `kinema::rhai_import` diagnostic before the
//! file is opened, so nothing of it is shown. Only regular files are read. Import cycles are
//! refused too. Every source read is remembered, so a diagnostic inside a module shows that
//! module.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use rhai::{Engine, EvalAltResult, Module, ModuleResolver, Position, Scope, Shared};

use super::ScriptErrorKind;
use super::api_error::ApiError;
use super::sink::lock;
use crate::files::{ALLOW_PATH_HELP, OutsideScope, ReadScope};

/// Source texts by source name (the main script's name, then each module's path relative
/// to the script folder).
pub(crate) type SharedSources = Arc<Mutex<HashMap<String, Arc<str>>>>;

/// The module files read, canonical, in the order of reading.
pub(crate) type ModuleFiles = Arc<Mutex<Vec<PathBuf>>>;

/// Where imports may come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ImportPolicy {
    /// No imports (scripts run from a string).
    Disabled,
    /// Files inside this folder only (the main script's folder).
    Folder(PathBuf),
    /// Modules relative to `folder` (the main script's), read inside `scope`.
    Scope {
        /// The main script's folder.
        folder: PathBuf,
        /// Where modules may be read.
        scope: ReadScope,
    },
}

/// The resolver Kinema installs on its engine.
pub(crate) struct FolderResolver {
    policy: ImportPolicy,
    /// The main script's canonical folder, when imports are allowed.
    root: Option<PathBuf>,
    /// Where modules may be read.
    scope: ReadScope,
    main_source: String,
    sources: SharedSources,
    files: ModuleFiles,
    loading: Mutex<Vec<PathBuf>>,
    loaded: Mutex<usize>,
    max_modules: usize,
}

fn refuse(message: String, help: &str, pos: Position) -> Box<EvalAltResult> {
    Box::new(EvalAltResult::ErrorRuntime(
        rhai::Dynamic::from(ApiError::new(ScriptErrorKind::Import, message, help)),
        pos,
    ))
}

impl FolderResolver {
    pub(crate) fn new(
        policy: ImportPolicy,
        main_source: String,
        (sources, files): (SharedSources, ModuleFiles),
        max_modules: usize,
    ) -> Self {
        let (root, scope) = match &policy {
            ImportPolicy::Folder(dir) => (dir.canonicalize().ok(), ReadScope::new([dir.clone()])),
            ImportPolicy::Scope { folder, scope } => (folder.canonicalize().ok(), scope.clone()),
            ImportPolicy::Disabled => (None, ReadScope::default()),
        };
        Self {
            policy,
            root,
            scope,
            main_source,
            sources,
            files,
            loading: Mutex::new(Vec::new()),
            loaded: Mutex::new(0),
            max_modules,
        }
    }

    fn file_for(
        &self,
        source: Option<&str>,
        path: &str,
        pos: Position,
    ) -> Result<(PathBuf, String), Box<EvalAltResult>> {
        let Some(root) = &self.root else {
            let msg = match &self.policy {
                ImportPolicy::Disabled => {
                    format!("cannot import `{path}`: imports are disabled for this script")
                }
                ImportPolicy::Folder(dir) | ImportPolicy::Scope { folder: dir, .. } => format!(
                    "cannot import `{path}`: the script folder `{}` cannot be read",
                    dir.display()
                ),
            };
            return Err(refuse(
                msg,
                "run the script from a file to import modules next to it",
                pos,
            ));
        };
        let rel = Path::new(path);
        if rel.as_os_str().is_empty() {
            return Err(refuse(
                "cannot import ``: the path is empty".to_owned(),
                "write a path relative to the script, e.g. `import \"legs\" as legs;`",
                pos,
            ));
        }
        // Modules resolve relative to the importing module's folder. A module's source
        // name is its path relative to the root, or its absolute path outside the root.
        let base = match source {
            Some(s) if s != self.main_source => {
                let module = Path::new(s);
                let file = if module.is_absolute() {
                    module.to_path_buf()
                } else {
                    root.join(module)
                };
                file.parent()
                    .map_or_else(|| root.clone(), Path::to_path_buf)
            }
            _ => root.clone(),
        };
        let mut full = base.join(rel);
        if full.extension().is_none() {
            full.set_extension("rhai");
        }
        let canonical = match self.scope.resolve(&full) {
            Ok(c) => c,
            Err(e) if OutsideScope::is(&e) => {
                return Err(refuse(
                    format!(
                        "cannot import `{path}`: it is outside the folders this script may read"
                    ),
                    ALLOW_PATH_HELP,
                    pos,
                ));
            }
            Err(_) => {
                return Err(Box::new(EvalAltResult::ErrorModuleNotFound(
                    path.to_string(),
                    pos,
                )));
            }
        };
        let name = match canonical.strip_prefix(root) {
            Ok(inside) => inside
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/"),
            Err(_) => canonical.display().to_string(),
        };
        Ok((canonical, name))
    }
}

impl ModuleResolver for FolderResolver {
    fn resolve(
        &self,
        engine: &Engine,
        source: Option<&str>,
        path: &str,
        pos: Position,
    ) -> Result<Shared<Module>, Box<EvalAltResult>> {
        let (file, name) = self.file_for(source, path, pos)?;
        {
            let mut n = lock(&self.loaded);
            if *n >= self.max_modules {
                return Err(Box::new(EvalAltResult::ErrorTooManyModules(pos)));
            }
            *n += 1;
        }
        if lock(&self.loading).contains(&file) {
            return Err(refuse(
                format!("import cycle: `{name}` imports itself, directly or through other modules"),
                "break the cycle by moving shared functions into a third module",
                pos,
            ));
        }
        let text: Arc<str> = match crate::files::read_source(&file) {
            Ok(t) => t.into(),
            Err(e) => {
                return Err(refuse(
                    format!("cannot read module `{name}`: {e}"),
                    "check the file's permissions and encoding (UTF-8)",
                    pos,
                ));
            }
        };
        lock(&self.sources).insert(name.clone(), Arc::clone(&text));
        lock(&self.files).push(file.clone());
        let mut ast = engine
            .compile(&*text)
            .map_err(|e| Box::new(EvalAltResult::ErrorInModule(name.clone(), e.into(), pos)))?;
        ast.set_source(name.as_str());
        lock(&self.loading).push(file.clone());
        let module = Module::eval_ast_as_new(Scope::new(), &ast, engine);
        lock(&self.loading).retain(|f| f != &file);
        let module =
            module.map_err(|e| Box::new(EvalAltResult::ErrorInModule(name.clone(), e, pos)))?;
        Ok(module.into())
    }
}

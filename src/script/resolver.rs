//! Module imports confined to the script's own folder.
//!
//! `import "legs" as legs;` loads `legs.rhai` next to the importing script. A path must be
//! relative, without `..`, and must resolve (symbolic links followed) inside the folder of
//! the script that started the run; anything else, and every import of a script run from a
//! string, is refused with a `kinema::rhai_import` diagnostic. Import cycles are refused too.
//! Every source read is remembered, so a diagnostic inside a module shows that module.

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};
use std::sync::{Arc, Mutex};

use rhai::{Engine, EvalAltResult, Module, ModuleResolver, Position, Scope, Shared};

use super::ScriptErrorKind;
use super::api_error::ApiError;
use super::sink::lock;

/// Source texts by source name (the main script's name, then each module's path relative
/// to the script folder).
pub(crate) type SharedSources = Arc<Mutex<HashMap<String, Arc<str>>>>;

/// Where imports may come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ImportPolicy {
    /// No imports (scripts run from a string).
    Disabled,
    /// Files inside this folder only (the main script's folder).
    Folder(PathBuf),
}

/// The resolver Kinema installs on its engine.
pub(crate) struct FolderResolver {
    policy: ImportPolicy,
    /// The canonical folder, when imports are allowed.
    root: Option<PathBuf>,
    main_source: String,
    sources: SharedSources,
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
        sources: SharedSources,
        max_modules: usize,
    ) -> Self {
        let root = match &policy {
            ImportPolicy::Folder(dir) => dir.canonicalize().ok(),
            ImportPolicy::Disabled => None,
        };
        Self {
            policy,
            root,
            main_source,
            sources,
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
                ImportPolicy::Folder(dir) => format!(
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
        if rel.as_os_str().is_empty()
            || !rel.components().all(|c| matches!(c, Component::Normal(_)))
        {
            return Err(refuse(
                format!(
                    "cannot import `{path}`: only relative paths inside the script's folder are allowed"
                ),
                "write a path relative to the script, without `..` or a leading `/`",
                pos,
            ));
        }
        // Modules resolve relative to the importing module's folder (source names of
        // modules are paths relative to the root).
        let base = match source {
            Some(s) if s != self.main_source => Path::new(s)
                .parent()
                .map_or_else(PathBuf::new, Path::to_path_buf),
            _ => PathBuf::new(),
        };
        let mut rel_file = base.join(rel);
        if rel_file.extension().is_none() {
            rel_file.set_extension("rhai");
        }
        let full = root.join(&rel_file);
        let Ok(canonical) = full.canonicalize() else {
            return Err(Box::new(EvalAltResult::ErrorModuleNotFound(
                path.to_string(),
                pos,
            )));
        };
        if !canonical.starts_with(root) {
            return Err(refuse(
                format!("cannot import `{path}`: it resolves outside the script's folder"),
                "keep imported modules inside the script's folder",
                pos,
            ));
        }
        let name = rel_file
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join("/");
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

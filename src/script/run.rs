//! [`Runner`]: compile and evaluate one script in a fresh sandboxed engine, on a thread with
//! a large stack, and hand back the model it built or one diagnostic.

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use rhai::{Dynamic, Scope};

use super::api_skeleton::SkeletonHandle;
use super::args::{ScriptArgs, check_name};
use super::engine::{self, SharedLog};
use super::map_error::{from_eval, from_parse};
use super::resolver::{FolderResolver, ImportPolicy, ModuleFiles, SharedSources};
use super::sink::{ModelSink, lock};
use super::{Limits, ScriptError, ScriptErrorKind};
use crate::files::{ALLOW_PATH_HELP, Inputs, OutsideScope, ReadScope};
use crate::model::{Model, SkeletonIndex};

/// Stack of the evaluation thread: deep (but limited) script recursion and nesting must be
/// a diagnostic, never a stack overflow.
const EVAL_STACK: usize = 64 << 20;

/// What a successful run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptOutput {
    /// Everything the script built and saved.
    pub model: Model,
    /// The skeleton the script's last expression evaluated to, if it was one.
    pub returned_skeleton: Option<SkeletonIndex>,
    /// Lines printed with `print` / `debug`.
    pub printed: Vec<String>,
    /// The module files `import` read (canonical paths), so a caller can protect them.
    pub modules: Vec<std::path::PathBuf>,
}

/// A callback that receives each line a script prints.
pub type EchoFn = Arc<dyn Fn(&str) + Send + Sync>;

/// How scripts run: the sandbox limits, and whether `print` also goes to stderr.
#[derive(Clone, Default)]
pub struct Runner {
    /// Sandbox limits.
    pub limits: Limits,
    /// Called with each printed line as it is printed (besides collecting it).
    pub echo: Option<EchoFn>,
}

impl std::fmt::Debug for Runner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Runner")
            .field("limits", &self.limits)
            .field("echo", &self.echo.is_some())
            .finish()
    }
}

impl Runner {
    /// A runner with default limits that echoes printed lines to stderr (what a command
    /// line tool wants).
    #[must_use]
    pub fn with_stderr_echo() -> Self {
        Self {
            limits: Limits::default(),
            echo: Some(Arc::new(|s: &str| eprintln!("{s}"))),
        }
    }

    /// Runs the script file at `path`; imports resolve inside its folder.
    ///
    /// # Errors
    /// `kinema::rhai_io` if the file cannot be read, else as [`run_source`](Self::run_source).
    pub fn run_file(&self, path: &Path, args: &ScriptArgs) -> Result<ScriptOutput, ScriptError> {
        self.run_file_in(path, args, &ReadScope::for_script(path, &[]), None)
    }

    /// Runs the script file at `path`, which must lie inside `scope`; its modules resolve
    /// relative to the importing file and must lie inside `scope` too. The script file is
    /// recorded in `inputs` when given.
    ///
    /// # Errors
    /// `kinema::rhai_io` if the file cannot be read or lies outside `scope`, else as
    /// [`run_source`](Self::run_source).
    pub fn run_file_in(
        &self,
        path: &Path,
        args: &ScriptArgs,
        scope: &ReadScope,
        inputs: Option<&Inputs>,
    ) -> Result<ScriptOutput, ScriptError> {
        let (text, id) = scope.read_source(path).map_err(|e| {
            let help = if OutsideScope::is(&e) {
                ALLOW_PATH_HELP
            } else {
                "check the path and that the file is UTF-8 text"
            };
            ScriptError::new(
                ScriptErrorKind::Io,
                format!("cannot read `{}`: {e}", path.display()),
            )
            .with_help(help)
        })?;
        if let Some(inputs) = inputs {
            inputs.record(id, path);
        }
        let folder = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        let out = self.run(
            path.display().to_string(),
            text,
            args,
            ImportPolicy::Scope {
                folder,
                scope: scope.clone(),
            },
        )?;
        if let Some(inputs) = inputs {
            for m in &out.modules {
                inputs.record_path(m);
            }
        }
        Ok(out)
    }

    /// Runs `source`, named `name` in diagnostics; `import` is disabled.
    ///
    /// # Errors
    /// A [`ScriptError`] for a bad argument name, a syntax error, a runtime or API error, or
    /// a sandbox limit, pointing at the script line.
    pub fn run_source(
        &self,
        name: &str,
        source: &str,
        args: &ScriptArgs,
    ) -> Result<ScriptOutput, ScriptError> {
        self.run(
            name.to_string(),
            source.to_string(),
            args,
            ImportPolicy::Disabled,
        )
    }

    /// Runs `source` with an explicit import policy.
    ///
    /// # Errors
    /// As [`run_source`](Self::run_source).
    pub fn run(
        &self,
        name: String,
        source: String,
        args: &ScriptArgs,
        imports: ImportPolicy,
    ) -> Result<ScriptOutput, ScriptError> {
        for (n, _) in args {
            check_name(n)?;
        }
        let runner = self.clone();
        let args = args.clone();
        let job = move || runner.run_here(name, source, args, imports);
        let spawned = std::thread::Builder::new()
            .name("kinema-rhai".into())
            .stack_size(EVAL_STACK)
            .spawn(job);
        match spawned {
            Ok(handle) => handle.join().unwrap_or_else(|_| {
                Err(ScriptError::new(
                    ScriptErrorKind::Runtime,
                    "internal error: the script thread panicked",
                )
                .with_help("please report this script as a bug"))
            }),
            Err(e) => Err(ScriptError::new(
                ScriptErrorKind::Runtime,
                format!("cannot start the script thread: {e}"),
            )),
        }
    }

    fn run_here(
        &self,
        name: String,
        source: String,
        args: ScriptArgs,
        imports: ImportPolicy,
    ) -> Result<ScriptOutput, ScriptError> {
        let deadline = Instant::now() + self.limits.time_limit;
        let text: Arc<str> = source.into();
        let sources: SharedSources = Arc::new(Mutex::new(HashMap::new()));
        lock(&sources).insert(name.clone(), Arc::clone(&text));
        let sink = ModelSink::new(self.limits.clone());
        let log: SharedLog = Arc::new(Mutex::new(Vec::new()));
        let modules: ModuleFiles = Arc::default();
        let resolver = FolderResolver::new(
            imports,
            name.clone(),
            (Arc::clone(&sources), Arc::clone(&modules)),
            self.limits.max_modules,
        );
        let args = Arc::new(args);
        let asked: engine::SharedAsked = Arc::new(Mutex::new(Vec::new()));
        let engine = engine::build(
            &self.limits,
            &sink,
            resolver,
            Arc::clone(&args),
            &asked,
            &log,
            self.echo.clone(),
            deadline,
        );
        let mut scope = Scope::new();
        for (n, v) in args.iter() {
            scope.push_constant_dynamic(n.clone(), v.to_dynamic());
        }
        let mut ast = engine
            .compile_with_scope(&scope, &*text)
            .map_err(|e| from_parse(&e, &name, Arc::clone(&text), &self.limits))?;
        ast.set_source(name.as_str());
        let result = engine.eval_ast_with_scope::<Dynamic>(&mut scope, &ast);
        drop(engine); // releases the closures' handles on the sink
        let value = result.map_err(|e| from_eval(&e, &name, &lock(&sources), &self.limits))?;
        unread_args(&args, &lock(&asked), &text)?;
        let returned_skeleton = value.try_cast::<SkeletonHandle>().map(|h| h.index);
        let model = std::mem::take(&mut lock(&sink).model);
        let printed = std::mem::take(&mut *lock(&log));
        let modules = std::mem::take(&mut *lock(&modules));
        Ok(ScriptOutput {
            model,
            returned_skeleton,
            printed,
            modules,
        })
    }
}

/// The names `source` asks for as `arg("NAME"` or `has_arg("NAME"` (whether or not that
/// line ran).
fn names_in_calls(source: &str) -> Vec<String> {
    let mut out = Vec::new();
    for call in ["arg(\"", "has_arg(\""] {
        let mut rest = source;
        while let Some(i) = rest.find(call) {
            let after = &rest[i + call.len()..];
            let preceded = rest[..i]
                .chars()
                .next_back()
                .is_some_and(|c| c.is_alphanumeric() || c == '_');
            if let Some(end) = after.find('"')
                && !preceded
            {
                out.push(after[..end].to_owned());
            }
            rest = after;
        }
    }
    out
}

/// True when `source` names `word` as an identifier (a given argument is also a constant
/// of that name, which a script may read directly).
fn reads_constant(source: &str, word: &str) -> bool {
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    source.match_indices(word).any(|(i, _)| {
        let before = source[..i].chars().next_back();
        let after = source[i + word.len()..].chars().next();
        !before.is_some_and(ident) && !after.is_some_and(ident) && before != Some('"')
    })
}

/// A `--arg` (or `generate (name: value)`) that the script never reads is an error naming
/// the arguments it does read, so that a typo is not silently replaced by a default.
fn unread_args(args: &ScriptArgs, asked: &[String], source: &str) -> Result<(), ScriptError> {
    let mut reads: Vec<String> = asked.to_vec();
    reads.extend(names_in_calls(source));
    reads.sort_unstable();
    reads.dedup();
    for (name, _) in args {
        if reads.iter().any(|r| r == name) || reads_constant(source, name) {
            continue;
        }
        let list = if reads.is_empty() {
            "it reads no arguments".to_owned()
        } else {
            format!("it reads: {}", reads.join(", "))
        };
        let help =
            crate::lang::suggest::did_you_mean_then(name, reads.iter().map(String::as_str), list);
        return Err(ScriptError::new(
            ScriptErrorKind::Arg,
            format!("the generator never reads the argument `{name}`"),
        )
        .with_help(help));
    }
    Ok(())
}

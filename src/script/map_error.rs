//! Rhai's errors -> [`ScriptError`] diagnostics.
//!
//! A runtime error arrives wrapped once per script-function call (`ErrorInFunctionCall`) and
//! per module (`ErrorInModule`); the innermost error is the diagnostic, labelled where it
//! happened, and each call site becomes a secondary label (same source) or a related
//! diagnostic (another file), so the reader sees both the failing line and how it was
//! reached.

use std::collections::HashMap;
use std::sync::Arc;

use rhai::{EvalAltResult, ParseError, ParseErrorType, Position};

use super::api_error::ApiError;
use super::{Limits, ScriptError, ScriptErrorKind};

/// The token `on_progress` terminates a run with when the time limit passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct TimeLimitHit;

/// A parse error of the source `name` with text `text`.
pub(crate) fn from_parse(
    err: &ParseError,
    name: &str,
    text: Arc<str>,
    limits: &Limits,
) -> ScriptError {
    parse_diagnostic(&err.0, err.1, name, Some(text), limits)
}

fn parse_diagnostic(
    ty: &ParseErrorType,
    pos: Position,
    name: &str,
    text: Option<Arc<str>>,
    limits: &Limits,
) -> ScriptError {
    let (kind, message, help, label) = match ty {
        ParseErrorType::ExprTooDeep => (
            ScriptErrorKind::Limit,
            format!(
                "expressions are nested too deeply (more than {} levels at the top level, {} in a function)",
                limits.max_expr_depth, limits.max_function_expr_depth
            ),
            "split the expression using `let` variables or functions".to_string(),
            "too deep here",
        ),
        ParseErrorType::LiteralTooLarge(what, max) => (
            ScriptErrorKind::Limit,
            format!("this {what} literal is larger than the limit of {max}"),
            "build large data in a loop, or raise the limit".to_string(),
            "too large",
        ),
        ParseErrorType::UnexpectedEOF => (
            ScriptErrorKind::Syntax,
            "the script ends in the middle of a statement".to_string(),
            "check for an unclosed `{`, `(` or `[`".to_string(),
            "the script ends here",
        ),
        ParseErrorType::MissingToken(token, _) => (
            ScriptErrorKind::Syntax,
            format!("syntax error: {ty}"),
            format!("add the missing `{token}`"),
            "expected here",
        ),
        other => (
            ScriptErrorKind::Syntax,
            format!("syntax error: {other}"),
            "see the Rhai book (rhai.rs/book) for the syntax; Kinema's functions are in docs/rhai.md"
                .to_string(),
            "here",
        ),
    };
    let mut e = ScriptError::new(kind, message).with_help(help);
    if let Some(text) = text {
        e = e.with_source(name, text);
        if let (Some(line), col) = (pos.line(), pos.position()) {
            e = e.at(line, col.unwrap_or(1), label);
        }
    }
    e
}

/// What an error says: kind, message, help, label.
type Described = (ScriptErrorKind, String, String, String);

/// What the innermost error says: a limit of the sandbox, a Kinema function's refusal, a
/// `throw`, a missing name, or Rhai's own message.
fn describe_leaf(err: &EvalAltResult, limits: &Limits) -> Described {
    use EvalAltResult as E;
    if let Some(limit) = describe_limit(err, limits) {
        return limit;
    }
    // Rhai's message without its " (line L, position C)" suffix: the label shows that.
    let plain = || {
        let text = err.to_string();
        match text.rfind(" (line ") {
            Some(i) if text.ends_with(')') => text[..i].to_string(),
            _ => text,
        }
    };
    match err {
        E::ErrorRuntime(d, _) => {
            if let Some(api) = d.clone().try_cast::<ApiError>() {
                let label = match api.kind {
                    ScriptErrorKind::Type => "wrong kind of value",
                    ScriptErrorKind::Limit => "the limit was hit here",
                    ScriptErrorKind::Import => "refused import",
                    _ => "rejected here",
                };
                return (api.kind, api.message, api.help.unwrap_or_default(), label.into());
            }
            (
                ScriptErrorKind::Runtime,
                format!("the script threw: {d}"),
                "a `throw` in the script ended the run".into(),
                "thrown here".into(),
            )
        }
        E::ErrorModuleNotFound(name, _) => (
            ScriptErrorKind::Import,
            format!("no module `{name}` next to the script"),
            "an import names a `.rhai` file relative to the importing script".into(),
            "not found".into(),
        ),
        E::ErrorVariableNotFound(name, _) => (
            ScriptErrorKind::Runtime,
            format!("there is no variable `{name}`"),
            format!(
                "declare it with `let {name} = ...;`, pass it with `--arg {name}=VALUE`, or read an optional input with `arg(\"{name}\", default)`; functions do not see the script's variables"
            ),
            "unknown variable".into(),
        ),
        E::ErrorFunctionNotFound(sig, _) => (
            ScriptErrorKind::Runtime,
            format!("there is no function `{sig}`"),
            "check the name and the types of the arguments; docs/rhai.md lists Kinema's functions (angles are deg(..)/rad(..), vectors vec3(..))".into(),
            "no such function".into(),
        ),
        E::ErrorParsing(..) => (
            ScriptErrorKind::Syntax,
            plain(),
            "see the Rhai book (rhai.rs/book) for the syntax".into(),
            "here".into(),
        ),
        _ => (
            ScriptErrorKind::Runtime,
            plain(),
            "see the Rhai book (rhai.rs/book) on runtime errors".into(),
            "here".into(),
        ),
    }
}

/// A sandbox limit the script hit, with the limit's value from `limits`; None for any
/// other error.
fn describe_limit(err: &EvalAltResult, limits: &Limits) -> Option<Described> {
    use EvalAltResult as E;
    let k = ScriptErrorKind::Limit;
    Some(match err {
        E::ErrorTooManyOperations(_) => (
            k,
            format!(
                "the script ran more than {} operations (an endless loop?)",
                limits.max_operations
            ),
            "check the loop's exit condition, or raise Limits::max_operations".into(),
            "still running here".into(),
        ),
        E::ErrorTerminated(..) => (
            k,
            format!(
                "the script ran longer than the time limit of {} s (an endless loop?)",
                limits.time_limit.as_secs_f64()
            ),
            "check the loop's exit condition, or raise Limits::time_limit".into(),
            "still running here".into(),
        ),
        E::ErrorStackOverflow(_) => (
            k,
            format!(
                "function calls are nested more than {} deep (endless recursion?)",
                limits.max_call_depth
            ),
            "check the recursion's base case, or use a loop".into(),
            "too deep here".into(),
        ),
        E::ErrorDataTooLarge(what, _) => {
            let (thing, max) = match what.as_str() {
                w if w.starts_with("Length of string") => {
                    ("a string", format!("{} bytes", limits.max_string_size))
                }
                w if w.starts_with("Size of object map") => (
                    "an object map",
                    format!("{} properties", limits.max_map_size),
                ),
                _ => ("an array", format!("{} elements", limits.max_array_size)),
            };
            (
                k,
                format!("{thing} grew over the limit of {max}"),
                "build smaller data, or raise the limit in Limits".into(),
                "too large here".into(),
            )
        }
        E::ErrorTooManyModules(_) => (
            k,
            format!(
                "the script imports more than {} modules",
                limits.max_modules
            ),
            "import fewer modules (every `import` counts, repeated ones too)".into(),
            "one import too many".into(),
        ),
        E::ErrorTooManyVariables(_) => (
            k,
            "the script declares too many variables".into(),
            "use arrays or maps for bulk data".into(),
            "here".into(),
        ),
        _ => return None,
    })
}

fn pos_of(p: Position) -> Option<(usize, usize)> {
    p.line().map(|l| (l, p.position().unwrap_or(1)))
}

/// A runtime error of a run whose main source is `main`, with every source text read.
pub(crate) fn from_eval(
    err: &EvalAltResult,
    main: &str,
    sources: &HashMap<String, Arc<str>>,
    limits: &Limits,
) -> ScriptError {
    // Unwrap call and module layers, remembering each call site.
    let mut frames: Vec<(String, Position, String)> = Vec::new();
    let mut source = main.to_string();
    let mut e = err;
    loop {
        match e {
            EvalAltResult::ErrorInFunctionCall(name, src, inner, pos) => {
                frames.push((source.clone(), *pos, format!("in this call to `{name}`")));
                if !src.is_empty() {
                    source.clone_from(src);
                }
                e = inner;
            }
            EvalAltResult::ErrorInModule(name, inner, pos) => {
                frames.push((source.clone(), *pos, format!("while importing `{name}`")));
                source.clone_from(name);
                e = inner;
            }
            _ => break,
        }
    }
    let text = sources.get(&source).cloned();
    if let (EvalAltResult::ErrorParsing(ty, pos), Some(_)) = (e, &text) {
        let mut d = parse_diagnostic(ty, *pos, &source, text.clone(), limits);
        d = add_frames(d, &source, &frames, sources);
        return d;
    }
    let (kind, message, help, label) = describe_leaf(e, limits);
    let mut d = ScriptError::new(kind, message).with_help(help);
    if let Some(text) = text {
        d = d.with_source(&source, text);
        // A native error without a position takes its innermost call site's.
        let at = pos_of(e.position()).or_else(|| {
            frames
                .iter()
                .rev()
                .find(|(s, ..)| *s == source)
                .and_then(|(_, p, _)| pos_of(*p))
        });
        if let Some((line, col)) = at {
            d = d.at(line, col, label);
        }
    }
    add_frames(d, &source, &frames, sources)
}

fn add_frames(
    mut d: ScriptError,
    source: &str,
    frames: &[(String, Position, String)],
    sources: &HashMap<String, Arc<str>>,
) -> ScriptError {
    // Innermost call first.
    for (src, pos, note) in frames.iter().rev() {
        let Some((line, col)) = pos_of(*pos) else {
            continue;
        };
        if src == source {
            d = d.with_secondary(line, col, note.clone());
        } else if let Some(text) = sources.get(src) {
            let kind = d.kind();
            d = d.with_related(
                ScriptError::new(kind, format!("called from `{src}`"))
                    .with_source(src.clone(), Arc::clone(text))
                    .at(line, col, note.clone()),
            );
        }
    }
    d
}

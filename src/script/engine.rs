//! The sandboxed Rhai [`Engine`] with Kinema's API registered.
//!
//! Sandbox (rhai book, "Safety and Protection"): every limit of [`Limits`] is set, `eval` is
//! disabled (code cannot be built from strings at run time), imports go through
//! [`FolderResolver`], `print`/`debug` are captured instead of written to stdout, and a
//! progress callback ends the run at the wall-clock deadline. Rhai's standard packages have
//! no file, network or process access.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use rhai::{Dynamic, Engine};

use super::api_error::{RhaiResult, api};
use super::args::{ScriptArg, ScriptArgs};
use super::map_error::TimeLimitHit;
use super::resolver::FolderResolver;
use super::sink::{SharedSink, lock};
use super::value::{describe, to_str};
use super::{
    Limits, api_anim, api_balance, api_ik, api_math, api_pose, api_skeleton, api_solve, rng,
};

/// Lines the script printed, in order (`print` as is, `debug` prefixed with `[debug]`).
pub(crate) type SharedLog = Arc<Mutex<Vec<String>>>;

/// How often (in operations) the progress callback looks at the clock.
const CLOCK_EVERY: u64 = 1024;

/// The argument names a run asked for with `arg` or `has_arg` (given or not).
pub(crate) type SharedAsked = Arc<Mutex<Vec<String>>>;

/// Builds the engine of one run.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build(
    limits: &Limits,
    sink: &SharedSink,
    resolver: FolderResolver,
    args: Arc<ScriptArgs>,
    asked: &SharedAsked,
    log: &SharedLog,
    echo: Option<super::run::EchoFn>,
    deadline: Instant,
) -> Engine {
    let mut engine = Engine::new();
    engine
        .set_max_operations(limits.max_operations)
        .set_max_call_levels(limits.max_call_depth)
        .set_max_expr_depths(limits.max_expr_depth, limits.max_function_expr_depth)
        .set_max_string_size(limits.max_string_size)
        .set_max_array_size(limits.max_array_size)
        .set_max_map_size(limits.max_map_size)
        .set_max_modules(limits.max_modules)
        .set_strict_variables(true)
        .set_module_resolver(resolver);
    engine.disable_symbol("eval");
    engine.on_progress(move |ops| {
        if ops % CLOCK_EVERY == 0 && Instant::now() >= deadline {
            Some(Dynamic::from(TimeLimitHit))
        } else {
            None
        }
    });
    let (l, e) = (Arc::clone(log), echo.clone());
    engine.on_print(move |s| {
        if let Some(f) = &e {
            f(s);
        }
        lock(&l).push(s.to_string());
    });
    let (l, e) = (Arc::clone(log), echo);
    engine.on_debug(move |s, _src, pos| {
        let line = match pos.line() {
            Some(n) => format!("[debug] line {n}: {s}"),
            None => format!("[debug] {s}"),
        };
        if let Some(f) = &e {
            f(&line);
        }
        lock(&l).push(line);
    });

    api_math::register(&mut engine);
    api_skeleton::register(&mut engine, sink);
    api_pose::register(&mut engine, sink);
    api_anim::register(&mut engine, sink, deadline);
    api_ik::register(&mut engine);
    api_balance::register(&mut engine);
    api_solve::register(&mut engine, deadline);
    rng::register(&mut engine);
    register_args(&mut engine, args, asked);
    engine
}

/// `arg(name, default)`, `arg(name)` and `has_arg(name)`; each records the name it asks
/// for in `asked`, so that a given argument nothing asked for is reported.
fn register_args(engine: &mut Engine, args: Arc<ScriptArgs>, asked: &SharedAsked) {
    let a = Arc::clone(&args);
    let seen = Arc::clone(asked);
    engine.register_fn(
        "arg",
        move |name: Dynamic, default: Dynamic| -> RhaiResult<Dynamic> {
            let name = to_str(&name, "the argument name")?;
            lock(&seen).push(name.clone());
            let Some((_, given)) = a.iter().rev().find(|(n, _)| *n == name) else {
                return Ok(default);
            };
            typed_arg(&name, given, &default)
        },
    );
    let a = Arc::clone(&args);
    let seen = Arc::clone(asked);
    engine.register_fn("arg", move |name: Dynamic| -> RhaiResult<Dynamic> {
        let name = to_str(&name, "the argument name")?;
        lock(&seen).push(name.clone());
        match a.iter().rev().find(|(n, _)| *n == name) {
            Some((_, v)) => Ok(v.to_dynamic()),
            None => api(
                format!("the script needs the argument `{name}`"),
                format!("pass it with --arg {name}=VALUE"),
            ),
        }
    });
    let seen = Arc::clone(asked);
    engine.register_fn("has_arg", move |name: &str| {
        lock(&seen).push(name.to_owned());
        args.iter().any(|(n, _)| n == name)
    });
}

/// The argument converted to the default's type: an int default takes an int, a float
/// default an int or a float, a bool or string default its own type, `()` anything.
fn typed_arg(name: &str, given: &ScriptArg, default: &Dynamic) -> RhaiResult<Dynamic> {
    let ok = match given {
        _ if default.is_unit() => Some(given.to_dynamic()),
        ScriptArg::Int(i) if default.is_int() => Some(Dynamic::from(*i)),
        #[allow(clippy::cast_precision_loss)]
        ScriptArg::Int(i) if default.is_float() => Some(Dynamic::from(*i as f64)),
        ScriptArg::Float(f) if default.is_float() => Some(Dynamic::from(*f)),
        ScriptArg::Bool(b) if default.is_bool() => Some(Dynamic::from(*b)),
        ScriptArg::Str(s) if default.is_string() => Some(Dynamic::from(s.clone())),
        _ => None,
    };
    ok.map_or_else(
        || {
            Err(super::api_error::ApiError::new(
                super::ScriptErrorKind::Arg,
                format!(
                    "--arg {name} is a {}, but the script expects {} (its default)",
                    given.type_name(),
                    describe(default)
                ),
                format!("pass a value of the default's type, e.g. --arg {name}=..."),
            )
            .into_rhai())
        },
        Ok,
    )
}

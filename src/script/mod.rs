//! Procedural rigs and motion in Rhai: a sandboxed [Rhai](https://rhai.rs) engine with
//! Kinema's types registered, so that "a centipede with N legs" or "40 random rigs" is a
//! program that builds the same [`Model`] a `.kin` file does.
//!
//! ```
//! use kinema::script;
//! let src = r#"
//!     let n = arg("n", 3);
//!     let b = skeleton("chain");
//!     let parent = b.root("base", vec3(0, 0, 0));
//!     for i in 0..n {
//!         parent = b.joint(`link_${i}`, parent, hinge("x").limit(deg(-90), deg(90)), vec3(0, 0.2, 0));
//!     }
//!     b.effector("tip", parent, vec3(0, 0.2, 0));
//!     b.build();
//! "#;
//! let model = script::run_source("chain.rhai", src, &vec![("n".into(), script::ScriptArg::Int(5))]).unwrap();
//! assert_eq!(model.skeletons[0].len(), 6);
//! ```
//!
//! # Module map
//! | file | idea |
//! | --- | --- |
//! | `run.rs` | [`Runner`]: compile + evaluate on a big-stack thread, collect the model |
//! | `engine.rs` | the sandboxed engine: limits, no `eval`, captured `print`, deadline, `arg()` |
//! | `limits.rs` | [`Limits`] of the sandbox |
//! | `load.rs` | [`load_file`]: a `.kin` script or a `.rhai` generator to a [`Model`] |
//! | `args.rs` | [`ScriptArg`]: typed `--arg name=value` inputs |
//! | `motion_file.rs` | a `.bvh`/`.glb`/`.gltf` read for `retarget`, confined like an import |
//! | `resolver.rs` | imports confined to the script's folder ([`ImportPolicy`]) |
//! | `error.rs` | [`ScriptError`]: the miette diagnostic, codes `kinema::rhai_*` |
//! | `map_error.rs` | Rhai's parse and runtime errors -> [`ScriptError`] |
//! | `api_error.rs` | [`ApiError`]: how Kinema's functions fail, at the call's position |
//! | `value.rs` | conversions from Rhai values; [`Angle`] |
//! | `api_math.rs` | `Vec3`, `Quat` `(w, x, y, z)`, `Angle` |
//! | `api_skeleton.rs` | joint specs, the skeleton builder, joints, skeletons |
//! | `api_pose.rs` | poses, FK queries, `save_pose` |
//! | `api_anim.rs` | baked animations, `save_animation` |
//! | `api_anim_balance.rs` | `a.balance(..)`: balance along time on a keyed animation |
//! | `api_ik.rs` | IK goals |
//! | `api_solve.rs` | `solve(pose, goals)` with the IK layer's solvers |
//! | `rng.rs` | the seeded generator `rng(seed)` |
//! | `sink.rs` | the model under construction and its budget |
//!
//! The Rhai-side API is documented in `docs/rhai.md`.

mod api_anim;
mod api_anim_balance;
mod api_balance;
mod api_error;
mod api_ik;
mod api_math;
mod api_pose;
mod api_skeleton;
mod api_solve;
mod args;
mod engine;
mod error;
mod limits;
mod load;
mod loader;
mod map_error;
mod motion_file;
mod resolver;
mod rng;
mod run;
mod sink;
mod value;

use std::path::Path;

pub use api_error::ApiError;
pub use args::{ScriptArg, ScriptArgs, check_name, parse_arg};
pub use error::{ScriptError, ScriptErrorKind, ScriptLocation};
pub use limits::Limits;
pub use load::{LoadError, Loaded, check_regular_file, from_lang, load_file};
pub use loader::ScriptLoader;
pub use resolver::ImportPolicy;
pub use run::{EchoFn, Runner, ScriptOutput};
pub use value::Angle;

use crate::model::{Model, SkeletonIndex};
use crate::skeleton::Skeleton;

/// Runs the Rhai script at `path` with named arguments and default [`Limits`]; printed lines
/// go to stderr. Imports resolve inside the script's folder.
///
/// # Errors
/// A [`ScriptError`] diagnostic (a `miette::Diagnostic`) pointing at the script line.
pub fn run_file(path: impl AsRef<Path>, args: &ScriptArgs) -> Result<Model, ScriptError> {
    Runner::with_stderr_echo()
        .run_file(path.as_ref(), args)
        .map(|o| o.model)
}

/// Runs Rhai `source`, called `name` in diagnostics, with default [`Limits`]; imports are
/// disabled; printed lines go to stderr.
///
/// # Errors
/// As [`run_file`].
pub fn run_source(name: &str, source: &str, args: &ScriptArgs) -> Result<Model, ScriptError> {
    Runner::with_stderr_echo()
        .run_source(name, source, args)
        .map(|o| o.model)
}

/// Runs a generator script and returns the one skeleton it builds: the skeleton its last
/// expression evaluates to, else its only skeleton. For `.kin`'s
/// `skeleton bugs = generate "centipede.rhai" (legs: 12)`.
///
/// # Errors
/// As [`run_file`], and `kinema::rhai_output` when the script builds no skeleton or several
/// without returning one.
pub fn generate_skeleton(
    path: impl AsRef<Path>,
    args: &ScriptArgs,
) -> Result<Skeleton, ScriptError> {
    let path = path.as_ref();
    let out = Runner::with_stderr_echo().run_file(path, args)?;
    pick_generated(out, &path.display().to_string()).map(|g| g.skeleton)
}

/// The one skeleton of a generator's output (as [`generate_skeleton`] picks it) with the
/// segment masses the script gave its joints.
pub(crate) fn pick_generated(
    mut out: ScriptOutput,
    name: &str,
) -> Result<crate::lang::source::GeneratedSkeleton, ScriptError> {
    let index = match (out.returned_skeleton, out.model.skeletons.len()) {
        (Some(i), _) => i.0,
        (None, 1) => 0,
        (None, n) => {
            return Err(ScriptError::new(
                ScriptErrorKind::Output,
                format!("`{name}` builds {n} skeletons; a generator must build one or return one"),
            )
            .with_help(
                "end the script with the skeleton to use, e.g. `b.build()` as its last expression",
            ));
        }
    };
    if index < out.model.skeletons.len() {
        let masses = out
            .model
            .masses_of(SkeletonIndex(index))
            .map(|m| m.segments.clone())
            .unwrap_or_default();
        Ok(crate::lang::source::GeneratedSkeleton {
            skeleton: out.model.skeletons.swap_remove(index),
            masses,
        })
    } else {
        Err(ScriptError::new(
            ScriptErrorKind::Output,
            format!("`{name}` returned a skeleton that is not in its model"),
        ))
    }
}

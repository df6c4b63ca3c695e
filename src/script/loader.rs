//! [`ScriptLoader`]: the language's file loader with Rhai generators, so that a `.kin`
//! file can say `skeleton bugs = generate "centipede.rhai" (legs: 12)`.

use std::path::Path;

use crate::lang::source::{GenArg, GenerateError, Loader};
use crate::lang::value::Dim;
use crate::skeleton::Skeleton;

use super::{ScriptArg, ScriptArgs, ScriptError};

/// Reads `.kin` files from disk and runs `generate` scripts in the Rhai sandbox (default
/// [`Limits`](super::Limits); printed lines go to stderr).
#[derive(Clone, Copy, Debug, Default)]
pub struct ScriptLoader;

impl Loader for ScriptLoader {
    fn load(&self, path: &Path) -> std::io::Result<String> {
        crate::files::read_source(path)
    }

    fn generate(&self, path: &Path, args: &[GenArg]) -> Result<Skeleton, GenerateError> {
        let args: ScriptArgs = args
            .iter()
            .map(|a| (a.name.clone(), script_arg(a)))
            .collect();
        super::generate_skeleton(path, &args).map_err(|e| generate_error(path, &e))
    }
}

/// A `.kin` number as a Rhai value: a bare whole number is an `int` (`legs: 12`), anything
/// else a `float` in SI units (`spacing: 20cm` is `0.2`, `bend: 30deg` is `0.5236`).
fn script_arg(a: &GenArg) -> ScriptArg {
    const EXACT: f64 = 9_007_199_254_740_992.0; // 2^53: every integer below is exact.
    if a.dim == Dim::Scalar && a.value.fract() == 0.0 && a.value.abs() < EXACT {
        // Whole and below 2^53, so the conversion is exact.
        #[allow(clippy::cast_possible_truncation)]
        ScriptArg::Int(a.value as i64)
    } else {
        ScriptArg::Float(a.value)
    }
}

/// The script's diagnostic in one line: `[code] file:line:col: message`.
fn generate_error(path: &Path, e: &ScriptError) -> GenerateError {
    let file = e
        .source_name()
        .map_or_else(|| path.display().to_string(), str::to_owned);
    let place = e.location().map_or_else(
        || file.clone(),
        |l| format!("{file}:{}:{}", l.line, l.column),
    );
    GenerateError {
        message: format!("[{}] {place}: {}", e.code_str(), e.message()),
        help: e.help_text().map(str::to_owned),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arg(value: f64, dim: Dim) -> ScriptArg {
        script_arg(&GenArg {
            name: "x".into(),
            value,
            dim,
        })
    }

    #[test]
    fn whole_bare_numbers_are_ints() {
        assert_eq!(arg(12.0, Dim::Scalar), ScriptArg::Int(12));
        assert_eq!(arg(-3.0, Dim::Scalar), ScriptArg::Int(-3));
        assert_eq!(arg(0.5, Dim::Scalar), ScriptArg::Float(0.5));
        assert_eq!(arg(2.0, Dim::Length), ScriptArg::Float(2.0));
        assert_eq!(arg(1e300, Dim::Scalar), ScriptArg::Float(1e300));
    }
}

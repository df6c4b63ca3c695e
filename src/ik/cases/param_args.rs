//! `kinema ik-bench --param [METHOD.]NAME=VALUE`: solver parameters read through the one
//! parameter table ([`crate::ik::params::METHODS`], [`MethodConfig::set`]) that scripts'
//! `using METHOD(..)`, the REPL and Rhai read, so that a parameter the bench accepts reaches
//! the solver and one it refuses is refused with the table's own message.
//!
//! - `METHOD.NAME=VALUE` sets `NAME` of that method only (its bench id, `jt`, or its name in
//!   the table, `transpose`); the method must be one of those run.
//! - `NAME=VALUE` sets `NAME` of every method run, and is refused unless every one of them
//!   has it: the same name means different things in different methods (`damping` of
//!   `dls` is a length ratio, of `ccd` a fraction of each turn), and a parameter that some
//!   methods ran without would be accepted and ignored.
//! - `max_iters` is refused: the iteration budget is the file's `success.max_iterations`,
//!   which the judge counts.
//! - Values are SI numbers (metres, radians) or a direction `(x, y, z)`; items are given in
//!   several `--param`s or comma-separated in one (a direction's commas stay inside its
//!   parentheses). A parameter may be set once per method.

use crate::ik::params::{ParamSpec, ParamUnit};
use crate::ik::{Method, MethodConfig, ParamValue};

/// One `--param` item, split: `(method, name, value)` as written.
struct Item<'a> {
    text: &'a str,
    method: Option<&'a str>,
    name: &'a str,
    value: &'a str,
}

/// The items of every `--param` argument: split at the commas outside parentheses, blanks
/// dropped.
fn items(args: &[String]) -> Vec<&str> {
    let mut out = Vec::new();
    for arg in args {
        let (mut depth, mut start) = (0usize, 0);
        for (i, c) in arg.char_indices() {
            match c {
                '(' => depth += 1,
                ')' => depth = depth.saturating_sub(1),
                ',' if depth == 0 => {
                    out.push(arg[start..i].trim());
                    start = i + 1;
                }
                _ => {}
            }
        }
        out.push(arg[start..].trim());
    }
    out.retain(|s| !s.is_empty());
    out
}

/// `text` as `[METHOD.]NAME=VALUE`.
fn split(text: &str) -> Result<Item<'_>, String> {
    let Some((key, value)) = text.split_once('=') else {
        return Err(format!(
            "--param `{text}`: expected NAME=VALUE or METHOD.NAME=VALUE (`max_step=0.1`, `dls.damping=0.05`)"
        ));
    };
    let (method, name) = match key.split_once('.') {
        Some((m, n)) => (Some(m.trim()), n.trim()),
        None => (None, key.trim()),
    };
    if name.is_empty() {
        return Err(format!("--param `{text}`: the parameter name is missing"));
    }
    Ok(Item {
        text,
        method,
        name,
        value: value.trim(),
    })
}

/// A value as written: a direction `(x, y, z)`, else a number. `None` when it is neither.
fn value_of(text: &str) -> Option<ParamValue> {
    match text.strip_prefix('(').and_then(|t| t.strip_suffix(')')) {
        Some(inner) => {
            let v: Vec<f64> = inner
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .ok()?;
            match v[..] {
                [x, y, z] => Some(ParamValue::Direction(glam::DVec3::new(x, y, z))),
                _ => None,
            }
        }
        None => text.parse::<f64>().ok().map(ParamValue::Number),
    }
}

/// How a message names `m`: its bench id, and its name in the table where that differs
/// (`` `jt` (`transpose`) ``).
fn label(m: Method) -> String {
    let table = m.spec().name;
    if table == m.name() {
        format!("`{table}`")
    } else {
        format!("`{}` (`{table}`)", m.name())
    }
}

fn names(methods: &[Method]) -> String {
    let v: Vec<&str> = methods.iter().map(|m| m.name()).collect();
    v.join(", ")
}

/// The methods `item` applies to, among `run`.
fn targets(item: &Item<'_>, run: &[Method]) -> Result<Vec<Method>, String> {
    let Some(m) = item.method else {
        if let Some(&without) = run.iter().find(|m| m.spec().param(item.name).is_none()) {
            let having: Vec<Method> = run
                .iter()
                .copied()
                .filter(|m| m.spec().param(item.name).is_some())
                .collect();
            let hint = match having.first() {
                Some(h) => format!(
                    "; run only methods that take it (--methods), or scope it: `{}.{}`",
                    h.name(),
                    item.text
                ),
                None => String::new(),
            };
            return Err(format!(
                "--param `{}`: {} has no parameter `{}` (it takes: {}); a parameter without \
                 `METHOD.` applies to every method run ({}){hint}",
                item.text,
                label(without),
                item.name,
                without.spec().param_list(),
                names(run)
            ));
        }
        return Ok(run.to_vec());
    };
    let Some(method) = Method::from_name(m) else {
        let all: Vec<Method> = Method::ALL.to_vec();
        return Err(format!(
            "--param `{}`: unknown method `{m}`; expected one of {}",
            item.text,
            names(&all)
        ));
    };
    if !run.contains(&method) {
        return Err(format!(
            "--param `{}`: {} is not among the methods run ({}); add it to --methods",
            item.text,
            label(method),
            names(run)
        ));
    }
    Ok(vec![method])
}

/// Sets `item` on `config`.
fn apply(config: &mut MethodConfig, item: &Item<'_>) -> Result<(), String> {
    let m = config.method;
    let spec = config.spec();
    let Some(param) = spec.param(item.name) else {
        // The table's message: the method and every parameter it takes.
        let why = config
            .set(item.name, ParamValue::Number(0.0))
            .err()
            .unwrap_or_default();
        return Err(format!("--param `{}`: {why}", item.text));
    };
    if param.name == "max_iters" {
        return Err(format!(
            "--param `{}`: `max_iters` of {} is the cases file's `success.max_iterations`, \
             which the judge counts; change it in the file",
            item.text,
            label(m)
        ));
    }
    if config.get(param.name).is_some() {
        return Err(format!(
            "--param `{}`: `{}` of {} is given twice",
            item.text,
            param.name,
            label(m)
        ));
    }
    let Some(value) = value_of(item.value) else {
        return Err(format!(
            "--param `{}`: `{}` of {} takes {}, found `{}`",
            item.text,
            param.name,
            label(m),
            expected(param),
            item.value
        ));
    };
    config.set(param.name, value).map_err(|why| {
        format!(
            "--param `{}`: {why} (for {}; `{}`: {}, default {})",
            item.text,
            label(m),
            param.name,
            param.range_text(),
            param.default
        )
    })
}

/// What a value of `param` looks like, for messages.
fn expected(param: &ParamSpec) -> String {
    match param.unit {
        ParamUnit::Direction => "a direction (x, y, z)".to_owned(),
        unit => format!("a number ({}) {}", unit.name(), param.range_text()),
    }
}

/// The configuration of each method of `run` (in that order) with the `--param` items of
/// `args` set.
///
/// # Errors
/// A message naming the item, the parameter and its method, and what is accepted: a
/// malformed item, an unknown method or one not run, a parameter the method does not have
/// (or, unscoped, some method run does not have), `max_iters`, a parameter given twice, a
/// value that is not a number or direction, out of its range, or in conflict with another.
pub fn method_configs(run: &[Method], args: &[String]) -> Result<Vec<MethodConfig>, String> {
    let mut configs: Vec<MethodConfig> = run.iter().map(|&m| MethodConfig::new(m)).collect();
    for text in items(args) {
        let item = split(text)?;
        let to = targets(&item, run)?;
        for c in configs.iter_mut().filter(|c| to.contains(&c.method)) {
            apply(c, &item)?;
        }
    }
    Ok(configs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn configs(run: &[Method], args: &[&str]) -> Result<Vec<MethodConfig>, String> {
        let args: Vec<String> = args.iter().map(|s| (*s).to_owned()).collect();
        method_configs(run, &args)
    }

    fn err(run: &[Method], args: &[&str]) -> String {
        configs(run, args).unwrap_err()
    }

    #[test]
    fn scoped_and_unscoped_items_reach_the_table() {
        let c = configs(
            &[Method::Dls, Method::Ccd],
            &["dls.max_step=0.1, ccd.damping=0.5", "tolerance=1e-6"],
        )
        .unwrap();
        assert_eq!(c[0].number("max_step"), Some(0.1));
        assert_eq!(c[0].tolerance(), Some(1e-6));
        assert_eq!(c[1].number("damping"), Some(0.5));
        assert_eq!(c[1].tolerance(), Some(1e-6));
        assert_eq!(c[0].to_source(), "dls(tolerance: 0.000001, max_step: 0.1)");
        // Bench ids and table names both scope; a direction keeps its commas.
        let c = configs(
            &[Method::JacobianTranspose, Method::TwoBone],
            &["transpose.max_step=0.05,two-bone.pole=(1, 0, 0),two_bone.weight=0.5"],
        )
        .unwrap();
        assert_eq!(c[0].number("max_step"), Some(0.05));
        assert_eq!(
            c[1].get("pole"),
            Some(ParamValue::Direction(glam::DVec3::X))
        );
        assert!(
            configs(&[Method::Dls], &[]).unwrap()[0]
                .values()
                .next()
                .is_none()
        );
    }

    #[test]
    fn every_refusal_names_the_parameter_and_its_method() {
        let run = [Method::Dls, Method::Ccd];
        let e = err(&run, &["max_step=0.1"]);
        assert!(e.contains("`ccd` has no parameter `max_step`"), "{e}");
        assert!(
            e.contains("it takes: max_iters, tolerance, damping, max_angle"),
            "{e}"
        );
        assert!(e.contains("`dls.max_step=0.1`"), "{e}");
        let e = err(&run, &["dls.nope=1"]);
        assert!(
            e.contains("`dls` has no parameter `nope`; it takes:"),
            "{e}"
        );
        let e = err(&run, &["dls.max_step=20"]);
        assert!(e.contains(
            "`max_step` must be a number (rad or reach lengths) > 0 and <= 10, found 20"
        ));
        assert!(e.contains("for `dls`"), "{e}");
        let e = err(&run, &["dls.damping=0.1,dls.bias=0.1"]);
        assert!(
            e.contains("`bias` and `damping` of `dls` cannot be given together"),
            "{e}"
        );
        let e = err(&run, &["dls.max_step=fast"]);
        assert!(
            e.contains("`max_step` of `dls` takes a number (rad or reach lengths)"),
            "{e}"
        );
        assert!(e.contains("found `fast`"), "{e}");
        let e = err(&run, &["jt.max_step=0.1"]);
        assert!(
            e.contains("`jt` (`transpose`) is not among the methods run"),
            "{e}"
        );
        let e = err(&run, &["magic.x=1"]);
        assert!(e.contains("unknown method `magic`"), "{e}");
        let e = err(&run, &["dls.max_iters=50"]);
        assert!(
            e.contains("`max_iters` of `dls` is the cases file's"),
            "{e}"
        );
        let e = err(&run, &["dls.max_step=0.1", "dls.max_step=0.2"]);
        assert!(e.contains("given twice"), "{e}");
        let e = err(&run, &["max_step"]);
        assert!(e.contains("expected NAME=VALUE"), "{e}");
        let e = err(&[Method::TwoBone], &["pole=1"]);
        assert!(e.contains("`pole` takes a direction (x, y, z)"), "{e}");
        let e = err(&[Method::TwoBone], &["pole=(1, 0)"]);
        assert!(
            e.contains("takes a direction (x, y, z), found `(1, 0)`"),
            "{e}"
        );
    }
}

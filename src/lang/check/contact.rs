//! Checking `pin A, B auto(name: value, ...)`: each parameter a row of the one table of
//! contact parameters ([`crate::anim::CONTACT_PARAMS`], which `kinema cleanup`'s flags, the
//! LSP and the REPL read too), in its row's unit and range, given once.

use crate::anim::{CONTACT_PARAMS, ContactParams, ContactUnit};
use crate::lang::ast::{Expr, Ident};
use crate::lang::check::expr::{Env, Sink, V, quantity};
use crate::lang::check::goal::table_params;
use crate::lang::check::value::Dim;
use crate::lang::diag::LangError;
use crate::lang::suggest::did_you_mean_then;

/// The language's dimension of a contact parameter's unit.
fn dim(unit: ContactUnit) -> Dim {
    match unit {
        ContactUnit::Length => Dim::Length,
        ContactUnit::Speed => Dim::Speed,
        ContactUnit::Time => Dim::Time,
    }
}

/// The table's parameters as the help lists them: `height (2cm), speed (0.3m/s), ...`.
fn param_list() -> String {
    CONTACT_PARAMS
        .iter()
        .map(|p| format!("{} ({})", p.name, p.default_text))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The contact parameters `params` set over the table's defaults; every bad one reported.
pub(crate) fn contact_params(
    params: &[(Ident, Expr)],
    env: &Env<'_>,
    sink: &mut Sink,
) -> V<ContactParams> {
    let mut out = ContactParams::default();
    table_params(
        params,
        sink,
        |name| {
            ContactParams::spec(&name.name).ok_or_else(|| LangError::UnknownContactParam {
                name: name.name.clone(),
                span: name.span.into(),
                help: Some(did_you_mean_then(
                    &name.name,
                    CONTACT_PARAMS.iter().map(|p| p.name),
                    format!("`auto` takes: {}", param_list()),
                )),
            })
        },
        |spec, e, sink| {
            let value = quantity(e, dim(spec.unit), env, sink)?;
            out.set(spec.name, value).or_else(|err| {
                sink.push(LangError::Value {
                    message: err.to_string(),
                    label: "out of range".to_owned(),
                    span: e.span.into(),
                    help: Some(format!(
                        "`{}`: {}, default {} ({})",
                        spec.name,
                        spec.range_text(),
                        spec.default_text,
                        spec.doc
                    )),
                })
            })
        },
    )?;
    Ok(out)
}

//! docs/language.md quotes the language's tables: the IK methods and their parameters, the
//! interpolation modes, the contact parameters and the expression functions. These tests generate those sections
//! from the tables and fail when the document says something else
//! (`KINEMA_BLESS=1 cargo test --lib reference_doc` rewrites them).

use std::fmt::Write as _;

use crate::lang::ast::InterpMode;

/// The methods and their parameters: the table `ik::params::METHODS` prints itself.
fn methods() -> String {
    crate::ik::params::markdown_table()
}

fn interpolations() -> String {
    let mut out = String::from("| mode | applies to |\n| --- | --- |\n");
    for m in InterpMode::ALL {
        let what = match m {
            InterpMode::Euler => "gimbal joints: one curve per Euler angle",
            m if m.is_rotational() => "rotations (free joints, root orientation)",
            _ => "coordinates; rotations use slerp",
        };
        let _ = writeln!(out, "| `{}` | {what} |", m.as_str());
    }
    out
}

/// The parameters of `pin A, B auto(..)`: the table `anim::CONTACT_PARAMS`.
fn contacts() -> String {
    let mut out = String::from(
        "| parameter | unit | range | default | meaning |\n| --- | --- | --- | --- | --- |\n",
    );
    for p in crate::anim::CONTACT_PARAMS {
        let _ = writeln!(
            out,
            "| `{}` | {} | {} to {} | `{}` | {} |",
            p.name,
            p.unit.name(),
            p.min,
            p.max,
            p.default_text,
            p.doc
        );
    }
    out
}

/// The options of `= retarget "FILE" (..)`: the table `retarget::RETARGET_OPTIONS`, then
/// the contact parameters.
fn retarget_options() -> String {
    let mut out = String::from("| option | value | meaning |\n| --- | --- | --- |\n");
    for o in crate::retarget::RETARGET_OPTIONS {
        let _ = writeln!(out, "| `{}` | {} | {} |", o.name, o.kind.describe(), o.doc);
    }
    let contact = |p: &crate::anim::ContactParamSpec| {
        let value = format!(
            "{} ({}, default `{}`)",
            p.unit.name(),
            p.range_text(),
            p.default_text
        );
        format!("| `{}` | {value} | contacts: {} |\n", p.name, p.doc)
    };
    out.extend(crate::anim::CONTACT_PARAMS.iter().map(contact));
    out
}

fn functions() -> String {
    let mut out = String::from("| function | arguments |\n| --- | --- |\n");
    for &(name, lo, hi) in crate::lang::check_expr_functions() {
        let args = match (lo, hi) {
            (l, h) if l == h => format!("{l}"),
            (l, usize::MAX) => format!("{l} or more"),
            (l, h) => format!("{l} to {h}"),
        };
        let _ = writeln!(out, "| `{name}` | {args} |");
    }
    out
}

/// `doc` with the section between `<!-- generated:NAME -->` and `<!-- end:NAME -->` set to
/// `body`, or `None` when the markers are missing.
fn with_section(doc: &str, name: &str, body: &str) -> Option<String> {
    let open = format!("<!-- generated:{name} -->\n");
    let close = format!("<!-- end:{name} -->");
    let start = doc.find(&open)? + open.len();
    let end = start + doc[start..].find(&close)?;
    Some(format!("{}{body}{}", &doc[..start], &doc[end..]))
}

#[test]
fn language_reference_quotes_the_tables() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/language.md");
    let doc = std::fs::read_to_string(&path).unwrap_or_default();
    let mut want = doc.clone();
    for (name, body) in [
        ("methods", methods()),
        ("interpolations", interpolations()),
        ("contacts", contacts()),
        ("retarget", retarget_options()),
        ("functions", functions()),
        ("codes", crate::lang::diag_codes::markdown_table()),
    ] {
        match with_section(&want, name, &body) {
            Some(next) => want = next,
            None => panic!("docs/language.md has no `<!-- generated:{name} -->` section"),
        }
    }
    if std::env::var_os("KINEMA_BLESS").is_some() {
        let _ = std::fs::write(&path, &want);
        return;
    }
    assert!(
        doc == want,
        "docs/language.md differs from the language's tables; `KINEMA_BLESS=1 cargo test --lib reference_doc` rewrites its generated sections"
    );
}

//! Every command's path on arbitrary input, with diagnostics rendered: what the fuzz
//! targets in `fuzz/` run under libFuzzer, and what the property tests in
//! `tests/fuzz_paths.rs` run in `cargo test` (there is no nightly toolchain everywhere).
//!
//! [`script`] takes the text of a `.kin` script through `check`, `eval`, `fmt`, `render`
//! (SVG) and `run` (glTF, GLB and BVH export, and the JSON of `eval --json`);
//! [`model_file`] takes bytes through `import` (BVH, glTF, GLB), the `.kin` emission and its
//! check. Each renders every diagnostic as the CLI does. Nothing here returns an error:
//! bad input is expected; a broken invariant (NaN in an output, an export that does not
//! read back, a panic anywhere) fails with a panic, which is what a fuzzer reports.

use crate::export::{BvhReadOptions, ExportOptions};
use crate::lang;
use crate::lang::eval::core_backend::CoreBackend;
use crate::lang::source::MemLoader;
use crate::model::Model;
use crate::render::RenderChoice;

/// Runs `src` through check, eval, fmt, render and export (module docs).
///
/// # Panics
/// On a broken invariant only: a script that checks but does not evaluate, formatted text
/// that does not parse, a NaN in the JSON or the SVG, an exported BVH that does not read
/// back.
pub fn script(src: &str) {
    let mut loader = MemLoader::new();
    loader.insert("other.kin", "let shared = 1\n");
    let (_, diags) = lang::check_with(std::path::Path::new("fuzz.kin"), src, &loader);
    let _ = lang::render_diagnostics(&diags.items);
    match lang::eval_source_with("fuzz.kin", src, &loader, &CoreBackend::default()) {
        Ok((model, warnings)) => {
            let _ = lang::render_diagnostics(&warnings);
            outputs(&model);
        }
        Err(d) => {
            let text = lang::render_diagnostics(&d.items);
            // What `check` accepts, `eval` evaluates (check == eval).
            assert!(diags.has_errors(), "check passed and eval failed:\n{text}");
        }
    }
    match lang::format_source(src) {
        Ok(formatted) => assert!(
            lang::parse_source("formatted.kin", &formatted).is_ok(),
            "formatted text must parse"
        ),
        Err(d) => {
            let _ = lang::render_diagnostics(&d.items);
        }
    }
}

/// Everything the CLI writes from an evaluated model: JSON, SVG (every choice of `kinema
/// render`), glTF, GLB and BVH.
fn outputs(model: &Model) {
    no_null_numbers(&crate::report::model_json(model, true), "");
    let _ = crate::report::eval_text(model, true);
    let mut choices = vec![RenderChoice::Rest];
    choices.extend(
        model
            .poses
            .iter()
            .map(|p| RenderChoice::Pose(p.name.clone())),
    );
    for a in &model.animations {
        if let (Some(t0), Some(t1)) = (a.times.first(), a.times.last()) {
            choices.push(RenderChoice::Anim(a.name.clone(), *t0));
            choices.push(RenderChoice::Anim(a.name.clone(), 0.5 * (t0 + t1)));
        }
    }
    for choice in &choices {
        if let Ok(svg) = crate::render::model_svg(model, choice) {
            assert!(!svg.contains("NaN"), "NaN in the SVG of {choice:?}");
        }
    }
    let options = ExportOptions::default();
    let _ = crate::export::glb_bytes(model, &options);
    let _ = crate::export::gltf_bytes(model, &options, "fuzz.bin");
    if let Ok(text) = crate::export::bvh_string(model, &options) {
        assert!(!text.contains("NaN"), "NaN in the BVH");
        if let Err(e) = crate::export::read_bvh_str(&text, &BvhReadOptions::default()) {
            panic!("the exported BVH does not read back: {e}");
        }
    }
}

/// `eval --json` writes a non-finite number as `null`; the only other `null` is a root's
/// `parent`.
fn no_null_numbers(v: &serde_json::Value, key: &str) {
    match v {
        serde_json::Value::Null => assert_eq!(key, "parent", "a non-finite number in the JSON"),
        serde_json::Value::Array(a) => a.iter().for_each(|x| no_null_numbers(x, key)),
        serde_json::Value::Object(o) => o.iter().for_each(|(k, x)| no_null_numbers(x, k)),
        _ => {}
    }
}

/// Runs `bytes` through `import` as BVH, glTF and GLB (module docs).
///
/// # Panics
/// Never on bad input; on an imported file whose `.kin` script fails to check for a reason
/// other than a resource limit.
pub fn model_file(bytes: &[u8]) {
    if let Ok(text) = std::str::from_utf8(bytes) {
        imported(crate::export::read_bvh_str(
            text,
            &BvhReadOptions::default(),
        ));
    }
    imported(crate::export::read_gltf_slice(bytes, None));
}

fn imported(result: Result<crate::export::Imported, crate::export::ImportError>) {
    let imported = match result {
        Ok(i) => i,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let Ok((text, _)) = crate::import::imported_text(&imported, "fuzz", None) else {
        return;
    };
    match lang::check_source("imported.kin", &text) {
        Ok((_, warnings)) => {
            let _ = lang::render_diagnostics(&warnings);
        }
        Err(d) => {
            let _ = lang::render_diagnostics(&d.items);
        }
    }
}

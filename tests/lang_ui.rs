//! UI tests: every `tests/ui/NAME.kin` is checked (and evaluated when it has no errors),
//! its diagnostics rendered without colour at 100 columns and compared with
//! `tests/ui/NAME.stderr`. Run with `KINEMA_BLESS=1` to rewrite the stored files.

use std::collections::BTreeSet;
use std::path::Path;

use kinema::lang;
use kinema::script::ScriptLoader;

/// Every diagnostic code the checker can report; each must appear in some UI test.
/// (`kinema::eval` is the evaluation's: the kinematics core refusing what it was handed,
/// which the checker refuses first, or a solve or a sampled frame past what the files hold,
/// which only evaluating finds: `tests/lang_eval.rs` and `tests/lang_check_agrees.rs`.)
const CODES: &[&str] = &[
    "kinema::syntax",
    "kinema::nesting",
    "kinema::unknown_joint",
    "kinema::unknown_skeleton",
    "kinema::unknown_pose",
    "kinema::unknown_constant",
    "kinema::unknown_function",
    "kinema::unknown_method",
    "kinema::unknown_param",
    "kinema::unknown_field",
    "kinema::arity",
    "kinema::unit_mismatch",
    "kinema::missing_unit",
    "kinema::type_mismatch",
    "kinema::duplicate_name",
    "kinema::duplicate_option",
    "kinema::time_order",
    "kinema::import_cycle",
    "kinema::import",
    "kinema::read",
    "kinema::limit",
    "kinema::gimbal_lock",
    "kinema::anim_range",
    "kinema::goal_overlap",
    "kinema::axis",
    "kinema::range",
    "kinema::value",
    "kinema::interpolation",
    "kinema::no_fps",
    "kinema::skeleton_mismatch",
    "kinema::solver_conflict",
    "kinema::name",
    "kinema::no_keys",
    "kinema::quat_norm",
    "kinema::unsupported",
    "kinema::generate",
    "kinema::retarget",
    "kinema::unknown_option",
    "kinema::frame_budget",
];

#[test]
fn ui_snapshots() -> Result<(), Box<dyn std::error::Error>> {
    let bless = std::env::var_os("KINEMA_BLESS").is_some_and(|v| v == "1");
    let dir = Path::new("tests/ui");
    let mut scripts: Vec<_> = std::fs::read_dir(dir)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "kin"))
        .collect();
    scripts.sort();
    assert!(
        scripts.len() >= 30,
        "at least 30 UI scripts, found {}",
        scripts.len()
    );
    let mut seen = BTreeSet::new();
    let mut failures = Vec::new();
    for script in &scripts {
        // Some UI scripts generate from `scripts/`, as with `--allow-path scripts`.
        let loader = ScriptLoader::with_allowed(vec!["scripts".into()]);
        // A script that is not UTF-8 goes through the file API, as `kinema check` reads it.
        let diags = match std::fs::read_to_string(script) {
            Ok(src) => lang::check_with(script, &src, &loader).1,
            Err(_) => match lang::check_file_with(script, &loader) {
                Err(diags) => diags,
                Ok((_, warnings)) => lang::Diagnostics { items: warnings },
            },
        };
        assert!(
            !diags.items.is_empty(),
            "{} reports nothing; a UI script must be broken",
            script.display()
        );
        seen.extend(diags.codes());
        let rendered = lang::render_diagnostics(&diags.items);
        let stored = script.with_extension("stderr");
        if bless {
            std::fs::write(&stored, &rendered)?;
            continue;
        }
        let expected = std::fs::read_to_string(&stored).unwrap_or_default();
        if expected != rendered {
            failures.push(format!("--- {}\n{rendered}", stored.display()));
        }
    }
    assert!(
        failures.is_empty(),
        "UI output differs (KINEMA_BLESS=1 rewrites):\n{}",
        failures.join("\n")
    );
    let missing: Vec<&&str> = CODES.iter().filter(|c| !seen.contains(**c)).collect();
    assert!(missing.is_empty(), "codes without a UI test: {missing:?}");
    Ok(())
}

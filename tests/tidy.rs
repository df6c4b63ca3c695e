//! Tidy checks (as rust-analyzer runs inside `cargo test`): the layers' dependencies point one
//! way. The core never uses the language, the REPL, Rhai, miette, pest or rustyline; the
//! exporters never use the language.
//!
//! The check reads the module paths each file really names (`tidy_support/paths.rs`: every
//! `crate::`, `super::` and `self::` path, grouped or not, in `use` items or inline), so a
//! grouped import, a `super::super::` or a path in an expression cannot walk around it; the
//! fixture `tidy_fixtures/evasions.rs` holds each evasion and must fail it.
//!
//! `src/cli/` holds argument handling only (`tidy_support/cli_rules.rs`: no kinematics, no
//! long functions, no behaviour for library types); `tidy_fixtures/cli_logic.rs` breaks each
//! rule and must fail it.

#[path = "tidy_support/cli_rules.rs"]
mod cli_rules;
#[path = "tidy_support/lengths.rs"]
mod lengths;
#[path = "tidy_support/paths.rs"]
mod paths;

use std::fs;
use std::path::{Path, PathBuf};

use paths::named_paths;

/// Layers from the bottom up; each may use only the layers before it.
const LAYERS: &[&str] = &[
    "plural", "files", "math", "skeleton", "pose", "fk", "ik", "anim", "rigs", "model", "report",
    "retarget", "lang", "export", "import", "render", "fuzz", "script", "motion", "batch", "lsp",
    "preview", "repl", "cli",
];

/// What a layer may use besides lower layers (sibling presentation layers sit side by side).
fn allowed_extra(layer: &str) -> &'static [&'static str] {
    match layer {
        // The REPL drives everything below the CLI.
        "repl" => &["export", "render", "script"],
        _ => &[],
    }
}

/// Crates the core (every layer up to `model`) must not use.
const CORE_FORBIDDEN_CRATES: &[&str] =
    &["miette", "rhai", "rustyline", "pest", "pest_derive", "clap"];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `src/` and its `.rs` files below `src/DIR` (`""`: all of them), sorted.
fn src_files(dir: &str) -> (PathBuf, Vec<PathBuf>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src.join(dir), &mut files);
    files.sort();
    (src, files)
}

/// The module path of a file under `src/` (`src/ik/problem.rs` -> `["ik", "problem"]`,
/// `src/ik/mod.rs` -> `["ik"]`).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap_or(file).with_extension("");
    let mut m: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if m.last()
        .is_some_and(|l| l == "mod" || l == "lib" || l == "main")
    {
        m.pop();
    }
    m
}

/// Every layering problem of one file of `layer`, as `file:line: message`.
fn problems_of(file_name: &str, text: &str, module: &[String], layer: &str) -> Vec<String> {
    let Some(i) = LAYERS.iter().position(|l| *l == layer) else {
        return Vec::new();
    };
    let higher: Vec<&str> = LAYERS[i + 1..]
        .iter()
        .copied()
        .filter(|h| !allowed_extra(layer).contains(h))
        .collect();
    let core = LAYERS
        .iter()
        .position(|l| *l == "model")
        .is_some_and(|m| i <= m);
    let mut out = Vec::new();
    for p in named_paths(text, module, CORE_FORBIDDEN_CRATES) {
        let first = p.segments.first().map_or("", String::as_str);
        if p.external {
            if core {
                out.push(format!(
                    "{file_name}:{}: core layer `{layer}` uses `{first}`",
                    p.line
                ));
            }
        } else if first == "<crate alias>" {
            out.push(format!(
                "{file_name}:{}: `crate as ..` hides which layer a path names",
                p.line
            ));
        } else if higher.contains(&first) {
            out.push(format!(
                "{file_name}:{}: layer `{layer}` uses higher layer `{first}` ({})",
                p.line,
                p.segments.join("::")
            ));
        }
    }
    out
}

/// The lines (1-based, sorted, once each) that `file:line: message` problems name.
fn flagged_lines(problems: &[String]) -> Vec<usize> {
    let mut flagged: Vec<usize> = problems
        .iter()
        .filter_map(|p| p.split(':').nth(1)?.parse().ok())
        .collect();
    flagged.sort_unstable();
    flagged.dedup();
    flagged
}

/// The lines (1-based) of a fixture that carry `marker`: the ones a check must flag.
fn marked_lines(text: &str, marker: &str) -> Vec<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.contains(marker))
        .map(|(n, _)| n + 1)
        .collect()
}

#[test]
fn layers_depend_only_downwards() {
    let (src, files) = src_files("");
    let mut problems = Vec::new();
    let mut checked = 0;
    for file in &files {
        let module = module_of(&src, file);
        let Some(layer) = module.first() else {
            continue;
        };
        let Ok(text) = fs::read_to_string(file) else {
            continue;
        };
        checked += 1;
        problems.extend(problems_of(
            &file.display().to_string(),
            &text,
            &module,
            layer,
        ));
    }
    assert!(checked > 100, "only {checked} files under src/ were read");
    assert!(
        problems.is_empty(),
        "layering violations:\n{}",
        problems.join("\n")
    );
}

/// Runs `check` on the fixture `tests/tidy_fixtures/NAME` and asserts that it flags exactly
/// the lines marked `marker` (at least `min` of them).
#[allow(clippy::expect_used)] // a test helper: a missing fixture fails the test
fn assert_flags_marked(name: &str, marker: &str, min: usize, check: fn(&str) -> Vec<String>) {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/tidy_fixtures")
        .join(name);
    let text = fs::read_to_string(&fixture).expect("the fixture is readable");
    let found = check(&text);
    let expected = marked_lines(&text, marker);
    assert!(expected.len() >= min, "{name} lost its cases");
    assert_eq!(
        flagged_lines(&found),
        expected,
        "problems found:\n{}",
        found.join("\n")
    );
}

/// The check itself: every evasion in the fixture is caught, on its own line, and nothing
/// else is.
#[test]
fn every_evasion_fails_the_check() {
    assert_flags_marked("evasions.rs", "// EVASION", 10, |text| {
        let module = vec!["ik".to_owned(), "evasions".to_owned()];
        problems_of("evasions.rs", text, &module, "ik")
    });
}

#[test]
fn cli_holds_argument_handling_only() {
    let (src, files) = src_files("cli");
    let mut problems = Vec::new();
    let mut checked = 0;
    for file in &files {
        let Ok(text) = fs::read_to_string(file) else {
            continue;
        };
        checked += 1;
        let module = module_of(&src, file);
        problems.extend(cli_rules::cli_problems(
            &file.display().to_string(),
            &text,
            &module,
        ));
    }
    assert!(checked >= 12, "only {checked} files of src/cli/ were read");
    assert!(
        problems.is_empty(),
        "src/cli/ holds more than argument handling:\n{}",
        problems.join("\n")
    );
}

/// The CLI rules themselves: each line of the fixture marked `// CLI-LOGIC` is flagged, and
/// nothing else is (a long function at its `fn` line).
#[test]
fn every_piece_of_logic_fails_the_cli_check() {
    assert_flags_marked("cli_logic.rs", "// CLI-LOGIC", 6, |text| {
        let module = vec!["cli".to_owned(), "cli_logic".to_owned()];
        cli_rules::cli_problems("cli_logic.rs", text, &module)
    });
}

/// No function of `src/` is over 120 lines, and each of 80 or more says why in a `// Long:`
/// comment (issue #16).
#[test]
fn every_long_function_is_cut_or_says_why() {
    let (src, files) = src_files("");
    let mut problems = Vec::new();
    for file in &files {
        let Ok(text) = fs::read_to_string(file) else {
            continue;
        };
        let name = file
            .strip_prefix(&src)
            .unwrap_or(file)
            .display()
            .to_string();
        problems.extend(lengths::length_problems(&name, &text));
    }
    assert!(
        files.len() >= 200,
        "only {} files of src/ were read",
        files.len()
    );
    assert!(
        problems.is_empty(),
        "{} long functions:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

/// The length rule itself, on functions written here: these are flagged (too long even
/// with a reason, long without one, a reason only in a string, a doc comment that only
/// names the marker), and none else (reasons above the
/// doc comment and attributes or atop the body, 79 lines).
#[test]
fn every_breach_of_the_length_rule_fails_it() {
    // `fn NAME` with `head` lines at the top of its body, filled to `lines` in all.
    let func = |above: &str, name: &str, head: &[&str], lines: usize| {
        let fill = (0..lines - 2 - head.len()).map(|i| format!("    let _v{i} = {i};\n"));
        let head: String = head.iter().map(|l| format!("    {l}\n")).collect();
        format!(
            "{above}fn {name}() {{\n{head}{}}}\n\n",
            fill.collect::<String>()
        )
    };
    let reason = "// Long: the steps in order.\n";
    let text = [
        func(reason, "too_long", &[], 121),
        func("/// No reason.\n", "long_without_reason", &[], 85),
        func(
            &format!("{reason}/// Doc.\n#[allow(dead_code)]\n"),
            "reason_above",
            &[],
            85,
        ),
        func("", "reason_inside", &[reason.trim_end()], 85),
        func("", "short_enough", &[], 79),
        func(
            "",
            "reason_in_a_string",
            &["let _s = \"// Long: not one\";"],
            85,
        ),
        func("/// Says `Long:` ... \n", "doc_only_names_it", &[], 85),
    ]
    .concat();
    let found = lengths::length_problems("t.rs", &text);
    let names: Vec<&str> = found
        .iter()
        .filter_map(|p| p.split("fn ").nth(1)?.split(' ').next())
        .collect();
    assert_eq!(
        names,
        [
            "too_long",
            "long_without_reason",
            "reason_in_a_string",
            "doc_only_names_it"
        ],
        "{found:#?}"
    );
}

/// Function lengths are measured from `fn` to its closing brace, braces in strings and
/// comments ignored.
#[test]
fn function_lengths_count_fn_to_brace() {
    let code = "fn a() {\n    let s = \"}\";\n}\n// fn b() {\nfn c(f: fn(u8) -> u8) -> u8 {\n    f(1)\n}\n";
    let found = cli_rules::functions(&paths::blank_non_code(code));
    assert_eq!(
        found,
        vec![(1, "a".to_string(), 3), (5, "c".to_string(), 3)]
    );
}

/// The crate docs' module map lists the layers in the order [`LAYERS`] holds them, so the
/// map a newcomer reads is the one this test enforces.
#[test]
#[allow(clippy::expect_used)] // a test: a missing lib.rs fails it
fn the_crate_docs_list_the_layers_in_order() {
    let lib = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs"))
        .expect("src/lib.rs is readable");
    let listed: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("//! - [`"))
        .filter_map(|l| l.split_once('`').map(|(name, _)| name))
        .collect();
    let in_order: Vec<&str> = LAYERS
        .iter()
        .copied()
        .filter(|l| listed.contains(l))
        .collect();
    assert!(
        listed.len() >= 20,
        "the module map lost its entries: {listed:?}"
    );
    assert_eq!(
        listed, in_order,
        "src/lib.rs's module map is not in layer order"
    );
}

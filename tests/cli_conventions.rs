//! The command line keeps the conventions of rustfmt, gofmt and friends (issue 15): `fmt
//! --write`, `-` for standard input, `run` without `-o` says nothing was written, `eval`
//! reads without `--json`, counts agree with their nouns, every `--help` has an example.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::Write as _;
use std::process::{Command, Stdio};

/// Runs `kinema ARGS` with `stdin`; (exit code, stdout, stderr).
fn kinema(args: &[&str], stdin: &str) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(args)
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    // A command that refuses its arguments exits without reading its input (`fmt --write
    // -`): the pipe is then closed, which is not the test's failure.
    match input.write_all(stdin.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        r => r.unwrap(),
    }
    drop(input);
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const ARM: &str = "skeleton arm {\n  root pelvis at (0, 1, 0) {\n    joint elbow: hinge(x) at (0, -0.3, 0) {\n      effector hand at (0, -0.25, 0)\n    }\n  }\n}\n\npose bent on arm from rest {\n  elbow = -45deg\n}\n";

#[test]
fn fmt_write_rewrites_and_check_says_how() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a.kin");
    let messy = ARM.replace("  ", "      ");
    std::fs::write(&file, &messy).unwrap();
    let name = file.to_str().unwrap();
    let (code, _, err) = kinema(&["fmt", "--check", name], "");
    assert_eq!(code, 1);
    assert!(
        err.contains(&format!("run `kinema fmt --write {name}`")),
        "{err}"
    );
    let (code, out, err) = kinema(&["fmt", "-w", name], "");
    assert_eq!(code, 0, "{err}");
    assert!(out.is_empty(), "{out}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), ARM);
    assert_eq!(kinema(&["fmt", "--check", name], "").0, 0);
    let (code, _, err) = kinema(&["fmt", "--write", "-"], ARM);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn a_dash_reads_the_script_from_stdin() {
    let (code, _, err) = kinema(&["check", "-"], ARM);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("<stdin>: ok"), "{err}");
    let (code, _, err) = kinema(&["check", "-"], "skeleton {");
    assert_eq!(code, 1);
    assert!(err.contains("<stdin>"), "{err}");
    let (code, out, err) = kinema(&["eval", "-", "--json"], ARM);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(json["poses"]["bent"].is_object(), "{out}");
    let (code, out, _) = kinema(&["fmt", "-"], &ARM.replace("  ", " "));
    assert_eq!((code, out.as_str()), (0, ARM));
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("a.glb");
    let (code, out, err) = kinema(&["run", "-", "-o", glb.to_str().unwrap()], ARM);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("wrote") && glb.exists(), "{out}");
}

#[test]
fn run_without_output_says_nothing_was_written() {
    let (code, out, err) = kinema(&["run", "scripts/arm.kin"], "");
    assert_eq!(code, 0);
    assert!(out.contains("skeleton arm"), "{out}");
    assert!(
        err.contains("nothing was written") && err.contains("-o"),
        "{err}"
    );
}

/// What the script makes cannot be written: an error in the input (exit 1), as the README
/// says, not a usage or I/O error (2); a name the flags give that the script lacks is the
/// usage error. (A model with nothing to write exited 2.)
#[test]
fn an_export_the_script_cannot_make_exits_1_and_a_bad_flag_2() {
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("out.glb");
    let glb = glb.to_str().unwrap();
    let (code, _, err) = kinema(&["run", "-", "-o", glb], "// no skeleton\n");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("no skeleton to export"), "{err}");
    let (code, _, err) = kinema(&["run", "-", "-o", glb, "--anim", "walk"], ARM);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no animation named `walk`"), "{err}");
    assert!(!std::path::Path::new(glb).exists());
}

#[test]
fn eval_without_json_is_a_readable_summary() {
    let (code, out, err) = kinema(&["eval", "-"], ARM);
    assert_eq!(code, 0, "{err}");
    assert!(!out.trim_start().starts_with('{'), "{out}");
    assert!(
        out.contains("skeleton arm: 2 joints, 1 effector, "),
        "{out}"
    );
    assert!(out.contains("pose bent:"), "{out}");
    assert!(out.contains("hand at ("), "{out}");
}

#[test]
fn counts_agree_with_their_nouns() {
    let (_, out, _) = kinema(&["run", "-"], ARM);
    assert!(
        out.contains("1 effector,") && !out.contains("1 effectors"),
        "{out}"
    );
    // Two-bone is analytic: one iteration.
    let solve = "skeleton leg {\n  root hip at (0, 1, 0) {\n    joint thigh: free at (0, 0, 0) {\n      joint knee: hinge(x) at (0, -0.45, 0) {\n        effector foot at (0, -0.45, 0)\n      }\n    }\n  }\n}\npose p on leg from rest {}\nsolve s from p {\n  ik foot -> (0, 0.3, 0.3) using two_bone\n}\n";
    let (code, out, err) = kinema(&["run", "-"], solve);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("1 iteration,") && !out.contains("1 iterations"),
        "{out}"
    );
}

#[test]
fn every_help_has_an_example() {
    let (code, top, _) = kinema(&["--help"], "");
    assert_eq!(code, 0);
    assert!(top.contains("Example: kinema "), "{top}");
    for sub in [
        "check", "eval", "fmt", "run", "import", "ik-bench", "repl", "render", "lsp",
    ] {
        let (code, out, err) = kinema(&[sub, "--help"], "");
        assert_eq!(code, 0, "{sub}: {err}");
        assert!(
            out.contains(&format!("Example: kinema {sub}")),
            "{sub}:\n{out}"
        );
    }
}

//! One table of file types (`kinema::files::FILE_TYPES`): every command treats `.kin` and
//! `.rhai` the same way or refuses with a message naming what it takes; a generator argument
//! nothing reads is an error naming the ones it does read.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

use kinema::script::{ScriptArg, run_source};

fn kinema(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run kinema");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn render_runs_a_generator_and_fmt_refuses_it_by_name() {
    let (code, svg, err) = kinema(&["render", "scripts/centipede.rhai"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        svg.starts_with("<svg") || svg.contains("<svg"),
        "{svg:.200}"
    );
    let (code, _, err) = kinema(&["fmt", "scripts/centipede.rhai"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("is a Rhai generator; `fmt` takes `.kin`"),
        "{err}"
    );
    assert!(!err.contains("syntax"), "{err}");
}

#[test]
fn every_script_command_names_what_it_takes() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("x.svg");
    std::fs::write(&svg, "<svg/>").unwrap();
    let svg = svg.to_string_lossy().into_owned();
    for cmd in ["check", "eval", "run", "fmt", "render"] {
        let (code, _, err) = kinema(&[cmd, &svg]);
        assert_eq!(code, Some(2), "{cmd}: {err}");
        assert!(err.contains("is an SVG drawing;"), "{cmd}: {err}");
        assert!(
            err.contains(&format!("`{cmd}` takes `.kin`")),
            "{cmd}: {err}"
        );
    }
}

#[test]
fn an_argument_nothing_reads_is_an_error_with_a_suggestion() {
    let (code, _, err) = kinema(&["run", "scripts/centipede.rhai", "--arg", "lgs=8"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("never reads the argument `lgs`"), "{err}");
    assert!(err.contains("did you mean `legs`?"), "{err}");
    assert!(
        err.contains("it reads: foot, legs, name, segment, shin, thigh"),
        "{err}"
    );
    let (code, _, err) = kinema(&["run", "scripts/centipede.rhai", "--arg", "legs=8"]);
    assert_eq!(code, Some(0), "{err}");

    let src = "let b = skeleton(\"s\"); b.root(\"r\", vec3(0, n, 0)); b.build()";
    let args = vec![("n".to_string(), ScriptArg::Int(2))];
    assert!(
        run_source("const.rhai", src, &args).is_ok(),
        "read as a constant"
    );
    let args = vec![
        ("n".to_string(), ScriptArg::Int(2)),
        ("m".to_string(), ScriptArg::Int(2)),
    ];
    let e = run_source("const.rhai", src, &args).expect_err("m is never read");
    assert!(format!("{e:?}").contains("`m`"), "{e:?}");

    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/centipede.rhai"),
        dir.path().join("centipede.rhai"),
    )
    .unwrap();
    let kin = dir.path().join("gen.kin");
    std::fs::write(&kin, "skeleton c = generate \"centipede.rhai\" (lgs: 8)\n").unwrap();
    let (code, _, err) = kinema(&["check", &kin.to_string_lossy()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("did you mean `legs`?"), "{err}");
}

//! Writers: every output is atomic (exclusive random temporaries, never through a planted
//! link), keeps a replaced file's permissions, refuses to replace an input of the same run,
//! and a `.gltf` with its `.bin` is always a consistent pair, even with writers racing.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::{Command, Output};

use kinema::export::{ExportOptions, bin_path, read_gltf, write_model};

fn kinema(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kinema"))
        .current_dir(dir)
        .args(args)
        .env_remove("KINEMA_PATH")
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

const ARM: &str = "skeleton arm {\n  root base at (0, 0, 0) {\n    joint elbow: hinge(x) at (0, 0.3, 0) {\n      effector hand at (0, 0.2, 0)\n    }\n  }\n}\npose up on arm {\n  elbow = 30deg\n}\n";

#[cfg(unix)]
#[test]
fn a_planted_link_at_the_old_temporary_name_does_not_redirect_run_o() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("arm.kin"), ARM).unwrap();
    let victim = d.join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    // The old name was `.out.glb.kinema-tmp-PID-0`: plant it for every PID the child is
    // likely to get (PIDs are handed out in order).
    let me = std::process::id();
    for pid in me..me + 20_000 {
        std::os::unix::fs::symlink(&victim, d.join(format!(".out.glb.kinema-tmp-{pid}-0")))
            .unwrap();
    }
    let out = kinema(d, &["run", "arm.kin", "-o", "out.glb"]);
    assert!(out.status.success(), "{}", text(&out));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert_eq!(&std::fs::read(d.join("out.glb")).unwrap()[..4], b"glTF");
}

#[test]
fn outputs_never_replace_an_input_of_the_same_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("lib.kin"), ARM).unwrap();
    std::fs::write(d.join("r.kin"), "import \"lib.kin\"\n").unwrap();
    for (args, victim) in [
        (vec!["render", "r.kin", "-o", "r.kin"], "r.kin"),
        (vec!["render", "r.kin", "-o", "./lib.kin"], "lib.kin"),
        (vec!["render", "lib.kin", "-o", "lib.kin"], "lib.kin"),
    ] {
        let before = std::fs::read(d.join(victim)).unwrap();
        let out = kinema(d, &args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out));
        assert!(
            text(&out).contains("an input of this run")
                || text(&out).contains("the session's script"),
            "{}",
            text(&out)
        );
        assert_eq!(std::fs::read(d.join(victim)).unwrap(), before, "{args:?}");
    }
    // A Rhai module is an input too, whatever its name.
    std::fs::write(d.join("mod.bvh"), "fn f() { 1 }\n").unwrap();
    std::fs::write(
        d.join("gen.rhai"),
        "import \"mod.bvh\" as m;\nlet b = skeleton(\"g\");\nb.root(\"r\", vec3(0, 1, 0));\nb.build()\n",
    )
    .unwrap();
    let out = kinema(d, &["run", "gen.rhai", "-o", "mod.bvh"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert_eq!(
        std::fs::read_to_string(d.join("mod.bvh")).unwrap(),
        "fn f() { 1 }\n"
    );
    let out = kinema(d, &["run", "gen.rhai", "-o", "gen.bvh"]);
    assert!(out.status.success(), "{}", text(&out));
    let out = kinema(d, &["render", "r.kin", "-o", "r.svg"]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(
        std::fs::read_to_string(d.join("r.svg"))
            .unwrap()
            .contains("<svg")
    );
}

#[test]
fn import_never_replaces_its_input_or_a_buffer_of_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    // The buffer file named `take.kin`: the output name the user asks for.
    let gltf = std::fs::read_to_string(fixtures.join("blender_style.gltf"))
        .unwrap()
        .replace("blender_style.bin", "take.kin");
    std::fs::write(d.join("m.gltf"), gltf).unwrap();
    std::fs::copy(fixtures.join("blender_style.bin"), d.join("take.kin")).unwrap();
    let before = std::fs::read(d.join("take.kin")).unwrap();
    let out = kinema(d, &["import", "m.gltf", "-o", "take.kin"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        text(&out).contains("an input of this run"),
        "{}",
        text(&out)
    );
    assert_eq!(std::fs::read(d.join("take.kin")).unwrap(), before);
    let out = kinema(d, &["import", "m.gltf", "-o", "other.kin"]);
    assert!(out.status.success(), "{}", text(&out));
}

#[test]
fn ik_bench_raw_never_replaces_its_cases() {
    let dir = tempfile::tempdir().unwrap();
    let cases = dir.path().join("cases.json");
    let body = r#"{"format": "ik-cases/1", "seed": 1, "n_reachable_per_set": 0, "chains": {}, "sets": []}"#;
    std::fs::write(&cases, body).unwrap();
    let out = kinema(
        dir.path(),
        &["ik-bench", "cases.json", "--raw", "cases.json"],
    );
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert_eq!(std::fs::read_to_string(&cases).unwrap(), body);
}

#[test]
fn repl_save_refuses_an_import_and_show_the_script() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let lib = d.join("lib.kin");
    let main = d.join("main.kin");
    std::fs::write(&lib, ARM).unwrap();
    std::fs::write(&main, "import \"lib.kin\"\n").unwrap();
    let mut repl = kinema::repl::ReplState::new();
    assert!(repl.load(&main).is_ok());
    let out = repl.eval_line(&format!(":save {}", lib.display()));
    assert!(
        out.is_error && out.text.contains("an input of this run"),
        "{}",
        out.text
    );
    assert_eq!(std::fs::read_to_string(&lib).unwrap(), ARM);
    let out = repl.eval_line(&format!(":show {}", main.display()));
    assert!(
        out.is_error && out.text.contains("the session's"),
        "{}",
        out.text
    );
    assert_eq!(
        std::fs::read_to_string(&main).unwrap(),
        "import \"lib.kin\"\n"
    );
    // Saving the session over its own script is what `:save` is for; it is atomic.
    let out = repl.eval_line(&format!(":save {}", main.display()));
    assert!(!out.is_error, "{}", out.text);
    assert!(
        std::fs::read_to_string(&main)
            .unwrap()
            .contains("import \"lib.kin\"")
    );
    let out = repl.eval_line(&format!(":show {}", d.join("pose.svg").display()));
    assert!(!out.is_error, "{}", out.text);
    // No temporary left behind.
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("kinema-tmp")), "{names:?}");
}

#[cfg(unix)]
#[test]
fn a_replaced_file_keeps_its_permissions() {
    use std::os::unix::fs::PermissionsExt as _;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("arm.kin"), ARM).unwrap();
    for name in ["out.glb", "out.bvh", "out.svg"] {
        let p = d.join(name);
        std::fs::write(&p, "old").unwrap();
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o604)).unwrap();
        let args: Vec<&str> = if name.ends_with(".svg") {
            vec!["render", "arm.kin", "-o", name]
        } else {
            vec!["run", "arm.kin", "-o", name]
        };
        let out = kinema(d, &args);
        assert!(out.status.success(), "{}", text(&out));
        let mode = std::fs::metadata(&p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o604, "{name}");
        assert_ne!(std::fs::read(&p).unwrap(), b"old");
    }
}

fn model() -> kinema::model::Model {
    kinema::lang::eval_source("arm.kin", ARM).unwrap().0
}

/// The `.gltf` at `p` reads back, and its `.bin` exists with the declared length.
fn assert_valid_pair(p: &Path) {
    let bin = bin_path(p).expect("the .gltf names a .bin");
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap();
    let declared = json["buffers"][0]["byteLength"].as_u64().unwrap();
    assert_eq!(std::fs::metadata(&bin).unwrap().len(), declared);
    read_gltf(p).unwrap();
}

#[test]
fn gltf_pairs_replace_their_old_bin() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("arm.gltf");
    write_model(&model(), &p, &ExportOptions::default()).unwrap();
    let first = bin_path(&p).unwrap();
    write_model(&model(), &p, &ExportOptions::default()).unwrap();
    let second = bin_path(&p).unwrap();
    assert_ne!(first, second);
    assert!(!first.exists(), "the old .bin was left");
    assert_valid_pair(&p);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}

#[test]
fn racing_writers_never_leave_an_invalid_pair() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("race.gltf");
    let m = model();
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| {
                for _ in 0..25 {
                    write_model(&m, &p, &ExportOptions::default()).unwrap();
                }
            });
        }
    });
    assert_valid_pair(&p);
    // Two processes, too.
    std::fs::write(dir.path().join("arm.kin"), ARM).unwrap();
    let spawn = || {
        Command::new("sh")
            .current_dir(dir.path())
            .arg("-c")
            .arg(format!(
                "for i in 1 2 3 4 5 6 7 8 9 10; do {} run arm.kin -o race.gltf >/dev/null || exit 1; done",
                env!("CARGO_BIN_EXE_kinema")
            ))
            .spawn()
            .unwrap()
    };
    let (mut a, mut b) = (spawn(), spawn());
    assert!(a.wait().unwrap().success() && b.wait().unwrap().success());
    assert_valid_pair(&p);
}

#[test]
fn an_output_named_for_another_kind_of_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // `other.kin` is a script this run does not read: `render -o` replaced it with SVG.
    for (name, body) in [("arm.kin", ARM), ("other.kin", "let keep = 1\n")] {
        std::fs::write(d.join(name), body).unwrap();
    }
    for name in ["other.kin", "x.glb", "x.bvh"] {
        let out = kinema(d, &["render", "arm.kin", "-o", name]);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", text(&out));
        assert!(
            text(&out).contains("`render` writes `.svg`"),
            "{}",
            text(&out)
        );
    }
    assert_eq!(
        std::fs::read_to_string(d.join("other.kin")).unwrap(),
        "let keep = 1\n"
    );
    assert!(!d.join("x.glb").exists() && !d.join("x.bvh").exists());
    let out = kinema(d, &["render", "arm.kin", "-o", "x.svg"]);
    assert!(out.status.success(), "{}", text(&out));

    // The REPL's `:save` wrote the script into a `.glb`, `:show` the SVG into a `.kin`.
    let mut repl = kinema::repl::ReplState::new();
    assert!(repl.load(&d.join("arm.kin")).is_ok());
    for (line, wants) in [
        (
            format!(":save {}", d.join("s.glb").display()),
            "`:save` writes `.kin`",
        ),
        (
            format!(":show {}", d.join("other.kin").display()),
            "`:show` writes `.svg`",
        ),
    ] {
        let out = repl.eval_line(&line);
        assert!(
            out.is_error && out.text.contains(wants),
            "{line}: {}",
            out.text
        );
    }
    assert!(!d.join("s.glb").exists());
    assert_eq!(
        std::fs::read_to_string(d.join("other.kin")).unwrap(),
        "let keep = 1\n"
    );
    let out = repl.eval_line(&format!(":save {}", d.join("s.kin").display()));
    assert!(!out.is_error, "{}", out.text);
}

#[cfg(unix)]
#[test]
fn an_output_that_is_not_a_regular_file_is_refused_and_left_as_it_was() {
    use std::os::unix::fs::FileTypeExt as _;
    // The rename that publishes a write replaced whatever had the name: `-o /dev/null` run
    // as root turned the device into a regular file holding the output. A FIFO (directly
    // or through a link) stands for a device here.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("arm.kin"), ARM).unwrap();
    for name in ["pipe.svg", "pipe.glb", "pipe.gltf", "pipe.kin"] {
        let made = Command::new("mkfifo").arg(d.join(name)).status().unwrap();
        assert!(made.success());
    }
    std::os::unix::fs::symlink(d.join("pipe.svg"), d.join("link.svg")).unwrap();
    std::fs::create_dir(d.join("folder.glb")).unwrap();
    let runs: [&[&str]; 5] = [
        &["render", "arm.kin", "-o", "pipe.svg"],
        &["render", "arm.kin", "-o", "link.svg"],
        &["run", "arm.kin", "-o", "pipe.glb"],
        &["run", "arm.kin", "-o", "pipe.gltf"],
        &["run", "arm.kin", "-o", "folder.glb"],
    ];
    for args in runs {
        let o = kinema(d, args);
        let out = text(&o);
        assert!(!o.status.success(), "{args:?}: {out}");
        assert!(!out.contains("panicked"), "{args:?}: {out}");
        assert!(out.contains("not a regular file"), "{args:?}: {out}");
    }
    let o = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .current_dir(d)
        .args(["repl", "arm.kin"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .and_then(|mut child| {
            use std::io::Write as _;
            child
                .stdin
                .take()
                .unwrap()
                .write_all(b":save pipe.kin\n:show link.svg\n")?;
            child.wait_with_output()
        })
        .unwrap();
    let out = text(&o);
    assert_eq!(out.matches("not a regular file").count(), 2, "{out}");
    for name in ["pipe.svg", "pipe.glb", "pipe.gltf", "pipe.kin"] {
        let t = std::fs::symlink_metadata(d.join(name)).unwrap().file_type();
        assert!(t.is_fifo(), "{name} was replaced");
    }
    assert!(d.join("folder.glb").is_dir());
    let left: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("kinema-tmp") || n.ends_with(".bin"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

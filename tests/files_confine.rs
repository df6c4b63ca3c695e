//! What a script may read (README "What a script may read"): imports, generators, Rhai
//! modules and glTF buffers stay inside the allowed folders, only regular files are opened,
//! and a refused file is neither read (its access time does not move) nor quoted.
//!
//! Every attack puts a secret in a folder beside the script's, never inside it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

const SECRET: &str = "TOPSECRET-7f3a";

/// Runs kinema in `dir` with `args` (and `env`); fails the test after 20 s (a hang).
fn kinema(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> (i32, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_kinema"));
    cmd.current_dir(dir)
        .args(args)
        .env_remove("KINEMA_PATH")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for (k, v) in env {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().unwrap();
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            panic!("kinema {args:?} hung");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.code().unwrap_or(-1), text)
}

/// `root/proj` (the script's folder) and `root/secret` (outside it, holding secret files
/// whose access times are set to 2000-01-01, so that any read moves them).
struct Setup {
    _dir: tempfile::TempDir,
    root: PathBuf,
    proj: PathBuf,
    secret: PathBuf,
}

fn setup() -> Setup {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().canonicalize().unwrap();
    let proj = root.join("proj");
    let secret = root.join("secret");
    std::fs::create_dir_all(&proj).unwrap();
    std::fs::create_dir_all(&secret).unwrap();
    for name in ["s.kin", "s.txt", "gen.rhai", "legs.rhai", "s.bin"] {
        let p = secret.join(name);
        std::fs::write(&p, format!("{SECRET} first line\nsecond {SECRET}\n")).unwrap();
        age(&p);
    }
    Setup {
        _dir: dir,
        root,
        proj,
        secret,
    }
}

fn epoch_2000() -> SystemTime {
    SystemTime::UNIX_EPOCH + Duration::from_secs(946_684_800)
}

fn age(p: &Path) {
    let f = std::fs::File::options().write(true).open(p).unwrap();
    f.set_times(std::fs::FileTimes::new().set_accessed(epoch_2000()))
        .unwrap();
}

fn read_since_aged(p: &Path) -> bool {
    std::fs::metadata(p).unwrap().accessed().unwrap() > epoch_2000() + Duration::from_secs(1)
}

/// Checks that no secret file was read and none is quoted in `out`; `control` (a file
/// read on purpose, aged too) proves that this file system records reads.
fn assert_untouched(s: &Setup, out: &str, control: &Path) {
    assert!(!out.contains(SECRET), "the secret leaked:\n{out}");
    assert!(
        read_since_aged(control),
        "this file system does not record access times: the test cannot tell reads apart"
    );
    for e in std::fs::read_dir(&s.secret).unwrap() {
        let p = e.unwrap().path();
        assert!(!read_since_aged(&p), "{} was read", p.display());
    }
}

/// `out` with the renderer's line wrapping undone: gutters dropped, spaces collapsed.
fn flat(out: &str) -> String {
    out.replace('│', " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

fn write(p: &Path, text: &str) {
    std::fs::write(p, text).unwrap();
}

const SKELETON: &str = "skeleton arm {\n  root base at (0, 0, 0) {\n    joint elbow: hinge(x) at (0, 0.3, 0)\n  }\n}\n";

/// The control: an allowed import, aged like the secrets.
fn control(s: &Setup) -> PathBuf {
    let c = s.proj.join("ok.kin");
    write(&c, "let ok = 1\n");
    age(&c);
    c
}

#[test]
fn imports_out_of_the_folder_are_refused_unread_and_unquoted() {
    let s = setup();
    let ctl = control(&s);
    let abs = s.secret.join("s.kin");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&abs, s.proj.join("link.kin")).unwrap();
    let mut paths = vec![
        "../secret/s.kin".to_owned(),
        "../secret/s.txt".to_owned(),
        "../secret/missing.kin".to_owned(),
        abs.display().to_string(),
        "/etc/passwd".to_owned(),
        "/proc/self/environ".to_owned(),
    ];
    if cfg!(unix) {
        paths.push("link.kin".to_owned());
    }
    for p in &paths {
        write(
            &s.proj.join("main.kin"),
            &format!("import \"ok.kin\"\nimport \"{p}\"\n{SKELETON}"),
        );
        for cmd in ["check", "eval", "run", "render"] {
            let (code, out) = kinema(&s.proj, &[cmd, "main.kin"], &[]);
            assert_eq!(code, 1, "{cmd} {p}:\n{out}");
            assert!(out.contains("kinema::import"), "{cmd} {p}:\n{out}");
            assert!(out.contains("--allow-path"), "{cmd} {p}: no hint\n{out}");
            assert!(
                out.contains("outside the folders this script may read"),
                "{cmd} {p}:\n{out}"
            );
            // The label sits on the path, line 2.
            assert!(out.contains("main.kin:2:8"), "{cmd} {p}:\n{out}");
            assert_untouched(&s, &out, &ctl);
            age(&ctl);
        }
    }
}

#[test]
fn allowed_folders_widen_the_scope() {
    let s = setup();
    let lib = s.root.join("lib");
    std::fs::create_dir_all(&lib).unwrap();
    write(&lib.join("arm.kin"), SKELETON);
    write(&s.proj.join("main.kin"), "import \"../lib/arm.kin\"\n");
    let (code, out) = kinema(&s.proj, &["check", "main.kin"], &[]);
    assert_eq!(code, 1, "{out}");
    let (code, out) = kinema(
        &s.proj,
        &["check", "main.kin", "--allow-path", "../lib"],
        &[],
    );
    assert_eq!(code, 0, "{out}");
    let env = format!("/nonexistent:{}", lib.display());
    let (code, out) = kinema(&s.proj, &["eval", "main.kin"], &[("KINEMA_PATH", &env)]);
    assert_eq!(code, 0, "{out}");
    // Inside the allowed folder, the secret folder is still out of reach.
    write(&lib.join("arm.kin"), "import \"../secret/s.kin\"\n");
    let (code, out) = kinema(
        &s.proj,
        &["check", "main.kin", "--allow-path", "../lib"],
        &[],
    );
    assert_eq!(code, 1, "{out}");
    assert!(!out.contains(SECRET), "{out}");
}

#[test]
fn generators_and_rhai_modules_stay_inside() {
    let s = setup();
    let ctl = control(&s);
    // A generator outside the folder.
    write(
        &s.proj.join("main.kin"),
        "import \"ok.kin\"\nskeleton g = generate \"../secret/gen.rhai\"\n",
    );
    let (code, out) = kinema(&s.proj, &["check", "main.kin"], &[]);
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("kinema::generate") && out.contains("--allow-path"),
        "{out}"
    );
    assert_untouched(&s, &out, &ctl);
    // A generator inside whose module import leaves the folder (relative, absolute, link).
    age(&ctl);
    let abs = s.secret.join("legs.rhai").display().to_string();
    let mut imports = vec!["../secret/legs".to_owned(), abs];
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(s.secret.join("legs.rhai"), s.proj.join("legs.rhai")).unwrap();
        imports.push("legs".to_owned());
    }
    for imp in &imports {
        write(
            &s.proj.join("gen.rhai"),
            &format!(
                "import \"{imp}\" as legs;\nlet b = skeleton(\"g\");\nb.root(\"r\", vec3(0, 1, 0));\nb.build()\n"
            ),
        );
        write(
            &s.proj.join("main.kin"),
            "import \"ok.kin\"\nskeleton g = generate \"gen.rhai\"\n",
        );
        let (code, out) = kinema(&s.proj, &["check", "main.kin"], &[]);
        assert_eq!(code, 1, "{imp}: {out}");
        assert!(
            out.contains("rhai_import") && out.contains("--allow-path"),
            "{imp}: {out}"
        );
        assert_untouched(&s, &out, &ctl);
        age(&ctl);
        // The same generator run directly.
        let (code, out) = kinema(&s.proj, &["run", "gen.rhai"], &[]);
        assert_eq!(code, 1, "{imp}: {out}");
        assert!(!out.contains(SECRET), "{out}");
    }
}

/// A `.gltf` whose one buffer is `uri`, of `len` bytes.
fn gltf_with_buffer(uri: &str, len: usize) -> String {
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "nodes": [{{"name": "a"}}], "scenes": [{{"nodes": [0]}}], "scene": 0,
  "buffers": [{{"uri": "{uri}", "byteLength": {len}}}]}}"#
    )
}

#[test]
fn gltf_buffers_only_beside_the_file_regular_and_of_their_length() {
    let s = setup();
    let secret_bin = s.secret.join("s.bin");
    let size = std::fs::metadata(&secret_bin).unwrap().len().to_string();
    let mut uris = vec![
        "../secret/s.bin".to_owned(),
        secret_bin.display().to_string(),
        "/dev/zero".to_owned(),
        "/etc/passwd".to_owned(),
        "..%2Fsecret%2Fs.bin".to_owned(),
    ];
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&secret_bin, s.proj.join("link.bin")).unwrap();
        uris.push("link.bin".to_owned());
    }
    for uri in &uris {
        write(&s.proj.join("m.gltf"), &gltf_with_buffer(uri, 1 << 30));
        let start = Instant::now();
        let (code, out) = kinema(&s.proj, &["import", "m.gltf", "-o", "m.kin"], &[]);
        assert_ne!(code, 0, "{uri}: {out}");
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "{uri} took {:?}",
            start.elapsed()
        );
        assert!(!out.contains(SECRET), "{uri}: {out}");
        assert!(!out.contains(&size), "{uri}: the size leaked: {out}");
        assert!(!s.proj.join("m.kin").exists());
        for e in std::fs::read_dir(&s.secret).unwrap() {
            let p = e.unwrap().path();
            assert!(!read_since_aged(&p), "{uri}: {} was read", p.display());
        }
    }
    // Beside the file but shorter than declared: refused without its size.
    write(&s.proj.join("short.bin"), "abc");
    write(&s.proj.join("m.gltf"), &gltf_with_buffer("short.bin", 64));
    let (code, out) = kinema(&s.proj, &["import", "m.gltf", "-o", "m.kin"], &[]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("shorter than its byteLength 64"), "{out}");
}

#[cfg(unix)]
fn mkfifo(p: &Path) {
    let ok = Command::new("mkfifo").arg(p).status().unwrap().success();
    assert!(ok, "mkfifo {}", p.display());
}

/// A command and the file it needs written first (name, text).
#[cfg(unix)]
type Case<'a> = (Vec<&'a str>, Option<(&'a str, &'a str)>);

#[cfg(unix)]
#[test]
fn fifos_and_devices_fail_at_once_everywhere() {
    let s = setup();
    let fifo = s.proj.join("pipe.kin");
    mkfifo(&fifo);
    for name in [
        "pipe.rhai",
        "pipe.bvh",
        "pipe.gltf",
        "pipe.json",
        "pipe.bin",
    ] {
        mkfifo(&s.proj.join(name));
    }
    let not_regular = "not a regular file";
    let pipe_buffer = gltf_with_buffer("pipe.bin", 4);
    let cases: Vec<Case<'_>> = vec![
        (
            vec!["check", "main.kin"],
            Some(("main.kin", "import \"pipe.kin\"\n")),
        ),
        (
            vec!["check", "main.kin"],
            Some(("main.kin", "skeleton g = generate \"pipe.rhai\"\n")),
        ),
        (
            vec!["run", "gen.rhai"],
            Some(("gen.rhai", "import \"pipe\" as p;\n")),
        ),
        (vec!["eval", "pipe.kin"], None),
        (vec!["run", "pipe.rhai"], None),
        (vec!["import", "pipe.bvh", "-o", "x.kin"], None),
        (vec!["import", "pipe.gltf", "-o", "x.kin"], None),
        (
            vec!["import", "m.gltf", "-o", "x.kin"],
            Some(("m.gltf", &pipe_buffer)),
        ),
        (vec!["ik-bench", "pipe.json"], None),
        (vec!["render", "pipe.kin"], None),
        // A report to merge was read with no bound: `/dev/zero` read forever.
        (vec!["batch", "--merge", "pipe.json"], None),
        (vec!["batch", "--merge", "/dev/zero"], None),
    ];
    for (args, file) in cases {
        if let Some((name, text)) = file {
            write(&s.proj.join(name), text);
        }
        let start = Instant::now();
        let (code, out) = kinema(&s.proj, &args, &[]);
        assert_ne!(code, 0, "{args:?}: {out}");
        assert!(flat(&out).contains(not_regular), "{args:?}: {out}");
        assert!(start.elapsed() < Duration::from_secs(30), "{args:?}: slow");
    }
}

#[cfg(unix)]
#[test]
fn the_repl_refuses_a_fifo_at_once() {
    let s = setup();
    let fifo = s.proj.join("pipe.kin");
    mkfifo(&fifo);
    let mut repl = kinema::repl::ReplState::new();
    let start = Instant::now();
    let out = repl.eval_line(&format!(":load {}", fifo.display()));
    assert!(
        out.is_error && out.text.contains("not a regular file"),
        "{}",
        out.text
    );
    let out = repl.eval_line(&format!("import \"{}\"", fifo.display()));
    assert!(out.is_error, "{}", out.text);
    assert!(start.elapsed() < Duration::from_secs(30));
}

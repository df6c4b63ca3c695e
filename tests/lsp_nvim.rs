//! Neovim (Debian's `neovim`, headless) as a real client of `kinema lsp`: it loads
//! editors/nvim.lua, opens tests/nvim/broken.kin and runs tests/nvim/lsp_test.lua, which
//! checks diagnostics (codes and ranges), hover on a joint and definition on a joint
//! reference, and exits non-zero when anything differs.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
#[ignore = "needs nvim (Debian's neovim; .ci/run installs it and runs this with --ignored)"]
fn neovim_gets_diagnostics_hover_and_definition() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bin = env!("CARGO_BIN_EXE_kinema");
    let out = tempfile::NamedTempFile::new().unwrap_or_else(|e| panic!("{e}"));
    let mut child = Command::new("nvim")
        .current_dir(root)
        .args(["--headless", "-u", "NONE", "-i", "NONE", "-n", "--cmd"])
        .arg(format!("let g:kinema_cmd = '{bin}'"))
        .args([
            "-c",
            "luafile editors/nvim.lua",
            "-c",
            "luafile tests/nvim/lsp_test.lua",
        ])
        .env("KINEMA_NVIM_SCRIPT", root.join("tests/nvim/broken.kin"))
        .stdin(Stdio::null())
        .stdout(out.reopen().unwrap_or_else(|e| panic!("{e}")))
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run nvim: {e}"));
    let start = Instant::now();
    let status = loop {
        if let Ok(Some(s)) = child.try_wait() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("nvim did not finish in 120 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let printed = std::fs::read_to_string(out.path()).unwrap_or_default();
    assert!(status.success(), "nvim exited with {status}:\n{printed}");
    assert!(printed.contains("nvim lsp test: ok"), "{printed}");
}

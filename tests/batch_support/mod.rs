//! A workspace of clips for `kinema batch` tests: copies of the shipped scripts and
//! generators (`scripts/`), a jobs file over them, and one broken clip.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The shipped `.kin` scripts the clips are copies of (their imports are copied beside).
pub const KIN: &[&str] = &[
    "walk",
    "arm_wave",
    "centipede_crawl",
    "euler_vs_slerp",
    "gimbal_lock",
    "arm",
];
/// Clips made from `.kin` scripts (one of them broken), then from Rhai generators.
pub const KIN_CLIPS: usize = 30;
/// Clips made by Rhai generators.
pub const RHAI_CLIPS: usize = 20;
/// The broken clip's index.
pub const BROKEN: usize = 13;

/// A temporary folder with `clips/` and `jobs.toml`.
pub struct Workspace {
    pub dir: tempfile::TempDir,
}

impl Workspace {
    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    pub fn jobs(&self) -> PathBuf {
        self.path().join("jobs.toml")
    }

    pub fn out(&self) -> PathBuf {
        self.path().join("out")
    }

    /// Runs `kinema batch jobs.toml ARGS..`.
    pub fn batch(&self, args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_kinema"))
            .arg("batch")
            .arg(self.jobs())
            .args(args)
            .output()
            .unwrap()
    }

    /// The output files written (not our hidden temporaries), sorted.
    pub fn outputs(&self) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(self.out())
            .map(|d| d.flatten().map(|e| e.path()).collect())
            .unwrap_or_default();
        v.retain(|p| !p.file_name().unwrap().to_string_lossy().starts_with('.'));
        v.sort();
        v
    }
}

fn scripts() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts")
}

/// The name of clip `i` (`c07_walk.kin`, `c31_spine.rhai`).
pub fn clip_name(i: usize) -> String {
    if i < KIN_CLIPS {
        let base = if i == BROKEN {
            "walk"
        } else {
            KIN[i % KIN.len()]
        };
        format!("c{i:02}_{base}.kin")
    } else {
        let base = ["tentacle_wave", "spine", "centipede", "random_rig"][i % 4];
        format!("c{i:02}_{base}.rhai")
    }
}

/// 50 clips: 30 copies of the shipped `.kin` scripts (clip 13 a walk with a misspelt joint),
/// 20 of the shipped generators; three jobs (the `.kin` clips resampled at `fps`, the
/// tentacles with arguments as `.gltf`, the other generators as `.glb`).
pub fn workspace(fps: u32) -> Workspace {
    let dir = tempfile::tempdir().unwrap();
    let clips = dir.path().join("clips");
    std::fs::create_dir_all(&clips).unwrap();
    // Imports and generators the scripts name, beside them.
    for e in std::fs::read_dir(scripts()).unwrap().flatten() {
        std::fs::copy(e.path(), clips.join(e.file_name())).unwrap();
    }
    for i in 0..KIN_CLIPS + RHAI_CLIPS {
        let name = clip_name(i);
        let base = name.split_once('_').unwrap().1;
        let mut text = std::fs::read_to_string(scripts().join(base)).unwrap();
        if i == BROKEN {
            text = text.replacen("l_knee = 22.02deg", "l_kne = 22.02deg", 1);
            assert!(text.contains("l_kne ="));
        }
        std::fs::write(clips.join(&name), text).unwrap();
    }
    let jobs = format!(
        r#"# 50 clips, three jobs.
[[job]]
inputs = ["clips/c[0-2][0-9]_*.kin"]
output = "out/{{stem}}.glb"
run = {{ fps = {fps} }}

[[job]]
inputs = ["clips/c*_tentacle_wave.rhai"]
output = "out/{{stem}}.gltf"
run = {{ arg = {{ segments = "12", duration = "0.5" }} }}

[[job]]
inputs = ["clips/c*_spine.rhai", "clips/c*_centipede.rhai", "clips/c*_random_rig.rhai"]
output = "out/{{stem}}.glb"

[job.run]
message-format = "human"
"#
    );
    std::fs::write(dir.path().join("jobs.toml"), jobs).unwrap();
    Workspace { dir }
}

/// Parses a written glTF file (`.glb`, or `.gltf` with its `.bin`) with Kinema's reader.
pub fn parses(path: &Path) -> Result<(), String> {
    kinema::export::read_gltf(path)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

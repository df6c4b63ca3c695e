//! BVH holds frames one `Frame Time` apart: a bake that keeps its keys' exact times off the
//! sampling grid (the walk's keys at 0.05 s and 0.25 s, sampled at 30 fps) is written on the
//! grid, so the take lasts as long as the script says.

use std::process::Command;

#[test]
fn a_bake_with_keys_off_the_grid_is_written_on_the_grid() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("walk30.bvh");
    let status = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["run", "scripts/walk.kin", "--fps", "30", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(status.status.success(), "{status:?}");
    let text = std::fs::read_to_string(&out).unwrap();
    let frames: usize = text
        .lines()
        .find_map(|l| l.strip_prefix("Frames:"))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let frame_time: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("Frame Time:"))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    // The walk is one second long: 31 frames 1/30 s apart, the same number of value lines.
    assert_eq!(frames, 31);
    assert!((frame_time - 1.0 / 30.0).abs() < 1e-9, "{frame_time}");
    let motion = text.split("Frame Time:").nth(1).unwrap();
    assert_eq!(
        motion
            .lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .count(),
        31
    );
}

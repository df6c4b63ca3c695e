//! The shipped walk (`scripts/walk.kin`: the 22-joint humanoid, each foot pinned at its sole
//! and its toe through its stance) made `seconds` long: one cycle per second, each cycle's
//! keys the walk's poses moved on by the 0.8 m the hips travel per cycle, sampled at `fps`.

use std::fmt::Write as _;

/// The walk's poses: name, the pose it starts from, its hips' forward position (m) and its
/// key time within the cycle (s).
const POSES: &[(&str, f64, f64)] = &[
    ("contact_l", 0.0, 0.0),
    ("r_off", 0.04, 0.05),
    ("r_lift", 0.08, 0.1),
    ("r_passing", 0.2, 0.25),
    ("contact_r", 0.4, 0.5),
    ("l_off", 0.44, 0.55),
    ("l_lift", 0.48, 0.6),
    ("l_passing", 0.6, 0.75),
];

/// The `.kin` text of the walk, `seconds` (whole) long at `fps`, importing `walk.kin`.
pub fn long_walk(seconds: usize, fps: u32) -> String {
    let walk = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/walk.kin"))
        .unwrap_or_default();
    let hips_y = |name: &str| -> String {
        // The pose's own `hips.position = (0, Y, ..)`, from walk.kin.
        let head = format!("pose {name} on human");
        walk.split(&head)
            .nth(1)
            .and_then(|rest| rest.split("hips.position = (0, ").nth(1))
            .and_then(|rest| rest.split(',').next())
            .unwrap_or("0.94")
            .to_string()
    };
    let mut s = String::from("import \"walk.kin\"\n\n");
    for c in 0..=seconds {
        for (name, z, _) in POSES {
            if c == seconds && *name != "contact_l" {
                continue;
            }
            let _ = writeln!(
                s,
                "pose {name}_{c} on human from {name} {{\n  hips.position = (0, {}, {:.4})\n}}",
                hips_y(name),
                z + 0.8 * c as f64
            );
        }
    }
    let _ = writeln!(s, "animation long_walk on human {{\n  fps {fps}\n  clamp");
    for c in 0..=seconds {
        for (name, _, t) in POSES {
            if c == seconds && *name != "contact_l" {
                continue;
            }
            let _ = writeln!(s, "  {:.2}s: {name}_{c}", c as f64 + t);
        }
    }
    s.push_str(
        "  interpolate * catmull-rom\n  interpolate l_hip slerp\n  interpolate r_hip slerp\n  interpolate l_shoulder squad\n  interpolate r_shoulder squad\n",
    );
    s.push_str(
        "  pin r_sole during 0s..0.05s blend 0.1s\n  pin r_toe during 0s..0.05s blend 0.1s\n",
    );
    for c in 0..seconds {
        let t = c as f64;
        let r_end = if c + 1 == seconds { t + 1.0 } else { t + 1.05 };
        for foot in ["sole", "toe"] {
            let _ = writeln!(
                s,
                "  pin l_{foot} during {t:.2}s..{:.2}s blend 0.1s",
                t + 0.55
            );
            let _ = writeln!(
                s,
                "  pin r_{foot} during {:.2}s..{r_end:.2}s blend 0.1s",
                t + 0.5
            );
        }
    }
    s.push_str("}\n");
    s
}

// A file that pretends to live at `src/cli/cli_logic.rs` and holds what a command must not:
// kinematics, long functions, behaviour for library types. `tests/tidy.rs` must flag each
// line marked CLI-LOGIC, and no other.
use std::process::ExitCode;

use super::{EXIT_USAGE, script::ReadArgs}; // the CLI's own helpers: allowed
use crate::fk::{WorldTransforms, forward}; // CLI-LOGIC forward kinematics
use crate::{lang, pose::Pose}; // CLI-LOGIC a pose in a grouped use
use glam::DVec3; // CLI-LOGIC vector maths
use crate::model::Model; // the model is what library calls return: allowed

/// Arguments of a command.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// A file.
    pub file: std::path::PathBuf,
}

impl DemoArgs {
    /// An inherent impl of the file's own argument type: allowed.
    fn folder(&self) -> Option<&std::path::Path> {
        self.file.parent()
    }
}

impl std::fmt::Display for DemoArgs { // CLI-LOGIC a trait impl
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.file.display())
    }
}

impl Model { // CLI-LOGIC behaviour for a library type
    fn extra(&self) -> usize {
        self.poses.len()
    }
}

fn returns_impl() -> impl std::fmt::Display {
    // `impl Trait` as a return type is not an impl block.
    "fn in a string { is not a function"
}

fn inline_kinematics(model: &Model) -> f64 {
    let s = &model.skeletons[0];
    crate::anim::set_max_joint_frames(10); // a setting: allowed
    crate::ik::Dls::default().tolerance // CLI-LOGIC an IK solver's parameter inline
}

fn fifty_lines() -> u32 {
    let _x0 = 0;
    let _x1 = 1;
    let _x2 = 2;
    let _x3 = 3;
    let _x4 = 4;
    let _x5 = 5;
    let _x6 = 6;
    let _x7 = 7;
    let _x8 = 8;
    let _x9 = 9;
    let _x10 = 10;
    let _x11 = 11;
    let _x12 = 12;
    let _x13 = 13;
    let _x14 = 14;
    let _x15 = 15;
    let _x16 = 16;
    let _x17 = 17;
    let _x18 = 18;
    let _x19 = 19;
    let _x20 = 20;
    let _x21 = 21;
    let _x22 = 22;
    let _x23 = 23;
    let _x24 = 24;
    let _x25 = 25;
    let _x26 = 26;
    let _x27 = 27;
    let _x28 = 28;
    let _x29 = 29;
    let _x30 = 30;
    let _x31 = 31;
    let _x32 = 32;
    let _x33 = 33;
    let _x34 = 34;
    let _x35 = 35;
    let _x36 = 36;
    let _x37 = 37;
    let _x38 = 38;
    let _x39 = 39;
    let _x40 = 40;
    let _x41 = 41;
    let _x42 = 42;
    let _x43 = 43;
    let _x44 = 44;
    let _x45 = 45;
    let _x46 = 46;
    0
}

fn fifty_one_lines() -> u32 { // CLI-LOGIC a function over 50 lines
    let f: fn(u32) -> u32 = |x| x + 1; // a `fn` pointer type is not a function
    let _y0 = 0;
    let _y1 = 1;
    let _y2 = 2;
    let _y3 = 3;
    let _y4 = 4;
    let _y5 = 5;
    let _y6 = 6;
    let _y7 = 7;
    let _y8 = 8;
    let _y9 = 9;
    let _y10 = 10;
    let _y11 = 11;
    let _y12 = 12;
    let _y13 = 13;
    let _y14 = 14;
    let _y15 = 15;
    let _y16 = 16;
    let _y17 = 17;
    let _y18 = 18;
    let _y19 = 19;
    let _y20 = 20;
    let _y21 = 21;
    let _y22 = 22;
    let _y23 = 23;
    let _y24 = 24;
    let _y25 = 25;
    let _y26 = 26;
    let _y27 = 27;
    let _y28 = 28;
    let _y29 = 29;
    let _y30 = 30;
    let _y31 = 31;
    let _y32 = 32;
    let _y33 = 33;
    let _y34 = 34;
    let _y35 = 35;
    let _y36 = 36;
    let _y37 = 37;
    let _y38 = 38;
    let _y39 = 39;
    let _y40 = 40;
    let _y41 = 41;
    let _y42 = 42;
    let _y43 = 43;
    let _y44 = 44;
    let _y45 = 45;
    let _y46 = 46;
    f(0)
}

/// The command.
#[must_use]
pub fn demo(args: &DemoArgs) -> ExitCode {
    // fn in a comment { is not a function
    match args.folder() {
        Some(_) => ExitCode::SUCCESS,
        None => ExitCode::from(EXIT_USAGE),
    }
}

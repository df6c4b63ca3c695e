//! Motion files in and out, the jobs behind `kinema cleanup` and `kinema retarget` without
//! their arguments: the CLI parses flags, makes one call here and turns the error into an
//! exit code; a script, a batch job or a test can make the same call.
//!
//! | file | idea |
//! | --- | --- |
//! | `load.rs` | [`load_motion`]: one skeleton and one animation from `.bvh`, `.glb`, `.gltf`, `.kin`, `.rhai` |
//! | `write.rs` | [`write_motion`]: baked frames to `.glb`, `.gltf`, `.bvh` or `.kin` by extension |
//! | `cleanup_job.rs` | [`cleanup`]: load, find and pin the contacts, write, report |
//! | `retarget_job.rs` | [`retarget`]: load, read the rig and the map file, retarget, write, report |
//! | `done.rs` | [`Done`]: a finished job's result, report, warnings and notes |
//! | `error.rs` | [`MotionError`]: why a job stopped, with its exit class |
//!
//! This layer sits above `script` (a `.rhai` generator can be the input) and below the
//! CLI; nothing here prints.

mod cleanup_job;
mod done;
mod error;
mod load;
mod retarget_job;
mod write;

pub use cleanup_job::{CleanupDone, CleanupJob, cleanup};
pub use done::Done;
pub use error::MotionError;
pub use load::{MotionIn, MotionJob, MotionReadOptions, load_motion};
pub use retarget_job::{RetargetDone, RetargetJob, retarget};
pub use write::{MotionOut, OutputKind, output_kind, write_motion};

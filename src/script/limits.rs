//! [`Limits`]: the sandbox of a script run.
//!
//! Rhai counts operations, call depth, expression depth and the sizes of strings, arrays
//! and maps itself (rhai book, "Safety and Protection"); Kinema adds a wall-clock deadline
//! (checked from Rhai's progress callback) and caps on what the API may allocate on a
//! script's behalf (joints, frames, stored numbers), which Rhai cannot see.

use std::time::Duration;

/// Resource limits of one script run. `Limits::default()` is what `kinema run` uses.
///
/// A limit that is hit ends the run with a `kinema::rhai_limit` diagnostic at the Rhai
/// line that hit it.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Most Rhai operations (expression nodes evaluated) per run; 0 means no limit.
    pub max_operations: u64,
    /// Wall-clock budget of the whole run (parse, evaluation, imports).
    pub time_limit: Duration,
    /// Deepest script-function call nesting (recursion depth).
    pub max_call_depth: usize,
    /// Deepest expression nesting at the top level of a script, checked when parsing.
    pub max_expr_depth: usize,
    /// Deepest expression nesting inside a function body, checked when parsing.
    pub max_function_expr_depth: usize,
    /// Longest string, in bytes.
    pub max_string_size: usize,
    /// Most elements of one array (nested arrays count their elements too).
    pub max_array_size: usize,
    /// Most properties of one object map.
    pub max_map_size: usize,
    /// Most modules a run may import (0 forbids `import`).
    pub max_modules: usize,
    /// Most joints of one skeleton.
    pub max_joints: usize,
    /// Most frames of one animation.
    pub max_frames: usize,
    /// Most numbers the model may hold in total (poses and animation frames), a memory cap:
    /// the default, 20 million, is 160 MB of coordinates.
    pub max_model_values: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_operations: 50_000_000,
            time_limit: Duration::from_millis(1500),
            max_call_depth: 64,
            max_expr_depth: 64,
            max_function_expr_depth: 48,
            max_string_size: 1 << 20,
            max_array_size: 20_000,
            max_map_size: 10_000,
            max_modules: 32,
            max_joints: 100_000,
            max_frames: 100_000,
            max_model_values: 20_000_000,
        }
    }
}

//! The frame budget: the most joint-frames (frames x joints) one sampling may produce.
//!
//! `fps 1e9`, a key at `1000000s` or `--bake 10000` on a long clip used to pass `check`
//! and then allocate 8-10 GB. Every sampler (baking a clip, resampling for export,
//! sampling an imported file, and the checker, which predicts the count) asks
//! [`check_joint_frames`] before it allocates, and a request over the budget is an error
//! that says how many joint-frames were asked for.
//!
//! The budget is one process-wide number, like the worker's stack size: the CLI sets it
//! once from `--max-frames` ([`set_max_joint_frames`]) before any work starts, and every
//! sampler in the process reads it. The default, [`DEFAULT_MAX_JOINT_FRAMES`], keeps a
//! sampling well under a gigabyte (a joint-frame is at most a few dozen bytes).

use std::sync::atomic::{AtomicU64, Ordering};

/// Default budget: 10 million joint-frames (a 100-joint character for 100,000 frames,
/// 28 minutes at 60 fps).
pub const DEFAULT_MAX_JOINT_FRAMES: u64 = 10_000_000;

static MAX_JOINT_FRAMES: AtomicU64 = AtomicU64::new(DEFAULT_MAX_JOINT_FRAMES);

/// The budget in force (joint-frames).
#[must_use]
pub fn max_joint_frames() -> u64 {
    MAX_JOINT_FRAMES.load(Ordering::Relaxed)
}

/// Sets the process-wide budget (joint-frames, at least 1).
pub fn set_max_joint_frames(n: u64) {
    MAX_JOINT_FRAMES.store(n.max(1), Ordering::Relaxed);
}

/// A sampling that would produce more joint-frames than the budget allows.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "sampling asks for {frames} frames x {joints} joints = {asked} joint-frames, over the \
     budget of {limit} (lower the frame rate or the time range, or raise the budget with \
     --max-frames)",
    frames = Count(*frames),
    joints = Count(*joints as f64),
    asked = Count(frames * (*joints).max(1) as f64),
    limit = Count(*limit as f64)
)]
pub struct FrameBudgetError {
    /// Frames asked for (a float: the request may exceed any integer type).
    pub frames: f64,
    /// Joints per frame.
    pub joints: usize,
    /// The budget (joint-frames).
    pub limit: u64,
}

/// Checks `frames` frames of `joints` joints against the budget.
///
/// # Errors
/// [`FrameBudgetError`] when `frames x joints` (joints counted as at least 1) exceeds
/// [`max_joint_frames`], or `frames` is not finite.
pub fn check_joint_frames(frames: f64, joints: usize) -> Result<(), FrameBudgetError> {
    let limit = max_joint_frames();
    let asked = frames * joints.max(1) as f64;
    if asked.is_finite() && asked <= limit as f64 {
        Ok(())
    } else {
        Err(FrameBudgetError {
            frames,
            joints,
            limit,
        })
    }
}

/// Frames of the grid `[start, end]` at `fps`, the last time included (as
/// [`FrameTimes`](super::FrameTimes) counts them, or one more when the end is off the grid), as a float so that
/// no request overflows; infinite for a non-finite or non-positive input.
#[must_use]
pub fn grid_frames(start: f64, end: f64, fps: f64) -> f64 {
    let n = ((end - start) * fps).max(0.0).ceil() + 1.0;
    if n.is_finite() && fps > 0.0 {
        n
    } else {
        f64::INFINITY
    }
}

/// A count with thousands separators (`12,000,000`), or `e` notation past 1e15.
struct Count(f64);

impl std::fmt::Display for Count {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if !v.is_finite() {
            return f.write_str("infinitely many");
        }
        if v >= 1e15 {
            return write!(f, "{v:.2e}");
        }
        let digits = format!("{v:.0}");
        for (i, c) in digits.chars().enumerate() {
            if i > 0 && (digits.len() - i).is_multiple_of(3) {
                f.write_str(",")?;
            }
            write!(f, "{c}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_budget_refuses_a_billion_frames_and_says_how_many() {
        // The default is in force: no test in this crate changes it.
        let e = check_joint_frames(grid_frames(0.0, 1.0, 1e9), 5).unwrap_err();
        let m = e.to_string();
        assert!(m.contains("1,000,000,001 frames x 5 joints"), "{m}");
        assert!(m.contains("5,000,000,005 joint-frames"), "{m}");
        assert!(m.contains("budget of 10,000,000"), "{m}");
        assert!(check_joint_frames(grid_frames(0.0, 10.0, 60.0), 100).is_ok());
        assert!(check_joint_frames(f64::INFINITY, 1).is_err());
        assert!(check_joint_frames(grid_frames(0.0, 1e300, 1e300), 1).is_err());
        let m = check_joint_frames(1e300, 1).unwrap_err().to_string();
        assert!(m.contains("1.00e300 frames"), "{m}");
    }
}

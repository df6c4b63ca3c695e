//! Time handling shared by every channel: what happens outside the key range, and
//! the frame grid `t_k = start + k / fps` with the last key always included.

use super::AnimError;

/// What a channel does outside its key range `[first key, last key]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Extrapolation {
    /// Hold the first key's value before the range and the last key's after it;
    /// the velocity there is zero.
    #[default]
    Clamp,
    /// Repeat the key range forever in both directions (a loop, "cycle" in Blender):
    /// `t` maps to `start + (t - start) mod duration`. Inside the range nothing
    /// changes, so the last key is still reached at the end time; a seamless loop
    /// wants its last key equal to its first.
    Cycle,
}

impl Extrapolation {
    /// Maps a time `t` (s) into the key range `[start, end]` (s).
    ///
    /// Returns the mapped time and whether the channel is "held" there (clamped
    /// outside the range, so the velocity is zero). Inside the range `t` is
    /// returned unchanged; a zero-length range maps every time to `start`, and so
    /// does NaN (held), so no NaN time reaches a curve.
    #[must_use]
    pub fn map_time(self, t: f64, start: f64, end: f64) -> (f64, bool) {
        if t.is_nan() {
            return (start, true);
        }
        if (start..=end).contains(&t) {
            return (t, false);
        }
        let duration = end - start;
        match self {
            Self::Clamp => (t.clamp(start, end), true),
            Self::Cycle if duration > 0.0 && t.is_finite() => {
                let wrapped = start + (t - start).rem_euclid(duration);
                // `rem_euclid` may round up to exactly `duration`; that is `end`,
                // which is inside the range and means the same point of the loop.
                (wrapped.clamp(start, end), false)
            }
            Self::Cycle => (t.clamp(start, end), true),
        }
    }
}

/// The sampling grid of a time range at a frame rate: `t_k = start + k / fps` for
/// every `t_k < end`, then `end` itself, so the last key is ALWAYS a frame.
///
/// When `end` falls on the grid (within a floating-point tolerance of a
/// millionth of a frame) it is not repeated: the grid point is replaced by `end`
/// exactly. `k / fps` is computed per frame, never accumulated, so frame 1000 of a
/// 120 fps grid is exactly `1000.0 / 120.0` after `start`.
///
/// An iterator, so a baker walks the frames without allocating.
///
/// # Invariants
/// Times are strictly increasing, the first is `start`, the last is `end`;
/// a zero-length range yields the single frame `start`.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameTimes {
    start: f64,
    end: f64,
    fps: f64,
    /// Number of frames in total, `end` included.
    count: usize,
    next: usize,
}

impl FrameTimes {
    /// Relative tolerance, in frames, under which `end` counts as on the grid.
    pub const ON_GRID_TOLERANCE: f64 = 1e-6;

    /// The frame grid of `[start, end]` (s) at `fps` frames per second.
    ///
    /// # Errors
    /// [`AnimError::BadFrameRate`] if `fps` is not finite and positive,
    /// [`AnimError::BadTimeRange`] if `start`/`end` are not finite or `end < start`.
    pub fn new(start: f64, end: f64, fps: f64) -> Result<Self, AnimError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(AnimError::BadFrameRate { fps });
        }
        if !(start.is_finite() && end.is_finite() && end >= start) {
            return Err(AnimError::BadTimeRange { start, end });
        }
        let frames = (end - start) * fps;
        let nearest = frames.round();
        // Number of grid intervals strictly before `end`.
        let intervals = if (frames - nearest).abs() <= Self::ON_GRID_TOLERANCE {
            // `end` is (numerically) grid point `nearest`: it replaces it.
            nearest
        } else {
            // Grid points 0..=floor(frames) lie before `end`, then `end` itself.
            frames.floor() + 1.0
        };
        if !(intervals < (usize::MAX / 2) as f64) {
            return Err(AnimError::BadFrameRate { fps });
        }
        // `intervals` is a non-negative whole number well inside usize here.
        let count = intervals as usize + 1;
        Ok(Self {
            start,
            end,
            fps,
            count,
            next: 0,
        })
    }

    /// Total number of frames (the last one is `end`).
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.count
    }

    /// Time of frame `k` (s): `start + k / fps`, or `end` for the last frame;
    /// `None` past the last frame.
    #[must_use]
    pub fn time(&self, k: usize) -> Option<f64> {
        if k + 1 < self.count {
            Some(self.start + k as f64 / self.fps)
        } else if k + 1 == self.count {
            Some(self.end)
        } else {
            None
        }
    }
}

impl Iterator for FrameTimes {
    type Item = f64;

    fn next(&mut self) -> Option<f64> {
        let t = self.time(self.next)?;
        self.next += 1;
        Some(t)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.count.saturating_sub(self.next);
        (left, Some(left))
    }
}

impl ExactSizeIterator for FrameTimes {}

/// The frame times of `grid` and the key times `keys` (sorted) inside its range, in order:
/// a frame within [`FrameTimes::ON_GRID_TOLERANCE`] frames, or within f32 rounding
/// (`2e-7 · |t|`: key times read from glTF files are f32), of a key gives way to the key,
/// whose time is exact (CONVENTIONS.md, Animation: an export at a rate includes every key
/// time). At most `keys.len()` more times than the grid.
#[must_use]
pub fn with_key_times(grid: FrameTimes, keys: &[f64]) -> Vec<f64> {
    let (start, end) = (grid.start, grid.end);
    let tol = FrameTimes::ON_GRID_TOLERANCE / grid.fps + 2e-7 * start.abs().max(end.abs());
    let keys: Vec<f64> = keys
        .iter()
        .copied()
        .filter(|k| *k >= start - tol && *k <= end + tol)
        .collect();
    let mut out = Vec::with_capacity(grid.frame_count() + keys.len());
    let mut k = 0;
    for t in grid {
        while k < keys.len() && keys[k] < t - tol {
            out.push(keys[k]);
            k += 1;
        }
        if k < keys.len() && (keys[k] - t).abs() <= tol {
            out.push(keys[k]);
            k += 1;
        } else {
            out.push(t);
        }
    }
    out.extend_from_slice(&keys[k..]);
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(start: f64, end: f64, fps: f64) -> Vec<f64> {
        FrameTimes::new(start, end, fps).unwrap().collect()
    }

    #[test]
    fn key_times_are_kept_exactly_among_the_frames() {
        let grid = FrameTimes::new(0.0, 1.0, 2.0).unwrap();
        assert_eq!(
            with_key_times(grid, &[0.0, 0.37, 0.5 + 1e-9, 1.0]),
            vec![0.0, 0.37, 0.5 + 1e-9, 1.0]
        );
        let grid = FrameTimes::new(0.0, 1.0, 4.0).unwrap();
        assert_eq!(
            with_key_times(grid, &[0.1, 0.9]),
            vec![0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0]
        );
    }

    #[test]
    fn end_on_grid_is_not_duplicated() {
        assert_eq!(frames(0.0, 1.0, 4.0), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        // 0.1 * 3 is 0.30000000000000004: still on the grid, still no duplicate.
        let f = frames(0.0, 0.1 * 3.0, 10.0);
        assert_eq!(f.len(), 4);
        assert_eq!(*f.last().unwrap(), 0.1 * 3.0);
    }

    #[test]
    fn end_off_grid_is_appended() {
        assert_eq!(frames(0.0, 0.6, 4.0), vec![0.0, 0.25, 0.5, 0.6]);
        let f = frames(0.0, 1.0 / 3.0, 25.0);
        assert_eq!(f.len(), 10);
        assert_eq!(*f.last().unwrap(), 1.0 / 3.0);
        assert!(f.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn grid_times_are_k_over_fps() {
        let f = frames(0.0, 60.0, 120.0);
        assert_eq!(f.len(), 7201);
        assert_eq!(f[1000], 1000.0 / 120.0);
        assert_eq!(f[7200], 60.0);
    }

    #[test]
    fn zero_length_range_is_one_frame() {
        assert_eq!(frames(2.0, 2.0, 30.0), vec![2.0]);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(FrameTimes::new(0.0, 1.0, 0.0).is_err());
        assert!(FrameTimes::new(0.0, 1.0, f64::NAN).is_err());
        assert!(FrameTimes::new(1.0, 0.0, 30.0).is_err());
        assert!(FrameTimes::new(0.0, f64::INFINITY, 30.0).is_err());
        assert!(FrameTimes::new(0.0, 1e300, 1e300).is_err());
    }

    #[test]
    fn cycle_wraps_and_clamp_holds() {
        let c = Extrapolation::Cycle;
        assert_eq!(c.map_time(2.5, 0.0, 2.0), (0.5, false));
        assert_eq!(c.map_time(-0.5, 0.0, 2.0), (1.5, false));
        assert_eq!(c.map_time(2.0, 0.0, 2.0), (2.0, false));
        assert_eq!(Extrapolation::Clamp.map_time(3.0, 0.0, 2.0), (2.0, true));
        assert_eq!(Extrapolation::Clamp.map_time(1.0, 0.0, 2.0), (1.0, false));
        assert!(c.map_time(f64::NAN, 0.0, 2.0).1);
    }
}

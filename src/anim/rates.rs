//! The frame rates every layer accepts: the script's `fps`, `--fps` and `--bake`, a jobs
//! file's rates, Rhai's `animation(..)` and an imported file's frame time all read
//! [`fps_fits`] (or, where the frame budget keeps the top, [`MIN_FPS`]).

/// The highest frame rate `--fps` and `--bake` accept (frames per second).
pub const MAX_FPS: f64 = 10_000.0;

/// The lowest frame rate any layer accepts (frames per second): one frame every 1000 s.
/// Below it a frame's period `1 / fps` (a BVH's `Frame Time`) outgrows any take, and under
/// `1 / f64::MAX` it is infinite: `fps 1e-320` passed as "positive" and wrote
/// `Frame Time: inf`.
pub const MIN_FPS: f64 = 1e-3;

/// Whether `fps` is a frame rate every layer accepts: finite and in
/// [`MIN_FPS`]`..=`[`MAX_FPS`], so its period `1 / fps` is finite and at least 0.1 ms (over
/// the 1 ns that keys must keep apart, after rounding). The script's `fps`, `--fps`,
/// `--bake`, a jobs file's rates and an imported file's frame time all read it.
#[must_use]
pub fn fps_fits(fps: f64) -> bool {
    fps.is_finite() && (MIN_FPS..=MAX_FPS).contains(&fps)
}

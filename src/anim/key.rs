//! Authoring data of a scalar channel: keys, their interpolation and their handles.

use super::CubicBezierEase;

/// How the segment from a key to the NEXT key is interpolated (the last key's
/// interpolation is unused). All except [`Interpolation::BSpline`] pass through
/// both keys of the segment.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Interpolation {
    /// Hold this key's value until the next key (velocity 0).
    Step,
    /// `v(t) = (1 - s) v_i + s v_(i+1)`, `s = (t - t_i) / (t_(i+1) - t_i)`.
    Linear,
    /// Cubic Bezier in (time, value) through this key's right handle and the next
    /// key's left handle ([`Handles`]), as Blender's F-curves. Handles longer than
    /// the segment are shortened, keeping their slope, so time never runs back.
    #[default]
    Bezier,
    /// A timing function between the two key values (CSS `cubic-bezier`, or the
    /// ease-in / ease-out / ease-in-out presets); the handles are ignored.
    Ease(CubicBezierEase),
    /// Cubic Hermite with the slopes of the keys' [`Handles`] (their lengths are
    /// ignored): C1 at a key whose in- and out-slopes agree.
    Hermite,
    /// Cubic Hermite with Catmull-Rom slopes `m_i = (v_(i+1) - v_(i-1)) /
    /// (t_(i+1) - t_(i-1))` (one-sided at the first and last key), ignoring the
    /// handles: interpolating and C1 (Catmull & Rom 1974; the non-uniform form of
    /// the "finite difference" spline).
    CatmullRom,
    /// **Approximating**: the uniform cubic B-spline whose control values are the
    /// key values. It does NOT pass through its keys (it stays in their convex
    /// hull, smoothing them); C2, uniform in the key index (time is mapped linearly
    /// per key interval, so velocity is continuous only where neighbouring
    /// intervals are equal). Consecutive `BSpline` segments form one spline; the
    /// control values are repeated at the ends of such a run, so a run starts at
    /// `(5 v_a + v_(a+1)) / 6`, not at `v_a`.
    BSpline,
    /// Interpolating cubic B-spline: the control values are solved (a tridiagonal
    /// system) so the spline passes through every key of the run; with knots at the
    /// key times this is the natural cubic spline (zero curvature at the run's
    /// ends), C2 in time for any key spacing.
    InterpolatingBSpline,
}

/// One Bezier handle, as an offset from its key: the left handle sits at
/// `(t - dt, v - dv)`, the right one at `(t + dt, v + dv)`. Both therefore have slope
/// `dv / dt` (value units per second); a key is C1 when its two slopes agree.
///
/// # Invariants (checked when a channel is built)
/// `dt >= 0`, and `dt > 0` unless `dv = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Handle {
    /// Time length of the handle (s), `>= 0`.
    pub dt: f64,
    /// Value offset of the handle (value units), toward later time.
    pub dv: f64,
}

impl Handle {
    /// A handle of time length `dt` (s) with slope `slope` (value units / s).
    #[must_use]
    pub fn from_slope(dt: f64, slope: f64) -> Self {
        Self { dt, dv: dt * slope }
    }

    /// Slope `dv / dt` (value units / s); 0 for a zero-length handle.
    #[must_use]
    pub fn slope(&self) -> f64 {
        if self.dt > 0.0 {
            self.dv / self.dt
        } else {
            0.0
        }
    }
}

/// The Bezier handles (tangents) of one key, used by [`Interpolation::Bezier`]
/// and [`Interpolation::Hermite`] segments on either side of it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Handles {
    /// Aligned handles with the Catmull-Rom slope of the neighbouring keys (one-sided
    /// at the first and last key), each a third of its adjacent key interval long.
    Auto,
    /// As `Auto`, but never overshooting (Blender's "auto clamped", made strict):
    /// the slope is 0 at a local extremum and at the first and last key, and
    /// otherwise at most 3x the smaller adjacent secant slope (the Fritsch-Carlson
    /// bound), so every Bezier control value lies between the segment's two key
    /// values and the curve never leaves the keys' value range.
    #[default]
    AutoClamped,
    /// Aligned handles with this slope (value units / s), each a third of its
    /// adjacent key interval long: C1 at the key.
    Slope(f64),
    /// Explicit ("free") handles. Aligned (C1) when `left.slope() == right.slope()`.
    Explicit {
        /// The handle toward the previous key.
        left: Handle,
        /// The handle toward the next key.
        right: Handle,
    },
}

/// A key of a scalar channel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ScalarKey {
    /// Time (s). Strictly increasing within a channel.
    pub time: f64,
    /// Value (metres or radians for joint coordinates; any unit in general).
    pub value: f64,
    /// How the segment from this key to the next is interpolated.
    pub interpolation: Interpolation,
    /// This key's Bezier handles / Hermite slopes.
    pub handles: Handles,
}

impl ScalarKey {
    /// A key with the given interpolation and auto-clamped handles.
    #[must_use]
    pub fn new(time: f64, value: f64, interpolation: Interpolation) -> Self {
        Self {
            time,
            value,
            interpolation,
            handles: Handles::AutoClamped,
        }
    }

    /// The same key with other handles.
    #[must_use]
    pub fn with_handles(mut self, handles: Handles) -> Self {
        self.handles = handles;
        self
    }
}

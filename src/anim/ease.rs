//! Ease presets and CSS `cubic-bezier(x1, y1, x2, y2)` timing functions.

use super::AnimError;
use super::bezier::BezierSegment;

/// A timing function in the unit square, as CSS defines it (CSS Easing Functions
/// Level 1, §2.2 "cubic Bézier easing functions"): the cubic Bezier from `(0, 0)`
/// through control points `(x1, y1)`, `(x2, y2)` to `(1, 1)`, where x is the
/// fraction of the segment's duration and y the fraction of its value change.
///
/// `y1`, `y2` may leave `[0, 1]` (overshoot, "back" eases); `x1`, `x2` may not, so
/// time never runs backwards. For a time fraction `s` the curve parameter `u` with
/// `x(u) = s` is found by Newton's method safeguarded by bisection.
///
/// # Invariants
/// `x1, x2` in `[0, 1]`; all four numbers finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicBezierEase {
    x1: f64,
    y1: f64,
    x2: f64,
    y2: f64,
}

impl CubicBezierEase {
    /// CSS `ease-in`: `cubic-bezier(0.42, 0, 1, 1)`: starts slowly.
    pub const EASE_IN: Self = Self::preset(0.42, 0.0, 1.0, 1.0);
    /// CSS `ease-out`: `cubic-bezier(0, 0, 0.58, 1)`: ends slowly.
    pub const EASE_OUT: Self = Self::preset(0.0, 0.0, 0.58, 1.0);
    /// CSS `ease-in-out`: `cubic-bezier(0.42, 0, 0.58, 1)`: slow at both ends.
    pub const EASE_IN_OUT: Self = Self::preset(0.42, 0.0, 0.58, 1.0);
    /// CSS `ease`: `cubic-bezier(0.25, 0.1, 0.25, 1)`.
    pub const EASE: Self = Self::preset(0.25, 0.1, 0.25, 1.0);
    /// CSS `linear` as a cubic Bezier: `cubic-bezier(0, 0, 1, 1)`.
    pub const LINEAR: Self = Self::preset(0.0, 0.0, 1.0, 1.0);

    /// A preset's numbers, checked by the tests (`x1`, `x2` within `[0, 1]`).
    const fn preset(x1: f64, y1: f64, x2: f64, y2: f64) -> Self {
        Self { x1, y1, x2, y2 }
    }

    /// The timing function `cubic-bezier(x1, y1, x2, y2)`.
    ///
    /// # Errors
    /// [`AnimError::EaseOutOfRange`] if `x1` or `x2` is outside `[0, 1]` or any
    /// number is not finite.
    pub fn new(x1: f64, y1: f64, x2: f64, y2: f64) -> Result<Self, AnimError> {
        let ok = (0.0..=1.0).contains(&x1)
            && (0.0..=1.0).contains(&x2)
            && y1.is_finite()
            && y2.is_finite();
        if ok {
            Ok(Self { x1, y1, x2, y2 })
        } else {
            Err(AnimError::EaseOutOfRange { x1, y1, x2, y2 })
        }
    }

    /// The four numbers `(x1, y1, x2, y2)`.
    #[must_use]
    pub fn control_points(&self) -> (f64, f64, f64, f64) {
        (self.x1, self.y1, self.x2, self.y2)
    }

    /// Progress `y` and its rate `dy/ds` at time fraction `s` (clamped to `[0, 1]`).
    #[must_use]
    pub fn progress(&self, s: f64) -> (f64, f64) {
        self.segment(0.0, 1.0).eval(s)
    }

    /// The (time, value) Bezier segment that eases from `v0` to `v1`.
    #[must_use]
    pub(crate) fn segment(&self, v0: f64, v1: f64) -> BezierSegment {
        let dv = v1 - v0;
        BezierSegment {
            x: [0.0, self.x1, self.x2, 1.0],
            y: [v0, v0 + self.y1 * dv, v0 + self.y2 * dv, v1],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_start_and_end_on_the_keys() {
        for e in [
            CubicBezierEase::EASE_IN,
            CubicBezierEase::EASE_OUT,
            CubicBezierEase::EASE_IN_OUT,
            CubicBezierEase::EASE,
        ] {
            assert_eq!(e.progress(0.0).0, 0.0);
            assert_eq!(e.progress(1.0).0, 1.0);
        }
    }

    #[test]
    fn ease_in_is_slow_first_and_ease_out_fast_first() {
        assert!(CubicBezierEase::EASE_IN.progress(0.25).0 < 0.25);
        assert!(CubicBezierEase::EASE_OUT.progress(0.25).0 > 0.25);
        assert!(CubicBezierEase::EASE_IN.progress(0.0).1.abs() < 1e-9);
        assert!(CubicBezierEase::EASE_OUT.progress(1.0).1.abs() < 1e-9);
        let (m, _) = CubicBezierEase::EASE_IN_OUT.progress(0.5);
        assert!((m - 0.5).abs() < 1e-12, "symmetric ease-in-out: {m}");
    }

    #[test]
    fn linear_ease_is_identity() {
        for i in 0..=20 {
            let s = f64::from(i) / 20.0;
            let (y, d) = CubicBezierEase::LINEAR.progress(s);
            assert!((y - s).abs() < 1e-12);
            assert!((d - 1.0).abs() < 1e-6, "{s}: {d}");
        }
    }

    #[test]
    fn known_css_value() {
        // Chrome/WebKit: cubic-bezier(0.25, 0.1, 0.25, 1) at x = 0.5 gives y ≈ 0.8024.
        let (y, _) = CubicBezierEase::EASE.progress(0.5);
        assert!((y - 0.8024033877399112).abs() < 1e-6, "{y}");
    }

    #[test]
    fn x_out_of_range_is_an_error() {
        assert!(CubicBezierEase::new(-0.1, 0.0, 0.5, 1.0).is_err());
        assert!(CubicBezierEase::new(0.1, 0.0, 1.5, 1.0).is_err());
        assert!(CubicBezierEase::new(0.1, f64::NAN, 0.5, 1.0).is_err());
        assert!(CubicBezierEase::new(0.1, -2.0, 0.5, 3.0).is_ok());
    }
}

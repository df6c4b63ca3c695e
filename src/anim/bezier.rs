//! Cubic Bezier segments in (time, value): evaluation, and the robust solve of the
//! time polynomial `x(u) = s` for the curve parameter `u` (Newton + bisection).

/// Threshold under which `dx/du` counts as zero when forming `dy/dx`.
const FLAT: f64 = 1e-7;

/// Value of the 1-D cubic Bezier with control values `p` at parameter `u`
/// (Bernstein form, de Casteljau-free but exact at `u = 0` and `u = 1`).
#[must_use]
pub(crate) fn bezier(p: &[f64; 4], u: f64) -> f64 {
    let v = 1.0 - u;
    v * v * v * p[0] + 3.0 * v * v * u * p[1] + 3.0 * v * u * u * p[2] + u * u * u * p[3]
}

/// First derivative `d/du` of [`bezier`].
#[must_use]
pub(crate) fn bezier_d1(p: &[f64; 4], u: f64) -> f64 {
    let v = 1.0 - u;
    3.0 * (v * v * (p[1] - p[0]) + 2.0 * v * u * (p[2] - p[1]) + u * u * (p[3] - p[2]))
}

/// Second derivative `d²/du²` of [`bezier`].
#[must_use]
pub(crate) fn bezier_d2(p: &[f64; 4], u: f64) -> f64 {
    6.0 * ((1.0 - u) * (p[2] - 2.0 * p[1] + p[0]) + u * (p[3] - 2.0 * p[2] + p[1]))
}

/// Third derivative `d³/du³` of [`bezier`] (a constant).
#[must_use]
pub(crate) fn bezier_d3(p: &[f64; 4]) -> f64 {
    6.0 * (p[3] - 3.0 * p[2] + 3.0 * p[1] - p[0])
}

/// Solves `x(u) = s` for `u` in `[0, 1]`, where `x` is the cubic Bezier with
/// control values `(0, x1, x2, 1)` and `x1, x2` in `[0, 1]`, which makes `x`
/// non-decreasing (its derivative is a quadratic Bernstein polynomial with
/// coefficients `x1 >= 0`, `x2 - x1 >= -sqrt(x1 (1 - x2))`, `1 - x2 >= 0`).
///
/// Newton's method from `u = s`, safeguarded by a bisection bracket: a Newton step
/// that leaves the bracket, or a flat derivative, is replaced by a bisection step.
/// The bracket halves at least every other step, so the solve ends in at most ~110
/// iterations even in the worst case; typically 3-5 Newton steps reach 1e-14.
/// (WebKit's `UnitBezier::solveCurveX` does the same, with separate loops.)
#[must_use]
pub(crate) fn solve_monotone_x(x1: f64, x2: f64, s: f64) -> f64 {
    if s <= 0.0 || s.is_nan() {
        return 0.0;
    }
    if s >= 1.0 {
        return 1.0;
    }
    let p = [0.0, x1, x2, 1.0];
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    let mut u = s;
    for _ in 0..128 {
        let err = bezier(&p, u) - s;
        if err.abs() <= 1e-15 {
            return u;
        }
        if err > 0.0 {
            hi = u;
        } else {
            lo = u;
        }
        if hi - lo <= 1e-16 {
            break;
        }
        let d = bezier_d1(&p, u);
        let newton = u - err / d;
        u = if d > 1e-12 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
    }
    u
}

/// One cubic Bezier segment of a curve in (time, value), its time normalised:
/// the x control values are fractions of the segment duration, `x[0] = 0`,
/// `x[3] = 1`, `x[1], x[2]` in `[0, 1]` (so time never runs backwards); the y
/// control values are the curve's values (any unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BezierSegment {
    /// Time control values, fractions of the segment duration.
    pub x: [f64; 4],
    /// Value control values.
    pub y: [f64; 4],
}

impl BezierSegment {
    /// Value and `d value / d s` at normalised time `s` in `[0, 1]`.
    ///
    /// Where `dx/du` vanishes (a zero-length handle at a segment end), the slope is
    /// the limit `y^(k) / x^(k)` of the first non-vanishing derivative order
    /// (L'Hôpital); an infinite limit (a vertical tangent, possible with CSS eases
    /// such as `cubic-bezier(0, 1, 1, 1)`) is capped at `dy / 1e-7`, finite.
    #[must_use]
    pub fn eval(&self, s: f64) -> (f64, f64) {
        let u = solve_monotone_x(self.x[1], self.x[2], s);
        let value = bezier(&self.y, u);
        let dx = bezier_d1(&self.x, u);
        let dy = bezier_d1(&self.y, u);
        if dx.abs() > FLAT {
            return (value, dy / dx);
        }
        if dy.abs() > FLAT {
            return (value, dy / FLAT);
        }
        let dx2 = bezier_d2(&self.x, u);
        if dx2.abs() > FLAT {
            return (value, bezier_d2(&self.y, u) / dx2);
        }
        let dx3 = bezier_d3(&self.x);
        if dx3.abs() > FLAT {
            return (value, bezier_d3(&self.y) / dx3);
        }
        (value, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_inverts_x_everywhere() {
        for &(x1, x2) in &[
            (0.42, 1.0),
            (0.0, 0.58),
            (0.42, 0.58),
            (1.0, 0.0),
            (0.0, 0.0),
            (1.0, 1.0),
        ] {
            let p = [0.0, x1, x2, 1.0];
            for i in 0..=1000 {
                let s = f64::from(i) / 1000.0;
                let u = solve_monotone_x(x1, x2, s);
                assert!((0.0..=1.0).contains(&u));
                assert!((bezier(&p, u) - s).abs() < 1e-12, "x1={x1} x2={x2} s={s}");
            }
        }
    }

    #[test]
    fn straight_segment_is_linear() {
        let seg = BezierSegment {
            x: [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0],
            y: [1.0, 2.0, 3.0, 4.0],
        };
        for i in 0..=10 {
            let s = f64::from(i) / 10.0;
            let (v, d) = seg.eval(s);
            assert!((v - (1.0 + 3.0 * s)).abs() < 1e-12);
            assert!((d - 3.0).abs() < 1e-9);
        }
    }

    #[test]
    fn slope_limit_at_zero_length_handles() {
        // CSS ease-in: x2 = y2 = 1, so dx/du = dy/du = 0 at the end.
        let seg = BezierSegment {
            x: [0.0, 0.42, 1.0, 1.0],
            y: [0.0, 0.0, 1.0, 1.0],
        };
        let (v, d) = seg.eval(1.0);
        assert_eq!(v, 1.0);
        let (v2, _) = seg.eval(1.0 - 1e-6);
        let fd = (v - v2) / 1e-6;
        assert!((d - fd).abs() < 1e-3, "{d} vs {fd}");
        assert!(d.is_finite());
    }
}

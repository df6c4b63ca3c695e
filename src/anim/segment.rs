//! The runtime form of one key interval of a scalar channel: every interpolation
//! is lowered, when the channel is built, to one of four shapes that evaluate
//! without looking at other keys.

use super::bezier::BezierSegment;

/// One key interval `[t_i, t_(i+1)]` of a built channel, in its normalised time
/// `u = (t - t_i) / dt`, `dt = t_(i+1) - t_i > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Segment {
    /// A constant (step interpolation).
    Hold(f64),
    /// A straight line from `v0` to `v1`.
    Linear {
        /// Value at `u = 0`.
        v0: f64,
        /// Value at `u = 1`.
        v1: f64,
    },
    /// A cubic polynomial `c0 + c1 u + c2 u² + c3 u³` (Hermite, Catmull-Rom,
    /// B-splines).
    Cubic([f64; 4]),
    /// A Bezier in (time, value) whose time must be solved for (Bezier handles and
    /// eases).
    Bezier(BezierSegment),
}

impl Segment {
    /// Cubic Hermite from `(v0, slope m0)` to `(v1, slope m1)` over duration `dt`
    /// (slopes in value units / s), in power form: `h00 v0 + h10 dt m0 + h01 v1 +
    /// h11 dt m1` expanded in `u`.
    #[must_use]
    pub fn hermite(v0: f64, m0: f64, v1: f64, m1: f64, dt: f64) -> Self {
        let (a, b) = (dt * m0, dt * m1);
        Self::Cubic([
            v0,
            a,
            3.0 * (v1 - v0) - 2.0 * a - b,
            2.0 * (v0 - v1) + a + b,
        ])
    }

    /// Value and velocity (value units / s) at normalised time `u` in `[0, 1]`
    /// of a segment lasting `dt` seconds.
    #[must_use]
    pub fn eval(&self, u: f64, dt: f64) -> (f64, f64) {
        match *self {
            Self::Hold(v) => (v, 0.0),
            Self::Linear { v0, v1 } => (v0 + (v1 - v0) * u, (v1 - v0) / dt),
            Self::Cubic(c) => {
                let value = c[0] + u * (c[1] + u * (c[2] + u * c[3]));
                let d_du = c[1] + u * (2.0 * c[2] + u * 3.0 * c[3]);
                (value, d_du / dt)
            }
            Self::Bezier(b) => {
                let (value, d_ds) = b.eval(u);
                (value, d_ds / dt)
            }
        }
    }
}

//! Numbers as syntax: every value the emitter writes becomes an [`Expr`] that the checker
//! reads back to the same `f64`, and the formatter prints (its `number` writes the shortest
//! round-trip form, Rust's `{}` of `f64`).
//!
//! - A negative value is a unary minus on a non-negative literal (the grammar's literals
//!   have no sign); `-0` is written `0`.
//! - Lengths are bare numbers (metres), times carry `s`, angles carry `deg` only when the
//!   value in degrees is a decimal with at most [`DEGREE_DECIMALS`] places that the checker
//!   converts (`f64::to_radians`, `check/expr.rs`) back to the very same radians, else `rad`.
//! - A non-finite value cannot be written: the caller's [`Numbers`] records the first one
//!   and the whole script is refused.

use glam::{DQuat, DVec3};

use crate::lang::ast::{Expr, ExprKind, Span, Unit};

/// Most decimal places of an angle written in degrees (`12.5deg`, `-0.000001deg`).
pub const DEGREE_DECIMALS: i32 = 6;

/// Records the first non-finite value met, with a description of where it was.
#[derive(Debug, Default)]
pub struct Numbers {
    /// Where the first non-finite value was, e.g. `skeleton arm, joint elbow`.
    pub bad: Option<String>,
    /// What is being written now (for [`Numbers::bad`]).
    pub here: String,
}

impl Numbers {
    fn literal(&mut self, v: f64, unit: Option<Unit>) -> Expr {
        if !v.is_finite() && self.bad.is_none() {
            self.bad = Some(self.here.clone());
        }
        let v = if v.is_finite() { v } else { 0.0 };
        let lit = Expr {
            kind: ExprKind::Number {
                value: v.abs(),
                unit,
            },
            span: Span::default(),
        };
        if v < 0.0 {
            Expr {
                kind: ExprKind::Neg(Box::new(lit)),
                span: Span::default(),
            }
        } else {
            lit
        }
    }

    /// A bare number (a length in metres, a weight, a count, a frame rate).
    pub fn scalar(&mut self, v: f64) -> Expr {
        self.literal(v, None)
    }

    /// A mass in kilograms, `8kg`.
    pub fn kg(&mut self, v: f64) -> Expr {
        self.literal(v, Some(Unit::Kg))
    }

    /// A time in seconds, `0.5s`.
    pub fn seconds(&mut self, v: f64) -> Expr {
        self.literal(v, Some(Unit::S))
    }

    /// A speed in metres per second, `0.3m/s`.
    pub fn speed(&mut self, v: f64) -> Expr {
        self.literal(v, Some(Unit::MPerS))
    }

    /// An angle in radians: `30deg` when exact, else `0.5235987755982988rad`.
    pub fn angle(&mut self, rad: f64) -> Expr {
        match exact_degrees(rad) {
            Some(deg) => self.literal(deg, Some(Unit::Deg)),
            None => self.literal(rad, Some(Unit::Rad)),
        }
    }

    /// `(x, y, z)` of bare numbers (metres, or a direction).
    pub fn vec3(&mut self, v: DVec3) -> Expr {
        let items = v.to_array().map(|c| self.scalar(c)).into();
        tuple(items)
    }

    /// `quat(w, x, y, z)` of a unit quaternion, exactly as it is: the checker keeps a
    /// quaternion that is unit to rounding as written, so the same bits come back.
    pub fn quat(&mut self, q: DQuat) -> Expr {
        let parts = [q.w, q.x, q.y, q.z].map(|c| self.scalar(c));
        Expr {
            kind: ExprKind::Quat(Box::new(parts)),
            span: Span::default(),
        }
    }

    /// Coordinates of a joint: one value, or a tuple of them; angles or lengths.
    pub fn coords(&mut self, values: &[f64], angles: bool) -> Expr {
        let mut items: Vec<Expr> = values
            .iter()
            .map(|&v| {
                if angles {
                    self.angle(v)
                } else {
                    self.scalar(v)
                }
            })
            .collect();
        if items.len() == 1 {
            items.remove(0)
        } else {
            tuple(items)
        }
    }
}

/// `(a, b, ...)`.
pub(super) fn tuple(items: Vec<Expr>) -> Expr {
    Expr {
        kind: ExprKind::Tuple(items),
        span: Span::default(),
    }
}

/// The angle `rad` in degrees when a decimal of at most [`DEGREE_DECIMALS`] places reads
/// back, through the checker's `to_radians`, to exactly `rad`.
#[must_use]
pub fn exact_degrees(rad: f64) -> Option<f64> {
    if !rad.is_finite() {
        return None;
    }
    let scale = 10f64.powi(DEGREE_DECIMALS);
    let deg = (rad.to_degrees() * scale).round() / scale;
    // The checker converts the literal (non-negative) and negates: test that same path.
    let back = deg.abs().to_radians();
    let back = if deg < 0.0 { -back } else { back };
    (deg.is_finite() && back == rad).then_some(deg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_only_when_exact() {
        assert_eq!(exact_degrees(-45f64.to_radians()), Some(-45.0));
        assert_eq!(exact_degrees(12.5f64.to_radians()), Some(12.5));
        assert_eq!(exact_degrees(0.0), Some(0.0));
        assert_eq!(exact_degrees(0.1), None);
        assert_eq!(exact_degrees(1e-300), None);
        assert_eq!(exact_degrees(f64::NAN), None);
    }

    #[test]
    fn non_finite_values_are_recorded() {
        let mut n = Numbers {
            here: "joint a".into(),
            ..Numbers::default()
        };
        let _ = n.scalar(1.0);
        assert!(n.bad.is_none());
        let _ = n.angle(f64::INFINITY);
        let _ = n.scalar(f64::NAN);
        assert_eq!(n.bad.as_deref(), Some("joint a"));
    }
}

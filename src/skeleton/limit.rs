//! Per-coordinate joint limits.

/// An inclusive range `[lo, hi]` for one joint coordinate, in that coordinate's unit
/// (radians for angles, metres for translations).
///
/// # Invariants
/// `lo <= hi`, both finite (checked by the builder).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Lower bound, inclusive.
    pub lo: f64,
    /// Upper bound, inclusive.
    pub hi: f64,
}

impl Limit {
    /// A limit `[lo, hi]` (not validated: the builder checks it).
    #[must_use]
    pub const fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }

    /// `v` clamped into `[lo, hi]`. NaN stays NaN (callers reject non-finite values first).
    #[must_use]
    pub fn clamp(self, v: f64) -> f64 {
        v.max(self.lo).min(self.hi)
    }

    /// Whether `v` lies in `[lo - slack, hi + slack]`.
    #[must_use]
    pub fn contains(self, v: f64, slack: f64) -> bool {
        v >= self.lo - slack && v <= self.hi + slack
    }

    /// How far `v` lies outside the range (0 inside).
    #[must_use]
    pub fn violation(self, v: f64) -> f64 {
        (self.lo - v).max(v - self.hi).max(0.0)
    }

    /// The middle of the range.
    #[must_use]
    pub fn mid(self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
}

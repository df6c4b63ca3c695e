//! Swing-twist limits of a free (ball) joint: a swing cone about the rest direction (the
//! joint's local Y axis), circular or elliptical, and a twist range about local Y
//! (CONVENTIONS.md, Joints: "limits on a free joint are swing-twist").
//!
//! A rotation `q` splits as `q = swing · twist` with `twist` about local Y and `swing` about an
//! axis normal to Y (the swing-twist decomposition; Dobrowolski 2015, *Swing-twist
//! decomposition in Clifford algebra*): `twist` is the normalised projection of `q`'s vector
//! part on Y, `swing = q · twist⁻¹`. The swing is kept as its rotation vector `s = (sx, 0, sz)`:
//! a rotation about local X by `sx` tilts the Y axis toward +Z, about local Z by `sz` toward
//! -X. The cone holds `(sx / ax)² + (sz / az)² <= 1` with the half-angles `ax` (about X) and
//! `az` (about Z); `ax = az` is the circular cone of half-angle `ax`, the angle between the
//! rotated and the rest Y axis.

use std::f64::consts::PI;

use glam::{DQuat, DVec3};

use super::Limit;
use crate::math::{rotvec_exp, rotvec_log};

/// The swing-twist limits of a free joint (radians).
///
/// # Invariants
/// Half-angles in `[0, π]`; the twist range within `[-π, π]` with `lo <= hi` (the builder
/// checks both).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingTwist {
    /// Swing half-angles `(about local X, about local Z)`, radians; `None` for no cone.
    pub swing: Option<(f64, f64)>,
    /// Twist range about local Y, radians; `None` for no twist limit.
    pub twist: Option<Limit>,
}

impl SwingTwist {
    /// A circular cone of half-angle `half_angle` (radians) and no twist limit.
    #[must_use]
    pub const fn cone(half_angle: f64) -> Self {
        Self {
            swing: Some((half_angle, half_angle)),
            twist: None,
        }
    }

    /// The same limits with an elliptical cone: half-angles about local X and local Z.
    #[must_use]
    pub const fn with_ellipse(mut self, about_x: f64, about_z: f64) -> Self {
        self.swing = Some((about_x, about_z));
        self
    }

    /// The same limits with a twist range `[lo, hi]` about local Y (radians).
    #[must_use]
    pub const fn with_twist(mut self, lo: f64, hi: f64) -> Self {
        self.twist = Some(Limit::new(lo, hi));
        self
    }

    /// Whether the limits restrict anything.
    #[must_use]
    pub fn is_limiting(&self) -> bool {
        self.swing.is_some_and(|(a, b)| a < PI || b < PI)
            || self.twist.is_some_and(|t| t.lo > -PI || t.hi < PI)
    }

    /// Splits `q` into its swing rotation vector `(sx, 0, sz)` and its twist angle about Y
    /// in `[-π, π]` (radians). A half-turn swing (`q` has no Y or W part) has twist 0.
    #[must_use]
    pub fn decompose(q: DQuat) -> (DVec3, f64) {
        let q = if q.w < 0.0 { -q } else { q };
        let n = q.y.hypot(q.w);
        let (twist, angle) = if n < 1e-12 {
            (DQuat::IDENTITY, 0.0)
        } else {
            (
                DQuat::from_xyzw(0.0, q.y / n, 0.0, q.w / n),
                2.0 * q.y.atan2(q.w),
            )
        };
        let s = rotvec_log(q * twist.conjugate());
        (DVec3::new(s.x, 0.0, s.z), angle)
    }

    /// `swing · twist` from a swing rotation vector (its Y part ignored) and a twist angle.
    #[must_use]
    pub fn compose(swing: DVec3, twist: f64) -> DQuat {
        let s = rotvec_exp(DVec3::new(swing.x, 0.0, swing.z));
        (s * DQuat::from_rotation_y(twist)).normalize()
    }

    /// How far `q`'s swing lies out along its direction: `sqrt((sx/ax)² + (sz/az)²)` (1 on
    /// the cone, < 1 inside; `∞` off a zero half-angle), 0 without a cone.
    #[must_use]
    pub fn swing_ratio(&self, swing: DVec3) -> f64 {
        let Some((ax, az)) = self.swing else {
            return 0.0;
        };
        let part = |s: f64, a: f64| {
            if s == 0.0 {
                0.0
            } else if a <= 0.0 {
                f64::INFINITY
            } else {
                (s / a) * (s / a)
            }
        };
        (part(swing.x, ax) + part(swing.z, az)).sqrt()
    }

    /// How far `q` lies outside the limits (radians, 0 inside): the swing beyond the cone
    /// along its own direction, and the twist beyond its range.
    #[must_use]
    pub fn violation(&self, q: DQuat) -> f64 {
        let (s, t) = Self::decompose(q);
        let ratio = self.swing_ratio(s);
        let swing = if ratio > 1.0 {
            if ratio.is_finite() {
                s.length() * (1.0 - 1.0 / ratio)
            } else {
                s.length()
            }
        } else {
            0.0
        };
        let twist = self.twist.map_or(0.0, |l| l.violation(t));
        swing.max(twist)
    }

    /// Whether `q` lies inside the limits, within `slack` radians.
    #[must_use]
    pub fn contains(&self, q: DQuat, slack: f64) -> bool {
        self.violation(q) <= slack
    }

    /// `q` moved into the limits: the twist clamped to the nearer end of its range (on the
    /// circle), the swing scaled back onto the cone along its direction (the closest point
    /// for a circular cone). A rotation inside is returned as it is.
    #[must_use]
    pub fn project(&self, q: DQuat) -> DQuat {
        self.project_split(q).0
    }

    /// [`project`](Self::project), with `q`'s [`decompose`](Self::decompose) when `q` is
    /// returned as it is (inside the limits), for a caller that asks
    /// [`active_normals_of`](Self::active_normals_of) the same rotation next.
    #[must_use]
    pub fn project_split(&self, q: DQuat) -> (DQuat, Option<(DVec3, f64)>) {
        let (s, t) = Self::decompose(q);
        let (s2, t2) = self.project_parts(s, t);
        if s2 == s && t2 == t {
            return (q, Some((s, t)));
        }
        (Self::compose(s2, t2), None)
    }

    /// The projection of [`project`](Self::project) on the decomposed parts.
    #[must_use]
    pub fn project_parts(&self, swing: DVec3, twist: f64) -> (DVec3, f64) {
        let t = match self.twist {
            Some(l) if !l.contains(twist, 0.0) => {
                // Nearer end on the circle: a twist of 179° with range ±90° goes to 90°.
                let dist = |end: f64| {
                    let d = (twist - end).rem_euclid(2.0 * PI);
                    d.min(2.0 * PI - d)
                };
                if dist(l.lo) < dist(l.hi) { l.lo } else { l.hi }
            }
            _ => twist,
        };
        let mut s = swing;
        if let Some((ax, az)) = self.swing {
            if ax <= 0.0 {
                s.x = 0.0;
            }
            if az <= 0.0 {
                s.z = 0.0;
            }
            let ratio = self.swing_ratio(s);
            if ratio > 1.0 {
                // Scale a hair inside so that rounding never leaves it out by 1e-16.
                s *= (1.0 - 1e-13) / ratio;
            }
        }
        (s, t)
    }

    /// A rotation inside the limits from three uniform numbers in `[0, 1)`: the twist uniform
    /// in its range (or the circle), the swing uniform over the cone's ellipse (or, without a
    /// cone, over the disc of radius π: the swing axis uniform, the angle as `√u`).
    #[must_use]
    pub fn sample(&self, u: [f64; 3]) -> DQuat {
        let (lo, hi) = self
            .twist
            .map_or((-PI, PI), |l| (l.lo.max(-PI), l.hi.min(PI)));
        let t = lo + (hi - lo) * u[0];
        let (ax, az) = self.swing.unwrap_or((PI, PI));
        let (r, phi) = (u[1].sqrt(), 2.0 * PI * u[2]);
        let s = DVec3::new(ax * r * phi.cos(), 0.0, az * r * phi.sin());
        Self::compose(s, t)
    }

    /// The outward normals, in the joint's local tangent space (the step `δ` of
    /// `q · exp(δ)`), of the limits `q` sits on (within `1e-9` of the boundary): up to one for
    /// the cone and one for the twist; zero vectors where no limit is active. Central
    /// differences of the swing ratio and of the twist angle (step 1e-6 rad).
    #[must_use]
    pub fn active_normals(&self, q: DQuat) -> [DVec3; 2] {
        let (s, t) = Self::decompose(q);
        self.active_normals_of(q, (s, t))
    }

    /// [`active_normals`](Self::active_normals) of `q` given its
    /// [`decompose`](Self::decompose) `(s, t)` (the same numbers, one decomposition fewer).
    #[must_use]
    pub fn active_normals_of(&self, q: DQuat, (s, t): (DVec3, f64)) -> [DVec3; 2] {
        let mut out = [DVec3::ZERO; 2];
        let on_cone = self.swing.is_some() && self.swing_ratio(s) >= 1.0 - 1e-9;
        let twist_end = self.twist.and_then(|l| {
            if t >= l.hi - 1e-9 && l.hi < PI {
                Some(1.0)
            } else if t <= l.lo + 1e-9 && l.lo > -PI {
                Some(-1.0)
            } else {
                None
            }
        });
        if !on_cone && twist_end.is_none() {
            return out;
        }
        const H: f64 = 1e-6;
        let mut g_swing = DVec3::ZERO;
        let mut g_twist = DVec3::ZERO;
        for k in 0..3 {
            let mut e = DVec3::ZERO;
            e[k] = H;
            let (sp, tp) = Self::decompose(q * rotvec_exp(e));
            let (sm, tm) = Self::decompose(q * rotvec_exp(-e));
            let ratio = |v: DVec3| {
                let r = self.swing_ratio(v);
                if r.is_finite() { r } else { v.length() }
            };
            g_swing[k] = (ratio(sp) - ratio(sm)) / (2.0 * H);
            let mut dt = tp - tm;
            if dt > PI {
                dt -= 2.0 * PI;
            } else if dt < -PI {
                dt += 2.0 * PI;
            }
            g_twist[k] = dt / (2.0 * H);
        }
        if on_cone {
            out[0] = g_swing.normalize_or_zero();
        }
        if let Some(sign) = twist_end {
            out[1] = (g_twist * sign).normalize_or_zero();
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DQuat, b: DQuat) -> bool {
        a.dot(b).abs() > 1.0 - 1e-12
    }

    #[test]
    fn decompose_composes_back() {
        for &(x, y, z) in &[
            (0.3, 0.0, 0.0),
            (0.1, 0.7, -0.4),
            (0.0, -2.0, 0.0),
            (1.2, 2.5, 0.3),
        ] {
            let q = rotvec_exp(DVec3::new(x, y, z));
            let (s, t) = SwingTwist::decompose(q);
            assert!(s.y == 0.0);
            assert!(close(SwingTwist::compose(s, t), q), "{x} {y} {z}");
        }
        let (s, t) = SwingTwist::decompose(DQuat::from_rotation_y(1.0));
        assert!(s.length() < 1e-15 && (t - 1.0).abs() < 1e-15);
        let (s, t) = SwingTwist::decompose(DQuat::from_rotation_x(0.5));
        assert!((s.x - 0.5).abs() < 1e-15 && t.abs() < 1e-15);
    }

    #[test]
    fn cone_projection_lands_on_the_cone() {
        let lim = SwingTwist::cone(0.5).with_twist(-0.3, 0.2);
        let q = SwingTwist::compose(DVec3::new(0.9, 0.0, -0.6), 1.0);
        assert!(!lim.contains(q, 1e-9));
        let p = lim.project(q);
        assert!(lim.contains(p, 1e-12), "{}", lim.violation(p));
        let (s, t) = SwingTwist::decompose(p);
        assert!((s.length() - 0.5).abs() < 1e-9);
        assert!((t - 0.2).abs() < 1e-12);
        // Swing direction kept.
        assert!((s.normalize() - DVec3::new(0.9, 0.0, -0.6).normalize()).length() < 1e-9);
        // Inside stays exactly as it is.
        let inside = SwingTwist::compose(DVec3::new(0.1, 0.0, 0.2), 0.1);
        assert_eq!(lim.project(inside), inside);
    }

    /// The split projection gives the decomposition of a rotation it leaves as it is (none
    /// for one it moves), and the normals from it are those from the rotation.
    #[test]
    fn a_split_projection_hands_on_the_decomposition() {
        let lim = SwingTwist::cone(0.5).with_twist(-0.2, 0.2);
        let bits = |v: [DVec3; 2]| v.map(|n| n.to_array().map(f64::to_bits));
        let outside = SwingTwist::compose(DVec3::new(0.9, 0.0, -0.6), 1.0);
        let (p, parts) = lim.project_split(outside);
        assert_eq!((p, parts), (lim.project(outside), None));
        for q in [p, SwingTwist::compose(DVec3::new(0.1, 0.0, 0.2), 0.1)] {
            let (same, parts) = lim.project_split(q);
            assert_eq!((same, parts), (q, Some(SwingTwist::decompose(q))));
            let normals = lim.active_normals_of(q, SwingTwist::decompose(q));
            assert_eq!(bits(normals), bits(lim.active_normals(q)));
        }
        // The projected rotation sits on its limits: normals there.
        assert_ne!(lim.active_normals(p), [DVec3::ZERO; 2]);
    }

    #[test]
    fn ellipse_and_twist_wrap() {
        let lim = SwingTwist::cone(0.0)
            .with_ellipse(1.0, 0.25)
            .with_twist(-1.5, 1.5);
        // Along Z the cone is 0.25 wide: 0.2 is inside, 0.3 out.
        assert!(lim.contains(SwingTwist::compose(DVec3::Z * 0.2, 0.0), 0.0));
        assert!(!lim.contains(SwingTwist::compose(DVec3::Z * 0.3, 0.0), 1e-9));
        assert!(lim.contains(SwingTwist::compose(DVec3::X * 0.9, 0.0), 0.0));
        // 3.0 rad of twist is nearer to 1.5 than to -1.5 going round: 1.5.
        let (_, t) = SwingTwist::decompose(lim.project(DQuat::from_rotation_y(3.0)));
        assert!((t - 1.5).abs() < 1e-12);
        let (_, t) = SwingTwist::decompose(lim.project(DQuat::from_rotation_y(-3.1)));
        assert!((t + 1.5).abs() < 1e-12);
    }

    #[test]
    fn samples_are_inside() {
        let lim = SwingTwist::cone(0.7)
            .with_ellipse(0.7, 0.3)
            .with_twist(-0.4, 0.9);
        let mut u = 0.123f64;
        for _ in 0..500 {
            let mut next = || {
                u = (u * 9301.0 + 0.49297).fract();
                u
            };
            let q = lim.sample([next(), next(), next()]);
            assert!(lim.contains(q, 1e-12), "{}", lim.violation(q));
        }
    }

    #[test]
    fn active_normals_point_outward() {
        let lim = SwingTwist::cone(0.5).with_twist(-0.3, 0.3);
        let q = lim.project(SwingTwist::compose(DVec3::X * 0.9, 0.8));
        let [ns, nt] = lim.active_normals(q);
        assert!(ns.length() > 0.5 && nt.length() > 0.5);
        // A small step along a normal leaves the limits, against it stays inside.
        for n in [ns, nt] {
            assert!(!lim.contains(q * rotvec_exp(n * 1e-3), 1e-6));
        }
        assert!(lim.contains(q * rotvec_exp(-(ns + nt) * 1e-3), 1e-9));
        let inside = SwingTwist::compose(DVec3::X * 0.1, 0.0);
        assert_eq!(lim.active_normals(inside), [DVec3::ZERO; 2]);
    }
}

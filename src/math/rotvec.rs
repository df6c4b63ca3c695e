//! Rotation vectors: the exponential and logarithm maps between `R³` and unit quaternions.
//!
//! A rotation vector `v = θ u` is the rotation by `θ = |v|` radians about the unit axis `u`;
//! its quaternion is `(cos θ/2, u sin θ/2)` (CONVENTIONS.md, axis-angle). Free joints appear
//! in the generalized coordinates `q` as rotation vectors.
//!
//! Both maps use Taylor expansions near `θ = 0` so that they stay accurate to machine precision
//! there (`sin(θ/2)/θ` would lose digits), and the log map uses `atan2` so it is accurate near
//! `θ = π` as well. Source: Grassia, "Practical Parameterization of Rotations Using the
//! Exponential Map", J. Graphics Tools 3(3), 1998.

use glam::{DQuat, DVec3};

/// Quaternion of the rotation vector `v` (radians): `(cos(|v|/2), v sin(|v|/2)/|v|)`.
///
/// Exact to rounding for every finite `v`, including `v = 0` and `|v| ≥ π` (which wrap).
#[must_use]
pub fn rotvec_exp(v: DVec3) -> DQuat {
    let theta2 = v.length_squared();
    let theta = theta2.sqrt();
    // s = sin(θ/2)/θ; Taylor: 1/2 - θ²/48 + θ⁴/3840 (error below 1e-17 for θ < 1e-3).
    let (s, c) = if theta < 1e-3 {
        (
            0.5 - theta2 / 48.0 + theta2 * theta2 / 3840.0,
            1.0 - theta2 / 8.0 + theta2 * theta2 / 384.0,
        )
    } else {
        let (sh, ch) = (0.5 * theta).sin_cos();
        (sh / theta, ch)
    };
    DQuat::from_xyzw(v.x * s, v.y * s, v.z * s, c)
}

/// Rotation vector of the unit quaternion `q`, with angle in `[0, π]` (the shortest
/// representative: `q` and `-q` give the same vector).
///
/// Accurate near 0 (series) and near π (`atan2` instead of `acos`).
#[must_use]
pub fn rotvec_log(q: DQuat) -> DVec3 {
    // Choose the hemisphere w >= 0 so the angle is at most π.
    let q = if q.w < 0.0 { -q } else { q };
    let v = DVec3::new(q.x, q.y, q.z);
    let sin_half = v.length();
    if sin_half < 1e-8 {
        // θ ≈ 2 sin(θ/2) / cos(θ/2) to second order: v * 2 / w (w > 0 here).
        return v * (2.0 / q.w.max(f64::MIN_POSITIVE));
    }
    let theta = 2.0 * sin_half.atan2(q.w);
    v * (theta / sin_half)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn zero_is_identity() {
        assert_eq!(rotvec_exp(DVec3::ZERO), DQuat::IDENTITY);
        assert_eq!(rotvec_log(DQuat::IDENTITY), DVec3::ZERO);
    }

    #[test]
    fn matches_axis_angle() {
        let v = DVec3::new(0.3, -0.2, 0.9);
        let q = rotvec_exp(v);
        let r = DQuat::from_axis_angle(v.normalize(), v.length());
        assert!(q.abs_diff_eq(r, 1e-15));
    }

    #[test]
    fn near_pi() {
        let axis = DVec3::new(1.0, 2.0, -0.5).normalize();
        for eps in [0.0, 1e-12, 1e-9, 1e-6] {
            let v = axis * (std::f64::consts::PI - eps);
            let back = rotvec_log(rotvec_exp(v));
            // At exactly π, v and -v are the same rotation.
            let err = (back - v).length().min(if eps == 0.0 {
                (back + v).length()
            } else {
                f64::MAX
            });
            assert!(err < 1e-9, "{eps}: {back} vs {v}");
            assert!(
                rotvec_exp(back).abs_diff_eq(rotvec_exp(v), 1e-12)
                    || rotvec_exp(back).abs_diff_eq(-rotvec_exp(v), 1e-12)
            );
        }
    }

    proptest! {
        #[test]
        fn log_exp_round_trip(x in -1.0f64..1.0, y in -1.0f64..1.0, z in -1.0f64..1.0, scale in 0.0f64..(std::f64::consts::PI - 1e-6)) {
            let d = DVec3::new(x, y, z);
            prop_assume!(d.length() > 1e-9);
            let v = d.normalize() * scale;
            let q = rotvec_exp(v);
            prop_assert!((q.length() - 1.0).abs() < 1e-14);
            let back = rotvec_log(q);
            prop_assert!((back - v).length() < 1e-12 * (1.0 + scale), "{back} vs {v}");
        }

        #[test]
        fn tiny_vectors_are_exact(x in -1e-6f64..1e-6, y in -1e-6f64..1e-6, z in -1e-6f64..1e-6) {
            let v = DVec3::new(x, y, z);
            let back = rotvec_log(rotvec_exp(v));
            prop_assert!((back - v).length() <= 1e-20 + 1e-14 * v.length());
        }
    }
}
